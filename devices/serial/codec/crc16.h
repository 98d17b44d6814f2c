#pragma once
// CRC-16/CCITT-FALSE, the frame check of the RIASMC serial protocol (docs/serial-protocol.md).
//
// Parameters (Rocksoft model): width 16, polynomial 0x1021 (x^16 + x^12 + x^5 + 1), initial
// value 0xFFFF, no input or output reflection, final XOR 0x0000. Check value: the CRC of the
// nine ASCII bytes "123456789" is 0x29B1. The polynomial has Hamming distance 4 up to 32 751
// data bits: every frame of this protocol with 1, 2 or 3 flipped bits, any odd number of
// flipped bits, or any error burst of at most 16 bits is detected.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: pure functions, real-time safe, no allocation.

#include <stddef.h>
#include <stdint.h>

namespace riasmc {
namespace serial {

constexpr uint16_t kCrcInitial = 0xFFFF;

/// Continues a CRC-16/CCITT-FALSE over `length` bytes; start with kCrcInitial.
uint16_t crc16Update(uint16_t crc, const uint8_t *data, size_t length);

/// CRC-16/CCITT-FALSE of a whole buffer.
inline uint16_t crc16(const uint8_t *data, size_t length)
{
    return crc16Update(kCrcInitial, data, length);
}

} // namespace serial
} // namespace riasmc
