#pragma once
// The plots' data store: a bounded ring of samples, one column per plotted signal
// (struct of arrays, so that one signal of a time window is a contiguous scan). Time is
// kept as double, values as float (plotting needs 7 digits, and 60 s at 1 kHz of every
// signal then takes under 6 MB). Times must be non-decreasing: the ring is searched by
// time with a binary search.
//
// The live run appends every sample it drains; an overlaid previous run is loaded into a
// store of its own size. The ring keeps the recent window at full rate (its capacity, e.g.
// ten minutes); a sample leaving it goes into a bounded min/max history (core/
// minmax_history.h: a fixed number of buckets, each the min and the max of every channel
// over its span), so that the store always spans the whole run in bounded memory and the
// "all" view still shows every peak of an 8 h session. Logical indices run over the
// history's points (two per bucket: its minima at its first time, its maxima at its last)
// then the ring's samples; times stay non-decreasing.
//
// Derived channels: χ, λ and s switch every sample on a chattering loop (the SMA rig's
// 200 Hz), so their raw traces fill the plot as a solid block at any time window. ChiMean,
// LambdaMean and SMean hold their moving averages over the last averageSamples() samples
// (χ's mean is its duty cycle), computed here on append, so that they are decimated, kept in
// the min/max history, paused and overlaid like every other channel. A non-finite value
// (a controller without χ) does not count; a window with none is NaN.
//
// Threading: GUI thread only (plain value type, no locks).

#include "core/minmax_history.h"
#include "core/sample.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace riasmc::ui {

class SeriesStore
{
public:
    /// The plotted signals. Theta is the first of kMaxTheta components [b1..bnb, a1..ana].
    enum Channel
    {
        YRef,
        Y,
        U,
        E,
        AbsE,
        SigmaHat,
        ZetaHat,
        Chi,
        Lambda,
        SlidingS,
        ChiMean,    ///< moving average of Chi (its duty cycle), derived
        LambdaMean, ///< moving average of Lambda, derived
        SMean,      ///< moving average of SlidingS, derived
        Theta,
        kChannelCount = Theta + kMaxTheta
    };

    /// capacity: samples kept at full rate (the recent window); historyBuckets: buckets of
    /// the min/max history of older samples (0: none, the oldest are dropped).
    explicit SeriesStore(std::size_t capacity = 1, std::size_t historyBuckets = 4096);

    void clear();
    /// Capacity of the full-rate window in samples.
    std::size_t capacity() const { return m_capacity; }
    /// Points: the history's (2 per bucket) and the window's samples.
    std::size_t size() const { return historyPoints() + m_size; }
    bool empty() const { return size() == 0; }
    /// Points of the min/max history before the full-rate window.
    std::size_t historyPoints() const { return 2 * m_history.size(); }
    /// Total samples ever appended (including the overwritten ones).
    std::size_t appended() const { return m_appended; }

    void append(const Sample &sample);
    /// One row: time and every channel's value (kChannelCount values, NaN if absent). The
    /// derived channels (ChiMean, LambdaMean, SMean) are computed here: their values given
    /// are ignored.
    void appendRow(double t, const double *values);

    /// Samples in the moving average of the derived channels (>= 1; 1: the raw value). Set it
    /// before appending: a change restarts the averages.
    void setAverageSamples(std::size_t n);
    std::size_t averageSamples() const { return m_avgLength; }
    /// The derived channel of a raw one (ChiMean of Chi, ...), or -1.
    static int meanOf(int channel);
    /// The averaging the plots use: kAverageSeconds of samples at samplePeriod, at least
    /// kMinAverageSamples (a plant sampled once per time unit still averages a few samples).
    static constexpr double kAverageSeconds = 0.25;
    static constexpr std::size_t kMinAverageSamples = 5;
    static std::size_t averageSamplesFor(double samplePeriod);

