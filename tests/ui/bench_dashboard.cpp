// Benchmark: frame cost of the full dashboard (all six plots, every trace) at 1280 x 800,
// offscreen, showing a 60 s window of 1 kHz data (60 000 samples per signal), while new
// samples arrive at 1 kHz (33 per frame at 30 fps). A frame = replot() (min/max decimation to
// the pixel width) + the event processing that paints the charts. A second figure renders
// every frame from scratch into an image (grab(): all axes, legends, grids, traces). The target
// is 16 ms per frame, the 60 Hz budget. Prints; asserts nothing.
// Run: build/gui/bin/bench_dashboard   (RIASMC_BENCH_FRAMES=N, default 120)
#include "tests/common/dashboard_session.h"
#include "ui/dashboard.h"
#include "ui/plot_view.h"

#include <QElapsedTimer>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace riasmc;
using namespace riasmc::ui;

class BenchDashboard : public QObject
{
    Q_OBJECT
private slots:
    void frameCost()
    {
        const int frames = qEnvironmentVariableIsEmpty("RIASMC_BENCH_FRAMES")
                               ? 120
                               : qEnvironmentVariableIntValue("RIASMC_BENCH_FRAMES");
        test::DashboardSession session(Dashboard::Window::Seconds60);
        Dashboard &d = session.dashboard;
        QVERIFY(QTest::qWaitForWindowExposed(&d));
        session.append(60000);
        d.replot();
        d.repaint();

        std::vector<double> replotMs, paintMs, totalMs;
        QElapsedTimer clock;
        for (int f = 0; f < frames; ++f) {
            session.append(33);
            clock.start();
            d.replot();
            const double a = clock.nsecsElapsed() * 1e-6;
            // The scene's queued updates, then the paint of every changed chart: what the event
            // loop spends on the frame after replot().
            QCoreApplication::processEvents();
            d.repaint();
            const double b = clock.nsecsElapsed() * 1e-6;
            replotMs.push_back(a);
            paintMs.push_back(b - a);
            totalMs.push_back(b);
        }
        // The same frames rendered into an image (grab(): every chart painted from scratch,
        // after the queued scene updates are processed), as a cross-check of repaint().
        std::vector<double> grabMs;
        for (int f = 0; f < frames / 2; ++f) {
            session.append(33);
            clock.start();
            d.replot();
            QCoreApplication::processEvents();
            const QPixmap pm = d.grab();
            grabMs.push_back(clock.nsecsElapsed() * 1e-6);
            QVERIFY(!pm.isNull());
        }
        auto mean = [](const std::vector<double> &v) {
            double s = 0;
            for (double x : v)
                s += x;
            return s / v.size();
        };
        std::printf("\ndashboard frame cost: 6 plots, %d traces, 60 s window of 1 kHz data "
                    "(%zu samples per signal), 1280x800 offscreen, %d frames\n",
                    d.seriesCount(), d.store().size(), frames);
        std::printf("  points drawn per frame: %d (min/max decimated to the pixel width)\n",
                    d.pointsDrawn());
        std::printf("  %-28s %8s %8s %8s %8s\n", "ms per frame", "mean", "p50", "p95", "max");
        auto row = [&](const char *name, const std::vector<double> &v) {
            std::printf("  %-28s %8.2f %8.2f %8.2f %8.2f\n", name, mean(v),
                        test::percentile(v, 0.5), test::percentile(v, 0.95),
                        test::percentile(v, 1.0));
        };
        row("replot (decimate)", replotMs);
        row("paint (events + repaint)", paintMs);
        row("frame total", totalMs);
        row("frame via grab() (cross-check)", grabMs);
        const double live = test::percentile(totalMs, 0.95);
        std::printf("  target: <= 16 ms per frame (60 Hz); live frame p95 %.2f ms: %s (a full "
                    "repaint from scratch, grab(), p50 %.2f ms)\n",
                    live, live <= 16.0 ? "within budget" : "OVER budget",
                    test::percentile(grabMs, 0.5));
        std::fflush(stdout);
    }
};

QTEST_MAIN(BenchDashboard)
#include "bench_dashboard.moc"
