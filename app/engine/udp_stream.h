#pragma once
// The live stream: every sample of a run, decimated to a chosen rate, sent as one JSON
// object per UDP datagram, the form PlotJuggler's "UDP Server" (JSON protocol) reads:
//
//   {"timestamp":12.345,"k":2469,"t":12.345,"y_ref":0.0057,"y":0.00561,"u":0.31,...}
//
// The keys are the CSV's column names (csv_format.h); flags is the bit mask; values that do
// not exist (NaN) are left out. "timestamp" is the sample's time t in seconds.
//
// Threading: the stream has its own (non-real-time) thread that drains a telemetry ring of
// the engine; the control loop only pushes into that ring and never waits for the network
// (a paced loop drops into a full ring, counted; sends are non-blocking, failures counted).
// open()/start()/finish() and the counters on the owner thread.

#include "core/csv_format.h"
#include "core/sample.h"
#include "core/spsc_ring.h"

#include <atomic>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace riasmc {

struct StreamTarget
{
    std::string host; ///< a name or a numeric IPv4/IPv6 address
    int port = 0;
    std::string url() const;
};

/// "udp://HOST:PORT" ("udp://[::1]:9870" for IPv6); nullopt with *why otherwise.
std::optional<StreamTarget> parseStreamUrl(const std::string &url, std::string *why);

struct StreamConfig
{
    StreamTarget target;
    double rateHz = 50.0; ///< samples per second of run time; <= 0: every sample
    CsvLayout layout;
};

class SampleStream
{
public:
    SampleStream(SpscRing<Sample> &samples, StreamConfig config);
    ~SampleStream();
    SampleStream(const SampleStream &) = delete;
    SampleStream &operator=(const SampleStream &) = delete;

    /// Resolves the host and opens the socket; false with a message when it cannot.
    bool open(std::string *error);
    void start();
    /// Sends what is left (decimated) and stops the thread.
    void finish();

    std::uint64_t sent() const { return m_sent.load(std::memory_order_relaxed); }
    /// Samples the loop could not hand over (full ring) plus datagrams the network refused.
    std::uint64_t dropped() const
    {
        return m_samples.drops() + m_sendFailures.load(std::memory_order_relaxed);
    }

    /// The datagram of one sample (for tests and the stream thread).
    static void appendJson(std::string &out, const Sample &sample,
                           const std::vector<std::string> &names, double *scratch,
                           const CsvLayout &layout);

private:
    void threadMain();
    void drain();

    SpscRing<Sample> &m_samples;
    StreamConfig m_config;
    std::vector<std::string> m_names;
    std::vector<double> m_values;
    std::string m_datagram;
    int m_fd = -1;
    double m_nextT = -1e300;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<std::uint64_t> m_sent{0}, m_sendFailures{0};
};

} // namespace riasmc
