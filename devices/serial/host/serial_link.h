#pragma once
// SerialLink: the I/O side of the serial backend. It owns a QThread with its own event loop
// in which a QSerialPort talks the RIASMC serial protocol (docs/serial-protocol.md), and it
// exchanges values with the control thread without locks:
//
//   control thread                     I/O thread (event loop)
//   sendOutput(u) --LatestValue + eventfd wake--> SET_OUTPUT(seq, u) --> port
//   takeSample()  <--SampleStream (in order)--- MEASUREMENT <-- port
//   waitSample()  <--futex wake---------------- (a loop clocked by the device)
//   fault()       <--atomic (release/acquire)-- hang-up, silence, device watchdog trip
//
// Faults (raised once, in the I/O thread, until the next open()):
//  - the port reports an error (a pseudo-terminal or USB adapter that hangs up makes the
//    read fail: QSerialPort::ResourceError);
//  - monitoring on and no valid frame for the watchdog period (a silent or babbling link);
//  - monitoring on, the device armed, and a MEASUREMENT says it is no longer armed, or an
//    ERROR says its watchdog tripped.
// Lost frames are gaps in the MEASUREMENT sequence numbers that the device clock agrees
// with: a jump of the sequence number larger than the device time explains (a device that
// restarted its counter, or garbage that passed the CRC) counts as one corrupt frame and as
// at most the frames the device clock says passed, never as thousands of lost frames.
//
// The device's clock is not the host's (a board's ceramic resonator is +-0.5 % off). The link
// measures their ratio from the fastest frames: per half second of device time it keeps the
// measurement with the smallest transport delay (host arrival minus device timestamp, skew
// removed), and the ratio is the median slope between those points over the last ~30 s
// (clockRatio(); Theil-Sen: robust to a stretch of held-back frames).
// A late frame is a measurement whose transport delay, with the skew removed, is more than one
// sample period above the smallest of the current and the previous half second, or one that
// arrives after a newer one (those are moved from the lost count to the late count; they are
// not used). Without the skew correction a board 0.5 % slow makes every frame "late" after
// a second at 200 Hz.
//
// Measurements reach the control thread in order (SampleStream): a loop clocked by the device
// (waitSample) sees every sample once.
//
// Between ARM and the control loop's first output (the engine's start: memory locking and
// buffers can take longer than the device's watchdog on a loaded machine) the device holds
// its safe output; the I/O thread keeps its watchdog fed meanwhile with SET_WATCHDOG (same
// period, harmless). From the first output on only the control loop's frames feed it.
//
// The I/O thread asks for SCHED_FIFO at kIoThreadPriority (below a control thread at 80) and
// runs with the normal policy when that is refused.
//
// Threading: see each method. The owner thread (GUI/CLI) calls open/close/command methods;
// the control thread calls the real-time methods; counters may be read from any thread.

#include "devices/device.h"
#include "devices/latest_value.h"
#include "devices/sample_stream.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "devices/serial/codec/frame_decoder.h"

class QObject;
class QThread;
class QSerialPort;
class QSocketNotifier;
class QTimer;

namespace riasmc::dev {

/// One measurement as the I/O thread hands it to the control thread.
struct SerialSample
{
    double value = 0.0;
    double deviceTime = 0.0; ///< unwrapped device clock, seconds since the first sample
    double appliedOutput = 0.0;
    std::uint32_t status = 0;
    std::uint16_t lastOutputSeq = 0;
    std::uint16_t seq = 0;
};

/// The device clock against the host's, from the fastest measurements (I/O thread only).
class ClockSkew
{
public:
    /// A measurement taken at device time deviceUs (unwrapped) reached the host at hostUs.
    /// Returns its transport delay above the best recently seen, skew removed (us).
    double add(std::int64_t hostUs, std::int64_t deviceUs);
    void reset();
    /// Device seconds per host second (0 until measured over at least a second).
    double ratio() const { return m_ratio; }
    /// Device time the ratio is measured over, s.
    double span() const { return m_span; }

private:
    struct Point
    {
        std::int64_t hostUs = 0, deviceUs = 0;
    };
    double delayOf(const Point &p) const
    {
        return static_cast<double>(p.hostUs) - m_hostPerDevice * static_cast<double>(p.deviceUs);
    }
    static constexpr int kPoints = 64; ///< half seconds: ~32 s of history
    static constexpr std::int64_t kWindowUs = 500000;
    Point m_points[kPoints]; ///< the best point of each completed window (a ring)
    int m_count = 0, m_head = 0;
    Point m_best; ///< of the current window
    bool m_haveBest = false;
    std::int64_t m_windowEndUs = 0;
    double m_hostPerDevice = 1.0;
    double m_ratio = 0.0, m_span = 0.0;
    double m_slopes[kPoints * (kPoints - 1) / 2] = {}; ///< scratch of the median
};

/// An INFO, ACK or ERROR frame for the owner thread.
struct SerialReply
{
    std::uint8_t type = 0;
    std::uint16_t seq = 0;
    std::vector<std::uint8_t> payload;
};

class SerialLink
{
public:
    enum Fault : int
    {
        kNoFault = 0,
        kFaultPort,
        kFaultSilent,
        kFaultDeviceDisarmed
    };

