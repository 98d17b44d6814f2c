// The frame codec: encoding against hand-written bytes, parse(encode(x)) == x for random
// frames, malformed frames refused, Ethernet framing padded to 60 bytes.

#include "devices/ethercat/ec_ethernet.h"
#include "devices/ethercat/ec_frame.h"

#include <QtTest>

#include <random>
#include <vector>

using namespace riasmc::ec;

class TestEcFrame : public QObject
{
    Q_OBJECT

private slots:
    void encodeMatchesHandWrittenBytes();
    void logicalAddressSplitsIntoAdpAndAdo();
    void randomFramesRoundTrip();
    void malformedFramesAreRefused_data();
    void malformedFramesAreRefused();
    void frameNeverExceedsEthernetPayload();
    void ethernetFramingPadsAndUnwraps();
};

void TestEcFrame::encodeMatchesHandWrittenBytes()
{
    EcFrame f;
    const std::uint8_t al[2] = {0xAA, 0x55};
    QVERIFY(f.add(Cmd::APRD, 0x11, 0x0000, 0x0130, 2) != nullptr);
    QVERIFY(f.add(Cmd::FPWR, 0x22, 0x1002, 0x0120, 2, al, 0x0003) != nullptr);
    // header: 2 x (10 + 2 + 2) = 28 bytes of datagrams, type 1 -> 0x101C
    const std::vector<std::uint8_t> expected = {
        0x1C, 0x10,                                                 // EtherCAT header
        0x01, 0x11, 0x00, 0x00, 0x30, 0x01, 0x02, 0x80, 0x00, 0x00, // APRD, M bit set
        0x00, 0x00,                                                 // data
        0x00, 0x00,                                                 // WKC
        0x05, 0x22, 0x02, 0x10, 0x20, 0x01, 0x02, 0x00, 0x03, 0x00, // FPWR, last
        0xAA, 0x55,                                                 // data
        0x00, 0x00,                                                 // WKC
    };
    QCOMPARE(f.size(), expected.size());
    QCOMPARE(std::vector<std::uint8_t>(f.payload(), f.payload() + f.size()), expected);
}

void TestEcFrame::logicalAddressSplitsIntoAdpAndAdo()
{
    EcFrame f;
    QVERIFY(f.addLogical(Cmd::LRW, 7, 0x12345678u, 10) != nullptr);
    const std::uint8_t *d = f.payload() + kEcHeaderSize;
    QCOMPARE(getU16(d + 2), std::uint16_t(0x5678));
    QCOMPARE(getU16(d + 4), std::uint16_t(0x1234));
    EcDatagramView v[2];
    int n = 0;
    QVERIFY(EcFrame::parse(f.payload(), f.size(), v, 2, &n) == nullptr);
    QCOMPARE(n, 1);
    QCOMPARE(v[0].logicalAddress(), 0x12345678u);
    QCOMPARE(v[0].length, std::uint16_t(10));
}

void TestEcFrame::randomFramesRoundTrip()
{
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 300; ++trial) {
        EcFrame f;
        struct Expect
        {
            std::uint8_t cmd, idx;
            std::uint16_t adp, ado, irq;
            std::vector<std::uint8_t> data;
        };
        std::vector<Expect> sent;
        const int count = 1 + static_cast<int>(rng() % 8);
        for (int i = 0; i < count; ++i) {
            Expect e{static_cast<std::uint8_t>(rng() % 15), static_cast<std::uint8_t>(rng()),
                     static_cast<std::uint16_t>(rng()),     static_cast<std::uint16_t>(rng()),
                     static_cast<std::uint16_t>(rng()),     {}};
            e.data.resize(rng() % 120);
            for (auto &b : e.data)
                b = static_cast<std::uint8_t>(rng());
            QVERIFY(f.add(static_cast<Cmd>(e.cmd), e.idx, e.adp, e.ado,
                          static_cast<std::uint16_t>(e.data.size()), e.data.data(), e.irq));
            sent.push_back(e);
        }
        EcDatagramView v[EcFrame::kMaxDatagrams];
        int n = 0;
        // Trailing padding (as on raw Ethernet) must not disturb the parse.
        std::vector<std::uint8_t> buf(f.payload(), f.payload() + f.size());
        buf.resize(buf.size() + rng() % 40, 0);
        QVERIFY(EcFrame::parse(buf.data(), buf.size(), v, EcFrame::kMaxDatagrams, &n) == nullptr);
        QCOMPARE(n, count);
        for (int i = 0; i < n; ++i) {
            QCOMPARE(v[i].cmd, sent[i].cmd);
            QCOMPARE(v[i].idx, sent[i].idx);
            QCOMPARE(v[i].adp, sent[i].adp);
            QCOMPARE(v[i].ado, sent[i].ado);
            QCOMPARE(v[i].irq, sent[i].irq);
            QCOMPARE(v[i].more, i + 1 < n);
            QCOMPARE(v[i].wkc, std::uint16_t(0));
            QCOMPARE(std::vector<std::uint8_t>(v[i].data, v[i].data + v[i].length), sent[i].data);
        }
    }
}

