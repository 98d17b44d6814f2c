#pragma once
// A bounded min/max history of a stream of rows (time + values), for plots of runs of any
// length in constant memory.
//
// The history holds at most `buckets` buckets. Each bucket covers `width()` consecutive
// rows and keeps two rows: `lo`, the element-wise minimum of every value, stamped with the
// time of the bucket's first row, and `hi`, the element-wise maximum, stamped with the time
// of its last row. While fewer rows than buckets have arrived every bucket holds one row
// (lo = hi = the row: nothing is lost). When the buckets are full, neighbours merge
// pairwise and the width doubles, so the history always spans the whole stream with
// between buckets/2 and buckets buckets. A plot through lo, hi, lo, hi ... of the buckets
// draws the envelope of every sample: no peak is lost, whatever the length of the run.
//
// Row is a plain value type; Traits provides
//   static double time(const Row &);
//   static void setTime(Row &, double);
//   static void lower(Row &into, const Row &other);   // into = element-wise min(into, other)
//   static void raise(Row &into, const Row &other);   // into = element-wise max(into, other)
// (time is not one of the values merged; NaN values must not win a comparison).
//
// Threading: plain value type; append() does not allocate (storage reserved up front).

#include "core/sample.h"

#include <cmath>
#include <cstddef>
#include <vector>

