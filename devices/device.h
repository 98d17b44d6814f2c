#pragma once
// The device interface: what the control engine reads measurements from and writes
// actuation to. Qt-free. A lifecycle in the manner of ros2_control hardware components:
//
//   Unconfigured --configure(settings[, plant])--> Inactive --activate()--> Active
//        ^                                  |  ^                      |
//        +-------------cleanup()------------+  +-----deactivate()-----+
//   any state --fault--> Error (outputs safe) --deactivate()/cleanup()--> Inactive/Unconfigured
//
// The public methods are non-virtual and enforce the lifecycle; backends implement the
// protected do*() hooks. write() in any state but Active is refused and never reaches the
// hardware; deactivate() writes the safe output before the link goes quiet.
//
// Threading contract:
//  - info(), configure(), activate(), deactivate(), cleanup(), lastError(): non-real-time,
//    called by the engine's owner thread (GUI or CLI) while the loop is not cycling, or by
//    the control thread at start/stop. They may allocate and block (bounded by timeouts).
//  - read(), write(), stats(): real-time, control thread only. They must not allocate,
//    lock a contended mutex, log, or block: slow links exchange latest values with their own
//    I/O thread.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "core/plant_factory.h"
#include "core/setting_spec.h"
#include "core/spsc_ring.h"

namespace riasmc::dev {

// The settings schema type is core's (core/setting_spec.h), shared with the simulated
// plants' schemas: one type for every settings form.
using riasmc::makeSetting;
using riasmc::Settings;
using riasmc::SettingSpec;
using riasmc::SettingValue;
using riasmc::withCheck;

struct Range
{
    double min = 0.0;
    double max = 0.0;
};

/// Self-description of a backend.
struct DeviceInfo
{
    std::string name;        ///< backend name used as device.type ("sim", "serial", ...)
    std::string displayName; ///< for the GUI
    std::string version;     ///< backend version
    std::string yName = "y"; ///< the measurement the controller reads
    std::string yUnit;
    Range yRange;
    std::string uName = "u"; ///< the actuation the controller drives
    std::string uUnit;
    Range uRange;
    double safeOutput = 0.0;
    std::vector<double> samplePeriods; ///< supported periods in seconds; empty: any
    /// The period the configured device runs at (its rate setting), 0 when it has none:
    /// the control loop runs at this period unless the scenario sets one.
    double samplePeriod = 0.0;
    std::vector<SettingSpec> settings;
    std::vector<std::string> extraColumns; ///< names of Measurement::extra, for the CSV
    /// The device samples on its own clock and streams its measurements: a paced control loop
    /// runs one cycle per measurement (Device::waitMeasurement), not on the host's deadlines,
    /// since no two clocks agree (a board's ceramic resonator is +-0.5 % off).
    bool clocksLoop = false;
    /// The backend simulates a plant: it takes the plant typed, configure(settings, plant)
    /// (the preset's plant section read into core's PlantConfig), not as a setting.
    bool simulatesPlant = false;
    /// Checks the settings together, after each passed its own check and the defaults are
    /// filled in (e.g. a sample rate the baud rate cannot carry): "" when they fit, else the
    /// whole message, naming the values and what is valid. validateSettings() runs it, so a
    /// combination that cannot work is refused as input before anything is opened.
    std::function<std::string(const Settings &)> checkCombination;
};

enum class DeviceState
{
    Unconfigured,
    Inactive,
    Active,
    Error
};
const char *toString(DeviceState state);

enum class IoStatus
{
    Ok,      ///< fresh value exchanged
    Stale,   ///< no fresh measurement this cycle; the value is the last one
    Refused, ///< not allowed in this lifecycle state (nothing reached the hardware)
    /// write(): not applied; the device holds its safe output for now (e.g. while a slave
    /// fault is being recovered). The loop records the safe output as what was applied.
    Held,
    Error ///< the device failed; the engine goes safe
};

/// Result of a non-real-time call: ok, or a message saying what went wrong.
struct Result
{
    bool ok = true;
    std::string message;
    static Result success() { return {}; }
    static Result failure(std::string text) { return {false, std::move(text)}; }
    explicit operator bool() const { return ok; }
};

constexpr int kMaxDeviceExtra = 8;

struct Measurement
{
    double y = 0.0;
    double deviceTime = 0.0; ///< device timestamp in seconds (or the host time if none)
    int nExtra = 0;
    double extra[kMaxDeviceExtra] = {};
};

/// Counters every backend keeps (read from the control thread; atomics for other readers).
struct DeviceStats
{
    std::uint64_t framesSent = 0;
    std::uint64_t framesReceived = 0;
    std::uint64_t lostFrames = 0;  ///< replies that never came
    std::uint64_t lateFrames = 0;  ///< replies that came after their cycle
    std::uint64_t errorFrames = 0; ///< corrupt / rejected frames
    /// Errors the device itself reported while running (the serial protocol's ERROR frames):
    /// each is also a notice, for the event log.
    std::uint64_t deviceErrors = 0;
    std::uint64_t staleCycles = 0; ///< read() returned Stale
    /// Measurements that arrived but were never read (the reader fell behind): a loop clocked
    /// by the device (DeviceInfo::clocksLoop) should have none.
    std::uint64_t skippedSamples = 0;
    /// The device's clock rate over the host's (1.005: the device's clock runs 0.5 % fast),
    /// measured from its timestamps; 0 while unknown or for a device without a clock.
    double clockRatio = 0.0;
};

/// DeviceStats as a backend counts them: any thread adds, any thread reads (relaxed atomics,
/// each counter a statistic of its own). Real-time safe and lock-free.
struct DeviceCounters
{
    std::atomic<std::uint64_t> framesSent{0};
    std::atomic<std::uint64_t> framesReceived{0};
    std::atomic<std::uint64_t> lostFrames{0};
    std::atomic<std::uint64_t> lateFrames{0};
    std::atomic<std::uint64_t> errorFrames{0};
    std::atomic<std::uint64_t> deviceErrors{0};
    std::atomic<std::uint64_t> staleCycles{0};
    std::atomic<std::uint64_t> skippedSamples{0};
    std::atomic<double> clockRatio{0.0};

