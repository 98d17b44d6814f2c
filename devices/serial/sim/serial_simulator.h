#pragma once
// SerialSimulator: a RIASMC serial device on a pseudo-terminal, for tests and for trying the
// serial backend without hardware (riasmc-serial-sim is a thin command line around it).
//
// It opens a pty pair (PseudoTerminal), runs the device side of the protocol
// (DeviceEndpoint, the same code as the AVR firmware) in its own thread with a poll(2) loop
// on absolute CLOCK_MONOTONIC deadlines (SCHED_FIFO when allowed), and drives a plant
// (riasmc::Plant; unless another is given, the first-order lag of
// devices/common/first_order_plant.h) with the output the endpoint applies: the plant
// advances once per plant sample period, and a MEASUREMENT of plant.output() goes out once
// per device sample period (default 200 Hz, changed by SET_RATE).
//
// Fault injection (SimulatorOptions), to test a host against a bad link:
//  - garbage bursts of random bytes (may contain 0x00) written between frames;
//  - MEASUREMENT frames dropped (their sequence numbers are used: the host sees a gap) or
//    truncated (cut at a random point, then the next frame follows);
//  - MEASUREMENT frames delayed by a fixed time (all, or with a probability: those then
//    arrive after their successors);
//  - single-bit corruption of bytes received from the host (tests the device's decoder);
//  - a silent period (no frame at all is sent, received frames are still handled);
//  - a hang-up at a given time: the master side is closed, the host's port fails; the
//    device keeps running and its watchdog applies the safe output;
//  - a different protocol version in INFO, or no reply at all (mute);
//  - a boot delay: deaf for a while after the host first talks to it (an Arduino's reset
//    and bootloader when the port opens).
//
// Records for tests: every output the endpoint applied (value, seq, safe or host), and
// counters. Threading: start()/stop() from one owner thread; the accessors are thread-safe
// (mutex or atomics) and may be called while the simulator runs.

#include "core/plant.h"
#include "devices/serial/codec/messages.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace riasmc::serial {

struct SimulatorOptions
{
    InfoMessage info = defaultInfo(); ///< what INFO announces (ranges, rates, version...)
    std::uint32_t seed = 1;           ///< random generator seed for the faults
    bool mute = false;                ///< never send anything (a silent or absent device)
    double garbageBurstsPerSecond = 0.0;
    int garbageBurstMaxBytes = 24;
    double dropProbability = 0.0;      ///< per MEASUREMENT
    double truncateProbability = 0.0;  ///< per MEASUREMENT
    double delayMs = 0.0;              ///< added to a delayed MEASUREMENT
    double delayProbability = 1.0;     ///< per MEASUREMENT, when delayMs > 0
    double rxCorruptProbability = 0.0; ///< per received byte: one random bit flipped
    double silentStart = -1.0;         ///< s after start(); < 0: never
    double silentDuration = 0.0;       ///< s
    double hangupAt = -1.0;            ///< s after start(); < 0: never
    double errorAt = -1.0;             ///< s after start(): one ERROR frame (BAD_VALUE); < 0: never
    /// A board that resets when its port opens (an Arduino): the device boots this long after
    /// the first byte from the host arrives, and everything received before is lost.
    double bootDelayMs = 0.0;

    /// INFO of the built-in lag plant: y and u normalised to [0, 1], safe output 0,
    /// rates 50/100/200/500/1000 Hz (default 200), watchdog 10..5000 ms (default 100).
    static InfoMessage defaultInfo();
};

/// The plant's own description into INFO: the output range is the plant's input range (its
/// actuator's, e.g. the SMA rig's current driver, 0 .. SmaParams::driverMaxCurrent) where it
/// is bounded, and the units are the plant's.
void describePlant(InfoMessage &info, const riasmc::Plant &plant);

/// One output the device applied.
struct AppliedOutput
{
    double time = 0.0; ///< s since start()
    float value = 0.0f;
    std::uint16_t seq = 0; ///< SET_OUTPUT seq (for safe outputs: the last applied one)
    bool safe = false;     ///< HELLO / DISARM / watchdog, not a host value
};

class SerialSimulator
{
public:
    /// `plant` may be null: a first-order lag (tau 0.1 s, gain 1, 5 ms) is used, with
    /// options.info as given. A plant given describes itself in INFO (describePlant()).
    explicit SerialSimulator(SimulatorOptions options = {},
                             std::unique_ptr<riasmc::Plant> plant = nullptr);
    ~SerialSimulator();
    SerialSimulator(const SerialSimulator &) = delete;
    SerialSimulator &operator=(const SerialSimulator &) = delete;

    /// Opens the pty and starts the device thread. False with *error on failure.
    bool start(std::string *error = nullptr);
    /// Stops the thread and closes the pty (idempotent).
    void stop();
    /// The slave side to open as a serial port (valid after start()).
    std::string slavePath() const { return m_slavePath; }

    /// Closes the master now (as if the cable were pulled), from any thread.
    void hangUp() { m_hangupRequested.store(true); }
    bool hungUp() const { return m_hungUp.load(); }
    /// CLOCK_MONOTONIC time of the hang-up in microseconds (0 before).
    std::int64_t hangupMonotonicUs() const { return m_hangupUs.load(); }

    std::vector<AppliedOutput> appliedOutputs() const;
    bool armed() const { return m_armed.load(); }
    bool watchdogTripped() const { return m_tripped.load(); }
    float currentOutput() const { return m_output.load(); }
    std::uint32_t rxFrames() const { return m_rxFrames.load(); }
    std::uint32_t rxErrors() const { return m_rxErrors.load(); }
    std::uint32_t measurementsSent() const { return m_measurementsSent.load(); }
    std::uint32_t garbageBytesSent() const { return m_garbageBytes.load(); }
    std::uint32_t framesDropped() const { return m_dropped.load(); }
    std::uint32_t framesTruncated() const { return m_truncated.load(); }
    std::uint32_t framesDelayed() const { return m_delayedCount.load(); }
    std::uint16_t rateHz() const { return m_rateHz.load(); }

    static std::int64_t monotonicUs();
    /// Whether the device thread got SCHED_FIFO (priority kThreadPriority).
    bool realtime() const { return m_realtime.load(); }
    static constexpr int kThreadPriority = 50;

private:
    class Hardware;
    void run();

    /// What the plant gets for the applied (f32) output.
    double plantInput(float applied) const;
    SimulatorOptions m_options;
    std::unique_ptr<riasmc::Plant> m_plant;
    std::unique_ptr<Hardware> m_hardware;
    std::string m_slavePath;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_hangupRequested{false};
    std::atomic<bool> m_hungUp{false};
    std::atomic<std::int64_t> m_hangupUs{0};
    std::atomic<bool> m_realtime{false};
    std::atomic<bool> m_armed{false};
    std::atomic<bool> m_tripped{false};
    std::atomic<float> m_output{0.0f};
    std::atomic<std::uint16_t> m_rateHz{0};
    std::atomic<std::uint32_t> m_rxFrames{0}, m_rxErrors{0}, m_measurementsSent{0},
        m_garbageBytes{0}, m_dropped{0}, m_truncated{0}, m_delayedCount{0};
    mutable std::mutex m_recordMutex;
    std::vector<AppliedOutput> m_applied;
};

} // namespace riasmc::serial
