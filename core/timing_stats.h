#pragma once
// Wake-up latency histogram of the control loop: 1 us bins up to 50 ms, then one overflow
// bin. Written by the control thread only (relaxed atomics), read by anyone.

#include <array>
#include <atomic>
#include <cstdint>

namespace riasmc {

struct LatencySummary
{
    std::uint64_t count = 0;
    double p50Us = 0.0, p99Us = 0.0, maxUs = 0.0, meanUs = 0.0;
    std::uint64_t overruns = 0;
};

class LatencyHistogram
{
public:
    static constexpr int kBins = 50000;

    /// Real-time safe.
    void add(double latencyUs, bool overrun)
    {
        int bin = latencyUs <= 0.0 ? 0 : static_cast<int>(latencyUs);
        if (bin >= kBins)
            bin = kBins;
        m_bins[static_cast<std::size_t>(bin)].fetch_add(1, std::memory_order_relaxed);
        m_count.fetch_add(1, std::memory_order_relaxed);
        if (overrun)
            m_overruns.fetch_add(1, std::memory_order_relaxed);
        double seen = m_max.load(std::memory_order_relaxed);
        while (latencyUs > seen &&
               !m_max.compare_exchange_weak(seen, latencyUs, std::memory_order_relaxed)) {
        }
        // Sum in nanoseconds as an integer: exact and lock-free.
        m_sumNs.fetch_add(static_cast<std::uint64_t>(latencyUs > 0 ? latencyUs * 1000.0 : 0.0),
                          std::memory_order_relaxed);
    }

    LatencySummary summary() const
    {
        LatencySummary s;
        s.count = m_count.load(std::memory_order_relaxed);
        s.overruns = m_overruns.load(std::memory_order_relaxed);
        s.maxUs = m_max.load(std::memory_order_relaxed);
        if (s.count == 0)
            return s;
        s.meanUs = static_cast<double>(m_sumNs.load(std::memory_order_relaxed)) / 1000.0 /
                   static_cast<double>(s.count);
        const std::uint64_t p50 = (s.count + 1) / 2, p99 = (s.count * 99 + 99) / 100;
        std::uint64_t seen = 0;
        bool have50 = false;
        for (int i = 0; i <= kBins; ++i) {
            seen += m_bins[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
            if (!have50 && seen >= p50) {
                s.p50Us = i + 0.5;
                have50 = true;
            }
            if (seen >= p99) {
                s.p99Us = i + 0.5;
                break;
            }
        }
        if (s.p99Us > s.maxUs)
            s.p99Us = s.maxUs;
        if (s.p50Us > s.maxUs)
            s.p50Us = s.maxUs;
        return s;
    }

private:
    std::array<std::atomic<std::uint64_t>, kBins + 1> m_bins{};
    std::atomic<std::uint64_t> m_count{0}, m_overruns{0}, m_sumNs{0};
    std::atomic<double> m_max{0.0};
};

} // namespace riasmc
