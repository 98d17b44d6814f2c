// Randomised differential test of the streaming decoder (fixed seed, >= 100 000 inputs):
// its output must equal that of an independent reference (split at 0x00, length limit,
// textbook COBS decode, bitwise CRC), so it never accepts a frame whose CRC does not match,
// never misses a valid one, and never crashes (run it under ASan/UBSan too). Plus the CRC's
// guarantee end to end: every error burst of <= 16 bits inside a frame is rejected.
#include "devices/serial/codec/cobs.h"
#include "devices/serial/codec/frame_decoder.h"
#include "devices/serial/codec/frame_encoder.h"

#include <QTest>
#include <optional>
#include <random>
#include <vector>

using namespace riasmc::serial;

namespace {

using Bytes = std::vector<uint8_t>;

// Reference COBS decode, written differently from the library (group by group into a vector).
std::optional<Bytes> referenceCobsDecode(const Bytes &in)
{
    Bytes out;
    size_t i = 0;
    while (i < in.size()) {
        const size_t code = in[i];
        if (code == 0 || i + code > in.size())
            return std::nullopt;
        out.insert(out.end(), in.begin() + static_cast<long>(i) + 1,
                   in.begin() + static_cast<long>(i + code));
        i += code;
        if (code < 0xFF && i < in.size())
            out.push_back(0);
    }
    return out;
}

uint16_t referenceCrc(const Bytes &data, size_t n)
{
    uint16_t crc = 0xFFFF;
    for (size_t i = 0; i < n; ++i)
        for (int bit = 7; bit >= 0; --bit) {
            const bool top = (crc & 0x8000) != 0;
            const bool in = ((data[i] >> bit) & 1) != 0;
            crc = static_cast<uint16_t>(crc << 1);
            if (top != in)
                crc ^= 0x1021;
        }
    return crc;
}

// The frames a correct decoder must accept from `stream`, as decoded bodies.
std::vector<Bytes> referenceFrames(const Bytes &stream)
{
    std::vector<Bytes> frames;
    Bytes segment;
    bool overflow = false;
    auto finish = [&] {
        if (!overflow && !segment.empty()) {
            const auto body = referenceCobsDecode(segment);
            if (body && body->size() >= 5) {
                const size_t n = body->size() - 2;
                const uint16_t crc = static_cast<uint16_t>(((*body)[n] << 8) | (*body)[n + 1]);
                if (crc == referenceCrc(*body, n))
                    frames.push_back(Bytes(body->begin(), body->begin() + static_cast<long>(n)));
            }
        }
        segment.clear();
        overflow = false;
    };
    for (uint8_t b : stream) {
        if (b == 0) {
            finish();
        } else if (segment.size() >= kMaxEncodedBody) {
            overflow = true;
        } else {
            segment.push_back(b);
        }
    }
    return frames; // a trailing segment without delimiter is not a frame yet
}

std::vector<Bytes> decoderFrames(FrameDecoder &d, const Bytes &stream)
{
    std::vector<Bytes> frames;
    for (uint8_t b : stream)
        if (d.push(b) == FrameDecoder::Result::FrameReady) {
            const Frame &f = d.frame();
            Bytes body = {f.type, static_cast<uint8_t>(f.seq & 0xFF),
                          static_cast<uint8_t>(f.seq >> 8)};
            body.insert(body.end(), f.payload, f.payload + f.length);
            frames.push_back(body);
        }
    return frames;
}

Bytes validFrame(std::mt19937 &rng)
{
    Bytes payload(rng() % (kMaxPayload + 1));
    for (auto &b : payload)
        b = (rng() % 5 == 0) ? 0 : static_cast<uint8_t>(rng());
    Bytes out(kMaxWireFrame);
    out.resize(encodeFrame(static_cast<uint8_t>(rng()), static_cast<uint16_t>(rng()),
                           payload.data(), payload.size(), out.data(), out.size()));
    return out;
}

} // namespace

