#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, IEEE/ACM Trans. Networking 7(2), 1999).
//
// COBS rewrites a buffer so that it contains no 0x00 byte, which then delimits frames on the
// wire. The output is a sequence of groups: a code byte c (1..255) followed by c-1 data bytes;
// each group with c < 255 stands for its data bytes followed by one 0x00, except that the
// final 0x00 of the whole buffer is implicit. Overhead: at most one byte per 254 bytes, plus
// one: cobsMaxEncodedLength(n) = n + n/254 + 1.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: pure functions, real-time safe, no allocation.

#include <stddef.h>
#include <stdint.h>

namespace riasmc {
namespace serial {

constexpr size_t cobsMaxEncodedLength(size_t n)
{
    return n + n / 254 + 1;
}

/// Encodes `length` bytes into `out` (capacity `capacity`, no delimiter written).
/// Returns the encoded length, or 0 if `capacity` is too small.
size_t cobsEncode(const uint8_t *in, size_t length, uint8_t *out, size_t capacity);

/// Decodes `length` COBS bytes (no delimiter) into `out`; `out` may equal `in` (in-place).
/// Returns the decoded length, or -1 if the input is not valid COBS (a 0x00 byte, or a code
/// byte pointing past the end) or does not fit in `capacity`.
long cobsDecode(const uint8_t *in, size_t length, uint8_t *out, size_t capacity);

} // namespace serial
} // namespace riasmc
