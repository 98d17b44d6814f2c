// Message payloads: pack/unpack round trips, the documented sizes, truncation and bad
// lengths refused, strings cut to their limits.
#include "devices/serial/codec/messages.h"

#include <QTest>
#include <cmath>
#include <cstring>
#include <random>

using namespace riasmc::serial;

class TestMessages : public QObject
{
    Q_OBJECT
private slots:
    void infoRoundTripAndFitsInAPayload()
    {
        InfoMessage info;
        info.protocolVersion = 0x0107;
        info.inputMin = -0.005f;
        info.inputMax = 0.02f;
        info.outputMin = 0.0f;
        info.outputMax = 0.4f;
        info.safeOutput = 0.0f;
        info.defaultRateHz = 200;
        info.defaultWatchdogMs = 150;
        info.minWatchdogMs = 20;
        info.maxWatchdogMs = 3000;
        info.rateCount = kMaxRates;
        for (size_t i = 0; i < kMaxRates; ++i)
            info.rates[i] = static_cast<uint16_t>(50 * (i + 1));
        std::memset(info.name, 'n', kMaxNameLength);
        std::strcpy(info.inputUnit, "m");
        std::memset(info.outputUnit, 'A', kMaxUnitLength);
        uint8_t payload[kMaxPayload];
        const size_t n = packInfo(info, payload);
        QVERIFY(n > 0 && n <= kMaxPayload); // the largest INFO fits
        InfoMessage back;
        QVERIFY(unpackInfo(payload, n, &back));
        QCOMPARE(back.protocolVersion, info.protocolVersion);
        QCOMPARE(back.inputMin, info.inputMin);
        QCOMPARE(back.inputMax, info.inputMax);
        QCOMPARE(back.outputMax, info.outputMax);
        QCOMPARE(back.defaultWatchdogMs, info.defaultWatchdogMs);
        QCOMPARE(back.maxWatchdogMs, info.maxWatchdogMs);
        QCOMPARE(back.rateCount, info.rateCount);
        for (size_t i = 0; i < kMaxRates; ++i)
            QCOMPARE(back.rates[i], info.rates[i]);
        QCOMPARE(QByteArray(back.name), QByteArray(info.name));
        QCOMPARE(QByteArray(back.inputUnit), QByteArray("m"));
        QCOMPARE(QByteArray(back.outputUnit), QByteArray(info.outputUnit));
        // Every proper prefix is refused.
        for (size_t k = 0; k < n; ++k)
            QVERIFY(!unpackInfo(payload, k, &back));
    }
    void infoWithTooManyRatesIsRefused()
    {
        InfoMessage info;
        uint8_t payload[kMaxPayload];
        const size_t n = packInfo(info, payload);
        // rateCount is at byte 30 (2 + 5*4 + 4*2).
        payload[30] = static_cast<uint8_t>(kMaxRates + 1);
        QVERIFY(!unpackInfo(payload, n, &info));
    }
    void measurementRoundTripIsBitExact()
    {
        std::mt19937 rng(4);
        for (int i = 0; i < 1000; ++i) {
            MeasurementMessage m;
            m.deviceTimeUs = static_cast<uint32_t>(rng());
            uint32_t bits = static_cast<uint32_t>(rng());
            std::memcpy(&m.value, &bits, 4); // any bit pattern, NaNs included
            m.lastOutputSeq = static_cast<uint16_t>(rng());
            m.appliedOutput = static_cast<float>(rng()) / 1e6f;
            m.status = static_cast<uint8_t>(rng());
            uint8_t payload[kMaxPayload];
            const size_t n = packMeasurement(m, payload);
            QCOMPARE(n, size_t(15));
            MeasurementMessage back;
            QVERIFY(unpackMeasurement(payload, n, &back));
            QVERIFY(std::memcmp(&back.value, &m.value, 4) == 0);
            QCOMPARE(back.deviceTimeUs, m.deviceTimeUs);
            QCOMPARE(back.lastOutputSeq, m.lastOutputSeq);
            QCOMPARE(back.appliedOutput, m.appliedOutput);
            QCOMPARE(back.status, m.status);
            QVERIFY(!unpackMeasurement(payload, n - 1, &back));
        }
    }
    void littleEndianLayout()
    {
        uint8_t payload[kMaxPayload];
        QCOMPARE(packU16(0x1234, payload), size_t(2));
        QCOMPARE(payload[0], uint8_t(0x34));
        QCOMPARE(payload[1], uint8_t(0x12));
        QCOMPARE(packF32(1.0f, payload), size_t(4)); // 0x3F800000
        QCOMPARE(payload[3], uint8_t(0x3F));
        QCOMPARE(payload[2], uint8_t(0x80));
    }
    void errorTextIsCutAndRoundTrips()
    {
        const std::string longText(200, 'x');
        uint8_t payload[kMaxPayload];
        const size_t n = packError(kErrOutOfRange, longText.c_str(), payload);
        QCOMPARE(n, 1 + kMaxErrorText);
        ErrorMessage e;
        QVERIFY(unpackError(payload, n, &e));
        QCOMPARE(e.code, uint8_t(kErrOutOfRange));
        QCOMPARE(std::strlen(e.text), kMaxErrorText);
        QVERIFY(!unpackError(payload, 0, &e));
    }
    void shortPayloadsAreRefused()
    {
        uint8_t payload[kMaxPayload] = {};
        uint16_t u = 0;
        float f = 0;
        uint8_t t = 0;
        QVERIFY(!unpackU16(payload, 1, &u));
        QVERIFY(!unpackF32(payload, 3, &f));
        QVERIFY(!unpackAck(payload, 0, &t));
        QVERIFY(unpackU16(payload, 2, &u));
    }
    void seqNewerIsSerialNumberArithmetic()
    {
        QVERIFY(seqNewer(1, 0));
        QVERIFY(seqNewer(0, 0xFFFF)); // across the wrap
        QVERIFY(!seqNewer(0, 0));
        QVERIFY(!seqNewer(0xFFFF, 0));
        QVERIFY(seqNewer(0x7FFF, 0));
        QVERIFY(!seqNewer(0x8001, 0));
    }
};

QTEST_GUILESS_MAIN(TestMessages)
#include "tst_messages.moc"
