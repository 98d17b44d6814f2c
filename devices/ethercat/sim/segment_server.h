#pragma once
// Serves a VirtualSegment over a transport: a thread receives EtherCAT payloads (UDP on
// loopback, or raw frames on one end of a veth pair), lets the segment process them and
// sends the processed frame back, as a real segment returns it to the master. Between frames
// the thread wakes every millisecond to advance the plant and the watchdogs.
//
// Threading: start()/stop() from one owner thread (non-real-time). The serving thread is the
// only user of the transport while running.

#include "devices/ethercat/ec_transport.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include <atomic>
#include <memory>
#include <thread>

namespace riasmc::ec::sim {

class SegmentServer
{
public:
    SegmentServer(VirtualSegment &segment, std::unique_ptr<EcTransport> transport);
    ~SegmentServer();
    SegmentServer(const SegmentServer &) = delete;
    SegmentServer &operator=(const SegmentServer &) = delete;

    /// Starts serving. priority > 0 asks for SCHED_FIFO at that priority (ignored when
    /// refused). Returns false when already running.
    bool start(int priority = 0);
    void stop();
    bool running() const { return m_running.load(); }
    EcTransport &transport() { return *m_transport; }
    std::uint64_t repliesSent() const { return m_replies.load(); }

    /// Seconds on CLOCK_MONOTONIC: the time base the server passes to the segment.
    static double monotonicNow();

private:
    void run(int priority);

    VirtualSegment &m_segment;
    std::unique_ptr<EcTransport> m_transport;
    std::thread m_thread;
    std::atomic<bool> m_running{false};
    std::atomic<bool> m_stop{false};
    std::atomic<std::uint64_t> m_replies{0};
};

} // namespace riasmc::ec::sim
