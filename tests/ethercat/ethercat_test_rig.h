#pragma once
// Test helper: a virtual segment served over UDP on 127.0.0.1 (a free port chosen by the
// kernel) by its own thread, as the tests' counterpart of a real segment.

#include "devices/ethercat/ec_udp_transport.h"
#include "devices/ethercat/sim/segment_server.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include <memory>
#include <stdexcept>

namespace riasmc::ec::test {

class UdpSegmentRig
{
public:
    explicit UdpSegmentRig(sim::SegmentConfig config = sim::SegmentConfig(),
                           std::unique_ptr<riasmc::Plant> plant = nullptr, int priority = 0)
        : m_segment(std::move(config), std::move(plant))
    {
        auto transport = std::make_unique<EcUdpTransport>();
        const dev::Result r = transport->openServer("127.0.0.1", 0);
        if (!r)
            throw std::runtime_error(r.message);
        m_port = transport->boundPort();
        m_server = std::make_unique<sim::SegmentServer>(m_segment, std::move(transport));
        m_server->start(priority);
    }
    ~UdpSegmentRig() { m_server->stop(); }

    int port() const { return m_port; }
    sim::VirtualSegment &segment() { return m_segment; }
    sim::SegmentServer &server() { return *m_server; }

private:
    sim::VirtualSegment m_segment;
    std::unique_ptr<sim::SegmentServer> m_server;
    int m_port = 0;
};

} // namespace riasmc::ec::test
