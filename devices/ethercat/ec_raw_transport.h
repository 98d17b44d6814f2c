#pragma once
// Raw Ethernet transport: an AF_PACKET socket bound to EtherType 0x88A4 on one named
// interface (SOEM's way). Frames are sent to the broadcast MAC with the configured source
// MAC and padded to 60 bytes; received frames of other types and our own outgoing copies
// (PACKET_OUTGOING) are skipped.
//
// Needs UID 0 or CAP_NET_RAW: without them open() fails with a message that says so and
// how to grant it (setcap cap_net_raw+ep on the executable).
//
// Threading: see EcTransport. open/close are non-real-time.

#include "devices/device.h"
#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/ec_transport.h"

#include <array>

namespace riasmc::ec {

class EcRawTransport : public EcTransport
{
public:
    EcRawTransport() = default;
    ~EcRawTransport() override;

    /// Opens interfaceName (e.g. "eth1"). srcMac: 6 bytes, default 01:01:01:01:01:01.
    dev::Result open(const std::string &interfaceName, const std::uint8_t *srcMac = nullptr);

    /// The segment side (a simulator): answer as a real ESC does, to the destination of the
    /// frame last received (unchanged) from that frame's source MAC with bit 1 of its first
    /// byte (locally administered) set, e.g. 01:01:01:01:01:01 -> 03:01:01:01:01:01.
    void setAnswerLikeEsc(bool on) { m_answerLikeEsc = on; }
    /// Source MAC of the last frame received (valid after a receive() that returned > 0).
    const std::array<std::uint8_t, 6> &lastSourceMac() const { return m_lastSrc; }

    bool send(const std::uint8_t *payload, std::size_t size) override;
    std::string describe() const override { return "raw " + m_interface; }
    void close() override;

protected:
    long readOne(std::uint8_t *buffer, std::size_t capacity) override;

private:
    int m_ifIndex = 0;
    std::string m_interface;
    std::array<std::uint8_t, 6> m_srcMac{{1, 1, 1, 1, 1, 1}};
    bool m_answerLikeEsc = false;
    std::array<std::uint8_t, 6> m_lastSrc{};
    std::array<std::uint8_t, 6> m_lastDst{{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}};
    std::array<std::uint8_t, kEthernetMaxFrame> m_txBuffer{};
    std::array<std::uint8_t, kEthernetMaxFrame + 4> m_rxBuffer{};
};

} // namespace riasmc::ec
