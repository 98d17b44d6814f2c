#include "ui/series_store.h"

#include <algorithm>
#include <cmath>

namespace riasmc::ui {

SeriesStore::SeriesStore(std::size_t capacity, std::size_t historyBuckets)
    : m_capacity(std::max<std::size_t>(1, capacity)), m_t(m_capacity, 0.0),
      m_values(m_capacity * kChannelCount, 0.0f), m_history(std::max<std::size_t>(2, historyBuckets)),
      m_keepHistory(historyBuckets > 0)
{
}

void SeriesStore::clear()
{
    m_head = 0;
    m_size = 0;
    m_appended = 0;
    m_history.clear();
}

void SeriesStore::append(const Sample &s)
{
    double v[kChannelCount];
    std::fill(v, v + kChannelCount, kNaN);
    v[YRef] = s.yRef;
    v[Y] = s.y;
    v[U] = s.u;
    v[E] = s.e;
    v[AbsE] = std::abs(s.e);
    v[SigmaHat] = s.sigmaHat;
    v[ZetaHat] = s.zetaHat;
    v[Chi] = s.chi;
    v[Lambda] = s.lambda;
    v[SlidingS] = s.s;
    const int n = std::min(kMaxTheta, s.nb + s.na);
    for (int i = 0; i < n; ++i)
        v[Theta + i] = s.theta[i];
    m_nb = s.nb;
    m_na = s.na;
    appendRow(s.t, v);
}

void SeriesStore::appendRow(double t, const double *values)
{
    std::size_t slot;
    if (m_size < m_capacity) {
        slot = physical(m_size);
        ++m_size;
    } else {
        slot = m_head;
        if (m_keepHistory) { // the oldest sample leaves the window for the history
            Row old;
            old.t = m_t[slot];
            for (int c = 0; c < kChannelCount; ++c)
                old.v[c] = m_values[static_cast<std::size_t>(c) * m_capacity + slot];
            m_history.append(old);
        }
        m_head = m_head + 1 == m_capacity ? 0 : m_head + 1;
    }
    m_t[slot] = t;
    for (int c = 0; c < kChannelCount; ++c)
        m_values[static_cast<std::size_t>(c) * m_capacity + slot] = static_cast<float>(values[c]);
    ++m_appended;
}

std::size_t SeriesStore::lowerBound(double t) const
{
    std::size_t lo = 0, hi = size();
    while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (time(mid) < t)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

std::size_t SeriesStore::nearest(double t) const
{
    const std::size_t n = size();
    if (n == 0)
        return 0;
    const std::size_t i = lowerBound(t);
    if (i == 0)
        return 0;
    if (i >= n)
        return n - 1;
    return (t - time(i - 1) <= time(i) - t) ? i - 1 : i;
}

} // namespace riasmc::ui