    SerialLink();
    ~SerialLink();
    SerialLink(const SerialLink &) = delete;
    SerialLink &operator=(const SerialLink &) = delete;

    // --- owner thread, non-real-time (may block, bounded) ---

    /// Starts the I/O thread and opens `port` at `baud` (8N1, no flow control). On failure
    /// the thread is stopped again and the message names the port and the reason.
    Result open(const std::string &port, int baud);
    /// Closes the port and stops the thread (idempotent).
    void close();
    bool isOpen() const { return m_thread != nullptr; }
    /// Queues a command frame; returns its sequence number.
    std::uint16_t sendCommand(std::uint8_t type, const std::uint8_t *payload, std::size_t length);
    /// Waits up to `timeoutMs` for a reply accepted by `match` (replies not matched stay
    /// queued). Returns false on timeout or when a fault is raised meanwhile.
    bool waitReply(const std::function<bool(const SerialReply &)> &match, int timeoutMs,
                   SerialReply *out);
    void clearReplies();
    /// Silence and disarm detection on (period = watchdog), with the sample rate for the
    /// late-frame test; off with watchdogMs = 0.
    void setMonitoring(int watchdogMs, int rateHz);
    /// The device's output range as INFO announced it (binary32): every SET_OUTPUT value is
    /// rounded to f32 and limited to it in f32, as the device compares (before the first
    /// output; owner thread).
    void setOutputRange(float min, float max)
    {
        m_outputMin.store(min, std::memory_order_relaxed);
        m_outputMax.store(max, std::memory_order_relaxed);
    }
    /// Whether the device is meant to be armed (set after ACK(ARM) arrives, cleared on DISARM).
    /// Setting it starts an ARM epoch: measurements the device took before it was armed may
    /// still arrive after the ACK (a slow link, a delayed stream); they report "not armed"
    /// and are told apart from a device that disarmed itself: a measurement belongs to the
    /// epoch once one reported ARMED, or once its lastOutputSeq is an output of this epoch.
    /// A device that reports ARMED in none within max(2 watchdog periods, 500 ms) of the
    /// ACK is a fault. (Owner thread, while the control loop does not send outputs.)
    void setExpectArmed(bool armed);
    /// Bytes received since open() and the decoder's error counts (for messages).
    std::uint64_t bytesReceived() const { return m_bytesReceived.load(std::memory_order_relaxed); }
    std::string decoderSummary() const;
    /// The fault message (valid once fault() != kNoFault).
    std::string faultMessage() const;
    const std::string &portName() const { return m_portName; }
    /// Whether the I/O thread got SCHED_FIFO (priority kIoThreadPriority).
    bool realtime() const { return m_realtime; }
    static constexpr int kIoThreadPriority = 60;

    // --- control thread, real-time safe (no allocation, no lock; wake = one eventfd write) ---

