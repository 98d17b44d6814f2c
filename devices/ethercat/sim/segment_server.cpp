#include "devices/ethercat/sim/segment_server.h"

#include "devices/ethercat/ec_protocol.h"

#include <array>
#include <ctime>
#include <pthread.h>
#include <sched.h>

namespace riasmc::ec::sim {

SegmentServer::SegmentServer(VirtualSegment &segment, std::unique_ptr<EcTransport> transport)
    : m_segment(segment), m_transport(std::move(transport))
{
}

SegmentServer::~SegmentServer()
{
    stop();
}

double SegmentServer::monotonicNow()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

bool SegmentServer::start(int priority)
{
    if (m_running.load())
        return false;
    m_stop = false;
    m_running = true;
    m_thread = std::thread([this, priority] { run(priority); });
    return true;
}

void SegmentServer::stop()
{
    m_stop = true;
    if (m_thread.joinable())
        m_thread.join();
    m_running = false;
}

void SegmentServer::run(int priority)
{
    if (priority > 0) {
        sched_param sp{};
        sp.sched_priority = priority;
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); // best effort
    }
    std::array<std::uint8_t, kMaxPayload + 64> buffer{};
    while (!m_stop.load(std::memory_order_relaxed)) {
        const long n = m_transport->receive(buffer.data(), buffer.size(), 1000);
        const double now = monotonicNow();
        if (n > 0) {
            if (m_segment.processFrame(buffer.data(), static_cast<std::size_t>(n), now)) {
                // Reply with the EtherCAT length only (padding of a raw frame is re-added by
                // the transport).
                const std::size_t size = kEcHeaderSize + (getU16(buffer.data()) & 0x07FF);
                if (m_transport->send(buffer.data(), size))
                    m_replies.fetch_add(1, std::memory_order_relaxed);
            }
        } else {
            m_segment.advance(now);
        }
    }
}

} // namespace riasmc::ec::sim
