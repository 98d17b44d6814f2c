#include "frame_encoder.h"

#include "cobs.h"
#include "crc16.h"
#include "protocol.h"

#include <string.h>

namespace riasmc {
namespace serial {

size_t encodeFrame(uint8_t type, uint16_t seq, const uint8_t *payload, size_t payloadLength,
                   uint8_t *out, size_t capacity)
{
    if (payloadLength > kMaxPayload)
        return 0;
    uint8_t body[kMaxFrameBody];
    body[0] = type;
    body[1] = static_cast<uint8_t>(seq & 0xFF);
    body[2] = static_cast<uint8_t>(seq >> 8);
    if (payloadLength)
        memcpy(body + kHeaderSize, payload, payloadLength);
    const size_t covered = kHeaderSize + payloadLength;
    const uint16_t crc = crc16(body, covered);
    // Big-endian, the one exception to little-endian fields: with the high byte first the
    // frame is a single CRC codeword (MSB first), so every burst of <= 16 bits is detected.
    body[covered] = static_cast<uint8_t>(crc >> 8);
    body[covered + 1] = static_cast<uint8_t>(crc & 0xFF);
    const size_t bodyLength = covered + kCrcSize;

    if (capacity < cobsMaxEncodedLength(bodyLength) + 2)
        return 0;
    out[0] = 0x00;
    const size_t encoded = cobsEncode(body, bodyLength, out + 1, capacity - 2);
    if (encoded == 0)
        return 0;
    out[1 + encoded] = 0x00;
    return encoded + 2;
}

} // namespace serial
} // namespace riasmc