    /// Logical index: 0 is the oldest point kept.
    double time(std::size_t i) const
    {
        const std::size_t h = historyPoints();
        return i < h ? m_history.point(i).t : m_t[physical(i - h)];
    }
    float value(int channel, std::size_t i) const
    {
        const std::size_t h = historyPoints();
        if (i < h)
            return m_history.point(i).v[channel];
        return m_values[static_cast<std::size_t>(channel) * m_capacity + physical(i - h)];
    }
    double firstTime() const { return empty() ? 0.0 : time(0); }
    double lastTime() const { return empty() ? 0.0 : time(size() - 1); }
    /// The smallest and largest finite value of a channel over logical indices [lo, hi), with
    /// their indices (lo..hi-1), in time O(blocks) rather than O(samples): full-rate samples
    /// are summarised per block of kBlock. False if every value there is NaN.
    bool minMax(int channel, std::size_t lo, std::size_t hi, std::size_t &iMin, float &vMin,
                std::size_t &iMax, float &vMax) const;
    /// First logical index whose time is >= t (size() if none).
    std::size_t lowerBound(double t) const;
    /// The sample nearest in time to t (size() if empty).
    std::size_t nearest(double t) const;

    /// Components of theta in the data: nb, na of the last sample appended.
    int nb() const { return m_nb; }
    int na() const { return m_na; }
    void setOrders(int nb, int na)
    {
        m_nb = nb;
        m_na = na;
    }

private:
    struct Row
    {
        double t = 0.0;
        float v[kChannelCount] = {};
    };
    struct RowMinMax
    {
        static double time(const Row &r) { return r.t; }
        static void setTime(Row &r, double t) { r.t = t; }
        static void lower(Row &into, const Row &o)
        {
            for (int c = 0; c < kChannelCount; ++c)
                if (std::isnan(into.v[c]) || o.v[c] < into.v[c])
                    into.v[c] = o.v[c];
        }
        static void raise(Row &into, const Row &o)
        {
            for (int c = 0; c < kChannelCount; ++c)
                if (std::isnan(into.v[c]) || o.v[c] > into.v[c])
                    into.v[c] = o.v[c];
        }
    };
    static constexpr std::uint64_t kBlock = 512; ///< samples per min/max block of the window
    struct BlockStat
    {
        float vMin = 0.0f, vMax = 0.0f;
        std::uint64_t sMin = ~0ull, sMax = ~0ull; ///< sequence numbers; ~0: no finite value
        /// Takes in the finite value v of sample seq.
        void add(std::uint64_t seq, float v)
        {
            if (sMin == ~0ull || v < vMin) {
                vMin = v;
                sMin = seq;
            }
            if (sMax == ~0ull || v > vMax) {
                vMax = v;
                sMax = seq;
            }
        }
    };
    BlockStat &block(std::uint64_t seq, int channel)
    {
        return m_blocks[((seq / kBlock) % m_blockCount) * kChannelCount +
                        static_cast<std::size_t>(channel)];
    }
    const BlockStat &block(std::uint64_t seq, int channel) const
    {
        return m_blocks[((seq / kBlock) % m_blockCount) * kChannelCount +
                        static_cast<std::size_t>(channel)];
    }
    std::size_t physical(std::size_t i) const
    {
        const std::size_t p = m_head + i;
        return p >= m_capacity ? p - m_capacity : p;
    }
    std::size_t m_capacity;
    std::size_t m_head = 0; ///< physical index of the oldest sample
    std::size_t m_size = 0;
    std::size_t m_appended = 0;
    std::vector<double> m_t;
    std::vector<float> m_values; ///< channel-major: channel c at [c * capacity, ...)
    std::size_t m_blockCount;
    std::vector<BlockStat> m_blocks; ///< per block of the window, per channel
    MinMaxHistory<Row, RowMinMax> m_history;
    /// The moving averages: the last m_avgLength raw values of each averaged channel.
    static constexpr int kAveraged = 3;
    void resetAverages();
    double averageNext(int which, double raw);
    std::size_t m_avgLength = 1;
    std::size_t m_avgPos = 0;               ///< slot of the next value in every window
    std::size_t m_avgSinceResum = 0;        ///< values since the sums were recomputed
    std::vector<double> m_avgWindow;        ///< kAveraged x m_avgLength, non-finite stored as NaN
    double m_avgSum[kAveraged] = {};        ///< sum of the finite values in each window
    std::size_t m_avgCount[kAveraged] = {}; ///< finite values in each window
    bool m_keepHistory;
    int m_nb = 0, m_na = 0;
};

} // namespace riasmc::ui
