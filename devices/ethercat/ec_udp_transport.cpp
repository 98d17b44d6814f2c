#include "devices/ethercat/ec_udp_transport.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <sys/socket.h>
#include <unistd.h>

namespace riasmc::ec {

namespace {

bool parseAddress(const std::string &host, int port, sockaddr_in *addr, std::string *error)
{
    if (port < 0 || port > 65535) {
        *error = "UDP port " + std::to_string(port) + " is out of range (valid: 0..65535)";
        return false;
    }
    std::memset(addr, 0, sizeof *addr);
    addr->sin_family = AF_INET;
    addr->sin_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET, host.c_str(), &addr->sin_addr) != 1) {
        *error = "UDP host \"" + host + "\" is not an IPv4 address (e.g. 127.0.0.1)";
        return false;
    }
    return true;
}

} // namespace

EcUdpTransport::~EcUdpTransport()
{
    close();
}

dev::Result EcUdpTransport::openClient(const std::string &host, int port)
{
    close();
    sockaddr_in addr{};
    std::string error;
    if (!parseAddress(host, port, &addr, &error) || port == 0)
        return dev::Result::failure(error.empty() ? "UDP port 0 is not valid for the master "
                                                    "(valid: 1..65535)"
                                                  : error);
    m_fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (m_fd < 0)
        return dev::Result::failure(std::string("UDP socket: ") + std::strerror(errno));
    if (::connect(m_fd, reinterpret_cast<const sockaddr *>(&addr), sizeof addr) != 0) {
        const std::string msg = std::string("UDP connect to ") + host + ":" + std::to_string(port) +
                                ": " + std::strerror(errno);
        close();
        return dev::Result::failure(msg);
    }
    m_server = false;
    m_host = host;
    m_port = port;
    return dev::Result::success();
}

dev::Result EcUdpTransport::openServer(const std::string &host, int port)
{
    close();
    sockaddr_in addr{};
    std::string error;
    if (!parseAddress(host, port, &addr, &error))
        return dev::Result::failure(error);
    m_fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (m_fd < 0)
        return dev::Result::failure(std::string("UDP socket: ") + std::strerror(errno));
    const int one = 1;
    ::setsockopt(m_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(m_fd, reinterpret_cast<const sockaddr *>(&addr), sizeof addr) != 0) {
        const std::string msg =
            "UDP bind " + host + ":" + std::to_string(port) + ": " + std::strerror(errno);
        close();
        return dev::Result::failure(msg);
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    ::getsockname(m_fd, reinterpret_cast<sockaddr *>(&bound), &len);
    m_boundPort = ntohs(bound.sin_port);
    m_server = true;
    m_havePeer = false;
    m_host = host;
    m_port = m_boundPort;
    return dev::Result::success();
}

bool EcUdpTransport::send(const std::uint8_t *payload, std::size_t size)
{
    if (m_fd < 0) {
        m_lastError = "UDP transport is not open";
        return false;
    }
    ssize_t n;
    if (m_server) {
        if (!m_havePeer) {
            m_lastError = "UDP server has no peer to answer yet";
            return false;
        }
        n = ::sendto(m_fd, payload, size, MSG_DONTWAIT, reinterpret_cast<const sockaddr *>(&m_peer),
                     sizeof m_peer);
    } else {
        n = ::send(m_fd, payload, size, MSG_DONTWAIT);
    }
    return sendDone(n, size, "UDP");
}

long EcUdpTransport::readOne(std::uint8_t *buffer, std::size_t capacity)
{
    // An empty datagram or a refused send's ICMP is not a reply (a flood of empty
    // datagrams must not look like lost frames): skipped.
    sockaddr_in from{};
    socklen_t fromLen = sizeof from;
    const ssize_t n = ::recvfrom(m_fd, buffer, capacity, MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr *>(&from), &fromLen);
    if (n < 0 && errno != EAGAIN && errno != ECONNREFUSED && errno != EINTR) {
        m_lastError = std::string("UDP receive: ") + std::strerror(errno);
        return -1;
    }
    if (n == 0)
        ++m_emptyDatagrams;
    if (n <= 0)
        return 0;
    if (m_server) {
        m_peer = from;
        m_havePeer = true;
    }
    return static_cast<long>(n);
}

int EcUdpTransport::localPort() const
{
    if (m_fd < 0)
        return 0;
    sockaddr_in local{};
    socklen_t len = sizeof local;
    if (::getsockname(m_fd, reinterpret_cast<sockaddr *>(&local), &len) != 0)
        return 0;
    return ntohs(local.sin_port);
}

std::string EcUdpTransport::describe() const
{
    return "udp " + m_host + ":" + std::to_string(m_port);
}

void EcUdpTransport::close()
{
    closeSocket();
    m_havePeer = false;
}

} // namespace riasmc::ec
