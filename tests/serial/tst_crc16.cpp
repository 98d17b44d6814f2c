// CRC-16/CCITT-FALSE: the catalogued check value, incremental use, and error detection.
#include "devices/serial/codec/crc16.h"

#include <QTest>
#include <random>
#include <vector>

using namespace riasmc::serial;

namespace {
// Independent reference: polynomial long division over GF(2), one bit at a time, with the
// message augmented by 16 zero bits (the textbook definition, no shift-register shortcut).
uint16_t referenceCrc(const std::vector<uint8_t> &data)
{
    std::vector<int> bits;
    // Initial value 0xFFFF == XOR of the first 16 message bits with ones.
    for (uint8_t b : data)
        for (int i = 7; i >= 0; --i)
            bits.push_back((b >> i) & 1);
    for (int i = 0; i < 16; ++i)
        bits.push_back(0);
    for (int i = 0; i < 16 && i < static_cast<int>(bits.size()); ++i)
        bits[i] ^= 1;
    const int poly[17] = {1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; // 0x11021
    for (size_t i = 0; i + 16 < bits.size(); ++i)
        if (bits[i])
            for (int j = 0; j < 17; ++j)
                bits[i + j] ^= poly[j];
    uint16_t crc = 0;
    for (size_t i = bits.size() - 16; i < bits.size(); ++i)
        crc = static_cast<uint16_t>((crc << 1) | bits[i]);
    return crc;
}
} // namespace

class TestCrc16 : public QObject
{
    Q_OBJECT
private slots:
    void catalogueCheckValue()
    {
        // The CRC catalogue's check value of CRC-16/CCITT-FALSE for "123456789".
        const char *s = "123456789";
        QCOMPARE(crc16(reinterpret_cast<const uint8_t *>(s), 9), uint16_t(0x29B1));
    }
    void matchesPolynomialDivision()
    {
        std::mt19937 rng(7);
        for (int n = 0; n < 200; ++n) {
            std::vector<uint8_t> data(rng() % 40);
            for (auto &b : data)
                b = static_cast<uint8_t>(rng());
            QCOMPARE(crc16(data.data(), data.size()), referenceCrc(data));
        }
    }
    void incrementalEqualsWhole()
    {
        std::mt19937 rng(11);
        std::vector<uint8_t> data(100);
        for (auto &b : data)
            b = static_cast<uint8_t>(rng());
        for (size_t split = 0; split <= data.size(); split += 7) {
            const uint16_t part = crc16Update(kCrcInitial, data.data(), split);
            QCOMPARE(crc16Update(part, data.data() + split, data.size() - split),
                     crc16(data.data(), data.size()));
        }
    }
    void detectsEveryBurstUpTo16Bits()
    {
        std::mt19937 rng(3);
        std::vector<uint8_t> data(64);
        for (auto &b : data)
            b = static_cast<uint8_t>(rng());
        const uint16_t good = crc16(data.data(), data.size());
        const int nbits = static_cast<int>(data.size() * 8);
        for (int trial = 0; trial < 3000; ++trial) {
            std::vector<uint8_t> bad = data;
            const int length = 1 + static_cast<int>(rng() % 16);
            const int start = static_cast<int>(rng() % (nbits - length + 1));
            // A burst: first and last bit flipped, those between at random.
            for (int i = 0; i < length; ++i) {
                const bool flip = i == 0 || i == length - 1 || (rng() & 1);
                if (flip)
                    bad[(start + i) / 8] ^= static_cast<uint8_t>(0x80 >> ((start + i) % 8));
            }
            QVERIFY(crc16(bad.data(), bad.size()) != good);
        }
    }
};

QTEST_GUILESS_MAIN(TestCrc16)
#include "tst_crc16.moc"
