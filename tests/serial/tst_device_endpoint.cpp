// The device side of the protocol (shared by the firmware and the simulator), in process:
// handshake, arming, output gating and ordering, clamping, the watchdog (across the u32
// clock wrap), and the refusals that name value and range.
#include "devices/serial/codec/device_endpoint.h"
#include "devices/serial/codec/frame_encoder.h"

#include <QTest>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace riasmc::serial;

namespace {

struct Reply
{
    uint8_t type;
    uint16_t seq;
    std::vector<uint8_t> payload;
};

class FakeHardware final : public DeviceHardware
{
public:
    float readInput(bool *fault) override
    {
        *fault = false;
        return input;
    }
    void applyOutput(float value, OutputReason reason, uint16_t seq) override
    {
        applied.push_back({value, reason, seq});
    }
    void sendFrame(uint8_t type, const uint8_t *bytes, size_t length) override
    {
        for (size_t i = 0; i < length; ++i)
            if (decoder.push(bytes[i]) == FrameDecoder::Result::FrameReady) {
                const Frame &f = decoder.frame();
                QCOMPARE(f.type, type);
                replies.push_back(
                    {f.type, f.seq, std::vector<uint8_t>(f.payload, f.payload + f.length)});
            }
    }
    struct Applied
    {
        float value;
        OutputReason reason;
        uint16_t seq;
    };
    float input = 0.25f;
    std::vector<Applied> applied;
    std::vector<Reply> replies;
    FrameDecoder decoder;

    std::vector<Applied> hostOutputs() const
    {
        std::vector<Applied> out;
        for (const Applied &a : applied)
            if (a.reason == OutputReason::Host)
                out.push_back(a);
        return out;
    }
};

InfoMessage testInfo()
{
    InfoMessage info;
    info.inputMin = -1.0f;
    info.inputMax = 1.0f;
    info.outputMin = 0.0f;
    info.outputMax = 0.4f;
    info.safeOutput = 0.05f;
    info.defaultRateHz = 200;
    info.defaultWatchdogMs = 100;
    info.minWatchdogMs = 10;
    info.maxWatchdogMs = 1000;
    info.rateCount = 3;
    info.rates[0] = 50;
    info.rates[1] = 100;
    info.rates[2] = 200;
    std::strcpy(info.name, "test-device");
    return info;
}

void send(DeviceEndpoint &ep, uint8_t type, uint16_t seq, const uint8_t *payload, size_t n,
          uint32_t now)
{
    uint8_t wire[kMaxWireFrame];
    const size_t len = encodeFrame(type, seq, payload, n, wire, sizeof wire);
    ep.receive(wire, len, now);
}

void sendU16(DeviceEndpoint &ep, uint8_t type, uint16_t seq, uint16_t v, uint32_t now)
{
    uint8_t p[kMaxPayload];
    send(ep, type, seq, p, packU16(v, p), now);
}

void sendOutput(DeviceEndpoint &ep, uint16_t seq, float v, uint32_t now)
{
    uint8_t p[kMaxPayload];
    send(ep, kMsgSetOutput, seq, p, packF32(v, p), now);
}

std::string errorText(const Reply &r)
{
    ErrorMessage e;
    unpackError(r.payload.data(), r.payload.size(), &e);
    return e.text;
}

} // namespace

