#pragma once
// Little-endian field writer and reader over a caller's fixed buffer, for message payloads.
// Reals travel as IEEE-754 binary32, copied bit for bit (memcpy), which is the native float
// of both x86-64 and avr-gcc. Out-of-bounds access never happens: a writer or reader that
// runs past its buffer stops and reports !ok().
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: real-time safe, no allocation.

#include <stddef.h>
#include <stdint.h>
#include <string.h>

namespace riasmc {
namespace serial {

class ByteWriter
{
public:
    ByteWriter(uint8_t *buffer, size_t capacity) : m_buffer(buffer), m_capacity(capacity) {}

    void u8(uint8_t v)
    {
        if (reserve(1))
            m_buffer[m_size++] = v;
    }
    void u16(uint16_t v)
    {
        u8(static_cast<uint8_t>(v & 0xFF));
        u8(static_cast<uint8_t>(v >> 8));
    }
    void u32(uint32_t v)
    {
        u16(static_cast<uint16_t>(v & 0xFFFF));
        u16(static_cast<uint16_t>(v >> 16));
    }
    void f32(float v)
    {
        static_assert(sizeof(float) == 4, "the protocol needs a 32-bit float");
        uint32_t bits;
        memcpy(&bits, &v, 4);
        u32(bits);
    }
    /// A string with a u8 length prefix, cut at `maxLength` bytes.
    void text(const char *s, size_t maxLength)
    {
        size_t n = s ? strlen(s) : 0;
        if (n > maxLength)
            n = maxLength;
        u8(static_cast<uint8_t>(n));
        for (size_t i = 0; i < n; ++i)
            u8(static_cast<uint8_t>(s[i]));
    }
    /// Raw bytes without a length prefix (the rest of a payload).
    void bytes(const char *s, size_t n)
    {
        for (size_t i = 0; i < n; ++i)
            u8(static_cast<uint8_t>(s[i]));
    }

    size_t size() const { return m_size; }
    bool ok() const { return m_ok; }

private:
    bool reserve(size_t n)
    {
        if (!m_ok || m_size + n > m_capacity) {
            m_ok = false;
            return false;
        }
        return true;
    }
    uint8_t *m_buffer;
    size_t m_capacity;
    size_t m_size = 0;
    bool m_ok = true;
};

class ByteReader
{
public:
    ByteReader(const uint8_t *data, size_t size) : m_data(data), m_size(size) {}

    uint8_t u8()
    {
        if (!m_ok || m_pos >= m_size) {
            m_ok = false;
            return 0;
        }
        return m_data[m_pos++];
    }
    uint16_t u16()
    {
        const uint16_t lo = u8();
        const uint16_t hi = u8();
        return static_cast<uint16_t>(lo | (hi << 8));
    }
    uint32_t u32()
    {
        const uint32_t lo = u16();
        const uint32_t hi = u16();
        return lo | (hi << 16);
    }
    float f32()
    {
        const uint32_t bits = u32();
        float v;
        memcpy(&v, &bits, 4);
        return v;
    }
    /// A u8-length-prefixed string into `out` (capacity `capacity` including the NUL).
    /// Fails if the string is longer than `capacity - 1`.
    void text(char *out, size_t capacity)
    {
        const size_t n = u8();
        if (!m_ok || n + 1 > capacity || m_pos + n > m_size) {
            m_ok = false;
            if (capacity)
                out[0] = '\0';
            return;
        }
        memcpy(out, m_data + m_pos, n);
        out[n] = '\0';
        m_pos += n;
    }
    /// The rest of the data as a string, cut to `capacity - 1` bytes.
    void rest(char *out, size_t capacity)
    {
        size_t n = m_size - m_pos;
        if (n + 1 > capacity)
            n = capacity - 1;
        memcpy(out, m_data + m_pos, n);
        out[n] = '\0';
        m_pos = m_size;
    }

    bool ok() const { return m_ok; }
    bool atEnd() const { return m_pos == m_size; }
    size_t remaining() const { return m_size - m_pos; }

private:
    const uint8_t *m_data;
    size_t m_size;
    size_t m_pos = 0;
    bool m_ok = true;
};

} // namespace serial
} // namespace riasmc
