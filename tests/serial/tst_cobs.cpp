// COBS: round trip, no zero in the output, the overhead bound, and rejection of bad input.
#include "devices/serial/codec/cobs.h"

#include <QTest>
#include <random>
#include <vector>

using namespace riasmc::serial;

class TestCobs : public QObject
{
    Q_OBJECT
private slots:
    void roundTripHasNoZeroAndBoundedOverhead_data()
    {
        QTest::addColumn<int>("length");
        QTest::addColumn<int>("zeroPercent");
        for (int length : {0, 1, 2, 253, 254, 255, 508, 600})
            for (int zeros : {0, 10, 50, 100})
                QTest::addRow("n%d-z%d", length, zeros) << length << zeros;
    }
    void roundTripHasNoZeroAndBoundedOverhead()
    {
        QFETCH(int, length);
        QFETCH(int, zeroPercent);
        std::mt19937 rng(static_cast<unsigned>(length * 101 + zeroPercent));
        for (int trial = 0; trial < 20; ++trial) {
            std::vector<uint8_t> in(static_cast<size_t>(length));
            for (auto &b : in)
                b = (static_cast<int>(rng() % 100) < zeroPercent)
                        ? 0
                        : static_cast<uint8_t>(1 + rng() % 255);
            std::vector<uint8_t> enc(cobsMaxEncodedLength(in.size()));
            const size_t n = cobsEncode(in.data(), in.size(), enc.data(), enc.size());
            QVERIFY(n >= in.size() + 1);
            QVERIFY(n <= cobsMaxEncodedLength(in.size()));
            for (size_t i = 0; i < n; ++i)
                QVERIFY(enc[i] != 0);
            std::vector<uint8_t> dec(in.size() + 1);
            const long m = cobsDecode(enc.data(), n, dec.data(), dec.size());
            QCOMPARE(m, static_cast<long>(in.size()));
            dec.resize(static_cast<size_t>(m));
            QCOMPARE(dec, in);
            // In place, as the frame decoder does it.
            const long k = cobsDecode(enc.data(), n, enc.data(), enc.size());
            QCOMPARE(k, static_cast<long>(in.size()));
            QVERIFY(std::equal(in.begin(), in.end(), enc.begin()));
        }
    }
    void encoderRefusesTooSmallBuffer()
    {
        const uint8_t in[10] = {1, 2, 3, 0, 5, 6, 7, 8, 9, 10};
        uint8_t out[10];
        QCOMPARE(cobsEncode(in, sizeof in, out, sizeof out), size_t(0));
    }
    void decoderRejectsZeroAndOverrun()
    {
        const uint8_t withZero[] = {3, 1, 0};
        uint8_t out[16];
        QCOMPARE(cobsDecode(withZero, sizeof withZero, out, sizeof out), -1L);
        const uint8_t pastEnd[] = {5, 1, 2};
        QCOMPARE(cobsDecode(pastEnd, sizeof pastEnd, out, sizeof out), -1L);
        const uint8_t fine[] = {3, 1, 2, 2, 7};
        QCOMPARE(cobsDecode(fine, sizeof fine, out, 2), -1L); // does not fit
        QCOMPARE(cobsDecode(fine, sizeof fine, out, sizeof out), 4L);
    }
};

QTEST_GUILESS_MAIN(TestCobs)
#include "tst_cobs.moc"