    /// Adds n to one of the counters.
    static void add(std::atomic<std::uint64_t> &counter, std::uint64_t n = 1)
    {
        counter.fetch_add(n, std::memory_order_relaxed);
    }
    static std::uint64_t value(const std::atomic<std::uint64_t> &counter)
    {
        return counter.load(std::memory_order_relaxed);
    }
    DeviceStats snapshot() const;
    void reset(); ///< every counter to 0 (a new configuration)
};

class Device
{
public:
    virtual ~Device() = default;
    Device(const Device &) = delete;
    Device &operator=(const Device &) = delete;

    /// Self-description (non-real-time).
    virtual DeviceInfo info() const = 0;

    Result configure(const Settings &settings);
    /// The same with the plant to simulate, typed: for a backend whose info() says
    /// simulatesPlant; refused by every other. configure(settings) of such a backend
    /// simulates the default PlantConfig.
    Result configure(const Settings &settings, const PlantConfig &plant);
    Result activate();
    Result deactivate();
    void cleanup();

    /// Real-time: fetch the newest measurement for the cycle at time t (seconds since start).
    IoStatus read(double t, Measurement &out);
    /// Real-time: send u for the cycle at time t. Refused unless Active.
    IoStatus write(double t, double u);
    /// Real-time, for a device whose info() says clocksLoop: blocks until a measurement that
    /// read() has not returned yet is there, or until untilNs (CLOCK_MONOTONIC, ns) passed.
    /// True if there is one, with *arrivalNs the time it reached the host. Other devices
    /// return false at once.
    bool waitMeasurement(std::int64_t untilNs, std::int64_t *arrivalNs)
    {
        return doWaitMeasurement(untilNs, arrivalNs);
    }

    DeviceState state() const { return m_state.load(std::memory_order_acquire); }
    /// Message of the last failure (non-real-time; any thread: published under a lock held
    /// only for a copy of at most kMaxErrorText bytes).
    std::string lastError() const;
    static constexpr std::size_t kMaxErrorText = 480;

    /// An event the backend reports while running (e.g. a slave fault and its recovery),
    /// for the run's event log.
    struct Notice
    {
        char text[kMaxErrorText] = {}; ///< as long as an error: a slave fault names 3 terminals
    };
    /// Real-time safe (control thread, the one consumer): the oldest notice not yet taken.
    bool takeNotice(Notice &out) { return m_notices.pop(out); }
    /// Notices lost because the consumer did not take them in time.
    std::uint64_t droppedNotices() const { return m_notices.drops(); }
    virtual DeviceStats stats() const { return {}; }
    /// The last fault the backend handled by itself without an error (e.g. a terminal that
    /// dropped out of OP and was recovered); empty when there was none (non-real-time).
    virtual std::string lastNotice() const { return {}; }

    /// Validates settings against the schema of info(): unknown keys, wrong types and values
    /// out of range are refused with a message naming the key, the value and what is valid.
    /// Missing keys take their defaults (filled into the returned map).
    static Result validateSettings(const DeviceInfo &info, const Settings &in, Settings *out);

protected:
    Device() = default;
    virtual Result doConfigure(const Settings &settings) = 0;
    /// configure(settings, plant): a backend that simulates a plant overrides it (and says
    /// DeviceInfo::simulatesPlant); the default refuses.
    virtual Result doConfigurePlant(const Settings &settings, const PlantConfig &plant);
    virtual Result doActivate() = 0;
    virtual Result doDeactivate() = 0;
    virtual void doCleanup() = 0;
    virtual IoStatus doRead(double t, Measurement &out) = 0;
    virtual IoStatus doWrite(double t, double u) = 0;
    virtual bool doWaitMeasurement(std::int64_t /*untilNs*/, std::int64_t * /*arrivalNs*/)
    {
        return false;
    }
    /// Called when read/write report Error: drive the safe output if the link allows.
    virtual void doSafeOutput() {}
    /// Records a failure message (sanitised, cut at kMaxErrorText). Any thread; does not
    /// allocate (a fixed buffer under a briefly held lock), so a control thread may call it.
    void setError(const char *message);
    void setError(const std::string &message) { setError(message.c_str()); }
    /// For one writer thread at a time (the backend's I/O thread): queue a notice (sanitised,
    /// truncated to fit). Does not allocate.
    void postNotice(const char *text);

private:
    Result configureWith(const Settings &settings, const PlantConfig *plant);

    std::atomic<DeviceState> m_state{DeviceState::Unconfigured};
    mutable std::mutex m_errorMutex;
    char m_lastError[kMaxErrorText + 1] = {};
    riasmc::SpscRing<Notice> m_notices{32};
};

/// Device-supplied text made safe for files and terminals: valid UTF-8 is kept, except
/// control characters (C0 incl. CR, LF, TAB, ESC, BEL; DEL; C1), which, like bytes that are
/// not valid UTF-8, are written as \xHH; at most maxBytes of input are kept (then "...").
/// Every backend passes what a device says (names, units, error texts) through it.
std::string printableText(const char *text, std::size_t length, std::size_t maxBytes = 256);
inline std::string printableText(const std::string &text, std::size_t maxBytes = 256)
{
    return printableText(text.data(), text.size(), maxBytes);
}

/// Text form of a setting value (for messages and CSV headers).
std::string toText(const SettingValue &value);

} // namespace riasmc::dev