namespace riasmc {

template <class Row, class Traits> class MinMaxHistory
{
public:
    struct Bucket
    {
        Row lo, hi;
        std::size_t count = 0;
    };

    /// buckets is rounded up to an even number >= 2.
    explicit MinMaxHistory(std::size_t buckets = 4096)
        : m_capacity(buckets < 2 ? 2 : buckets + (buckets & 1))
    {
        m_buckets.reserve(m_capacity);
    }

    void clear()
    {
        m_buckets.clear();
        m_width = 1;
        m_rows = 0;
    }

    void append(const Row &row)
    {
        ++m_rows;
        if (!m_buckets.empty() && m_buckets.back().count < m_width) {
            Bucket &b = m_buckets.back();
            Traits::lower(b.lo, row);
            Traits::raise(b.hi, row);
            Traits::setTime(b.hi, Traits::time(row));
            ++b.count;
            return;
        }
        if (m_buckets.size() == m_capacity)
            compact();
        m_buckets.push_back(Bucket{row, row, 1});
    }

    /// Buckets in time order.
    const std::vector<Bucket> &buckets() const { return m_buckets; }
    std::size_t size() const { return m_buckets.size(); }
    bool empty() const { return m_buckets.empty(); }
    std::size_t capacity() const { return m_capacity; }
    /// Rows per bucket (a power of two).
    std::size_t width() const { return m_width; }
    /// Rows appended since the last clear().
    std::size_t rows() const { return m_rows; }

    /// Point i of the envelope, 0 <= i < 2 size(): lo of bucket i/2 for even i, else hi.
    const Row &point(std::size_t i) const
    {
        const Bucket &b = m_buckets[i / 2];
        return (i & 1) ? b.hi : b.lo;
    }

private:
    void compact()
    {
        const std::size_t n = m_buckets.size();
        std::size_t out = 0;
        for (std::size_t i = 0; i + 1 < n; i += 2, ++out) {
            Bucket merged = m_buckets[i];
            const Bucket &next = m_buckets[i + 1];
            Traits::lower(merged.lo, next.lo);
            Traits::raise(merged.hi, next.hi);
            Traits::setTime(merged.hi, Traits::time(next.hi));
            merged.count += next.count;
            m_buckets[out] = merged;
        }
        if (n % 2)
            m_buckets[out++] = m_buckets[n - 1];
        m_buckets.resize(out);
        m_width *= 2;
    }

    std::size_t m_capacity;
    std::vector<Bucket> m_buckets;
    std::size_t m_width = 1;
    std::size_t m_rows = 0;
};

/// Traits for whole Samples: every recorded value (y*, y, u, e, ..., theta, P, Q, R, the
/// device columns, the timing) is merged; k, the orders and the counts are the first row's,
/// the flags the union.
struct SampleMinMax
{
    static double time(const Sample &s) { return s.t; }
    static void setTime(Sample &s, double t) { s.t = t; }
    static void lower(Sample &into, const Sample &other) { merge(into, other, false); }
    static void raise(Sample &into, const Sample &other) { merge(into, other, true); }

private:
    static void pick(double &into, double other, bool larger)
    {
        if (std::isnan(into) || (larger ? other > into : other < into))
            into = other;
    }
    static void merge(Sample &into, const Sample &o, bool larger)
    {
        double *const head[] = {
            &into.yRef,    &into.y,   &into.u, &into.e, &into.lambda,        &into.sigmaHat,
            &into.zetaHat, &into.chi, &into.s, &into.R, &into.wakeLatencyUs, &into.computeUs};
        const double other[] = {o.yRef,    o.y,   o.u, o.e, o.lambda,        o.sigmaHat,
                                o.zetaHat, o.chi, o.s, o.R, o.wakeLatencyUs, o.computeUs};
        for (std::size_t i = 0; i < sizeof other / sizeof other[0]; ++i)
            pick(*head[i], other[i], larger);
        for (int i = 0; i < kMaxTheta; ++i)
            pick(into.theta[i], o.theta[i], larger);
        for (int i = 0; i < kMaxWeights; ++i) {
            pick(into.p[i], o.p[i], larger);
            pick(into.q[i], o.q[i], larger);
        }
        for (int i = 0; i < kMaxExtra; ++i)
            pick(into.extra[i], o.extra[i], larger);
        into.flags |= o.flags;
    }
};

/// A row of the run's plot history: the sample and |e|. |e| is a history value of its own,
/// because the extremes of |e| over a bucket are not |min e| and |max e|: where e changes
/// sign the smallest |e| is near 0, not the smaller of |min e| and |max e|.
struct PlotRow
{
    Sample sample;
    double absE = kNaN;
};

struct PlotRowMinMax
{
    static double time(const PlotRow &r) { return r.sample.t; }
    static void setTime(PlotRow &r, double t) { r.sample.t = t; }
    static void lower(PlotRow &into, const PlotRow &o)
    {
        SampleMinMax::lower(into.sample, o.sample);
        if (std::isnan(into.absE) || o.absE < into.absE)
            into.absE = o.absE;
    }
    static void raise(PlotRow &into, const PlotRow &o)
    {
        SampleMinMax::raise(into.sample, o.sample);
        if (std::isnan(into.absE) || o.absE > into.absE)
            into.absE = o.absE;
    }
};

/// The bounded plot history of a run (about 5 MB with the default 4096 buckets).
class SampleHistory : public MinMaxHistory<PlotRow, PlotRowMinMax>
{
public:
    using MinMaxHistory::MinMaxHistory;
    void append(const Sample &s) { MinMaxHistory::append(PlotRow{s, std::abs(s.e)}); }
};

/// The envelope as samples in time order (lo, hi of each bucket; a bucket of one sample
/// gives it once): what a plot draws.
inline std::vector<Sample> envelopeOf(const SampleHistory &history)
{
    std::vector<Sample> out;
    out.reserve(2 * history.size());
    for (const SampleHistory::Bucket &b : history.buckets()) {
        out.push_back(b.lo.sample);
        if (b.count > 1)
            out.push_back(b.hi.sample);
    }
    return out;
}

/// The envelope of |e|, point for point with envelopeOf(): each sample's e is the bucket's
/// smallest |e| (lo) or largest |e| (hi).
inline std::vector<Sample> absErrorEnvelopeOf(const SampleHistory &history)
{
    std::vector<Sample> out;
    out.reserve(2 * history.size());
    for (const SampleHistory::Bucket &b : history.buckets()) {
        out.push_back(b.lo.sample);
        out.back().e = b.lo.absE;
        if (b.count > 1) {
            out.push_back(b.hi.sample);
            out.back().e = b.hi.absE;
        }
    }
    return out;
}

} // namespace riasmc
