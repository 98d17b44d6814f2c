// Benchmark: a simulated 8 h GUI session at 1 kHz, as fast as possible, through the real
// dashboard (its SeriesStore: a ten-minute full-rate window plus the bounded min/max history,
// and its six plot widgets, every trace), offscreen at 1280 x 800. 28.8 M samples are
// appended in the frames' rhythm of a live run (a frame every 33 ms of run time would be
// 870 000 frames: here one frame per 30 s of run time, 960 frames, each replot() + the paint
// of every changed chart), first with the "all" window (the whole 8 h, decimated from the
// history), the last hour with the 60 s window. Prints the process's peak and final RSS
// (target: under 600 MB) and the frame times (target: 16 ms, the 60 Hz budget). Asserts
// nothing. Run: build/release/bin/bench_gui_session   (RIASMC_BENCH_HOURS=H, default 8)
#include "tests/common/dashboard_session.h"
#include "ui/dashboard.h"

#include <QElapsedTimer>
#include <QFile>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

using namespace riasmc;
using namespace riasmc::ui;

namespace {

/// CPU time of this thread in ms: on a loaded machine the wall time of a frame includes the
/// time other processes had the CPU.
double threadCpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

} // namespace

class BenchGuiSession : public QObject
{
    Q_OBJECT
private slots:
    void eightHoursAtOneKilohertz()
    {
        const double hours = test::benchHours();
        const long n = static_cast<long>(hours * 3600.0 * 1000.0);
        const long perFrame = 30000; // 30 s of run time between the frames measured
        const long lastHour = std::max(0L, n - 3600L * 1000L);
        const long rssBefore = test::procStatusKb("VmRSS:");

        test::DashboardSession session(Dashboard::Window::All);
        Dashboard &d = session.dashboard;
        QVERIFY(QTest::qWaitForWindowExposed(&d));

        std::vector<double> allMs, recentMs, allCpuMs, recentCpuMs;
        std::vector<double> allReplotMs, recentReplotMs, allPaintMs, recentPaintMs; // CPU
        double appendS = 0.0;
        QElapsedTimer clock, total;
        total.start();
        while (session.samples() < n) {
            clock.start();
            session.append(std::min(n - session.samples(), perFrame));
            const long k = session.samples();
            appendS += clock.nsecsElapsed() * 1e-9;
            if (k >= lastHour && d.window() == Dashboard::Window::All)
                d.setWindow(Dashboard::Window::Seconds60);
            clock.start();
            const double cpu0 = threadCpuMs();
            d.replot();
            const double cpuReplot = threadCpuMs();
            QCoreApplication::processEvents();
            d.repaint();
            const double ms = clock.nsecsElapsed() * 1e-6, cpu1 = threadCpuMs();
            const double cpuMs = cpu1 - cpu0;
            const bool all = d.window() == Dashboard::Window::All;
            (all ? allMs : recentMs).push_back(ms);
            (all ? allCpuMs : recentCpuMs).push_back(cpuMs);
            (all ? allReplotMs : recentReplotMs).push_back(cpuReplot - cpu0);
            (all ? allPaintMs : recentPaintMs).push_back(cpu1 - cpuReplot);
        }
        const double totalS = total.nsecsElapsed() * 1e-9;
        const long rss = test::procStatusKb("VmRSS:"), hwm = test::procStatusKb("VmHWM:");
        std::printf("\nbench_gui_session: %.1f h at 1 kHz = %ld samples through the dashboard "
                    "(6 plots, %d traces, 1280x800 offscreen) in %.1f s (appending %.1f s, "
                    "%.0f ns per sample)\n",
                    hours, n, d.seriesCount(), totalS, appendS, appendS / n * 1e9);
        std::printf("  store: %zu points (%zu of min/max history, %zu at full rate)\n",
                    d.store().size(), d.store().historyPoints(),
                    d.store().size() - d.store().historyPoints());
        std::printf("  RSS: peak %.1f MB, at the end %.1f MB (%.1f MB before the dashboard)"
                    "   target: under 600 MB\n",
                    hwm / 1024.0, rss / 1024.0, rssBefore / 1024.0);
        std::printf("  %-34s %7s %7s %7s %7s %7s\n", "ms per frame (replot + paint)", "frames",
                    "mean", "p50", "p95", "max");
        auto row = [](const char *name, const std::vector<double> &v) {
            double sum = 0;
            for (double x : v)
                sum += x;
            std::printf("  %-34s %7zu %7.2f %7.2f %7.2f %7.2f\n", name, v.size(),
                        v.empty() ? 0.0 : sum / v.size(), test::percentile(v, 0.5),
                        test::percentile(v, 0.95), test::percentile(v, 1.0));
        };
        row("window \"all\", wall", allMs);
        row("window \"all\", CPU of the GUI thread", allCpuMs);
        row("  of which replot (decimation)", allReplotMs);
        row("  of which paint", allPaintMs);
        row("window 60 s (last hour), wall", recentMs);
        row("window 60 s (last hour), CPU", recentCpuMs);
        row("  of which replot (decimation)", recentReplotMs);
        row("  of which paint", recentPaintMs);
        const double worst =
            std::max(test::percentile(allMs, 0.95), test::percentile(recentMs, 0.95));
        const double worstCpu =
            std::max(test::percentile(allCpuMs, 0.95), test::percentile(recentCpuMs, 0.95));
        std::printf("  target: <= 16 ms per frame; frame p95 %.2f ms wall (%s), %.2f ms CPU (%s)\n",
                    worst, worst <= 16.0 ? "within budget" : "OVER budget", worstCpu,
                    worstCpu <= 16.0 ? "within budget" : "OVER budget");
        std::fflush(stdout);
    }
};

QTEST_MAIN(BenchGuiSession)
#include "bench_gui_session.moc"
