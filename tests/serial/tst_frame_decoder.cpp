// Frame encoder + streaming decoder: round trip, resynchronisation after garbage and partial
// frames, the error counters, and oversize handling.
#include "devices/serial/codec/crc16.h"
#include "devices/serial/codec/frame_decoder.h"
#include "devices/serial/codec/frame_encoder.h"

#include <QTest>
#include <random>
#include <vector>

using namespace riasmc::serial;

namespace {

struct Sent
{
    uint8_t type;
    uint16_t seq;
    std::vector<uint8_t> payload;
};

std::vector<uint8_t> wire(const Sent &s)
{
    std::vector<uint8_t> out(kMaxWireFrame);
    const size_t n =
        encodeFrame(s.type, s.seq, s.payload.data(), s.payload.size(), out.data(), out.size());
    out.resize(n);
    return out;
}

Sent randomFrame(std::mt19937 &rng)
{
    Sent s;
    s.type = static_cast<uint8_t>(rng());
    s.seq = static_cast<uint16_t>(rng());
    s.payload.resize(rng() % (kMaxPayload + 1));
    for (auto &b : s.payload)
        b = (rng() % 4 == 0) ? 0 : static_cast<uint8_t>(rng());
    return s;
}

std::vector<Sent> feed(FrameDecoder &d, const std::vector<uint8_t> &bytes)
{
    std::vector<Sent> got;
    for (uint8_t b : bytes)
        if (d.push(b) == FrameDecoder::Result::FrameReady) {
            const Frame &f = d.frame();
            got.push_back({f.type, f.seq, std::vector<uint8_t>(f.payload, f.payload + f.length)});
        }
    return got;
}

bool same(const Sent &a, const Sent &b)
{
    return a.type == b.type && a.seq == b.seq && a.payload == b.payload;
}

} // namespace

class TestFrameDecoder : public QObject
{
    Q_OBJECT
private slots:
    void roundTripOfAStream()
    {
        std::mt19937 rng(1);
        std::vector<Sent> sent;
        std::vector<uint8_t> stream;
        for (int i = 0; i < 500; ++i) {
            sent.push_back(randomFrame(rng));
            const auto w = wire(sent.back());
            QVERIFY(!w.empty() && w.size() <= kMaxWireFrame);
            QCOMPARE(w.front(), uint8_t(0));
            QCOMPARE(w.back(), uint8_t(0));
            stream.insert(stream.end(), w.begin(), w.end());
        }
        FrameDecoder d;
        const auto got = feed(d, stream);
        QCOMPARE(got.size(), sent.size());
        for (size_t i = 0; i < got.size(); ++i)
            QVERIFY(same(got[i], sent[i]));
        QCOMPARE(d.counters().errors(), 0u);
        QCOMPARE(d.counters().frames, 500u);
    }
    void encoderRefusesOversizePayload()
    {
        std::vector<uint8_t> payload(kMaxPayload + 1, 7);
        uint8_t out[2 * kMaxWireFrame];
        QCOMPARE(encodeFrame(1, 1, payload.data(), payload.size(), out, sizeof out), size_t(0));
        QVERIFY(encodeFrame(1, 1, payload.data(), kMaxPayload, out, sizeof out) > 0);
        QCOMPARE(encodeFrame(1, 1, payload.data(), kMaxPayload, out, 20), size_t(0));
    }
    void resynchronisesAfterGarbageAndPartialFrames()
    {
        std::mt19937 rng(2);
        FrameDecoder d;
        std::vector<Sent> expected;
        std::vector<uint8_t> stream;
        for (int i = 0; i < 300; ++i) {
            // Random garbage (zeros included), a truncated frame, then a good frame.
            const int garbage = static_cast<int>(rng() % 40);
            for (int g = 0; g < garbage; ++g)
                stream.push_back(static_cast<uint8_t>(rng()));
            const auto cut = wire(randomFrame(rng));
            stream.insert(stream.end(), cut.begin(), cut.begin() + 1 + rng() % (cut.size() - 2));
            expected.push_back(randomFrame(rng));
            const auto w = wire(expected.back());
            stream.insert(stream.end(), w.begin(), w.end());
        }
        const auto got = feed(d, stream);
        // Every good frame comes out (thanks to the leading delimiter), in order. Garbage
        // could in principle form a valid frame by chance (2^-16 per candidate); with this
        // seed none does, and any extra frame must at least be a CRC-valid one.
        size_t j = 0;
        for (const Sent &g : got)
            if (j < expected.size() && same(g, expected[j]))
                ++j;
        QCOMPARE(j, expected.size());
        QVERIFY(d.counters().errors() > 0);
        QCOMPARE(d.counters().frames, static_cast<uint32_t>(got.size()));
    }
    void countsEachKindOfError()
    {
        FrameDecoder d;
        const Sent s{0x83, 9, {1, 2, 3, 4}};
        auto w = wire(s);
        // CRC: flip a data bit of the body (COBS byte 2 is a data byte here: no zeros in it).
        auto bad = w;
        bad[3] ^= 0x01;
        QCOMPARE(feed(d, bad).size(), size_t(0));
        QCOMPARE(d.counters().crcErrors, 1u);
        // Short: a valid COBS body of 3 bytes.
        const std::vector<uint8_t> shortFrame = {0, 4, 1, 2, 3, 0};
        feed(d, shortFrame);
        QCOMPARE(d.counters().shortFrames, 1u);
        // COBS: a code byte pointing past the end.
        const std::vector<uint8_t> badCobs = {0, 9, 1, 2, 0};
        feed(d, badCobs);
        QCOMPARE(d.counters().cobsErrors, 1u);
        // Oversize: no delimiter for too long, then a good frame is still received.
        std::vector<uint8_t> longRun(kMaxEncodedBody + 50, 0x55);
        for (uint8_t b : w) // (push_back: GCC 12 gives a false -Warray-bounds on insert here)
            longRun.push_back(b);
        const auto got = feed(d, longRun);
        QCOMPARE(d.counters().oversize, 1u);
        QCOMPARE(got.size(), size_t(1));
        QVERIFY(same(got[0], s));
        QCOMPARE(d.counters().errors(), 4u);
    }
    void idleDelimitersAreNotErrors()
    {
        FrameDecoder d;
        feed(d, std::vector<uint8_t>(100, 0));
        QCOMPARE(d.counters().errors(), 0u);
    }
};

QTEST_GUILESS_MAIN(TestFrameDecoder)
#include "tst_frame_decoder.moc"
