#include "devices/ethercat/ec_raw_transport.h"

#include "devices/ethercat/ec_ethernet.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

namespace riasmc::ec {

namespace {
const std::uint8_t kBroadcast[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
}

EcRawTransport::~EcRawTransport()
{
    close();
}

dev::Result EcRawTransport::open(const std::string &interfaceName, const std::uint8_t *srcMac)
{
    close();
    if (interfaceName.empty() || interfaceName.size() >= IFNAMSIZ)
        return dev::Result::failure("raw EtherCAT: interface name \"" + interfaceName +
                                    "\" is invalid (1.." + std::to_string(IFNAMSIZ - 1) +
                                    " characters, e.g. eth1)");
    if (srcMac)
        std::memcpy(m_srcMac.data(), srcMac, 6);
    m_fd = ::socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(kEtherType));
    if (m_fd < 0) {
        const int err = errno;
        if (err == EPERM || err == EACCES)
            return dev::Result::failure(
                "raw EtherCAT on " + interfaceName + ": opening an AF_PACKET socket was refused (" +
                std::strerror(err) +
                "): this needs root or the CAP_NET_RAW capability (e.g. "
                "`sudo setcap cap_net_raw+ep <executable>`), or use device.transport=udp");
        return dev::Result::failure("raw EtherCAT: AF_PACKET socket: " +
                                    std::string(std::strerror(err)));
    }
    const int one = 1;
    ::setsockopt(m_fd, SOL_SOCKET, SO_DONTROUTE, &one, sizeof one);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interfaceName.c_str(), IFNAMSIZ - 1);
    if (::ioctl(m_fd, SIOCGIFINDEX, &ifr) != 0) {
        const std::string msg = "raw EtherCAT: no network interface named \"" + interfaceName +
                                "\" (" + std::strerror(errno) + ")";
        close();
        return dev::Result::failure(msg);
    }
    m_ifIndex = ifr.ifr_ifindex;
    sockaddr_ll sll{};
    sll.sll_family = AF_PACKET;
    sll.sll_protocol = htons(kEtherType);
    sll.sll_ifindex = m_ifIndex;
    if (::bind(m_fd, reinterpret_cast<const sockaddr *>(&sll), sizeof sll) != 0) {
        const std::string msg =
            "raw EtherCAT: bind to " + interfaceName + ": " + std::string(std::strerror(errno));
        close();
        return dev::Result::failure(msg);
    }
    // Drain anything queued before the bind took effect.
    while (::recv(m_fd, m_rxBuffer.data(), m_rxBuffer.size(), MSG_DONTWAIT) > 0) {
    }
    m_interface = interfaceName;
    return dev::Result::success();
}

bool EcRawTransport::send(const std::uint8_t *payload, std::size_t size)
{
    if (m_fd < 0) {
        m_lastError = "raw transport is not open";
        return false;
    }
    std::array<std::uint8_t, 6> src = m_srcMac;
    const std::uint8_t *dst = kBroadcast;
    if (m_answerLikeEsc) {
        src = m_lastSrc;
        src[0] |= 0x02;
        dst = m_lastDst.data();
    }
    const std::size_t n =
        wrapEthernet(payload, size, src.data(), dst, m_txBuffer.data(), m_txBuffer.size());
    if (n == 0) {
        m_lastError = "EtherCAT payload too large for one Ethernet frame";
        return false;
    }
    sockaddr_ll to{};
    to.sll_family = AF_PACKET;
    to.sll_protocol = htons(kEtherType);
    to.sll_ifindex = m_ifIndex;
    to.sll_halen = 6;
    std::memcpy(to.sll_addr, dst, 6);
    const ssize_t sent = ::sendto(m_fd, m_txBuffer.data(), n, MSG_DONTWAIT,
                                  reinterpret_cast<const sockaddr *>(&to), sizeof to);
    return sendDone(sent, n, "raw");
}

long EcRawTransport::readOne(std::uint8_t *buffer, std::size_t capacity)
{
    sockaddr_ll from{};
    socklen_t fromLen = sizeof from;
    const ssize_t n = ::recvfrom(m_fd, m_rxBuffer.data(), m_rxBuffer.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr *>(&from), &fromLen);
    if (n < 0) {
        if (errno == EAGAIN || errno == EINTR)
            return 0;
        m_lastError = std::string("raw receive: ") + std::strerror(errno);
        return -1;
    }
    if (from.sll_pkttype == PACKET_OUTGOING)
        return 0; // our own transmission
    const std::uint8_t *payload = nullptr;
    std::size_t size = 0;
    if (!unwrapEthernet(m_rxBuffer.data(), static_cast<std::size_t>(n), &payload, &size))
        return 0;
    if (size > capacity)
        size = capacity;
    std::memcpy(m_lastDst.data(), m_rxBuffer.data(), 6);
    std::memcpy(m_lastSrc.data(), m_rxBuffer.data() + 6, 6);
    std::memcpy(buffer, payload, size);
    return static_cast<long>(size);
}

void EcRawTransport::close()
{
    closeSocket();
}

} // namespace riasmc::ec
