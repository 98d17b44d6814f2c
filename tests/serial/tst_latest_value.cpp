// LatestValue: across two threads the reader only ever sees whole values that were
// published, in publication order, and it learns exactly when one is new.
#include "devices/latest_value.h"

#include <QTest>
#include <atomic>
#include <thread>

using riasmc::dev::LatestValue;

namespace {
struct Wide
{
    std::uint64_t seq = 0;
    std::uint64_t words[7] = {}; // each = seq * (i + 1): a torn copy would not match
};
} // namespace

class TestLatestValue : public QObject
{
    Q_OBJECT
private slots:
    void freshOnlyOncePerPublish()
    {
        LatestValue<int> slot;
        int v = -1;
        QVERIFY(!slot.take(v));
        QCOMPARE(v, 0);
        slot.publish(5);
        QVERIFY(slot.take(v));
        QCOMPARE(v, 5);
        QVERIFY(!slot.take(v));
        QCOMPARE(v, 5);
        slot.publish(6);
        slot.publish(7);
        QVERIFY(slot.take(v));
        QCOMPARE(v, 7); // newest wins
        slot.clear();
        QVERIFY(!slot.take(v));
    }
    void twoThreadsNeverTearNorGoBack()
    {
        LatestValue<Wide> slot;
        std::atomic<bool> done{false};
        constexpr std::uint64_t kCount = 300000;
        std::thread writer([&] {
            for (std::uint64_t s = 1; s <= kCount; ++s) {
                Wide w;
                w.seq = s;
                for (int i = 0; i < 7; ++i)
                    w.words[i] = s * static_cast<std::uint64_t>(i + 1);
                slot.publish(w);
            }
            done = true;
        });
        std::uint64_t last = 0, fresh = 0;
        bool torn = false, backwards = false;
        for (;;) {
            const bool finished = done.load();
            Wide w;
            if (slot.take(w)) {
                ++fresh;
                for (int i = 0; i < 7; ++i)
                    torn = torn || w.words[i] != w.seq * static_cast<std::uint64_t>(i + 1);
                backwards = backwards || w.seq <= last;
                last = w.seq;
            }
            if (finished && !slot.take(w))
                break;
        }
        writer.join();
        QVERIFY(!torn);
        QVERIFY(!backwards);
        QCOMPARE(last, kCount); // the final value is always delivered
        QVERIFY(fresh >= 1);
    }
};

QTEST_GUILESS_MAIN(TestLatestValue)
#include "tst_latest_value.moc"
