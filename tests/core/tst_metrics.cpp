// Metrics on hand-made signals whose values are known in closed form.
#include "core/metrics.h"
#include "core/sample.h"

#include <QtTest>

using namespace riasmc;

namespace {
Sample at(long k, double t, double yRef, double y, double u)
{
    Sample s;
    s.k = k;
    s.t = t;
    s.yRef = yRef;
    s.y = y;
    s.u = u;
    return s;
}
} // namespace

class TestMetrics : public QObject
{
    Q_OBJECT
private slots:
    void rmseMadIaeTotalVariation()
    {
        MetricsAccumulator m(0.5);
        // errors +1, -1, +1, -1; u = 0, 1, 0, 1
        for (int k = 0; k < 4; ++k)
            m.add(at(k, 0.5 * k, 0.0, k % 2 ? -1.0 : 1.0, k % 2));
        const Metrics r = m.result();
        QCOMPARE(r.samples, 4L);
        QCOMPARE(r.rmse, 1.0);
        QCOMPARE(r.mad, 1.0);
        QCOMPARE(r.iae, 2.0); // sum |e| Ts = 4 * 0.5
        QCOMPARE(r.totalVariationU, 3.0);
        QCOMPARE(r.uMin, 0.0);
        QCOMPARE(r.uMax, 1.0);
    }
    void overshootAndSettling()
    {
        // Step 0 -> 1 at t = 1 (Ts = 1): y = 0, 0, 1.5, 0.9, 1.01, 1.0, 1.0
        MetricsAccumulator m(1.0);
        const double ys[] = {0.0, 0.0, 1.5, 0.9, 1.01, 1.0, 1.0};
        for (int k = 0; k < 7; ++k)
            m.add(at(k, k, k >= 1 ? 1.0 : 0.0, ys[k], 0.0));
        const Metrics r = m.result();
        QCOMPARE(r.maxOvershootPct, 50.0);
        // Outside the 2 % band last at t = 3 (0.9): settled from t = 4, i.e. 3 s after the
        // step at t = 1.
        QCOMPARE(r.settlingTime, 3.0);
    }
    void unsettledIsNaN()
    {
        MetricsAccumulator m(1.0);
        for (int k = 0; k < 10; ++k)
            m.add(at(k, k, 1.0, k % 2 ? 1.1 : 0.9, 0.0));
        QVERIFY(std::isnan(m.result().settlingTime));
    }
    void noSetPointStepHasNoOvershootOrSettling()
    {
        // A regulation run: y* constant, y starts next to it (1e-6 off), a load disturbance
        // pushes y 50 % off and back. No set-point step: overshoot and settling are NaN
        // (the old rule divided by the 1e-6 start "step": 5e7 %).
        MetricsAccumulator m(1.0);
        for (int k = 0; k < 20; ++k)
            m.add(at(k, k, 0.005, 0.005 + (k == 0 ? 1e-6 : (k >= 5 && k < 8 ? 0.0025 : 0.0)), 0.0));
        const Metrics r = m.result();
        QCOMPARE(r.segments, 0);
        QVERIFY(std::isnan(r.maxOvershootPct));
        QVERIFY(std::isnan(r.settlingTime));
        QVERIFY(r.rmse > 0.0); // the error metrics still count
        // A start far from y* is a step (y from 0 to y* = 1): analysed.
        MetricsAccumulator step(1.0);
        const double ys[] = {0.0, 0.5, 1.2, 1.0, 1.0};
        for (int k = 0; k < 5; ++k)
            step.add(at(k, k, 1.0, ys[k], 0.0));
        QCOMPARE(step.result().segments, 1);
        QVERIFY(std::abs(step.result().maxOvershootPct - 20.0) < 1e-9);
        QCOMPARE(step.result().settlingTime, 3.0);
        // A later change of y* in a regulation run is a step: only it is analysed.
        MetricsAccumulator later(1.0);
        for (int k = 0; k < 10; ++k)
            later.add(at(k, k, k < 5 ? 1.0 : 2.0, k < 5 ? 1.0 : (k == 6 ? 2.5 : 2.0), 0.0));
        QCOMPARE(later.result().segments, 1);
        QVERIFY(std::abs(later.result().maxOvershootPct - 50.0) < 1e-9);
    }
    void tStartSkipsTransient()
    {
        MetricsAccumulator m(1.0, 5.0);
        for (int k = 0; k < 10; ++k)
            m.add(at(k, k, 0.0, k < 5 ? 100.0 : 0.0, 0.0));
        QCOMPARE(m.result().rmse, 0.0);
        QCOMPARE(m.result().samples, 5L);
    }
    void nonFiniteCounted()
    {
        MetricsAccumulator m(1.0);
        m.add(at(0, 0, 0, NAN, 0));
        m.add(at(1, 1, 0, 0, 0));
        QCOMPARE(m.result().nonFinite, 1L);
        QCOMPARE(m.result().samples, 1L);
    }
};

QTEST_GUILESS_MAIN(TestMetrics)
#include "tst_metrics.moc"
