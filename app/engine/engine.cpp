#include "app/engine/engine.h"

#include "app/engine/safety_layer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace riasmc {

namespace {

template <std::size_t N> void copyText(char (&dst)[N], const std::string &src)
{
    std::snprintf(dst, sizeof dst, "%s", src.c_str());
}

} // namespace

SafetyConfig safetyConfig(const EngineConfig &c, double safeOutput)
{
    SafetyConfig s;
    s.samplePeriod = c.samplePeriod;
    s.outputMin = c.outputMin;
    s.outputMax = c.outputMax;
    s.slewRate = c.slewRate;
    s.watchdogCycles = c.watchdogCycles;
    s.safeOutput = safeOutput;
    return s;
}

class Engine::Hooks final : public LoopHooks
{
public:
    explicit Hooks(Engine &e) : m_e(e), m_safety(safetyConfig(e.m_config, e.m_io.safeOutput())) {}

    void beginCycle(long k, double t) override
    {
        m_k = k;
        m_t = t;
        // m_cmd, not a local: a Command holds a whole ParamValues (1 kB), too much to zero and
        // destroy every cycle for a mailbox that is nearly always empty.
        Command &cmd = m_cmd;
        while (m_e.m_mailbox.pop(cmd)) {
            EngineEvent ev;
            ev.k = k;
            ev.t = t;
            if (cmd.kind == Command::Kind::Params) {
                ev.kind = EngineEvent::Kind::ParamsApplied;
                ev.table = m_e.m_controller.paramTable();
                ev.before = m_e.m_controller.paramValues();
                m_e.m_controller.applyParams(cmd.values);
                ev.after = m_e.m_controller.paramValues();
            } else {
                ev.kind = EngineEvent::Kind::EstimatorReset;
                m_e.m_controller.reset();
            }
            m_e.pushLoopEvent(ev);
        }
        const bool latched = m_e.m_eStop.load(std::memory_order_acquire);
        if (latched != m_lastEStop) {
            EngineEvent ev;
            ev.kind = latched ? EngineEvent::Kind::EStop : EngineEvent::Kind::Resumed;
            ev.k = k;
            ev.t = t;
            std::snprintf(ev.text, sizeof ev.text, "%s",
                          latched ? "e-stop latched: safe output held"
                                  : "control resumed: the controller drives the output again");
            m_e.pushLoopEvent(ev);
            m_lastEStop = latched;
        }
    }

    const char *checkInput(int status, Sample &sample) override
    {
        // The text first: an EngineEvent (two ParamValues) is built only for a notice.
        char text[sizeof EngineEvent::text];
        while (m_e.m_io.takeNotice(text, sizeof text)) {
            EngineEvent notice;
            std::snprintf(notice.text, sizeof notice.text, "%s", text);
            notice.kind = EngineEvent::Kind::Info;
            notice.k = m_k;
            notice.t = m_t;
            m_e.pushLoopEvent(notice);
        }
        if (sample.flags & kFlagRejectedInput) {
            if (m_rejected++ == 0) {
                double value = 0.0, lo = 0.0, hi = 0.0;
                m_e.m_io.rejection(value, lo, hi);
                EngineEvent ev;
                ev.kind = EngineEvent::Kind::Info;
                ev.k = m_k;
                ev.t = m_t;
                const char *why = std::isfinite(value) ? "outside" : "not finite, so not in";
                std::snprintf(ev.text, sizeof ev.text,
                              "measurement rejected at k = %ld: %.9g is %s the device's input "
                              "range [%.9g, %.9g]; the controller holds the last valid "
                              "measurement",
                              m_k, value, why, lo, hi);
                m_e.pushLoopEvent(ev);
            }
            m_e.m_rejected.store(m_rejected, std::memory_order_relaxed);
        }
        return m_safety.checkInput(status, m_k);
    }

    const char *checkOutput(double u, Sample &sample) override
    {
        return m_safety.checkOutput(u, sample, m_k);
    }

    double filterOutput(double u, Sample &sample) override
    {
        // The e-stop state of this cycle was sampled in beginCycle(): a reset takes effect at
        // the next cycle boundary (as its event says), but an e-stop pressed since then acts
        // on this cycle's output at once, and is logged at this k.
        if (!m_lastEStop && m_e.m_eStop.load(std::memory_order_acquire)) {
            EngineEvent ev;
            ev.kind = EngineEvent::Kind::EStop;
            ev.k = m_k;
            ev.t = m_t;
            std::snprintf(ev.text, sizeof ev.text, "%s", "e-stop latched: safe output held");
            m_e.pushLoopEvent(ev);
            m_lastEStop = true;
        }
        return m_safety.filterOutput(u, sample, m_lastEStop);
    }

