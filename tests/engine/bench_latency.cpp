// Benchmark: wake-up latency of the control loop at 200 Hz and 1 kHz (p50, p99, max),
// beside the same figures of a bare clock_nanosleep loop measured in the same program.
// Target: the engine's p99 within 1.5x the bare loop's. Prints; asserts nothing.
// Run: ./quickstart bench   (or build/dev/bin/bench_latency [seconds])
#include "app/engine/engine.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"
#include "core/timing_stats.h"
#include "engine_test_util.h"

#include <QtTest>
#include <ctime>
#include <pthread.h>

using namespace riasmc;

namespace {

double seconds()
{
    const QByteArray env = qgetenv("RIASMC_BENCH_SECONDS");
    return env.isEmpty() ? 5.0 : env.toDouble();
}

LatencySummary bareLoop(double rateHz, double durationS, bool realtime)
{
    if (realtime) {
        sched_param sp{};
        sp.sched_priority = 80;
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    LatencyHistogram h;
    const long periodNs = static_cast<long>(1e9 / rateHz);
    const long n = static_cast<long>(durationS * rateHz);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (long k = 0; k < n; ++k) {
        next.tv_nsec += periodNs;
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        const double lat = (now.tv_sec - next.tv_sec) * 1e6 + (now.tv_nsec - next.tv_nsec) * 1e-3;
        h.add(lat, lat > periodNs * 1e-3);
    }
    if (realtime) {
        sched_param sp{};
        pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    }
    return h.summary();
}

} // namespace

class BenchLatency : public QObject
{
    Q_OBJECT
private slots:
    void latency()
    {
        const double duration = seconds();
        std::printf("\nwake-up latency, %.0f s per row (microseconds)\n", duration);
        std::printf("%-34s %8s %8s %8s %8s %9s\n", "loop", "rate", "p50", "p99", "max", "overruns");
        for (double rate : {200.0, 1000.0}) {
            LatencySummary bare{};
            std::thread t([&] { bare = bareLoop(rate, duration, true); });
            t.join();
            std::printf("%-34s %7.0fHz %8.1f %8.1f %8.1f %9llu\n", "bare clock_nanosleep (FIFO)",
                        rate, bare.p50Us, bare.p99Us, bare.maxUs,
                        static_cast<unsigned long long>(bare.overruns));

            RiasmcController c;
            Section5Plant plant(0.05, 1, 1.0 / rate);
            PlantIo io(plant);
            const Reference ref = Reference::paperSquare();
            EngineConfig ec;
            ec.samplePeriod = 1.0 / rate;
            ec.cycles = static_cast<long>(duration * rate);
            ec.pacing.mode = Pacing::Mode::RealTime;
            Engine engine(c, io, ref, ec);
            SpscRing<Sample> &ring = engine.addSampleConsumer();
            engine.start();
            test::drainUntilDone(engine, ring);
            const LatencySummary e = engine.latency();
            std::printf("%-34s %7.0fHz %8.1f %8.1f %8.1f %9llu\n",
                        "engine (RIASMC + Section V plant)", rate, e.p50Us, e.p99Us, e.maxUs,
                        static_cast<unsigned long long>(e.overruns));
            std::printf("  engine p99 / bare p99 = %.2f (target <= 1.5); scheduling: %s\n",
                        bare.p99Us > 0 ? e.p99Us / bare.p99Us : 0.0,
                        engine.realtimeStatus().c_str());
        }
        std::fflush(stdout);
    }
};

QTEST_GUILESS_MAIN(BenchLatency)
#include "bench_latency.moc"
