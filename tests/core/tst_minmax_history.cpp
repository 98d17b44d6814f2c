// The bounded min/max history behind the headless plot and the GUI's long-run store: every
// row kept while it fits, beyond that a fixed number of buckets spanning the whole stream
// with every sample inside its bucket's envelope.
#include "core/minmax_history.h"

#include <QtTest>
#include <random>

using namespace riasmc;

namespace {

struct Row
{
    double t = 0.0;
    double v = 0.0;
};

struct RowTraits
{
    static double time(const Row &r) { return r.t; }
    static void setTime(Row &r, double t) { r.t = t; }
    static void lower(Row &into, const Row &o) { into.v = std::min(into.v, o.v); }
    static void raise(Row &into, const Row &o) { into.v = std::max(into.v, o.v); }
};

} // namespace

class TestMinMaxHistory : public QObject
{
    Q_OBJECT
private slots:
    void keepsEveryRowWhileItFits()
    {
        MinMaxHistory<Row, RowTraits> h(16);
        for (int i = 0; i < 16; ++i)
            h.append({double(i), double(i * i)});
        QCOMPARE(h.size(), std::size_t(16));
        QCOMPARE(h.width(), std::size_t(1));
        for (int i = 0; i < 16; ++i) {
            QCOMPARE(h.buckets()[i].lo.v, double(i * i));
            QCOMPARE(h.buckets()[i].hi.t, double(i));
        }
    }

    void boundedAndEveryPeakKept()
    {
        const std::size_t buckets = 64;
        MinMaxHistory<Row, RowTraits> h(buckets);
        std::mt19937 rng(5);
        std::normal_distribution<double> noise(0.0, 1.0);
        std::vector<double> values;
        const long n = 1000003;
        for (long k = 0; k < n; ++k) {
            const double v = std::sin(k * 1e-4) + 0.1 * noise(rng) + (k == 777777 ? 50.0 : 0.0);
            values.push_back(v);
            h.append({double(k), v});
            QVERIFY(h.size() <= buckets);
        }
        QVERIFY(h.size() >= buckets / 2);
        QCOMPARE(h.rows(), std::size_t(n));
        QCOMPARE(h.buckets().front().lo.t, 0.0);
        QCOMPARE(h.buckets().back().hi.t, double(n - 1));
        // Every sample lies within the envelope of the bucket that covers it.
        long covered = 0;
        for (std::size_t b = 0; b < h.size(); ++b) {
            const auto &bucket = h.buckets()[b];
            const long first = long(bucket.lo.t), last = long(bucket.hi.t);
            QCOMPARE(long(bucket.count), last - first + 1);
            for (long k = first; k <= last; ++k) {
                QVERIFY(values[k] >= bucket.lo.v && values[k] <= bucket.hi.v);
                ++covered;
            }
        }
        QCOMPARE(covered, n);
        double peak = -1e300;
        for (std::size_t b = 0; b < h.size(); ++b)
            peak = std::max(peak, h.buckets()[b].hi.v);
        QVERIFY(peak > 49.0); // the one-sample spike survived every merge
    }

    void samplesMergeEveryValue()
    {
        SampleHistory h(4);
        for (int k = 0; k < 12; ++k) {
            Sample s;
            s.k = k;
            s.t = 0.5 * k;
            s.y = k == 5 ? -3.0 : 1.0;
            s.u = k;
            s.theta[1] = k == 7 ? 9.0 : 0.0;
            s.flags = k == 3 ? std::uint32_t(kFlagClamped) : 0u;
            h.append(s);
        }
        const std::vector<Sample> env = envelopeOf(h);
        double yMin = 1e300, uMax = -1e300, thetaMax = -1e300;
        std::uint32_t flags = 0;
        for (const Sample &s : env) {
            yMin = std::min(yMin, s.y);
            uMax = std::max(uMax, s.u);
            thetaMax = std::max(thetaMax, s.theta[1]);
            flags |= s.flags;
        }
        QCOMPARE(yMin, -3.0);
        QCOMPARE(uMax, 11.0);
        QCOMPARE(thetaMax, 9.0);
        QVERIFY(flags & kFlagClamped);
        QCOMPARE(env.front().t, 0.0);
        QCOMPARE(env.back().t, 5.5);
        for (std::size_t i = 1; i < env.size(); ++i)
            QVERIFY(env[i].t >= env[i - 1].t);
    }

    void absoluteErrorKeepsItsOwnExtremes()
    {
        // e swings through zero: over a bucket the smallest |e| is the one near 0, not the
        // smaller of |min e| and |max e| (what a plot of |e| through the e envelope drew).
        SampleHistory h(4);
        const double e[] = {-3.0, 2.0,  -0.01, 1.5, 0.5,  -0.05, 4.0,     -1.0,
                            0.75, -2.5, 0.05,  1.0, -0.5, 3.5,   -0.0625, 2.0};
        for (int k = 0; k < 16; ++k) {
            Sample s;
            s.k = k;
            s.t = k;
            s.e = e[k];
            h.append(s);
        }
        QCOMPARE(h.width(), std::size_t(4)); // 4 buckets of 4 samples
        const std::vector<Sample> env = envelopeOf(h);
        const std::vector<Sample> absE = absErrorEnvelopeOf(h);
        QCOMPARE(absE.size(), env.size());
        QCOMPARE(absE.size(), std::size_t(8));
        for (std::size_t b = 0; b < 4; ++b) {
            double lo = 1e300, hi = 0.0;
            for (std::size_t i = 4 * b; i < 4 * b + 4; ++i) {
                lo = std::min(lo, std::abs(e[i]));
                hi = std::max(hi, std::abs(e[i]));
            }
            QCOMPARE(absE[2 * b].e, lo);
            QCOMPARE(absE[2 * b + 1].e, hi);
            QCOMPARE(absE[2 * b].t, env[2 * b].t);
            QCOMPARE(absE[2 * b + 1].t, env[2 * b + 1].t);
            // The old plot: |e| of the e envelope's points, whose smaller is far from lo.
            const double naiveLo = std::min(std::abs(env[2 * b].e), std::abs(env[2 * b + 1].e));
            QVERIFY(naiveLo > 4 * lo);
        }
    }
};

QTEST_GUILESS_MAIN(TestMinMaxHistory)
#include "tst_minmax_history.moc"
