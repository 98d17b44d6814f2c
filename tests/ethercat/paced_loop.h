#pragma once
// Test helper: a paced control loop on absolute deadlines (clock_nanosleep TIMER_ABSTIME)
// calling the Device API like the engine does, with a proportional controller
// u = clamp(kp (r - y), 0, uMax). Asks for SCHED_FIFO (best effort) while it runs.

#include "devices/device.h"

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <functional>
#include <pthread.h>
#include <sched.h>

namespace riasmc::ec::test {

struct LoopStats
{
    int cycles = 0;
    int ok = 0;
    int stale = 0;
    int error = 0;
    int refused = 0;
    int firstErrorCycle = -1;
    double lastY = 0.0;
    double lastU = 0.0;
};

struct LoopConfig
{
    double period = 0.005;
    double duration = 3.0;
    double reference = 0.005;
    double kp = 200.0;
    double uMax = 0.4;
    int priority = 40;
    bool stopOnError = true;
};

inline LoopStats runPacedLoop(dev::Device &device, const LoopConfig &c,
                              const std::function<void(int, const LoopStats &)> &hook = {})
{
    int oldPolicy = 0;
    sched_param oldParam{};
    pthread_getschedparam(pthread_self(), &oldPolicy, &oldParam);
    if (c.priority > 0) {
        sched_param sp{};
        sp.sched_priority = c.priority;
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    LoopStats s;
    const long periodNs = static_cast<long>(c.period * 1e9);
    const int n = static_cast<int>(c.duration / c.period + 0.5);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int k = 0; k < n; ++k) {
        next.tv_nsec += periodNs;
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            ++next.tv_sec;
        }
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
        }
        const double t = k * c.period;
        dev::Measurement m;
        const dev::IoStatus st = device.read(t, m);
        ++s.cycles;
        if (st == dev::IoStatus::Ok)
            ++s.ok;
        else if (st == dev::IoStatus::Stale)
            ++s.stale;
        else if (st == dev::IoStatus::Refused)
            ++s.refused;
        else {
            ++s.error;
            if (s.firstErrorCycle < 0)
                s.firstErrorCycle = k;
        }
        s.lastY = m.y;
        s.lastU = std::clamp(c.kp * (c.reference - m.y), 0.0, c.uMax);
        if (st == dev::IoStatus::Error) {
            if (c.stopOnError)
                break;
        } else {
            device.write(t, s.lastU);
        }
        if (hook)
            hook(k, s);
    }
    pthread_setschedparam(pthread_self(), oldPolicy, &oldParam);
    return s;
}

} // namespace riasmc::ec::test