class TestDeviceEndpoint : public QObject
{
    Q_OBJECT
private slots:
    void silentUntilHelloThenInfoAndStreaming()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        ep.sample(0);
        QVERIFY(hw.replies.empty());
        sendU16(ep, kMsgHello, 7, kProtocolVersion, 10);
        QCOMPARE(hw.replies.size(), size_t(1));
        QCOMPARE(hw.replies[0].type, uint8_t(kMsgInfo));
        QCOMPARE(hw.replies[0].seq, uint16_t(7));
        InfoMessage info;
        QVERIFY(unpackInfo(hw.replies[0].payload.data(), hw.replies[0].payload.size(), &info));
        QCOMPARE(QByteArray(info.name), QByteArray("test-device"));
        QCOMPARE(info.safeOutput, 0.05f);
        // HELLO applies the safe output.
        QVERIFY(!hw.applied.empty());
        QCOMPARE(hw.applied.back().value, 0.05f);
        hw.input = 0.5f;
        ep.sample(5000);
        ep.sample(10000);
        QCOMPARE(hw.replies.size(), size_t(3));
        MeasurementMessage m;
        QVERIFY(unpackMeasurement(hw.replies[2].payload.data(), hw.replies[2].payload.size(), &m));
        QCOMPARE(m.value, 0.5f);
        QCOMPARE(m.deviceTimeUs, 10000u);
        QCOMPARE(m.appliedOutput, 0.05f);
        QVERIFY(!(m.status & kStatusArmed));
        QCOMPARE(uint16_t(hw.replies[2].seq - hw.replies[1].seq), uint16_t(1));
    }
    void otherMajorVersionGetsAnErrorThenInfo()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        sendU16(ep, kMsgHello, 1, 0x0200, 0);
        QCOMPARE(hw.replies.size(), size_t(2));
        QCOMPARE(hw.replies[0].type, uint8_t(kMsgError));
        QVERIFY(errorText(hw.replies[0]).find("2.0") != std::string::npos);
        QCOMPARE(hw.replies[1].type, uint8_t(kMsgInfo));
    }
    void outputsOnlyWhenArmedInOrderAndClamped()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        sendU16(ep, kMsgHello, 1, kProtocolVersion, 0);
        sendOutput(ep, 1, 0.2f, 100);
        sendOutput(ep, 2, 0.3f, 200);
        QVERIFY(hw.hostOutputs().empty());
        int notArmed = 0;
        for (const Reply &r : hw.replies)
            notArmed += r.type == kMsgError;
        QCOMPARE(notArmed, 1); // reported once, not once per frame

        send(ep, kMsgArm, 9, nullptr, 0, 300);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgAck));
        QCOMPARE(hw.replies.back().seq, uint16_t(9));
        QCOMPARE(ep.appliedOutput(), 0.05f); // still safe until the first SET_OUTPUT
        sendOutput(ep, 10, 0.2f, 400);
        sendOutput(ep, 12, 0.3f, 500);
        sendOutput(ep, 11, 0.1f, 600);                                    // older than 12: ignored
        sendOutput(ep, 12, 0.1f, 700);                                    // duplicate: ignored
        sendOutput(ep, 13, 9.0f, 800);                                    // clamped to 0.4
        sendOutput(ep, 14, std::numeric_limits<float>::quiet_NaN(), 900); // refused
        const auto out = hw.hostOutputs();
        QCOMPARE(out.size(), size_t(3));
        QCOMPARE(out[0].seq, uint16_t(10));
        QCOMPARE(out[1].seq, uint16_t(12));
        QCOMPARE(out[2].seq, uint16_t(13));
        QCOMPARE(out[2].value, 0.4f);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgError));
        ep.sample(1000);
        MeasurementMessage m;
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY(m.status & kStatusArmed);
        QVERIFY(m.status & kStatusClamped);
        QCOMPARE(m.lastOutputSeq, uint16_t(13));
        QCOMPARE(m.appliedOutput, 0.4f);

        send(ep, kMsgDisarm, 20, nullptr, 0, 1100);
        QCOMPARE(ep.appliedOutput(), 0.05f);
        QVERIFY(!ep.armed());
        QCOMPARE(hw.applied.back().reason, DeviceHardware::OutputReason::Safe);
    }
    void watchdogAppliesSafeOutputAcrossClockWrap()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        const uint32_t t0 = 0xFFFFFFFFu - 30000u; // 30 ms before the u32 wrap
        sendU16(ep, kMsgHello, 1, kProtocolVersion, t0);
        sendU16(ep, kMsgSetWatchdog, 2, 50, t0);
        send(ep, kMsgArm, 3, nullptr, 0, t0);
        sendOutput(ep, 1, 0.3f, t0);
        ep.poll(t0 + 49000u); // wraps: still within 50 ms
        QVERIFY(ep.armed());
        QCOMPARE(ep.appliedOutput(), 0.3f);
        sendOutput(ep, 2, 0.31f, t0 + 49000u); // any frame feeds the watchdog
        ep.poll(t0 + 98000u);
        QVERIFY(ep.armed());
        ep.poll(t0 + 99500u);
        QVERIFY(!ep.armed());
        QVERIFY(ep.watchdogTripped());
        QCOMPARE(ep.appliedOutput(), 0.05f);
        QCOMPARE(hw.applied.back().reason, DeviceHardware::OutputReason::Safe);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgError));
        QVERIFY(errorText(hw.replies.back()).find("50 ms") != std::string::npos);
        // Outputs stay off until a new ARM.
        sendOutput(ep, 3, 0.2f, t0 + 100000u);
        QCOMPARE(ep.appliedOutput(), 0.05f);
        send(ep, kMsgArm, 4, nullptr, 0, t0 + 101000u);
        QVERIFY(!ep.watchdogTripped());
        sendOutput(ep, 4, 0.2f, t0 + 102000u);
        QCOMPARE(ep.appliedOutput(), 0.2f);
    }
    void rateAndWatchdogAreCheckedAgainstInfo()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        sendU16(ep, kMsgHello, 1, kProtocolVersion, 0);
        sendU16(ep, kMsgSetRate, 2, 300, 0);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgError));
        QCOMPARE(hw.replies.back().seq, uint16_t(2));
        const std::string text = errorText(hw.replies.back());
        QVERIFY(text.find("300") != std::string::npos);
        QVERIFY(text.find("50, 100, 200") != std::string::npos);
        QCOMPARE(ep.rateHz(), uint16_t(200));
        sendU16(ep, kMsgSetRate, 3, 50, 0);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgAck));
        QCOMPARE(ep.samplePeriodUs(), 20000u);
        sendU16(ep, kMsgSetWatchdog, 4, 5, 0);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgError));
        QVERIFY(errorText(hw.replies.back()).find("10..1000") != std::string::npos);
        QCOMPARE(ep.watchdogMs(), uint16_t(100));
        send(ep, 0x42, 5, nullptr, 0, 0);
        QCOMPARE(hw.replies.back().type, uint8_t(kMsgError));
        QVERIFY(errorText(hw.replies.back()).find("66") != std::string::npos);
        // HELLO resets rate and watchdog to the defaults.
        sendU16(ep, kMsgHello, 6, kProtocolVersion, 0);
        QCOMPARE(ep.rateHz(), uint16_t(200));
    }
    // Ranges compare in the wire's binary32: the host's 0.4 A arrives as 0.4f
    // (0.40000000596), which is the limit itself, not beyond it; the next float up is beyond.
    void outputRangeComparesInBinary32()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        sendU16(ep, kMsgHello, 1, kProtocolVersion, 0);
        send(ep, kMsgArm, 2, nullptr, 0, 0);
        const double hostValue = 0.4; // what a controller saturates at, in double
        sendOutput(ep, 3, static_cast<float>(hostValue), 10);
        QVERIFY(static_cast<double>(static_cast<float>(hostValue)) > hostValue);
        ep.sample(20);
        MeasurementMessage m;
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY2(!(m.status & kStatusClamped), "0.4f is the limit, not out of range");
        QCOMPARE(m.appliedOutput, 0.4f);
        sendOutput(ep, 4, std::nextafter(0.4f, 1.0f), 30);
        ep.sample(40);
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY(m.status & kStatusClamped);
        QCOMPARE(m.appliedOutput, 0.4f);
        sendOutput(ep, 5, 0.0f, 50); // the lower limit is inside too
        ep.sample(60);
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY(!(m.status & kStatusClamped));
        sendOutput(ep, 6, -std::numeric_limits<float>::denorm_min(), 70);
        ep.sample(80);
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY(m.status & kStatusClamped);
        QCOMPARE(m.appliedOutput, 0.0f);
    }
    void inputOutsideRangeIsClampedAndFlagged()
    {
        FakeHardware hw;
        DeviceEndpoint ep(testInfo(), hw);
        sendU16(ep, kMsgHello, 1, kProtocolVersion, 0);
        hw.input = 7.0f;
        ep.sample(1);
        MeasurementMessage m;
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QCOMPARE(m.value, 1.0f);
        QVERIFY(m.status & kStatusInputFault);
        hw.input = std::numeric_limits<float>::quiet_NaN();
        ep.sample(2);
        QVERIFY(unpackMeasurement(hw.replies.back().payload.data(),
                                  hw.replies.back().payload.size(), &m));
        QVERIFY(std::isfinite(m.value));
        QVERIFY(m.status & kStatusInputFault);
    }
};

QTEST_GUILESS_MAIN(TestDeviceEndpoint)
#include "tst_device_endpoint.moc"
