#pragma once
// Wake-up latency histogram of the control loop: 1 us bins up to 50 ms, then one overflow
// bin. Written by the control thread only (relaxed atomics), read by anyone. Any input is
// safe: NaN and values <= 0 count in the first bin, huge ones (and +inf) in the overflow bin.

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

    /// Real-time safe, for any value (NaN, infinities, negative, huge).
    void add(double latencyUs, bool overrun)
    {
        // Compare in double before any conversion: casting NaN or a value beyond int's
        // range to int is undefined (it gave a negative index).
        int bin = 0;
        if (latencyUs >= static_cast<double>(kBins))
            bin = kBins;
        else if (latencyUs > 0.0)
            bin = static_cast<int>(latencyUs);
        m_bins[static_cast<std::size_t>(bin)].fetch_add(1, std::memory_order_relaxed);
        m_count.fetch_add(1, std::memory_order_relaxed);
        if (overrun)
            m_overruns.fetch_add(1, std::memory_order_relaxed);
        double seen = m_max.load(std::memory_order_relaxed);
        while (latencyUs > seen &&
               !m_max.compare_exchange_weak(seen, latencyUs, std::memory_order_relaxed)) {
        }
        // Sum in nanoseconds as an integer: exact and lock-free. One cycle adds at most
        // about 3 years (kMaxAddNs), so neither the conversion nor the sum can overflow.
        constexpr double kMaxAddNs = 1e17;
        const double ns = latencyUs > 0.0 ? latencyUs * 1000.0 : 0.0;
        m_sumNs.fetch_add(static_cast<std::uint64_t>(ns < kMaxAddNs ? ns : kMaxAddNs),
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
