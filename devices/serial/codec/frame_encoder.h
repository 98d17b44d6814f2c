#pragma once
// Builds one wire frame: 0x00 | COBS(type | seq | payload | crc16) | 0x00.
// See protocol.h for the layout and docs/serial-protocol.md for the protocol.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: pure function, real-time safe, no allocation.

#include <stddef.h>
#include <stdint.h>

namespace riasmc {
namespace serial {

/// Writes the frame into `out` (capacity `capacity`; kMaxWireFrame always suffices).
/// Returns the number of bytes written, or 0 if `payloadLength > kMaxPayload` or the
/// capacity is too small.
size_t encodeFrame(uint8_t type, uint16_t seq, const uint8_t *payload, size_t payloadLength,
                   uint8_t *out, size_t capacity);

} // namespace serial
} // namespace riasmc
