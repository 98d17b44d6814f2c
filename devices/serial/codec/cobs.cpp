#include "cobs.h"

namespace riasmc {
namespace serial {

size_t cobsEncode(const uint8_t *in, size_t length, uint8_t *out, size_t capacity)
{
    if (capacity < cobsMaxEncodedLength(length))
        return 0;
    size_t codeIndex = 0; // where the code byte of the current group goes
    size_t write = 1;
    uint8_t code = 1;
    for (size_t read = 0; read < length; ++read) {
        if (in[read] == 0) {
            out[codeIndex] = code;
            codeIndex = write++;
            code = 1;
            continue;
        }
        out[write++] = in[read];
        if (++code == 0xFF) {
            // A full group of 254 data bytes has no implied zero.
            out[codeIndex] = code;
            codeIndex = write++;
            code = 1;
        }
    }
    out[codeIndex] = code;
    return write;
}

long cobsDecode(const uint8_t *in, size_t length, uint8_t *out, size_t capacity)
{
    size_t read = 0;
    size_t write = 0;
    while (read < length) {
        const uint8_t code = in[read++];
        if (code == 0)
            return -1;
        const size_t dataBytes = static_cast<size_t>(code) - 1;
        if (read + dataBytes > length)
            return -1;
        if (write + dataBytes > capacity)
            return -1;
        for (size_t i = 0; i < dataBytes; ++i) {
            const uint8_t b = in[read++];
            if (b == 0)
                return -1;
            out[write++] = b;
        }
        // Every group but a full one implies a zero, except at the very end of the buffer.
        if (code != 0xFF && read < length) {
            if (write >= capacity)
                return -1;
            out[write++] = 0;
        }
    }
    return static_cast<long>(write);
}

} // namespace serial
} // namespace riasmc
