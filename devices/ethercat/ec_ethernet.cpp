#include "devices/ethercat/ec_ethernet.h"

#include "devices/ethercat/ec_protocol.h"

#include <cstring>

namespace riasmc::ec {

std::size_t wrapEthernet(const std::uint8_t *payload, std::size_t size, const std::uint8_t *srcMac,
                         const std::uint8_t *dstMac, std::uint8_t *out, std::size_t cap)
{
    const std::size_t raw = kEthernetHeaderSize + size;
    const std::size_t total = raw < kEthernetMinFrame ? kEthernetMinFrame : raw;
    if (total > cap || total > kEthernetMaxFrame)
        return 0;
    std::memcpy(out, dstMac, 6);
    std::memcpy(out + 6, srcMac, 6);
    out[12] = static_cast<std::uint8_t>(kEtherType >> 8);
    out[13] = static_cast<std::uint8_t>(kEtherType & 0xFF);
    std::memcpy(out + kEthernetHeaderSize, payload, size);
    std::memset(out + raw, 0, total - raw);
    return total;
}

bool unwrapEthernet(const std::uint8_t *frame, std::size_t size, const std::uint8_t **payload,
                    std::size_t *payloadSize)
{
    if (size < kEthernetHeaderSize + kEcHeaderSize)
        return false;
    const std::uint16_t type = static_cast<std::uint16_t>((frame[12] << 8) | frame[13]);
    if (type != kEtherType)
        return false;
    *payload = frame + kEthernetHeaderSize;
    *payloadSize = size - kEthernetHeaderSize;
    return true;
}

} // namespace riasmc::ec
