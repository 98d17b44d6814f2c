#pragma once
// Payloads of the RIASMC serial protocol messages, with pack (struct -> payload bytes) and
// unpack (payload bytes -> struct, with length and range checks). Layouts, little-endian
// (docs/serial-protocol.md has the same tables):
//
//   HELLO        u16 hostVersion                                                     2 B
//   SET_OUTPUT   f32 value                                                           4 B
//   ARM, DISARM  (empty)                                                             0 B
//   SET_WATCHDOG u16 periodMs                                                        2 B
//   SET_RATE     u16 rateHz                                                          2 B
//   INFO         u16 version, f32 inputMin, inputMax, outputMin, outputMax, safeOutput,
//                u16 defaultRateHz, defaultWatchdogMs, minWatchdogMs, maxWatchdogMs,
//                u8 rateCount, u16 rates[rateCount], str name, str inputUnit,
//                str outputUnit        (str = u8 length + bytes, no NUL)     <= 96 B
//   ACK          u8 ackedType                                                        1 B
//   MEASUREMENT  u32 deviceTimeUs, f32 value, u16 lastOutputSeq, f32 appliedOutput,
//                u8 status                                                          15 B
//   ERROR        u8 code, then the text (the rest of the payload, <= 80 bytes)
//
// Unpack accepts longer payloads than listed (a later minor version may append fields) but
// never shorter ones.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: pure functions, real-time safe, no allocation.

#include <stddef.h>
#include <stdint.h>

#include "protocol.h"

namespace riasmc {
namespace serial {

struct InfoMessage
{
    uint16_t protocolVersion = kProtocolVersion;
    float inputMin = 0.0f;
    float inputMax = 1.0f;
    float outputMin = 0.0f;
    float outputMax = 1.0f;
    float safeOutput = 0.0f;
    uint16_t defaultRateHz = 200;
    uint16_t defaultWatchdogMs = 100;
    uint16_t minWatchdogMs = 10;
    uint16_t maxWatchdogMs = 5000;
    uint8_t rateCount = 0;
    uint16_t rates[kMaxRates] = {};
    char name[kMaxNameLength + 1] = {};
    char inputUnit[kMaxUnitLength + 1] = {};
    char outputUnit[kMaxUnitLength + 1] = {};
};

struct MeasurementMessage
{
    uint32_t deviceTimeUs = 0;  ///< device clock, wraps after 2^32 us (71.6 min)
    float value = 0.0f;         ///< the measurement, in INFO's input unit
    uint16_t lastOutputSeq = 0; ///< seq of the last SET_OUTPUT applied (0 before any)
    float appliedOutput = 0.0f; ///< what the device drives now (safe output when disarmed)
    uint8_t status = 0;         ///< StatusFlag bits
};

struct ErrorMessage
{
    uint8_t code = 0;
    char text[kMaxErrorText + 1] = {};
};

// Each pack function writes into `payload` (capacity kMaxPayload) and returns its length.
size_t packU16(uint16_t value, uint8_t *payload);
size_t packF32(float value, uint8_t *payload);

/// Ranges compare in the wire's binary32, on both sides (docs/serial-protocol.md, "Values"):
/// v is inside [lo, hi] when lo <= v <= hi as floats. An f32 limit is exactly representable
/// in double, so a host that clamps in double to those limits and then rounds to f32 stays
/// inside; a device that checked 0.4f against the double 0.4 would call the limit itself out
/// of range (0.4f = 0.40000000596). Limits v to [lo, hi]; true if it was outside.
inline bool clampToRange(float &v, float lo, float hi)
{
    if (v < lo) {
        v = lo;
        return true;
    }
    if (v > hi) {
        v = hi;
        return true;
    }
    return false;
}
size_t packAck(uint8_t ackedType, uint8_t *payload);
size_t packInfo(const InfoMessage &info, uint8_t *payload);
size_t packMeasurement(const MeasurementMessage &m, uint8_t *payload);
size_t packError(uint8_t code, const char *text, uint8_t *payload);

// Each unpack function returns false if the payload is too short or malformed.
bool unpackU16(const uint8_t *payload, size_t length, uint16_t *value);
bool unpackF32(const uint8_t *payload, size_t length, float *value);
bool unpackAck(const uint8_t *payload, size_t length, uint8_t *ackedType);
bool unpackInfo(const uint8_t *payload, size_t length, InfoMessage *info);
bool unpackMeasurement(const uint8_t *payload, size_t length, MeasurementMessage *m);
bool unpackError(const uint8_t *payload, size_t length, ErrorMessage *error);

/// A short name of a message type ("HELLO", ..., "?" if unknown), for messages and logs.
const char *messageTypeName(uint8_t type);
/// The name of an ERROR code ("BAD_VALUE", ..., "?" if unknown), for messages and logs.
const char *errorCodeName(uint8_t code);

} // namespace serial
} // namespace riasmc
