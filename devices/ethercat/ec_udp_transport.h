#pragma once
// EtherCAT over UDP: each UDP datagram carries one EtherCAT payload (header + datagrams),
// destination port 0x88A4 = 34980 by default.
//
// Client mode (the master): openClient(host, port) connects a socket to host:port; only
// replies from that peer are received. Server mode (the virtual segment):
// openServer(host, port) binds host:port (port 0 picks a free one, see boundPort());
// send() answers the peer of the last received datagram.
//
// Threading: see EcTransport. open*/close are non-real-time.

#include "devices/device.h"
#include "devices/ethercat/ec_transport.h"

#include <netinet/in.h>

namespace riasmc::ec {

class EcUdpTransport : public EcTransport
{
public:
    EcUdpTransport() = default;
    ~EcUdpTransport() override;

    /// host: an IPv4 address in dotted form ("127.0.0.1"). Non-real-time.
    dev::Result openClient(const std::string &host, int port);
    dev::Result openServer(const std::string &host, int port);
    int boundPort() const { return m_boundPort; }
    /// The local UDP port of the socket (0 when closed).
    int localPort() const;
    /// Empty datagrams received and skipped (not replies, not timeouts).
    std::uint64_t emptyDatagrams() const { return m_emptyDatagrams; }

    bool send(const std::uint8_t *payload, std::size_t size) override;
    std::string describe() const override;
    void close() override;

protected:
    long readOne(std::uint8_t *buffer, std::size_t capacity) override;

private:
    bool m_server = false;
    bool m_havePeer = false;
    sockaddr_in m_peer{};
    std::string m_host;
    int m_port = 0;
    int m_boundPort = 0;
    std::uint64_t m_emptyDatagrams = 0;
};

} // namespace riasmc::ec