    /// The next measurement not yet taken (in order; a reader more than
    /// SampleStream::kMaxBacklog behind jumps to the newest); true if there was one.
    bool takeSample(SerialSample &out) { return m_samples.take(out); }
    /// Blocks until a measurement not yet taken is there (true, *arrivalNs when it reached the
    /// host) or until untilNs (CLOCK_MONOTONIC) passed, or a fault is raised.
    bool waitSample(std::int64_t untilNs, std::int64_t *arrivalNs);
    /// From now on takeSample() starts with the newest measurement, none before it counted
    /// as skipped (the control thread does not read meanwhile: activate()).
    void restartSamples() { m_samples.clear(); }
    /// Measurements that arrived but were passed over by takeSample().
    std::uint64_t skippedSamples() const { return m_samples.skipped(); }
    /// Publishes the newest output (sequence numbers 1, 2, ...) and wakes the I/O thread.
    void sendOutput(double value);
    /// Asks the I/O thread to send DISARM (the device then applies its own safe output).
    void requestSafeOutput();
    Fault fault() const { return static_cast<Fault>(m_fault.load(std::memory_order_acquire)); }
    /// NUL-terminated fault text, valid once fault() != kNoFault.
    const char *faultText() const { return m_faultText; }

    /// The frame counters (any thread); the stale cycles are the device's to count.
    const DeviceCounters &counters() const { return m_counters; }
    /// Where the link says, once, what it measured of the device's clock (owner sets it before
    /// open(); called on the I/O thread).
    void setNoticeSink(std::function<void(const char *)> sink) { m_noticeSink = std::move(sink); }

private:
    struct Output
    {
        double value = 0.0;
        std::uint16_t seq = 0;
    };

    // I/O thread only.
    void setupInThread(const std::string &port, int baud, Result *result);
    void teardownInThread();
    void onReadyRead();
    void onPortError(int error);
    void onWake();
    void onMonitorTick();
    void handleFrame(const serial::Frame &frame);
    void handleMeasurement(const serial::Frame &frame);
    void checkArmed(std::uint8_t status, std::uint16_t lastOutputSeq);
    void writeFrame(std::uint8_t type, std::uint16_t seq, const std::uint8_t *payload,
                    std::size_t length);
    void raiseFault(Fault kind, const std::string &text);
    std::int64_t nowUs() const;

    std::string m_portName;
    QThread *m_thread = nullptr;
    QObject *m_context = nullptr; // lives in m_thread; receiver of queued calls
    QSerialPort *m_port = nullptr;
    QSocketNotifier *m_wakeNotifier = nullptr;
    QTimer *m_monitorTimer = nullptr;
    int m_wakeFd = -1;
    bool m_realtime = false;

    serial::FrameDecoder m_decoder; // I/O thread
    std::int64_t m_lastValidRxUs = 0;
    bool m_haveMeasurement = false;
    std::uint16_t m_lastMeasurementSeq = 0;
    std::uint32_t m_lastDeviceTimeUs = 0;
    std::int64_t m_deviceTimeUs = 0; // unwrapped
    ClockSkew m_skew;
    bool m_clockNoticed = false;
    std::function<void(const char *)> m_noticeSink;

    std::atomic<int> m_watchdogMs{0};
    std::atomic<int> m_rateHz{200};
    std::atomic<bool> m_expectArmed{false};
    std::atomic<std::uint32_t> m_armEpoch{0};       // +1 per setExpectArmed(true)
    std::atomic<std::uint16_t> m_armFirstOutput{1}; // first output seq of the epoch
    std::atomic<std::int64_t> m_armedAtUs{0};       // when the epoch began
    std::uint32_t m_seenEpoch = 0;                  // I/O thread
    bool m_epochConfirmed = false;                  // I/O thread: ARMED seen in this epoch
    std::uint16_t m_sentOutputSeq = 0;              // I/O thread: last SET_OUTPUT sent
    std::int64_t m_lastTxUs = 0;                    // I/O thread: last frame sent
    std::atomic<bool> m_safeRequested{false};
    std::atomic<float> m_outputMin{-3.4e38f}, m_outputMax{3.4e38f};

    SampleStream<SerialSample> m_samples; // I/O -> control
    LatestValue<Output> m_outputs;        // control -> I/O
    std::uint16_t m_outputSeq = 0;        // control thread
    std::atomic<std::uint16_t> m_commandSeq{0};

    std::atomic<int> m_fault{kNoFault};
    char m_faultText[320] = {};

    mutable std::mutex m_replyMutex;
    std::condition_variable m_replyCondition;
    std::deque<SerialReply> m_replies;

    std::atomic<std::uint64_t> m_bytesReceived{0};
    DeviceCounters m_counters;
    std::atomic<std::uint32_t> m_crcErrors{0}, m_cobsErrors{0}, m_otherDecodeErrors{0};
};

} // namespace riasmc::dev
