// The GUI's bounded history: the recent window at full rate, older samples in a min/max
// history of fixed size, so that the store spans the whole run (the "all" view) with every
// peak, in memory that does not grow with the run.
#include "app/run_config.h"
#include "app/runner.h"
#include "ui/min_max_decimation.h"
#include "ui/series_store.h"

#include <QtTest>
#include <limits>
#include <random>

using namespace riasmc;
using namespace riasmc::ui;

namespace {

Sample sampleAt(long k)
{
    Sample s;
    s.k = k;
    s.t = k * 1e-3;
    s.yRef = (k / 20000) % 2 ? 1.0 : 0.0;
    s.y = s.yRef + 0.01 * std::sin(k * 0.01) + (k == 5000 ? 7.0 : 0.0) + (k == 123457 ? -5.0 : 0.0);
    s.u = 0.5;
    s.nb = 2;
    s.na = 2;
    return s;
}

} // namespace

class TestSeriesStore : public QObject
{
    Q_OBJECT
private slots:
    void windowExactHistoryBoundedWholeRunShown()
    {
        SeriesStore store(1000, 64);
        const long n = 1000000;
        for (long k = 0; k < n; ++k) {
            store.append(sampleAt(k));
            QVERIFY(store.size() <= 1000 + 2 * 64);
        }
        QCOMPARE(store.appended(), std::size_t(n));
        QCOMPARE(store.firstTime(), 0.0);
        QCOMPARE(store.lastTime(), (n - 1) * 1e-3);
        // The full-rate window: the last 1000 samples exactly.
        const std::size_t h = store.historyPoints();
        QCOMPARE(store.size() - h, std::size_t(1000));
        for (std::size_t i = 0; i < 1000; ++i) {
            const Sample s = sampleAt(n - 1000 + long(i));
            QCOMPARE(store.time(h + i), s.t);
            QCOMPARE(store.value(SeriesStore::Y, h + i), float(s.y));
        }
        // Times never decrease across history and window.
        for (std::size_t i = 1; i < store.size(); ++i)
            QVERIFY(store.time(i) >= store.time(i - 1));
        // The "all" view decimated to 800 pixels still shows both one-sample spikes.
        std::vector<std::size_t> edges;
        bucketEdges(store, store.firstTime(), store.lastTime(), 800, edges);
        QList<QPointF> points;
        double lo = 1e300, hi = -1e300;
        decimateMinMax(store, SeriesStore::Y, edges, 1.0, points, lo, hi);
        QVERIFY2(hi > 6.9 && lo < -3.9, qPrintable(QString("range %1 .. %2").arg(lo).arg(hi)));
        QVERIFY(points.size() <= 2 * 800 + 4);
        store.clear();
        QVERIFY(store.empty());
        QCOMPARE(store.historyPoints(), std::size_t(0));
    }

    void blockMinMaxEqualsAScanOfEverySample()
    {
        // The per-block summaries of the window (used by the decimation) give exactly what
        // a scan of every sample gives, for ranges across history, window and block edges.
        SeriesStore store(5000, 16);
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> noise(-1.0, 1.0);
        for (long k = 0; k < 23456; ++k) {
            Sample s = sampleAt(k);
            s.u = noise(rng);
            s.e = k % 777 == 0 ? kNaN : noise(rng);
            // Ties (the first index counts), both zeros and infinities (never an extreme).
            const double q = std::round(noise(rng) * 4.0) / 4.0;
            s.y = k % 501 == 7        ? std::numeric_limits<double>::infinity()
                  : k % 499 == 3      ? -std::numeric_limits<double>::infinity()
                  : q == 0.0 && k % 2 ? -0.0
                                      : q;
            store.append(s);
        }
        std::uniform_int_distribution<std::size_t> pick(0, store.size());
        for (int trial = 0; trial < 2000; ++trial) {
            std::size_t lo = pick(rng), hi = pick(rng);
            if (lo > hi)
                std::swap(lo, hi);
            for (int c : {int(SeriesStore::U), int(SeriesStore::E), int(SeriesStore::Y)}) {
                std::size_t iMin = 0, iMax = 0, jMin = hi, jMax = hi;
                float vMin = 0, vMax = 0, wMin = 0, wMax = 0;
                const bool any = store.minMax(c, lo, hi, iMin, vMin, iMax, vMax);
                for (std::size_t i = lo; i < hi; ++i) {
                    const float v = store.value(c, i);
                    if (!std::isfinite(v))
                        continue;
                    if (jMin == hi || v < wMin) {
                        wMin = v;
                        jMin = i;
                    }
                    if (jMax == hi || v > wMax) {
                        wMax = v;
                        jMax = i;
                    }
                }
                QCOMPARE(any, jMin != hi);
                if (any) {
                    QCOMPARE(iMin, jMin);
                    QCOMPARE(iMax, jMax);
                    QCOMPARE(vMin, wMin);
                    QCOMPARE(vMax, wMax);
                    QCOMPARE(std::signbit(vMin), std::signbit(wMin));
                    QCOMPARE(std::signbit(vMax), std::signbit(wMax));
                }
            }
        }
    }

