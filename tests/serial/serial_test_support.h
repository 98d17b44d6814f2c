#pragma once
// Helpers shared by the serial tests: a paced loop on absolute CLOCK_MONOTONIC deadlines.

#include <cstdint>
#include <pthread.h>
#include <sched.h>
#include <time.h>

namespace serialtest {

inline std::int64_t monotonicUs()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `us` (clock_nanosleep, TIMER_ABSTIME).
inline void sleepUntilUs(std::int64_t us)
{
    timespec ts{static_cast<time_t>(us / 1000000), static_cast<long>((us % 1000000) * 1000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
}

/// SCHED_FIFO for the calling thread while in scope, as the engine's control thread asks for
/// (silently the normal policy without the privilege); restored afterwards.
class RealtimeScope
{
public:
    explicit RealtimeScope(int priority = 80)
    {
        pthread_getschedparam(pthread_self(), &m_policy, &m_param);
        sched_param p{};
        p.sched_priority = priority;
        m_active = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
    }
    ~RealtimeScope()
    {
        if (m_active)
            pthread_setschedparam(pthread_self(), m_policy, &m_param);
    }
    RealtimeScope(const RealtimeScope &) = delete;
    RealtimeScope &operator=(const RealtimeScope &) = delete;
    bool active() const { return m_active; }

private:
    int m_policy = SCHED_OTHER;
    sched_param m_param{};
    bool m_active = false;
};

} // namespace serialtest
