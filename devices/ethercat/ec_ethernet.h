#pragma once
// Ethernet framing of an EtherCAT payload for the raw transport:
//   dest MAC (6) | src MAC (6) | EtherType 0x88A4 (big-endian) | payload | zero padding to 60
// The master sends to the broadcast address FF:FF:FF:FF:FF:FF with source 01:01:01:01:01:01
// (SOEM's defaults); slaves pass the frame on, so the reply comes back with the same type.
//
// Threading: pure functions, no allocation, real-time safe.

#include <cstddef>
#include <cstdint>

namespace riasmc::ec {

/// Writes the Ethernet frame into out (capacity cap); returns its length (>= 60) or 0 when
/// it does not fit.
std::size_t wrapEthernet(const std::uint8_t *payload, std::size_t size, const std::uint8_t *srcMac,
                         const std::uint8_t *dstMac, std::uint8_t *out, std::size_t cap);
/// Finds the EtherCAT payload in an Ethernet frame. Returns false when the frame is too
/// short or its EtherType is not 0x88A4 (VLAN tags are not supported).
bool unwrapEthernet(const std::uint8_t *frame, std::size_t size, const std::uint8_t **payload,
                    std::size_t *payloadSize);

} // namespace riasmc::ec