    void endCycle(const Sample &sample) override
    {
        if (m_e.m_config.pacing.mode != Pacing::Mode::Fast)
            m_e.m_latency.add(sample.wakeLatencyUs, sample.flags & kFlagOverrun);
        m_e.m_cycles.store(sample.k + 1, std::memory_order_relaxed);
    }

private:
    Engine &m_e;
    long m_k = 0;
    double m_t = 0.0;
    std::uint64_t m_rejected = 0;
    bool m_lastEStop = false;
    SafetyLayer m_safety;
    Command m_cmd;
};

class Engine::Sink final : public SampleSink
{
public:
    explicit Sink(Engine &e) : m_e(e) {}
    void consume(const Sample &in) override
    {
        const Sample *out = &in;
        if (!m_e.m_monitors.empty()) {
            // The monitors' columns on a copy (a fixed-size value: no allocation).
            m_annotated = in;
            for (SampleMonitor *monitor : m_e.m_monitors)
                if (const char *text = monitor->observe(m_annotated)) {
                    m_event.kind = EngineEvent::Kind::Info;
                    m_event.k = in.k;
                    m_event.t = in.t;
                    std::snprintf(m_event.text, sizeof m_event.text, "%s", text);
                    m_e.pushLoopEvent(m_event);
                }
            out = &m_annotated;
        }
        const Sample &sample = *out;
        if (m_e.m_loopThreadConsumer)
            m_e.m_loopThreadConsumer->consume(sample);
        for (auto &ring : m_e.m_consumers) {
            if (m_wait)
                ring->pushWait(sample);
            else
                ring->tryPush(sample);
        }
    }

private:
    Engine &m_e;
    const bool m_wait = m_e.m_config.pacing.mode == Pacing::Mode::Fast;
    Sample m_annotated;
    EngineEvent m_event; ///< a member: an event holds two ParamValues (2 kB)
};

Engine::Engine(Controller &controller, LoopIo &io, const Reference &reference,
               const EngineConfig &config)
    : m_controller(controller), m_io(io), m_reference(reference), m_config(config),
      m_hooks(std::make_unique<Hooks>(*this)), m_sink(std::make_unique<Sink>(*this)),
      m_loop(controller, io, reference, *m_sink, m_hooks.get()), m_mailbox(kMailboxCapacity)
{
    m_submitted = controller.paramValues();
}

Engine::~Engine()
{
    requestStop();
    for (auto &ring : m_consumers)
        ring->abandon();
    if (m_thread.joinable())
        m_thread.join();
}

SpscRing<Sample> &Engine::addSampleConsumer(std::size_t capacity)
{
    m_consumers.push_back(
        std::make_unique<SpscRing<Sample>>(capacity ? capacity : m_config.ringCapacity));
    return *m_consumers.back();
}

void Engine::start()
{
    m_running.store(true, std::memory_order_release);
    m_thread = std::thread([this] { threadMain(); });
    // Wait until the thread has its scheduling settled, so realtimeStatus() is meaningful.
    while (!m_rtDone.load(std::memory_order_acquire))
        std::this_thread::yield();
}

void Engine::threadMain()
{
    const bool paced = m_config.pacing.mode != Pacing::Mode::Fast;
    if (paced && m_config.requestRealtime) {
        std::string status;
#if defined(__SANITIZE_ADDRESS__)
        status = "mlockall skipped (AddressSanitizer build)";
#else
        if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
            status = "mlockall";
        else
            status = std::string("mlockall refused (") + std::strerror(errno) + ")";
#endif
        sched_param sp{};
        sp.sched_priority = m_config.realtimePriority;
        const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
        if (rc == 0)
            status = "SCHED_FIFO " + std::to_string(m_config.realtimePriority) + " and " + status;
        else
            status = std::string("SCHED_FIFO refused (") + std::strerror(rc) +
                     "; running SCHED_OTHER) and " + status;
        m_realtimeStatus = status;
    } else {
        m_realtimeStatus = paced ? "SCHED_OTHER (real-time scheduling not requested)"
                                 : "SCHED_OTHER (unpaced run)";
    }
    // Touch the stack the loop will use, so that no page fault happens in the first cycles.
    volatile char stack[64 * 1024];
    for (std::size_t i = 0; i < sizeof stack; i += 4096)
        stack[i] = 0;
    m_rtDone.store(true, std::memory_order_release);

    LoopOptions options;
    options.steps = m_config.cycles;
    options.samplePeriod = m_config.samplePeriod;
    options.pacing = m_config.pacing;
    m_outcome = m_loop.run(options);

    if (const std::uint64_t rejected = m_rejected.load(std::memory_order_relaxed)) {
        EngineEvent ev;
        ev.kind = EngineEvent::Kind::Info;
        ev.k = m_outcome.cycles > 0 ? m_outcome.cycles - 1 : 0;
        ev.t = ev.k * m_config.samplePeriod;
        std::snprintf(ev.text, sizeof ev.text,
                      "%llu measurement(s) rejected in all (not finite or outside the device's "
                      "input range; flag rejected_input)",
                      static_cast<unsigned long long>(rejected));
        pushLoopEvent(ev);
    }

    if (m_outcome.end == LoopOutcome::End::Fault) {
        EngineEvent ev;
        ev.kind = EngineEvent::Kind::Fault;
        ev.k = m_outcome.cycles - 1;
        ev.t = ev.k * m_config.samplePeriod;
        copyText(ev.text, m_outcome.message);
        pushLoopEvent(ev);
    }
    { // Every run's last event says how it ended (a stop with the reason given, e.g. a signal).
        EngineEvent ev;
        ev.kind = EngineEvent::Kind::RunEnd;
        ev.k = m_outcome.cycles;
        ev.t = ev.k * m_config.samplePeriod;
        // Formatted in place: the control thread allocates nothing.
        const char *how = m_outcome.end == LoopOutcome::End::Completed ? "run completed"
                          : m_outcome.end == LoopOutcome::End::Stopped ? "run stopped"
                                                                       : "run ended by a fault";
        const char *why = m_outcome.end == LoopOutcome::End::Completed ? ""
                          : !m_outcome.message.empty()                 ? m_outcome.message.c_str()
                                                                       : "stop requested";
        std::snprintf(ev.text, sizeof ev.text, "%s after %ld samples%s%s", how, m_outcome.cycles,
                      *why ? ": " : "", why);
        pushLoopEvent(ev);
    }
#if !defined(__SANITIZE_ADDRESS__)
    if (paced && m_config.requestRealtime)
        munlockall();
#endif
    m_running.store(false, std::memory_order_release);
    m_finished.store(true, std::memory_order_release);
}

