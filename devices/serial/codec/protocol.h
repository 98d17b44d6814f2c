#pragma once
// The RIASMC serial protocol: constants shared by the host backend, the simulator and the
// AVR firmware. The full description, with byte layouts, is docs/serial-protocol.md.
//
// Wire format of one frame:
//
//     0x00 | COBS( type u8 | seq u16 | payload 0..kMaxPayload | crc u16 ) | 0x00
//
// All multi-byte fields are little-endian, except the CRC; reals are IEEE-754 binary32
// (f32). The CRC is CRC-16/CCITT-FALSE over type, seq and payload, sent high byte first, so
// that type..crc is one MSB-first CRC codeword and the code's guarantees (every burst of
// <= 16 bits, every error of <= 3 bits, every odd number of bit errors) hold for the frame. The
// leading delimiter lets a receiver recover the first frame after line noise; receivers ignore
// empty frames.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.

#include <stddef.h>
#include <stdint.h>

#include "cobs.h"

namespace riasmc {
namespace serial {

/// Protocol version: major in the high byte, minor in the low byte. A host accepts a device
/// with the same major version (minor versions only add optional fields at the end).
constexpr uint16_t kProtocolVersion = 0x0100; // 1.0
constexpr uint8_t protocolMajor(uint16_t version)
{
    return static_cast<uint8_t>(version >> 8);
}
constexpr uint8_t protocolMinor(uint16_t version)
{
    return static_cast<uint8_t>(version & 0xFF);
}

constexpr size_t kHeaderSize = 3;  ///< type u8 + seq u16
constexpr size_t kCrcSize = 2;     ///< CRC-16 u16
constexpr size_t kMaxPayload = 96; ///< largest payload of any message
constexpr size_t kMaxFrameBody = kHeaderSize + kMaxPayload + kCrcSize;
constexpr size_t kMaxEncodedBody = cobsMaxEncodedLength(kMaxFrameBody);
/// Largest number of bytes one frame takes on the wire (both delimiters included).
constexpr size_t kMaxWireFrame = kMaxEncodedBody + 2;

/// Message types. Host-to-device types have the high bit clear, device-to-host set.
enum MessageType : uint8_t
{
    kMsgHello = 0x01,       ///< host: u16 host protocol version. Reply: INFO. Resets the device.
    kMsgSetOutput = 0x02,   ///< host: f32 output value. seq = output sequence number
    kMsgArm = 0x03,         ///< host: no payload. Reply: ACK. Outputs live, watchdog running
    kMsgDisarm = 0x04,      ///< host: no payload. Reply: ACK. Safe output, watchdog stopped
    kMsgSetWatchdog = 0x05, ///< host: u16 period in ms. Reply: ACK or ERROR
    kMsgSetRate = 0x06,     ///< host: u16 sample rate in Hz. Reply: ACK or ERROR
    kMsgInfo = 0x81,        ///< device: identity, units, ranges, rates, safe output
    kMsgAck = 0x82,         ///< device: u8 acknowledged type; seq = the command's seq
    kMsgMeasurement = 0x83, ///< device: one sample; seq = measurement counter
    kMsgError = 0x84,       ///< device: u8 code + text; seq = the offending frame's seq (or 0)
};

/// Bits of MEASUREMENT.status.
enum StatusFlag : uint8_t
{
    kStatusArmed = 1u << 0,           ///< outputs from the host are being applied
    kStatusWatchdogTripped = 1u << 1, ///< the watchdog fired since the last ARM (latched)
    kStatusClamped = 1u << 2,         ///< the last SET_OUTPUT was outside the range and clamped
    kStatusInputFault = 1u << 3,      ///< the sensor reading is out of range (value clamped)
    kStatusRxErrors = 1u << 4,        ///< a corrupt frame was received since the last sample
};

/// ERROR codes.
enum ErrorCode : uint8_t
{
    kErrUnknownType = 1,     ///< a frame of a type the device does not know
    kErrBadPayload = 2,      ///< wrong payload length for the type
    kErrOutOfRange = 3,      ///< a value outside what INFO announced (rate, watchdog)
    kErrBadValue = 4,        ///< a non-finite output value (ignored)
    kErrWatchdogTripped = 5, ///< no frame from the host for the watchdog period: safe output
    kErrNotArmed = 6,        ///< SET_OUTPUT while disarmed (reported once per disarm)
    kErrVersionMismatch = 7, ///< HELLO with another major version (INFO still follows)
};

constexpr size_t kMaxRates = 8;       ///< rates listed in INFO
constexpr size_t kMaxNameLength = 24; ///< device name in INFO
constexpr size_t kMaxUnitLength = 8;  ///< unit strings in INFO
constexpr size_t kMaxErrorText = 80;  ///< ERROR text

/// Serial-number arithmetic (RFC 1982) on 16-bit sequence numbers: is `a` newer than `b`?
constexpr bool seqNewer(uint16_t a, uint16_t b)
{
    return static_cast<int16_t>(static_cast<uint16_t>(a - b)) > 0;
}

} // namespace serial
} // namespace riasmc
