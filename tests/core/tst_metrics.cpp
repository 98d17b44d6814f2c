// Metrics on hand-made signals whose values are known in closed form.
#include "core/metrics.h"
#include "core/paired_stats.h"
#include "core/sample.h"

#include <QtTest>
#include <cmath>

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
    void wilcoxonMatchesScipy();
    void pairedSummaryOfRatios();
    void peakErrorIsTheLargestDeviation()
    {
        MetricsAccumulator m(1.0);
        const double errors[] = {0.1, -0.7, 0.3, 0.65};
        for (int k = 0; k < 4; ++k)
            m.add(at(k, k, 0.0, errors[k], 0.0));
        QCOMPARE(m.result().peakError, 0.7);
        QVERIFY(std::isnan(MetricsAccumulator().result().peakError)); // no sample, no figure
    }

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
        QCOMPARE(r.peakError, 1.0);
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

// Reference values printed by SciPy 1.10.1 (Debian python3-scipy), scipy.stats.wilcoxon with
// its defaults (zero_method "wilcox", no continuity correction); the script and its output are
// quoted in docs/tuning-guide.md.
void TestMetrics::wilcoxonMatchesScipy()
{
    auto near = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, b); };
    // n = 12, no ties: the exact distribution.
    const double exact = wilcoxonSignedRankP(
        {0.12, -0.35, 0.8, 1.1, -0.05, 0.42, 0.9, -0.6, 0.33, 0.71, 0.28, -0.15});
    QVERIFY2(near(exact, 0.10986328125), qPrintable(QString::number(exact, 'g', 17)));
    // n = 60: the normal approximation.
    const double approx = wilcoxonSignedRankP(
        {-0.501931, -1.024359, 0.051638,  0.720445,  1.436047,  0.409706,  -0.252647, -0.48478,
         1.048746,  1.934783,  0.572769,  -0.933329, -0.658265, 1.900019,  0.502882,  -1.432135,
         0.216304,  -0.863226, -0.329288, -0.188006, -0.413313, 0.853378,  0.236914,  -0.289431,
         0.709638,  1.129855,  -1.343023, 0.04327,   -0.680747, 0.126845,  -0.989419, 0.32069,
         0.262114,  -0.004338, -0.747927, -0.09619,  -0.791329, -1.055209, 0.524786,  -0.80935,
         1.470296,  1.016588,  -1.697817, 0.572129,  -0.801717, 0.333057,  0.343632,  -1.68843,
         0.066577,  0.04421,   1.262001,  -0.881447, 1.038042,  -0.798973, -0.031291, -0.540473,
         1.748731,  0.868213,  2.731733,  0.941916});
    QVERIFY2(near(approx, 0.60633486798823499), qPrintable(QString::number(approx, 'g', 17)));
    // Ties: the normal approximation with the tie correction (SciPy method "approx").
    const double ties = wilcoxonSignedRankP({1, -2, 2, 3, -3, 3, 4, 5, -1, 6, 7, 2});
    QVERIFY2(near(ties, 0.036972774830670831), qPrintable(QString::number(ties, 'g', 17)));
    // Zeros are dropped (then the normal approximation, as SciPy switches to it).
    const double zeros = wilcoxonSignedRankP({0.0, 0.5, -0.2, 0.0, 0.9});
    QVERIFY2(near(zeros, 0.28504940740261275), qPrintable(QString::number(zeros, 'g', 17)));
    QCOMPARE(wilcoxonSignedRankP({0.0, 0.0}), 1.0);
    // numpy.quantile's linear interpolation
    QCOMPARE(quantileOf({3, 1, 2, 5, 4}, 0.5), 3.0);
    QVERIFY(near(quantileOf({3, 1, 2, 5, 4}, 0.9), 4.6));
    QCOMPARE(quantileOf({3, 1, 2, 5, 4}, 1.0), 5.0);
}

void TestMetrics::pairedSummaryOfRatios()
{
    // 40 pairs: the candidate 20 % better on 30, 10 % worse on 10.
    std::vector<double> cand, ref;
    for (int i = 0; i < 40; ++i) {
        ref.push_back(1.0 + 0.01 * i);
        cand.push_back(ref.back() * (i % 4 == 0 ? 1.1 : 0.8));
    }
    const PairedSummary s = pairedSummary(cand, ref);
    QCOMPARE(s.n, 40);
    QVERIFY(std::abs(s.median - 0.8) < 1e-12);
    QVERIFY(std::abs(s.worst - 1.1) < 1e-12);
    QVERIFY(std::abs(s.p90 - 1.1) < 1e-12);
    QCOMPARE(s.winRate, 0.75);
    QVERIFY(s.medianCi.lo <= s.median && s.median <= s.medianCi.hi);
    QVERIFY(s.pValue < 0.01); // ties (two values of |log ratio|): the normal approximation
    // The same data, the same interval (a fixed bootstrap seed).
    const PairedSummary again = pairedSummary(cand, ref);
    QCOMPARE(again.medianCi.lo, s.medianCi.lo);
    QCOMPARE(again.medianCi.hi, s.medianCi.hi);
    // A failed run (NaN) counts as a loss at +inf.
    cand[0] = std::nan("");
    const PairedSummary failed = pairedSummary(cand, ref);
    QVERIFY(std::isinf(failed.worst));
    QCOMPARE(failed.winRate, 0.75);
    // Equal controllers: no difference, p = 1.
    QCOMPARE(pairedSummary(ref, ref).pValue, 1.0);
    QCOMPARE(pairedSummary(ref, ref).winRate, 0.0);
}

QTEST_GUILESS_MAIN(TestMetrics)
#include "tst_metrics.moc"
