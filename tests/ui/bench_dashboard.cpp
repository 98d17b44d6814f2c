// Benchmark: frame cost of the full dashboard (all six plots, every trace) at 1280 x 800,
// offscreen, showing a 60 s window of 1 kHz data (60 000 samples per signal), while new
// samples arrive at 1 kHz (33 per frame at 30 fps). A frame = replot() (min/max decimation to
// the pixel width) + the event processing that paints the charts. A second figure renders
// every frame from scratch into an image (grab(): all axes, legends, grids, traces). The target
// (issue 6) is 16 ms per frame, the 60 Hz budget. Prints; asserts nothing.
// Run: build/gui/bin/bench_dashboard   (RIASMC_BENCH_FRAMES=N, default 120)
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

namespace {

Sample synthetic(long k, std::mt19937 &rng)
{
    std::normal_distribution<double> noise(0.0, 1e-5);
    const double t = k * 0.001;
    Sample s;
    s.k = k;
    s.t = t;
    s.yRef = (static_cast<long>(t / 15.0) % 2 ? 0.005 : 0.002);
    s.y = s.yRef * (1.0 - std::exp(-std::fmod(t, 15.0))) + noise(rng);
    s.u = std::clamp(0.2 + 0.2 * std::sin(t), 0.0, 0.4);
    s.e = noise(rng) * 10;
    s.sigmaHat = 1e-5 * (1 - std::exp(-t));
    s.zetaHat = s.e * 0.9;
    s.chi = std::abs(s.e) < 1e-4 ? 1 : 0;
    s.lambda = s.chi ? 0 : 0.5;
    s.s = noise(rng);
    s.nb = 2;
    s.na = 2;
    s.theta[0] = -6e-6 + 1e-7 * std::sin(t);
    s.theta[1] = 2.4e-5;
    s.theta[2] = -0.5027 + 1e-4 * std::cos(t);
    s.theta[3] = -0.4969;
    return s;
}

double percentile(std::vector<double> v, double p)
{
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

} // namespace

class BenchDashboard : public QObject
{
    Q_OBJECT
private slots:
    void frameCost()
    {
        const int frames = qEnvironmentVariableIsEmpty("RIASMC_BENCH_FRAMES")
                               ? 120
                               : qEnvironmentVariableIntValue("RIASMC_BENCH_FRAMES");
        Dashboard d;
        PlotSetup setup;
        setup.outputName = QStringLiteral("displacement");
        setup.outputUnit = QStringLiteral("m");
        setup.inputName = QStringLiteral("current");
        setup.inputUnit = QStringLiteral("A");
        setup.uMin = 0.0;
        setup.uMax = 0.4;
        setup.samplePeriod = 0.001;
        d.configure(setup);
        d.setWindow(Dashboard::Window::Seconds60);
        d.resize(1280, 800);
        d.show();
        QVERIFY(QTest::qWaitForWindowExposed(&d));
        std::mt19937 rng(1);
        long k = 0;
        for (; k < 60000; ++k)
            d.append(synthetic(k, rng));
        d.replot();
        d.repaint();

        std::vector<double> replotMs, paintMs, totalMs;
        QElapsedTimer clock;
        for (int f = 0; f < frames; ++f) {
            for (int i = 0; i < 33; ++i, ++k)
                d.append(synthetic(k, rng));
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
            for (int i = 0; i < 33; ++i, ++k)
                d.append(synthetic(k, rng));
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
            std::printf("  %-28s %8.2f %8.2f %8.2f %8.2f\n", name, mean(v), percentile(v, 0.5),
                        percentile(v, 0.95), percentile(v, 1.0));
        };
        row("replot (decimate)", replotMs);
        row("paint (events + repaint)", paintMs);
        row("frame total", totalMs);
        row("frame via grab() (cross-check)", grabMs);
        const double live = percentile(totalMs, 0.95);
        std::printf("  target: <= 16 ms per frame (60 Hz); live frame p95 %.2f ms: %s (a full "
                    "repaint from scratch, grab(), p50 %.2f ms)\n",
                    live, live <= 16.0 ? "within budget" : "OVER budget", percentile(grabMs, 0.5));
        std::fflush(stdout);
    }
};

QTEST_MAIN(BenchDashboard)
#include "bench_dashboard.moc"
