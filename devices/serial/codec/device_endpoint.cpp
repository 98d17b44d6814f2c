#include "device_endpoint.h"

#include "frame_encoder.h"

namespace riasmc {
namespace serial {

namespace {

// A tiny bounded text builder (no printf: it would cost the firmware ~1.5 kB of flash).
class Text
{
public:
    Text &add(const char *s)
    {
        while (*s && m_n < kMaxErrorText)
            m_buf[m_n++] = *s++;
        m_buf[m_n] = '\0';
        return *this;
    }
    Text &add(unsigned long v)
    {
        char digits[11];
        int n = 0;
        do {
            digits[n++] = static_cast<char>('0' + v % 10);
            v /= 10;
        } while (v && n < 10);
        while (n > 0 && m_n < kMaxErrorText)
            m_buf[m_n++] = digits[--n];
        m_buf[m_n] = '\0';
        return *this;
    }
    const char *str() const { return m_buf; }

private:
    char m_buf[kMaxErrorText + 1] = {};
    size_t m_n = 0;
};

bool isFinite(float v)
{
    // NaN fails every comparison; the bounds reject +-Inf. (No <math.h> dependency.)
    return v >= -3.4e38f && v <= 3.4e38f;
}

} // namespace

DeviceEndpoint::DeviceEndpoint(const InfoMessage &info, DeviceHardware &hardware)
    : m_info(info), m_hw(hardware), m_rateHz(info.defaultRateHz ? info.defaultRateHz : 1),
      m_watchdogMs(info.defaultWatchdogMs), m_output(info.safeOutput)
{
}

void DeviceEndpoint::receive(const uint8_t *data, size_t length, uint32_t nowUs)
{
    for (size_t i = 0; i < length; ++i) {
        switch (m_decoder.push(data[i])) {
        case FrameDecoder::Result::FrameReady:
            handleFrame(m_decoder.frame(), nowUs);
            break;
        case FrameDecoder::Result::Error:
            m_rxErrors = true;
            break;
        case FrameDecoder::Result::NeedMore:
            break;
        }
    }
}

void DeviceEndpoint::poll(uint32_t nowUs)
{
    if (!m_armed)
        return;
    if (static_cast<uint32_t>(nowUs - m_lastRxUs) > static_cast<uint32_t>(m_watchdogMs) * 1000UL) {
        applySafe();
        m_armed = false;
        m_tripped = true;
        Text t;
        t.add("no frame from the host for ")
            .add(static_cast<unsigned long>(m_watchdogMs))
            .add(" ms: safe output applied, disarmed");
        sendError(kErrWatchdogTripped, m_lastOutputSeq, t.str());
    }
}

void DeviceEndpoint::sample(uint32_t nowUs)
{
    if (!m_streaming)
        return;
    bool fault = false;
    float value = m_hw.readInput(&fault);
    if (!isFinite(value)) {
        fault = true;
        value = m_info.inputMin;
    }
    if (clampToRange(value, m_info.inputMin, m_info.inputMax))
        fault = true;
    MeasurementMessage m;
    m.deviceTimeUs = nowUs;
    m.value = value;
    m.lastOutputSeq = m_lastOutputSeq;
    m.appliedOutput = m_output;
    m.status = static_cast<uint8_t>(
        (m_armed ? kStatusArmed : 0) | (m_tripped ? kStatusWatchdogTripped : 0) |
        (m_clamped ? kStatusClamped : 0) | (fault ? kStatusInputFault : 0) |
        (m_rxErrors ? kStatusRxErrors : 0));
    m_rxErrors = false;
    uint8_t payload[kMaxPayload];
    const size_t n = packMeasurement(m, payload);
    send(kMsgMeasurement, m_measurementSeq++, payload, n);
}

void DeviceEndpoint::handleFrame(const Frame &frame, uint32_t nowUs)
{
    m_lastRxUs = nowUs;
    uint16_t u16 = 0;
    switch (frame.type) {
    case kMsgHello: {
        if (!unpackU16(frame.payload, frame.length, &u16)) {
            sendError(kErrBadPayload, frame.seq, "HELLO needs a u16 protocol version");
            return;
        }
        applySafe();
        m_armed = false;
        m_tripped = false;
        m_clamped = false;
        m_haveOutputSeq = false;
        m_lastOutputSeq = 0;
        m_rateHz = m_info.defaultRateHz ? m_info.defaultRateHz : 1;
        m_watchdogMs = m_info.defaultWatchdogMs;
        m_streaming = true;
        if (protocolMajor(u16) != protocolMajor(m_info.protocolVersion)) {
            Text t;
            t.add("host speaks protocol ")
                .add(static_cast<unsigned long>(protocolMajor(u16)))
                .add(".")
                .add(static_cast<unsigned long>(protocolMinor(u16)))
                .add(", this device ")
                .add(static_cast<unsigned long>(protocolMajor(m_info.protocolVersion)))
                .add(".")
                .add(static_cast<unsigned long>(protocolMinor(m_info.protocolVersion)));
            sendError(kErrVersionMismatch, frame.seq, t.str());
        }
        uint8_t payload[kMaxPayload];
        const size_t n = packInfo(m_info, payload);
        send(kMsgInfo, frame.seq, payload, n);
        return;
    }
    case kMsgSetOutput: {
        float value = 0.0f;
        if (!unpackF32(frame.payload, frame.length, &value)) {
            sendError(kErrBadPayload, frame.seq, "SET_OUTPUT needs an f32 value");
            return;
        }
        if (!m_armed) {
            if (!m_notArmedReported)
                sendError(kErrNotArmed, frame.seq, "SET_OUTPUT ignored: the device is disarmed");
            m_notArmedReported = true;
            return;
        }
        if (!isFinite(value)) {
            sendError(kErrBadValue, frame.seq, "SET_OUTPUT ignored: the value is not finite");
            return;
        }
        if (m_haveOutputSeq && !seqNewer(frame.seq, m_lastOutputSeq))
            return; // late duplicate or reordered frame: the newer value is already applied
        m_clamped = clampToRange(value, m_info.outputMin, m_info.outputMax);
        m_output = value;
        m_lastOutputSeq = frame.seq;
        m_haveOutputSeq = true;
        m_hw.applyOutput(value, DeviceHardware::OutputReason::Host, frame.seq);
        return;
    }
    case kMsgArm:
        m_armed = true;
        m_tripped = false;
        m_notArmedReported = false;
        m_haveOutputSeq = false;
        sendAck(kMsgArm, frame.seq);
        return;
    case kMsgDisarm:
        applySafe();
        m_armed = false;
        sendAck(kMsgDisarm, frame.seq);
        return;
    case kMsgSetWatchdog:
        if (!unpackU16(frame.payload, frame.length, &u16)) {
            sendError(kErrBadPayload, frame.seq, "SET_WATCHDOG needs a u16 period in ms");
            return;
        }
        if (u16 < m_info.minWatchdogMs || u16 > m_info.maxWatchdogMs) {
            Text t;
            t.add("watchdog ")
                .add(static_cast<unsigned long>(u16))
                .add(" ms outside ")
                .add(static_cast<unsigned long>(m_info.minWatchdogMs))
                .add("..")
                .add(static_cast<unsigned long>(m_info.maxWatchdogMs))
                .add(" ms");
            sendError(kErrOutOfRange, frame.seq, t.str());
            return;
        }
        m_watchdogMs = u16;
        sendAck(kMsgSetWatchdog, frame.seq);
        return;
    case kMsgSetRate: {
        if (!unpackU16(frame.payload, frame.length, &u16)) {
            sendError(kErrBadPayload, frame.seq, "SET_RATE needs a u16 rate in Hz");
            return;
        }
        bool supported = false;
        for (uint8_t i = 0; i < m_info.rateCount; ++i)
            supported = supported || m_info.rates[i] == u16;
        if (!supported || u16 == 0) {
            Text t;
            t.add("rate ").add(static_cast<unsigned long>(u16)).add(" Hz not supported (");
            for (uint8_t i = 0; i < m_info.rateCount; ++i)
                t.add(i ? ", " : "").add(static_cast<unsigned long>(m_info.rates[i]));
            t.add(" Hz)");
            sendError(kErrOutOfRange, frame.seq, t.str());
            return;
        }
        m_rateHz = u16;
        sendAck(kMsgSetRate, frame.seq);
        return;
    }
    default: {
        Text t;
        t.add("unknown message type ").add(static_cast<unsigned long>(frame.type));
        sendError(kErrUnknownType, frame.seq, t.str());
        return;
    }
    }
}

void DeviceEndpoint::applySafe()
{
    m_output = m_info.safeOutput;
    m_hw.applyOutput(m_output, DeviceHardware::OutputReason::Safe, m_lastOutputSeq);
}

void DeviceEndpoint::send(uint8_t type, uint16_t seq, const uint8_t *payload, size_t length)
{
    uint8_t wire[kMaxWireFrame];
    const size_t n = encodeFrame(type, seq, payload, length, wire, sizeof wire);
    if (n)
        m_hw.sendFrame(type, wire, n);
}

void DeviceEndpoint::sendAck(uint8_t type, uint16_t seq)
{
    uint8_t payload[1];
    packAck(type, payload);
    send(kMsgAck, seq, payload, 1);
}

void DeviceEndpoint::sendError(uint8_t code, uint16_t seq, const char *text)
{
    uint8_t payload[kMaxPayload];
    const size_t n = packError(code, text, payload);
    send(kMsgError, seq, payload, n);
}

} // namespace serial
} // namespace riasmc