    // Switching channels, on real data: the SMA rig with the paper's online weights switches χ
    // and λ almost every sample, so their raw traces are a solid block at any window. The
    // derived channels are their moving averages, exactly, and they plot as readable lines.
    void switchingChannelsAverageOnARealRun()
    {
        app::RunConfig config;
        try {
            QJsonObject preset = app::loadPreset(QStringLiteral("sma-load-200g"));
            app::applyOverride(preset, QStringLiteral("controller.type=riasmc"));
            app::applyOverride(preset, QStringLiteral("controller.weights=online"));
            config = app::buildRunConfig(preset);
        } catch (const app::ConfigError &e) {
            QFAIL(qPrintable(e.message));
        }
        app::RunOptions options;
        options.pacing.mode = Pacing::Mode::Fast;
        options.collect = true;
        const app::RunResult run = app::executeRun(config, options);
        QCOMPARE(int(run.status), int(app::RunResult::Status::Ok));
        const std::vector<Sample> &samples = run.samples;
        QVERIFY(samples.size() > 5000);

        const double ts = samples[1].t - samples[0].t;
        const std::size_t n = SeriesStore::averageSamplesFor(ts);
        QCOMPARE(n, std::size_t(std::lround(SeriesStore::kAverageSeconds / ts)));
        SeriesStore store(samples.size(), 0);
        store.setAverageSamples(n);
        for (const Sample &s : samples)
            store.append(s);

        // The raw switch toggles most samples (the solid block of the issue).
        long chiToggles = 0, lambdaChanges = 0;
        for (std::size_t i = 1; i < samples.size(); ++i) {
            chiToggles += samples[i].chi != samples[i - 1].chi;
            lambdaChanges += std::abs(samples[i].lambda - samples[i - 1].lambda) > 0.05;
        }
        qInfo("%zu samples, window %zu: chi toggles %ld, lambda changes %ld", samples.size(), n,
              chiToggles, lambdaChanges);
        QVERIFY(chiToggles > 400);

        // Every derived value is the mean of the raw values of its window (float storage).
        struct Pair
        {
            int raw, mean;
            double Sample::*field;
        };
        const Pair pairs[] = {{SeriesStore::Chi, SeriesStore::ChiMean, &Sample::chi},
                              {SeriesStore::Lambda, SeriesStore::LambdaMean, &Sample::lambda},
                              {SeriesStore::SlidingS, SeriesStore::SMean, &Sample::s}};
        for (const Pair &p : pairs) {
            QCOMPARE(SeriesStore::meanOf(p.raw), p.mean);
            double worst = 0.0, scale = 0.0;
            for (std::size_t i = 0; i < samples.size(); ++i) {
                const std::size_t from = i + 1 >= n ? i + 1 - n : 0;
                double sum = 0.0;
                int count = 0;
                for (std::size_t j = from; j <= i; ++j)
                    if (std::isfinite(samples[j].*p.field)) {
                        sum += samples[j].*p.field;
                        ++count;
                    }
                const double want = count ? sum / count : kNaN;
                const double got = store.value(p.mean, i);
                if (!count) {
                    QVERIFY(std::isnan(got));
                    continue;
                }
                worst = std::max(worst, std::abs(got - want));
                scale = std::max(scale, std::abs(want));
            }
            QVERIFY2(worst <= 1e-6 * std::max(1.0, scale) + 1e-12,
                     qPrintable(QStringLiteral("channel %1: off by %2").arg(p.mean).arg(worst)));
        }

        // Drawn at 800 pixels over the whole run: the raw χ spans its whole range in about a
        // third of the pixel columns (the solid block); its duty cycle in none (a line).
        std::vector<std::size_t> edges;
        bucketEdges(store, store.firstTime(), store.lastTime(), 800, edges);
        auto fullColumns = [&](int channel, double fraction) {
            QList<QPointF> pts;
            double lo = 1e300, hi = -1e300;
            decimateMinMax(store, channel, edges, 1.0, pts, lo, hi);
            int full = 0, columns = 0;
            for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
                float vMin = 0, vMax = 0;
                std::size_t iMin = 0, iMax = 0;
                if (!store.minMax(channel, edges[b], edges[b + 1], iMin, vMin, iMax, vMax))
                    continue;
                ++columns;
                full += (vMax - vMin) >= fraction * (hi - lo);
            }
            return columns ? double(full) / columns : 0.0;
        };
        const double rawFull = fullColumns(SeriesStore::Chi, 0.9);
        const double meanFull = fullColumns(SeriesStore::ChiMean, 0.5);
        qInfo("columns spanning the range: raw chi %.2f, chi duty %.2f", rawFull, meanFull);
        QVERIFY(rawFull > 0.2);
        QVERIFY(meanFull < 0.02);

        // clear() restarts the averages: the first value after it is the raw one.
        store.clear();
        store.append(samples[100]);
        QCOMPARE(store.value(SeriesStore::ChiMean, 0), float(samples[100].chi));
    }

    void withoutHistoryTheOldestAreDropped()
    {
        SeriesStore store(100, 0);
        for (long k = 0; k < 1000; ++k)
            store.append(sampleAt(k));
        QCOMPARE(store.size(), std::size_t(100));
        QCOMPARE(store.firstTime(), 900 * 1e-3);
    }
};

QTEST_GUILESS_MAIN(TestSeriesStore)
#include "tst_series_store.moc"