class TestFrameDecoderFuzz : public QObject
{
    Q_OBJECT
private slots:
    void matchesReferenceOnRandomInputs()
    {
        std::mt19937 rng(20240601);
        FrameDecoder d; // one decoder across all inputs: state carries over, as on a line
        constexpr int kInputs = 120000;
        size_t accepted = 0;
        Bytes pending; // bytes fed but not yet delimited, to keep the reference in step
        for (int i = 0; i < kInputs; ++i) {
            Bytes input;
            switch (rng() % 4) {
            case 0: // pure garbage, zeros included
                input.resize(rng() % 80);
                for (auto &b : input)
                    b = static_cast<uint8_t>(rng());
                break;
            case 1: // a valid frame
                input = validFrame(rng);
                break;
            case 2: { // a valid frame with 1..4 byte substitutions, insertions or deletions
                input = validFrame(rng);
                const int edits = 1 + static_cast<int>(rng() % 4);
                for (int e = 0; e < edits && input.size() > 2; ++e) {
                    const size_t at = 1 + rng() % (input.size() - 2);
                    switch (rng() % 3) {
                    case 0:
                        input[at] = static_cast<uint8_t>(rng());
                        break;
                    case 1:
                        input.insert(input.begin() + static_cast<long>(at),
                                     static_cast<uint8_t>(rng()));
                        break;
                    default:
                        input.erase(input.begin() + static_cast<long>(at));
                        break;
                    }
                }
                break;
            }
            default: { // a truncated valid frame
                input = validFrame(rng);
                input.resize(1 + rng() % (input.size() - 1));
                break;
            }
            }
            // The reference sees the carried-over tail plus this input, up to its last zero.
            Bytes stream = pending;
            stream.insert(stream.end(), input.begin(), input.end());
            size_t lastZero = stream.size();
            for (size_t k = stream.size(); k > 0; --k)
                if (stream[k - 1] == 0) {
                    lastZero = k;
                    break;
                }
            const bool anyZero =
                lastZero != stream.size() || (!stream.empty() && stream.back() == 0);
            Bytes delimited =
                anyZero ? Bytes(stream.begin(), stream.begin() + static_cast<long>(lastZero))
                        : Bytes();
            pending = anyZero ? Bytes(stream.begin() + static_cast<long>(lastZero), stream.end())
                              : stream;
            // A long undelimited tail can only ever be an oversize frame: keep it bounded.
            if (pending.size() > 2 * kMaxEncodedBody)
                pending.erase(pending.begin(),
                              pending.end() - static_cast<long>(kMaxEncodedBody + 1));

            const auto expected = referenceFrames(delimited);
            const auto got = decoderFrames(d, input);
            if (got != expected) {
                QFAIL(qPrintable(QString("input %1: decoder gave %2 frames, reference %3")
                                     .arg(i)
                                     .arg(got.size())
                                     .arg(expected.size())));
            }
            accepted += got.size();
        }
        qInfo("%d inputs, %zu frames accepted, %u errors counted", kInputs, accepted,
              d.counters().errors());
        QVERIFY(accepted > kInputs / 4); // the valid ones at least
        QVERIFY(d.counters().errors() > kInputs / 4);
    }

    void everyBurstUpTo16BitsIsRejected()
    {
        std::mt19937 rng(77);
        FrameDecoder d;
        for (int trial = 0; trial < 20000; ++trial) {
            // Body = type, seq, payload, crc; corrupt a burst anywhere in it, re-stuff.
            const Bytes wireFrame = validFrame(rng);
            auto body = *referenceCobsDecode(Bytes(wireFrame.begin() + 1, wireFrame.end() - 1));
            const size_t nbits = body.size() * 8;
            const size_t length = 1 + rng() % 16;
            const size_t start = rng() % (nbits - length + 1);
            for (size_t b = 0; b < length; ++b)
                if (b == 0 || b == length - 1 || (rng() & 1))
                    body[(start + b) / 8] ^= static_cast<uint8_t>(0x80 >> ((start + b) % 8));
            Bytes stuffed(cobsMaxEncodedLength(body.size()));
            stuffed.resize(cobsEncode(body.data(), body.size(), stuffed.data(), stuffed.size()));
            Bytes stream = {0};
            stream.insert(stream.end(), stuffed.begin(), stuffed.end());
            stream.push_back(0);
            const auto got = decoderFrames(d, stream);
            QVERIFY2(got.empty(), qPrintable(QString("burst of %1 bits accepted").arg(length)));
        }
        QCOMPARE(d.counters().frames, 0u);
        QCOMPARE(d.counters().crcErrors, 20000u);
    }
};

QTEST_GUILESS_MAIN(TestFrameDecoderFuzz)
#include "tst_frame_decoder_fuzz.moc"
