// Benchmark (label "bench"): round-trip time of the cyclic frame (LRW + BRD 0x0130) between
// the master and the virtual segment over UDP on 127.0.0.1, paced at 1 kHz and 200 Hz with
// SCHED_FIFO where allowed. Prints percentiles; asserts nothing about time.

#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_udp_transport.h"
#include "ethercat_test_rig.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <pthread.h>
#include <sched.h>
#include <vector>

using namespace riasmc::ec;

namespace {

double now()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int run(double period, double seconds)
{
    test::UdpSegmentRig rig(sim::SegmentConfig(), nullptr, 60);
    EcUdpTransport t;
    if (!t.openClient("127.0.0.1", rig.port()))
        return 1;
    EcMaster m(t);
    if (!m.scan() || !m.configureMailboxes() || !m.mapProcessData() || !m.goOperational()) {
        std::fprintf(stderr, "start-up failed\n");
        return 1;
    }
    m.setFrameTimeoutUs(100000);
    std::vector<double> rtt;
    int lost = 0;
    const int n = static_cast<int>(seconds / period);
    rtt.reserve(static_cast<std::size_t>(n));
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int k = 0; k < n; ++k) {
        next.tv_nsec += static_cast<long>(period * 1e9);
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        const double t0 = now();
        const EcCycleResult r = m.exchange();
        if (r.ok())
            rtt.push_back((now() - t0) * 1e6);
        else
            ++lost;
    }
    m.stop();
    std::sort(rtt.begin(), rtt.end());
    auto pct = [&](double p) {
        return rtt.empty() ? 0.0 : rtt[static_cast<std::size_t>(p * (rtt.size() - 1))];
    };
    std::printf("EtherCAT UDP round trip at %.0f Hz, %d cycles: p50 %.0f us, p99 %.0f us, "
                "p99.9 %.0f us, max %.0f us, lost (>100 ms) %d\n",
                1.0 / period, n, pct(0.5), pct(0.99), pct(0.999), rtt.empty() ? 0.0 : rtt.back(),
                lost);
    return 0;
}

} // namespace

int main()
{
    sched_param sp{};
    sp.sched_priority = 50;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0)
        std::printf("(SCHED_FIFO refused: running with normal scheduling)\n");
    return run(0.001, 5.0) | run(0.005, 5.0);
}
