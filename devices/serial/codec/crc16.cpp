#include "crc16.h"

namespace riasmc {
namespace serial {

// Bitwise, MSB first: 8 shifts per byte. A 512-byte table would be faster but costs a quarter
// of the ATmega328P's RAM (or flash reads via LPM); at 115 200 baud the bitwise form is ample.
uint16_t crc16Update(uint16_t crc, const uint8_t *data, size_t length)
{
    for (size_t i = 0; i < length; ++i) {
        crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
        for (int bit = 0; bit < 8; ++bit) {
            if (crc & 0x8000u)
                crc = static_cast<uint16_t>((crc << 1) ^ 0x1021u);
            else
                crc = static_cast<uint16_t>(crc << 1);
        }
    }
    return crc;
}

} // namespace serial
} // namespace riasmc