void TestEcFrame::malformedFramesAreRefused_data()
{
    QTest::addColumn<QByteArray>("bytes");
    // A valid single NOP with 1 data byte: 0D 10 | 00 00 00 00 00 00 01 00 00 00 | 00 | 00 00
    QTest::newRow("too short") << QByteArray::fromHex("0d");
    QTest::newRow("type 0") << QByteArray::fromHex("0d00"
                                                   "00000000000001000000"
                                                   "00"
                                                   "0000");
    QTest::newRow("reserved bit 11") << QByteArray::fromHex("0d18"
                                                            "00000000000001000000"
                                                            "00"
                                                            "0000");
    QTest::newRow("length beyond frame") << QByteArray::fromHex("2010"
                                                                "00000000000001000000"
                                                                "00"
                                                                "0000");
    QTest::newRow("datagram data past length") << QByteArray::fromHex("0d10"
                                                                      "00000000000005000000"
                                                                      "00"
                                                                      "0000"
                                                                      "00000000");
    QTest::newRow("M bit on last datagram") << QByteArray::fromHex("0d10"
                                                                   "00000000000001800000"
                                                                   "00"
                                                                   "0000");
    QTest::newRow("header longer than datagrams") << QByteArray::fromHex("1a10"
                                                                         "00000000000001000000"
                                                                         "00"
                                                                         "0000"
                                                                         "00000000000001000000"
                                                                         "00"
                                                                         "0000");
}

void TestEcFrame::malformedFramesAreRefused()
{
    QFETCH(QByteArray, bytes);
    EcDatagramView v[4];
    int n = 0;
    const char *error = EcFrame::parse(reinterpret_cast<std::uint8_t *>(bytes.data()),
                                       static_cast<std::size_t>(bytes.size()), v, 4, &n);
    QVERIFY2(error != nullptr, "a malformed frame was accepted");
    QVERIFY(std::strlen(error) > 10);
    // The well-formed reference frame parses.
    QByteArray good = QByteArray::fromHex("0d10"
                                          "00000000000001000000"
                                          "00"
                                          "0000");
    QVERIFY(EcFrame::parse(reinterpret_cast<std::uint8_t *>(good.data()), good.size(), v, 4, &n) ==
            nullptr);
    QCOMPARE(n, 1);
}

void TestEcFrame::frameNeverExceedsEthernetPayload()
{
    EcFrame f;
    int added = 0;
    while (f.add(Cmd::BRD, 0, 0, 0, 200) != nullptr)
        ++added;
    QVERIFY(added > 0);
    QVERIFY(f.size() <= kMaxPayload);
    QVERIFY((getU16(f.payload()) & 0x07FF) == f.size() - kEcHeaderSize);
    QVERIFY(f.add(Cmd::BRD, 0, 0, 0, kMaxDatagramData + 1) == nullptr);
    EcFrame g;
    QVERIFY(g.add(Cmd::LRW, 0, 0, 0, kMaxDatagramData) != nullptr);
    QCOMPARE(g.size(), kEcHeaderSize + kDatagramOverhead + kMaxDatagramData);
}

void TestEcFrame::ethernetFramingPadsAndUnwraps()
{
    // The example cycle of the spec: LRW of 10 bytes -> 38-byte frame, padded to 60.
    EcFrame f;
    f.addLogical(Cmd::LRW, 1, 0, 10);
    const std::uint8_t src[6] = {1, 1, 1, 1, 1, 1};
    const std::uint8_t dst[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    std::uint8_t out[kEthernetMaxFrame];
    std::memset(out, 0xEE, sizeof out);
    QCOMPARE(kEthernetHeaderSize + f.size(), std::size_t(38));
    const std::size_t n = wrapEthernet(f.payload(), f.size(), src, dst, out, sizeof out);
    QCOMPARE(n, std::size_t(60));
    QCOMPARE(out[12], std::uint8_t(0x88)); // EtherType big-endian
    QCOMPARE(out[13], std::uint8_t(0xA4));
    QCOMPARE(std::memcmp(out, dst, 6), 0);
    QCOMPARE(std::memcmp(out + 6, src, 6), 0);
    for (std::size_t i = 38; i < 60; ++i)
        QCOMPARE(out[i], std::uint8_t(0));
    const std::uint8_t *payload = nullptr;
    std::size_t size = 0;
    QVERIFY(unwrapEthernet(out, n, &payload, &size));
    QCOMPARE(std::memcmp(payload, f.payload(), f.size()), 0);
    out[13] = 0x00; // IPv4 0x0800-like: not EtherCAT
    QVERIFY(!unwrapEthernet(out, n, &payload, &size));
    // Large frames are not padded.
    EcFrame big;
    big.add(Cmd::LRD, 2, 0, 0, 100);
    QCOMPARE(wrapEthernet(big.payload(), big.size(), src, dst, out, sizeof out),
             kEthernetHeaderSize + big.size());
    QCOMPARE(wrapEthernet(big.payload(), big.size(), src, dst, out, 50), std::size_t(0));
}

QTEST_GUILESS_MAIN(TestEcFrame)
#include "tst_ec_frame.moc"
