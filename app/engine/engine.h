#pragma once
// The control engine: one control thread running the ControlLoop on absolute deadlines,
// with the command mailbox, the safety layer, the watchdog and the telemetry rings.
//
//   GUI / CLI thread                    control thread                 consumers
//   submitParams() --validate--> mailbox --applied at a cycle boundary--> events ring
//   (the controller's table values: Controller::checkParams off the loop,
//    Controller::applyParams on it; the engine names no controller type)
//   eStop()/releaseEStop() ----> atomics                                  samples rings
//                                 read -> step -> safety -> write ------> (recorder, GUI)
//
// Safety layer (app/engine/safety_layer.h, the one the tuner's evaluations use too), in
// order: e-stop latch (safe output until releaseEStop()), output clamp to [outputMin,
// outputMax], optional slew-rate limit (|du/dt| <= slewRate; preset key safety.slew_rate).
// Watchdog (safety.watchdog_cycles): a device read that fails, or that brings no fresh
// measurement for watchdogCycles cycles in a row, ends the run with the safe output driven
// (outcome Fault; the record is kept).
//
// Threading: the public methods are for the owner thread (GUI or CLI) unless noted; the
// control thread allocates nothing after start() (buffers are sized in the constructor).

#include "core/controller.h"
#include "core/param_table.h"
#include "core/reference.h"
#include "core/run_loop.h"
#include "core/sample.h"
#include "core/sample_monitor.h"
#include "core/spsc_ring.h"
#include "core/timing_stats.h"

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace riasmc {

struct EngineConfig
{
    double samplePeriod = 1.0;
    long cycles = 0; ///< <= 0: until stop()
    Pacing pacing;
    bool requestRealtime = true; ///< ask for SCHED_FIFO + mlockall when paced
    int realtimePriority = 80;
    int watchdogCycles = 50; ///< stale reads in a row before the watchdog trips (0: off)
    double outputMin = -1e300, outputMax = 1e300; ///< safety clamp
    double slewRate = 0.0; ///< max |du/dt| in output units per second (0: off)
    std::size_t ringCapacity = 1u << 15;
};

struct SafetyConfig;
/// The safety layer's part of an engine configuration, with the device's safe output.
SafetyConfig safetyConfig(const EngineConfig &config, double safeOutput);

/// One entry of the run's event log.
struct EngineEvent
{
    enum class Kind
    {
        ParamsApplied,
        ParamsRefused,
        EStop,
        EStopReset, ///< the operator reset the E-STOP: the output stays safe (ISO 13850)
        Resumed,    ///< the safe output released: the controller drives the output again
        EstimatorReset,
        Fault,
        RunEnd, ///< the last event of every run: how it ended (completed, stopped, fault)
        Info
    };
    Kind kind = Kind::Info;
    long k = 0;
    double t = 0.0;
    /// ParamsApplied / ParamsRefused: the controller's table (static storage) and the values
    /// before and after; ParamTable::diff names the changed keys.
    const ParamTable *table = nullptr;
    ParamValues before, after;
    /// Room for a device's whole error (Device::kMaxErrorText, 480) and what the engine says
    /// before it: the event log keeps the message stderr shows (200 cut EtherCAT's faults).
    char text[560] = {};
};

class Engine
{
public:
    /// controller, io and reference must outlive the engine; submitParams() changes the
    /// controller's parameters (Controller::paramTable()).
    Engine(Controller &controller, LoopIo &io, const Reference &reference,
           const EngineConfig &config);
    ~Engine();
    Engine(const Engine &) = delete;
    Engine &operator=(const Engine &) = delete;

    /// A telemetry ring for one consumer; call before start(). Unpaced runs wait for the
    /// consumer when its ring is full (nothing lost); paced runs never wait (drops counted).
    SpscRing<Sample> &addSampleConsumer(std::size_t capacity = 0);

    /// A consumer called with every sample on the control thread itself, before the rings
    /// (no copy into a ring, no hand-off to another thread); call before start(). It must
    /// keep to what the pacing allows: RunSession gives one to unpaced runs only (the
    /// headless runs' metrics), where nothing waits for the loop's deadlines.
    void setLoopThreadConsumer(SampleSink *sink) { m_loopThreadConsumer = sink; }
    /// A monitor (core/sample_monitor.h: the twin) that adds its columns to every sample on
    /// the control thread before any consumer sees it, and whose warnings become Info
    /// events; call before start(). It never changes the output. Not owned.
    void addMonitor(SampleMonitor *monitor) { m_monitors.push_back(monitor); }

    /// The event log as one consumer sees it: events of the loop (applied changes, e-stop,
    /// faults) and of the owner thread (refused changes). One consumer per channel.
    class EventChannel
    {
    public:
        /// Consumer thread. Events of the owner thread first, then the loop's.
        bool pop(EngineEvent &out);

    private:
        friend class Engine;
        EventChannel() : m_ring(1024) {}
        SpscRing<EngineEvent> m_ring; ///< from the control thread
        std::mutex m_mutex;           ///< guards m_owner (never taken by the control thread)
        std::deque<EngineEvent> m_owner;
    };
    /// Call before start().
    EventChannel &addEventConsumer();

    /// Starts the control thread.
    void start();
    /// Asks the loop to stop at the next cycle boundary (any thread).
    void requestStop() { m_loop.requestStop(); }
    /// The same, logged as an info event with reason (e.g. "interrupted by SIGTERM").
    void requestStop(const std::string &reason) { m_loop.requestStop(reason); }
    /// Any thread: ends the run as a fault at the next cycle boundary (safe output driven,
    /// fault event logged), e.g. when the record can no longer be written.
    void requestFault(const std::string &message) { m_loop.requestFault(message); }
    /// Waits for the control thread; returns how the run ended.
    LoopOutcome wait();
    bool running() const { return m_running.load(std::memory_order_acquire); }
    bool finished() const { return m_finished.load(std::memory_order_acquire); }

    /// Validates (off the loop, Controller::checkParams) and queues a parameter change, as
    /// the values of the controller's table; the loop applies it at the next cycle boundary.
    /// A refused one is logged as an event and never reaches the loop.
    std::optional<ParamError> submitParams(const ParamValues &values);
    /// The controller's table (nullptr: it has no live parameters).
    const ParamTable *paramTable() const { return m_controller.paramTable(); }
    /// Queues an estimator reset (Controller::reset at the next cycle boundary). Refused
    /// (the reason returned and logged as an event) when the command mailbox is full.
    std::optional<std::string> requestEstimatorReset();
    /// Any thread. Latches the safe output until releaseEStop().
    void eStop();
    /// Any thread: the controller drives the output again from the next cycle (logged by the
    /// loop as Resumed). The operator's reset of an E-STOP is not this: it starts nothing
    /// (app::RunController holds the output until a deliberate Resume).
    void releaseEStop();
    bool eStopLatched() const { return m_eStop.load(std::memory_order_acquire); }
    /// Owner thread: an event of the owner's in the log at the current cycle (k < 0 and t
    /// NaN: before the run, e.g. an E-STOP pressed while no run was on).
    void note(EngineEvent::Kind kind, const std::string &text, long k);

    LatencySummary latency() const { return m_latency.summary(); }
    /// "SCHED_FIFO 80 and mlockall" or why it was refused (set once the thread started).
    std::string realtimeStatus() const;
    long cyclesDone() const { return m_cycles.load(std::memory_order_relaxed); }
    /// Measurements the input guard rejected so far (flag rejected_input; any thread).
    std::uint64_t rejectedInputs() const { return m_rejected.load(std::memory_order_relaxed); }
    const EngineConfig &config() const { return m_config; }
    /// The parameters the loop runs with, as of the last accepted change (owner thread).
    ParamValues currentParams() const;
    /// Owner thread: an event for every event consumer, before the loop's (e.g. the fault of
    /// a device that could not be connected, in a record of a run that never started).
    void logEvent(const EngineEvent &event);

private:
    class Hooks;
    class Sink;
    struct Command
    {
        enum class Kind
        {
            Params,
            ResetEstimator
        } kind = Kind::Params;
        ParamValues values;
    };
    void threadMain();

    Controller &m_controller;
    LoopIo &m_io;
    const Reference &m_reference;
    EngineConfig m_config;
    std::unique_ptr<Hooks> m_hooks;
    std::unique_ptr<Sink> m_sink;
    ControlLoop m_loop;
    void pushLoopEvent(const EngineEvent &event); ///< control thread
    std::vector<std::unique_ptr<SpscRing<Sample>>> m_consumers;
    SampleSink *m_loopThreadConsumer = nullptr;
    std::vector<SampleMonitor *> m_monitors;
    std::vector<std::unique_ptr<EventChannel>> m_eventChannels;
    static constexpr int kMailboxCapacity = 64;
    SpscRing<Command> m_mailbox;
    std::atomic<bool> m_eStop{false};
    std::atomic<bool> m_running{false}, m_finished{false};
    std::atomic<long> m_cycles{0};
    std::atomic<std::uint64_t> m_rejected{0};
    LatencyHistogram m_latency;
    std::thread m_thread;
    LoopOutcome m_outcome;
    std::string m_realtimeStatus;
    ParamValues m_submitted; ///< owner thread's view of the latest accepted parameters
    std::atomic<bool> m_rtDone{false};
};

} // namespace riasmc
