// The GUI's bounded history: the recent window at full rate, older samples in a min/max
// history of fixed size, so that the store spans the whole run (the "all" view) with every
// peak, in memory that does not grow with the run.
#include "ui/min_max_decimation.h"
#include "ui/series_store.h"

#include <QtTest>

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
