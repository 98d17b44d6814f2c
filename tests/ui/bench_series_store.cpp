// Benchmark: a simulated 8 h session at 1 kHz (28.8 M samples, as fast as possible) into the
// dashboard's store (a ten-minute full-rate window, 600 000 samples, plus the bounded min/max
// history). Prints the process's RSS at the end (target: under 600 MB for the whole GUI) and
// the cost of decimating every channel of the "all" view and of a 60 s window to 1200 pixels
// (the frame's data work; the 16 ms frame budget). Asserts nothing.
// Run: build/release/bin/bench_series_store   (RIASMC_BENCH_HOURS=H, default 8)
#include "tests/common/dashboard_session.h"
#include "ui/min_max_decimation.h"
#include "ui/series_store.h"

#include <QElapsedTimer>
#include <QFile>
#include <QtTest>
#include <cmath>
#include <cstdio>

using namespace riasmc;
using namespace riasmc::ui;

namespace {

double decimateAllMs(const SeriesStore &store, double t0, double t1)
{
    QElapsedTimer clock;
    clock.start();
    std::vector<std::size_t> edges;
    bucketEdges(store, t0, t1, 1200, edges);
    QList<QPointF> points;
    for (int c = 0; c < SeriesStore::Theta + 4; ++c) {
        double lo = 1e300, hi = -1e300;
        decimateMinMax(store, c, edges, 1.0, points, lo, hi);
    }
    return clock.nsecsElapsed() / 1e6;
}

} // namespace

class BenchSeriesStore : public QObject
{
    Q_OBJECT
private slots:
    void eightHoursAtOneKilohertz()
    {
        const double hours = test::benchHours();
        const long n = long(hours * 3600.0 * 1000.0);
        const long before = test::procStatusKb("VmRSS:");
        SeriesStore store(600000); // the dashboard's ten minutes at 1 kHz
        QElapsedTimer clock;
        clock.start();
        Sample s;
        s.nb = 2;
        s.na = 2;
        for (long k = 0; k < n; ++k) {
            s.k = k;
            s.t = k * 1e-3;
            s.yRef = (k / 15000) % 2 ? 0.005 : 0.002;
            s.y = s.yRef + 1e-5 * std::sin(k * 0.37);
            s.u = 0.2 + 0.1 * std::sin(k * 1e-3);
            s.e = 1e-5 * std::cos(k * 0.11);
            s.theta[0] = 1e-3;
            store.append(s);
        }
        const double appendS = clock.elapsed() / 1000.0;
        std::printf("bench_series_store: %.1f h at 1 kHz = %ld samples appended in %.1f s "
                    "(%.0f ns each)\n",
                    hours, n, appendS, appendS / n * 1e9);
        std::printf("  store: %zu points (%zu of min/max history), RSS %.1f MB (%.1f MB before "
                    "the store)   target: GUI under 600 MB\n",
                    store.size(), store.historyPoints(), test::procStatusKb("VmRSS:") / 1024.0,
                    before / 1024.0);
        double all = 0, window = 0;
        for (int r = 0; r < 5; ++r) {
            all += decimateAllMs(store, store.firstTime(), store.lastTime()) / 5;
            window += decimateAllMs(store, store.lastTime() - 60.0, store.lastTime()) / 5;
        }
        std::printf("  decimation of %d channels to 1200 px: \"all\" %.2f ms, 60 s window %.2f ms "
                    "per frame   (frame budget 16 ms)\n",
                    SeriesStore::Theta + 4, all, window);
    }
};

QTEST_GUILESS_MAIN(BenchSeriesStore)
#include "bench_series_store.moc"
