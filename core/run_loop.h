#pragma once
// The one control loop: couples a controller, an I/O endpoint (a simulated plant or a
// device) and a reference, and yields one Sample per cycle. Headless runs, the GUI's
// engine and hardware runs all use this loop; only the pacing differs.
//
// Cycle k (nominal time t = k Ts):
//   wait for the deadline t0 + k Ts / factor (not in Fast mode), or, in real time with an
//   I/O that clocks the loop (LoopIo::clocksLoop: a device streaming on its own clock), for
//   the device's next measurement (at most 2 Ts after the previous one arrived)
//   y(k)   <- io.read(t)
//   u(k)   <- controller.step(y(k), y*(k+1))
//   hooks.checkOutput(u, sample)           (non-finite controller state: fault, safe output)
//   u      <- hooks.filterOutput(u)         (safety layer: limits, rate, e-stop)
//   io.write(t, u);  sink.consume(sample k)
//
// Threading: run() executes on the calling thread (the control thread) and does not
// allocate; requestStop() may be called from any thread. A paced loop waits for a deadline
// in slices of at most kStopPollNs, so a stop ends even a slow-motion run within that time.

#include "core/controller.h"
#include "core/plant.h"
#include "core/reference.h"
#include "core/sample.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <optional>
#include <string>

namespace riasmc {

/// How the loop is paced.
struct Pacing
{
    enum class Mode
    {
        Fast,
        RealTime,
        Scaled
    };
    Mode mode = Mode::Fast;
    double factor = 1.0; ///< Scaled: this many times real time
    /// The factors parse() accepts: from a thousandth of real time (a 1 s sample lasts
    /// 1000 s) to a million times real time.
    static constexpr double kMinFactor = 1e-3, kMaxFactor = 1e6;
    /// "fast", "realtime" or a factor in [kMinFactor, kMaxFactor] ("10" = ten times real
    /// time); nullopt for anything else.
    static std::optional<Pacing> parse(const std::string &text);
    std::string toString() const;
};

/// The loop's view of what it controls.
class LoopIo
{
public:
    enum class Status
    {
        Ok,
        Stale,
        Error
    };
    virtual ~LoopIo() = default;
    /// Real-time: the measurement for cycle time t; may fill sample.extra / nExtra.
    virtual Status read(double t, double &y, Sample &sample) = 0;
    /// Real-time: apply u for the cycle. Stale: not applied, the device holds its safe
    /// output (the loop then records the safe output as applied).
    virtual Status write(double t, double u) = 0;
    /// Whether the loop, paced in real time, runs one cycle per measurement of the I/O
    /// (waitInput) instead of on its own deadlines: a device that samples on its own clock.
    virtual bool clocksLoop() const { return false; }
    /// Real-time, for clocksLoop(): blocks until a measurement not yet read is there (true,
    /// arrivalNs = when it reached the host, CLOCK_MONOTONIC) or until `until` (false).
    virtual bool waitInput(const timespec & /*until*/, std::int64_t & /*arrivalNs*/)
    {
        return false;
    }
    /// The output that is safe to hold (e.g. 0 A).
    virtual double safeOutput() const = 0;
    /// Drive the safe output after a fault or at the end (may block briefly).
    virtual void goSafe() = 0;
    /// Non-real-time: what went wrong after an Error.
    virtual std::string errorText() const { return {}; }
    /// Real-time: the oldest event the device reported and the loop has not logged yet (e.g.
    /// a slave fault and its recovery), copied NUL-terminated into text; false if none.
    virtual bool takeNotice(char * /*text*/, std::size_t /*capacity*/) { return false; }
    /// Real-time: whether a measurement was rejected by the input guard (DeviceIo), with the
    /// last rejected value and the accepted range (for the event log).
    virtual bool rejection(double & /*value*/, double & /*min*/, double & /*max*/) const
    {
        return false;
    }
};

/// A simulated plant as a LoopIo: write(u) advances the plant one sample.
class PlantIo final : public LoopIo
{
public:
    explicit PlantIo(Plant &plant, double safe = 0.0) : m_plant(plant), m_safe(safe) {}
    Status read(double t, double &y, Sample &sample) override;
    Status write(double t, double u) override;
    double safeOutput() const override { return m_safe; }
    void goSafe() override {}

private:
    Plant &m_plant;
    double m_safe;
};

/// Receives every sample on the control thread; must not block (push to a ring).
class SampleSink
{
public:
    virtual ~SampleSink() = default;
    virtual void consume(const Sample &sample) = 0;
};

/// Per-cycle hooks of the engine (mailbox, safety); the defaults do nothing.
class LoopHooks
{
public:
    virtual ~LoopHooks() = default;
    /// At the cycle boundary, before the read (apply queued parameter changes here).
    virtual void beginCycle(long /*k*/, double /*t*/) {}
    /// After the read: the watchdog. Returns a fault text to end the run (the safe output is
    /// then driven), or nullptr to go on.
    virtual const char *checkInput(int /*LoopIo::Status*/ /*status*/, Sample & /*sample*/)
    {
        return nullptr;
    }
    /// After the controller step (u and the controller's fields of the sample filled):
    /// returns a fault text to end the run with the safe output driven, or nullptr.
    virtual const char *checkOutput(double /*u*/, Sample & /*sample*/) { return nullptr; }
    /// The safety layer: returns the output to write; may set flags in the sample.
    virtual double filterOutput(double u, Sample & /*sample*/) { return u; }
    /// After the write, with the complete sample (timing statistics).
    virtual void endCycle(const Sample & /*sample*/) {}
};

struct LoopOptions
{
    long steps = 0;            ///< cycles to run (k = 0 .. steps-1); <= 0: until stopped
    double samplePeriod = 1.0; ///< Ts in seconds
    Pacing pacing;
    /// Pacing only: nominal seconds per cycle of wall time = samplePeriod / factor.
};

struct LoopOutcome
{
    enum class End
    {
        Completed,
        Stopped,
        Fault
    };
    End end = End::Completed;
    long cycles = 0;
    std::string message;
};

class ControlLoop
{
public:
    /// The longest a paced loop sleeps before it looks at a stop request again.
    static constexpr long long kStopPollNs = 20'000'000;
    ControlLoop(Controller &controller, LoopIo &io, const Reference &reference, SampleSink &sink,
                LoopHooks *hooks = nullptr);
    /// Runs on the calling thread until the steps are done, a stop is requested, or the
    /// I/O fails (then the safe output is driven and the outcome says why).
    LoopOutcome run(const LoopOptions &options);
    void requestStop() { m_stop.store(true, std::memory_order_release); }
    /// Any thread: ends the run at the next cycle boundary (or during a paced wait) with
    /// outcome Stopped and reason as its message (e.g. "interrupted by SIGTERM"). The first
    /// reason given counts.
    void requestStop(const std::string &reason) { requestEnd(reason, false); }
    /// Any thread: ends the run at the next cycle boundary as a fault (e.g. the record can no
    /// longer be written): the safe output is driven, the outcome is Fault with this message.
    void requestFault(const std::string &message) { requestEnd(message, true); }
    bool stopRequested() const { return m_stop.load(std::memory_order_acquire); }

private:
    Controller &m_controller;
    LoopIo &m_io;
    const Reference &m_reference;
    SampleSink &m_sink;
    LoopHooks *m_hooks;
    std::atomic<bool> m_stop{false};
    void requestEnd(const std::string &text, bool fault);
    /// The stop or fault request's text: m_endState 0 none, 1 being written, 2 ready.
    std::atomic<int> m_endState{0};
    bool m_endFault = false;
    char m_endText[200] = {};
};

} // namespace riasmc
