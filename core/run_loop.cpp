#include "core/run_loop.h"

#include "core/cli_args.h"
#include "core/params.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <utility>

namespace riasmc {

std::optional<Pacing> Pacing::parse(const std::string &text)
{
    Pacing p;
    if (text == "fast") {
        p.mode = Mode::Fast;
        return p;
    }
    if (text == "realtime" || text == "1") {
        p.mode = Mode::RealTime;
        return p;
    }
    // Not std::strtod: under a locale with a decimal comma (Qt sets the user's), it would
    // refuse "2.5" and take "2,5".
    const std::optional<double> parsed = cli::parseNumber(text);
    const double f = parsed ? *parsed : 0.0;
    if (!parsed || !(f >= kMinFactor) || !(f <= kMaxFactor))
        return std::nullopt;
    p.mode = Mode::Scaled;
    p.factor = f;
    return p;
}

std::string Pacing::toString() const
{
    switch (mode) {
    case Mode::Fast:
        return "fast";
    case Mode::RealTime:
        return "realtime";
    case Mode::Scaled:
        return formatNumber(factor);
    }
    return "?";
}

LoopIo::Status PlantIo::read(double, double &y, Sample &sample)
{
    y = m_plant.output();
    const int n = m_plant.extraCount() < kMaxExtra ? m_plant.extraCount() : kMaxExtra;
    sample.nExtra = n;
    for (int i = 0; i < n; ++i)
        sample.extra[i] = m_plant.extraValue(i);
    return Status::Ok;
}

LoopIo::Status PlantIo::write(double, double u)
{
    m_plant.advance(u);
    return Status::Ok;
}

ControlLoop::ControlLoop(Controller &controller, LoopIo &io, const Reference &reference,
                         SampleSink &sink, LoopHooks *hooks)
    : m_controller(controller), m_io(io), m_reference(reference), m_sink(sink), m_hooks(hooks)
{
}

namespace {

constexpr long kNsPerSec = 1000000000L;

timespec addNs(timespec t, long long ns)
{
    long long total = static_cast<long long>(t.tv_nsec) + ns;
    t.tv_sec += static_cast<time_t>(total / kNsPerSec);
    t.tv_nsec = static_cast<long>(total % kNsPerSec);
    if (t.tv_nsec < 0) {
        t.tv_nsec += kNsPerSec;
        t.tv_sec -= 1;
    }
    return t;
}

/// The deadline of cycle k: start + k periodNs, saturated far in the future instead of
/// overflowing (a run that slow never gets there).
timespec deadlineOf(const timespec &start, long long periodNs, long k)
{
    constexpr long long kFar = 1'000'000'000'000'000'000LL; // ~31 years
    const long long offset = k > 0 && periodNs > kFar / k ? kFar : periodNs * k;
    return addNs(start, offset);
}

bool earlier(const timespec &a, const timespec &b)
{
    return a.tv_sec < b.tv_sec || (a.tv_sec == b.tv_sec && a.tv_nsec < b.tv_nsec);
}

double diffUs(const timespec &a, const timespec &b)
{
    return static_cast<double>(a.tv_sec - b.tv_sec) * 1e6 +
           static_cast<double>(a.tv_nsec - b.tv_nsec) * 1e-3;
}

} // namespace

void ControlLoop::requestEnd(const std::string &text, bool fault)
{
    int expected = 0;
    if (m_endState.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
        std::snprintf(m_endText, sizeof m_endText, "%s", text.c_str());
        m_endFault = fault;
        m_endState.store(2, std::memory_order_release);
    }
    requestStop();
}

LoopOutcome ControlLoop::run(const LoopOptions &options)
{
    LoopOutcome outcome;
    const double ts = options.samplePeriod;
    const bool paced = options.pacing.mode != Pacing::Mode::Fast;
    const double factor = options.pacing.mode == Pacing::Mode::Scaled ? options.pacing.factor : 1.0;
    // Bounded before the conversion: llround of a period beyond long long is undefined.
    constexpr double kMaxPeriodNs = 1e18;
    const double periodD = ts / factor * 1e9;
    const long long periodNs =
        periodD > 0.0 ? static_cast<long long>(std::llround(std::min(periodD, kMaxPeriodNs))) : 0;
    timespec start{};
    clock_gettime(CLOCK_MONOTONIC, &start);
    // Clocked by the device: a cycle per measurement; `due` is when the next one is expected
    // (the last one's arrival + Ts), and a cycle without one goes on at due + Ts (stale): a
    // measurement the link holds back for up to a period is waited for, not skipped.
    const bool clocked = options.pacing.mode == Pacing::Mode::RealTime && m_io.clocksLoop();
    timespec due = start;

    for (long k = 0; options.steps <= 0 || k < options.steps; ++k) {
        if (stopRequested()) {
            outcome.end = LoopOutcome::End::Stopped;
            break;
        }
        Sample sample;
        // Paced only: a deadline costs a 64-bit division per cycle.
        timespec deadline = paced && !clocked ? deadlineOf(start, periodNs, k) : timespec{};
        if (clocked) {
            const timespec timeout = addNs(due, periodNs);
            std::int64_t arrivalNs = 0;
            bool arrived = false, stopped = false;
            for (;;) {
                timespec now{};
                clock_gettime(CLOCK_MONOTONIC, &now);
                const timespec slice = addNs(now, kStopPollNs);
                const timespec until = earlier(slice, timeout) ? slice : timeout;
                if (m_io.waitInput(until, arrivalNs)) {
                    arrived = true;
                    break;
                }
                if (!earlier(until, timeout))
                    break;
                if (stopRequested()) {
                    stopped = true;
                    break;
                }
            }
            if (stopped) {
                outcome.end = LoopOutcome::End::Stopped;
                break;
            }
            // The wake-up latency is measured from the measurement's arrival (or from the
            // timeout when none came).
            deadline = arrived ? addNs(timespec{}, arrivalNs) : timeout;
            due = addNs(arrived ? deadline : due, periodNs);
        } else if (paced) {
            // Up to the deadline in slices of kStopPollNs, so that a stop is seen in time.
            bool stopped = false;
            for (;;) {
                timespec now{};
                clock_gettime(CLOCK_MONOTONIC, &now);
                const timespec slice = addNs(now, kStopPollNs);
                const timespec until = earlier(slice, deadline) ? slice : deadline;
                while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {
                }
                if (!earlier(until, deadline))
                    break;
                if (stopRequested()) {
                    stopped = true;
                    break;
                }
            }
            if (stopped) {
                outcome.end = LoopOutcome::End::Stopped;
                break;
            }
        }
        // Timing only when paced (sample.h: 0 in unpaced runs): two clock reads per cycle
        // are a good part of an unpaced cycle.
        timespec woke{};
        if (paced) {
            clock_gettime(CLOCK_MONOTONIC, &woke);
            sample.wakeLatencyUs = diffUs(woke, deadline);
            if (sample.wakeLatencyUs > periodNs * 1e-3)
                sample.flags |= kFlagOverrun;
        }

        const double t = static_cast<double>(k) * ts;
        if (m_hooks)
            m_hooks->beginCycle(k, t);
        sample.k = k;
        sample.t = t;
        sample.yRef = m_reference.at(k, t);
        // The run ends in a fault at this cycle: outputs safe, the cycle recorded. The message
        // is made first: going safe may fail too and replace the device's last error.
        auto finishInFault = [&](std::string message) {
            m_io.goSafe();
            m_sink.consume(sample);
            outcome.end = LoopOutcome::End::Fault;
            outcome.cycles = k + 1;
            outcome.message = std::move(message);
            return outcome;
        };
        auto deviceFailed = [&](const char *what) {
            sample.flags |= kFlagDeviceError | kFlagSafeOutput;
            return finishInFault(std::string("device ") + what +
                                 " failed at k = " + std::to_string(k) + ": " + m_io.errorText());
        };
        double y = 0.0;
        const LoopIo::Status readStatus = m_io.read(t, y, sample);
        sample.y = y;
        if (readStatus == LoopIo::Status::Error) {
            sample.y = kNaN; // no measurement this cycle: recorded as nan, not a made-up value
            sample.u = m_io.safeOutput();
            return deviceFailed("read");
        }
        if (readStatus == LoopIo::Status::Stale)
            sample.flags |= kFlagStaleInput;
        // A guard refused this cycle: the safe output goes out and is recorded, the run ends.
        auto endInFault = [&](std::uint32_t flags, const char *fault) {
            sample.flags |= flags | kFlagSafeOutput;
            sample.u = m_io.safeOutput();
            m_io.write(t, sample.u);
            return finishInFault(fault);
        };
        if (m_hooks) {
            if (const char *fault = m_hooks->checkInput(static_cast<int>(readStatus), sample))
                return endInFault(kFlagDeviceError, fault);
        }

        const double yRefNext = m_reference.at(k + 1, t + ts);
        double u = m_controller.step(y, yRefNext);
        m_controller.fillSample(sample);
        if (m_hooks) {
            if (const char *fault = m_hooks->checkOutput(u, sample)) {
                m_controller.overrideLastInput(m_io.safeOutput());
                return endInFault(0, fault);
            }
        }
        if (m_hooks) {
            const double filtered = m_hooks->filterOutput(u, sample);
            if (filtered != u) {
                m_controller.overrideLastInput(filtered);
                u = filtered;
            }
        }
        sample.u = u;
        const LoopIo::Status writeStatus = m_io.write(t, u);
        if (paced) {
            timespec done{};
            clock_gettime(CLOCK_MONOTONIC, &done);
            sample.computeUs = diffUs(done, woke);
        }
        if (writeStatus == LoopIo::Status::Error)
            return deviceFailed("write");
        if (writeStatus == LoopIo::Status::Stale) {
            // The device held its safe output instead: record (and remember) what was applied.
            sample.u = m_io.safeOutput();
            sample.flags |= kFlagSafeOutput;
            m_controller.overrideLastInput(sample.u);
        }
        if (m_hooks)
            m_hooks->endCycle(sample);
        m_sink.consume(sample);
        outcome.cycles = k + 1;
    }
    if (outcome.end == LoopOutcome::End::Stopped &&
        m_endState.load(std::memory_order_acquire) == 2) {
        outcome.message = m_endText;
        if (m_endFault) {
            outcome.end = LoopOutcome::End::Fault;
            m_io.goSafe();
        }
    }
    return outcome;
}

} // namespace riasmc
