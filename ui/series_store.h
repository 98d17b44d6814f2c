#pragma once
// The plots' data store: a bounded ring of samples, one column per plotted signal
// (struct of arrays, so that one signal of a time window is a contiguous scan). Time is
// kept as double, values as float (plotting needs 7 digits, and 60 s at 1 kHz of every
// signal then takes under 6 MB). Times must be non-decreasing: the ring is searched by
// time with a binary search.
//
// The live run appends every sample it drains; an overlaid previous run is loaded into a
// store of its own size. When the ring is full the oldest sample is overwritten.
//
// Threading: GUI thread only (plain value type, no locks).

#include "core/sample.h"

#include <cstddef>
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
        Theta,
        kChannelCount = Theta + kMaxTheta
    };

    explicit SeriesStore(std::size_t capacity = 1);

    void clear();
    /// Capacity in samples (the oldest are dropped beyond it).
    std::size_t capacity() const { return m_capacity; }
    std::size_t size() const { return m_size; }
    bool empty() const { return m_size == 0; }
    /// Total samples ever appended (including the overwritten ones).
    std::size_t appended() const { return m_appended; }

    void append(const Sample &sample);
    /// One row: time and every channel's value (kChannelCount values, NaN if absent).
    void appendRow(double t, const double *values);

    /// Logical index: 0 is the oldest sample kept.
    double time(std::size_t i) const { return m_t[physical(i)]; }
    float value(int channel, std::size_t i) const
    {
        return m_values[static_cast<std::size_t>(channel) * m_capacity + physical(i)];
    }
    double firstTime() const { return m_size ? time(0) : 0.0; }
    double lastTime() const { return m_size ? time(m_size - 1) : 0.0; }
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
    int m_nb = 0, m_na = 0;
};

} // namespace riasmc::ui