LoopOutcome Engine::wait()
{
    if (m_thread.joinable())
        m_thread.join();
    return m_outcome;
}

std::optional<ParamError> Engine::submitParams(const ParamValues &values)
{
    EngineEvent ev;
    ev.k = cyclesDone();
    ev.t = ev.k * m_config.samplePeriod;
    ev.table = m_controller.paramTable();
    ev.before = m_submitted;
    ev.after = values;
    std::optional<ParamError> error = m_controller.checkParams(values);
    if (!error && !m_mailbox.tryPush(Command{Command::Kind::Params, values}))
        error = ParamError{"mailbox", "full",
                           "at most " + std::to_string(kMailboxCapacity) + " pending commands",
                           "the loop is not cycling"};
    if (error) {
        ev.kind = EngineEvent::Kind::ParamsRefused;
        copyText(ev.text, error->message("controller."));
        logEvent(ev);
        return error;
    }
    m_submitted = values;
    return std::nullopt;
}

void Engine::logEvent(const EngineEvent &event)
{
    for (auto &channel : m_eventChannels) {
        std::lock_guard<std::mutex> lock(channel->m_mutex);
        channel->m_owner.push_back(event);
    }
}

void Engine::pushLoopEvent(const EngineEvent &event)
{
    for (auto &channel : m_eventChannels)
        channel->m_ring.tryPush(event);
}

Engine::EventChannel &Engine::addEventConsumer()
{
    m_eventChannels.push_back(std::unique_ptr<EventChannel>(new EventChannel()));
    return *m_eventChannels.back();
}

bool Engine::EventChannel::pop(EngineEvent &out)
{
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (!m_owner.empty()) {
            out = m_owner.front();
            m_owner.pop_front();
            return true;
        }
    }
    return m_ring.pop(out);
}

std::optional<std::string> Engine::requestEstimatorReset()
{
    if (m_mailbox.tryPush(Command{Command::Kind::ResetEstimator, {}}))
        return std::nullopt;
    const std::string why = "estimator reset refused: the command mailbox is full (" +
                            std::to_string(kMailboxCapacity) +
                            " pending commands; the loop is not cycling)";
    EngineEvent ev;
    ev.kind = EngineEvent::Kind::Info;
    ev.k = cyclesDone();
    ev.t = ev.k * m_config.samplePeriod;
    copyText(ev.text, why);
    logEvent(ev);
    return why;
}

void Engine::eStop()
{
    m_eStop.store(true, std::memory_order_release);
}

void Engine::releaseEStop()
{
    m_eStop.store(false, std::memory_order_release);
}

void Engine::note(EngineEvent::Kind kind, const std::string &text, long k)
{
    EngineEvent ev;
    ev.kind = kind;
    ev.k = k;
    ev.t = k < 0 ? std::nan("") : k * m_config.samplePeriod;
    copyText(ev.text, text);
    logEvent(ev);
}

std::string Engine::realtimeStatus() const
{
    return m_rtDone.load(std::memory_order_acquire) ? m_realtimeStatus : std::string();
}

ParamValues Engine::currentParams() const
{
    return m_submitted;
}

} // namespace riasmc
