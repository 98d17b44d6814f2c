#include "messages.h"

#include "byte_io.h"

namespace riasmc {
namespace serial {

size_t packU16(uint16_t value, uint8_t *payload)
{
    ByteWriter w(payload, kMaxPayload);
    w.u16(value);
    return w.size();
}

size_t packF32(float value, uint8_t *payload)
{
    ByteWriter w(payload, kMaxPayload);
    w.f32(value);
    return w.size();
}

size_t packAck(uint8_t ackedType, uint8_t *payload)
{
    payload[0] = ackedType;
    return 1;
}

size_t packInfo(const InfoMessage &info, uint8_t *payload)
{
    ByteWriter w(payload, kMaxPayload);
    w.u16(info.protocolVersion);
    w.f32(info.inputMin);
    w.f32(info.inputMax);
    w.f32(info.outputMin);
    w.f32(info.outputMax);
    w.f32(info.safeOutput);
    w.u16(info.defaultRateHz);
    w.u16(info.defaultWatchdogMs);
    w.u16(info.minWatchdogMs);
    w.u16(info.maxWatchdogMs);
    const uint8_t count =
        info.rateCount > kMaxRates ? static_cast<uint8_t>(kMaxRates) : info.rateCount;
    w.u8(count);
    for (uint8_t i = 0; i < count; ++i)
        w.u16(info.rates[i]);
    w.text(info.name, kMaxNameLength);
    w.text(info.inputUnit, kMaxUnitLength);
    w.text(info.outputUnit, kMaxUnitLength);
    return w.ok() ? w.size() : 0;
}

size_t packMeasurement(const MeasurementMessage &m, uint8_t *payload)
{
    ByteWriter w(payload, kMaxPayload);
    w.u32(m.deviceTimeUs);
    w.f32(m.value);
    w.u16(m.lastOutputSeq);
    w.f32(m.appliedOutput);
    w.u8(m.status);
    return w.size();
}

size_t packError(uint8_t code, const char *text, uint8_t *payload)
{
    ByteWriter w(payload, kMaxPayload);
    w.u8(code);
    size_t n = 0;
    while (text && text[n] && n < kMaxErrorText)
        ++n;
    w.bytes(text, n);
    return w.size();
}

bool unpackU16(const uint8_t *payload, size_t length, uint16_t *value)
{
    ByteReader r(payload, length);
    *value = r.u16();
    return r.ok();
}

bool unpackF32(const uint8_t *payload, size_t length, float *value)
{
    ByteReader r(payload, length);
    *value = r.f32();
    return r.ok();
}

bool unpackAck(const uint8_t *payload, size_t length, uint8_t *ackedType)
{
    ByteReader r(payload, length);
    *ackedType = r.u8();
    return r.ok();
}

bool unpackInfo(const uint8_t *payload, size_t length, InfoMessage *info)
{
    ByteReader r(payload, length);
    info->protocolVersion = r.u16();
    info->inputMin = r.f32();
    info->inputMax = r.f32();
    info->outputMin = r.f32();
    info->outputMax = r.f32();
    info->safeOutput = r.f32();
    info->defaultRateHz = r.u16();
    info->defaultWatchdogMs = r.u16();
    info->minWatchdogMs = r.u16();
    info->maxWatchdogMs = r.u16();
    info->rateCount = r.u8();
    if (!r.ok() || info->rateCount > kMaxRates)
        return false;
    for (uint8_t i = 0; i < info->rateCount; ++i)
        info->rates[i] = r.u16();
    r.text(info->name, sizeof info->name);
    r.text(info->inputUnit, sizeof info->inputUnit);
    r.text(info->outputUnit, sizeof info->outputUnit);
    return r.ok();
}

bool unpackMeasurement(const uint8_t *payload, size_t length, MeasurementMessage *m)
{
    ByteReader r(payload, length);
    m->deviceTimeUs = r.u32();
    m->value = r.f32();
    m->lastOutputSeq = r.u16();
    m->appliedOutput = r.f32();
    m->status = r.u8();
    return r.ok();
}

bool unpackError(const uint8_t *payload, size_t length, ErrorMessage *error)
{
    ByteReader r(payload, length);
    error->code = r.u8();
    if (!r.ok())
        return false;
    r.rest(error->text, sizeof error->text);
    return true;
}

const char *errorCodeName(uint8_t code)
{
    switch (code) {
    case kErrUnknownType:
        return "UNKNOWN_TYPE";
    case kErrBadPayload:
        return "BAD_PAYLOAD";
    case kErrOutOfRange:
        return "OUT_OF_RANGE";
    case kErrBadValue:
        return "BAD_VALUE";
    case kErrWatchdogTripped:
        return "WATCHDOG_TRIPPED";
    case kErrNotArmed:
        return "NOT_ARMED";
    case kErrVersionMismatch:
        return "VERSION_MISMATCH";
    default:
        return "?";
    }
}

const char *messageTypeName(uint8_t type)
{
    switch (type) {
    case kMsgHello:
        return "HELLO";
    case kMsgSetOutput:
        return "SET_OUTPUT";
    case kMsgArm:
        return "ARM";
    case kMsgDisarm:
        return "DISARM";
    case kMsgSetWatchdog:
        return "SET_WATCHDOG";
    case kMsgSetRate:
        return "SET_RATE";
    case kMsgInfo:
        return "INFO";
    case kMsgAck:
        return "ACK";
    case kMsgMeasurement:
        return "MEASUREMENT";
    case kMsgError:
        return "ERROR";
    default:
        return "?";
    }
}

} // namespace serial
} // namespace riasmc
