#include "ui/series_store.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace riasmc::ui {

namespace {

/// The smallest and largest finite value of v[0..n) and the first index of each (what a
/// sample-by-sample scan with strict comparisons finds); false if none is finite. Two passes:
/// the extremes four lanes at a time, then the first index holding each.
bool spanMinMax(const float *v, std::size_t n, std::size_t &iMin, float &vMin, std::size_t &iMax,
                float &vMax)
{
    constexpr float inf = std::numeric_limits<float>::infinity();
    float lo = inf, hi = -inf;
    std::size_t i = 0;
#if defined(__SSE2__)
    if (n >= 8) {
        const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
        const __m128 largest = _mm_set1_ps(std::numeric_limits<float>::max());
        const __m128 pinf = _mm_set1_ps(inf), ninf = _mm_set1_ps(-inf);
        __m128 l = pinf, h = ninf;
        for (; i + 4 <= n; i += 4) {
            const __m128 x = _mm_loadu_ps(v + i);
            // NaN and +-inf are left out: they stand in as the neutral values.
            const __m128 finite = _mm_cmple_ps(_mm_and_ps(x, absMask), largest);
            l = _mm_min_ps(l, _mm_or_ps(_mm_and_ps(finite, x), _mm_andnot_ps(finite, pinf)));
            h = _mm_max_ps(h, _mm_or_ps(_mm_and_ps(finite, x), _mm_andnot_ps(finite, ninf)));
        }
        alignas(16) float ls[4], hs[4];
        _mm_store_ps(ls, l);
        _mm_store_ps(hs, h);
        for (int k = 0; k < 4; ++k) {
            lo = ls[k] < lo ? ls[k] : lo;
            hi = hs[k] > hi ? hs[k] : hi;
        }
    }
#endif
    for (; i < n; ++i) {
        const float x = v[i];
        if (std::isfinite(x)) {
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
    }
    if (!(lo < inf))
        return false; // no finite value
    // The first value equal to the extreme (+0 and -0 are equal, as in the comparisons; a
    // NaN never is): there is one.
    const auto first = [v, n](float target) {
        std::size_t j = 0;
#if defined(__SSE2__)
        const __m128 t = _mm_set1_ps(target);
        for (; j + 4 <= n; j += 4)
            if (const int mask = _mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(v + j), t)))
                return j + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(mask)));
#endif
        while (!(v[j] == target))
            ++j;
        return j;
    };
    const std::size_t a = first(lo), b = first(hi);
    iMin = a;
    vMin = v[a];
    iMax = b;
    vMax = v[b];
    return true;
}

} // namespace

SeriesStore::SeriesStore(std::size_t capacity, std::size_t historyBuckets)
    : m_capacity(std::max<std::size_t>(1, capacity)), m_t(m_capacity, 0.0),
      m_values(m_capacity * kChannelCount, 0.0f), m_blockCount(m_capacity / kBlock + 3),
      m_blocks(m_blockCount * kChannelCount), m_history(std::max<std::size_t>(2, historyBuckets)),
      m_keepHistory(historyBuckets > 0)
{
    resetAverages();
}

namespace {
constexpr int kAveragedRaw[] = {SeriesStore::Chi, SeriesStore::Lambda, SeriesStore::SlidingS};
constexpr int kAveragedMean[] = {SeriesStore::ChiMean, SeriesStore::LambdaMean, SeriesStore::SMean};
} // namespace

int SeriesStore::meanOf(int channel)
{
    for (int i = 0; i < kAveraged; ++i)
        if (kAveragedRaw[i] == channel)
            return kAveragedMean[i];
    return -1;
}

std::size_t SeriesStore::averageSamplesFor(double samplePeriod)
{
    const double n = samplePeriod > 0 && std::isfinite(samplePeriod)
                         ? std::round(kAverageSeconds / samplePeriod)
                         : 0.0;
    return static_cast<std::size_t>(std::clamp(n, static_cast<double>(kMinAverageSamples), 4096.0));
}

void SeriesStore::setAverageSamples(std::size_t n)
{
    m_avgLength = std::max<std::size_t>(1, n);
    resetAverages();
}

void SeriesStore::resetAverages()
{
    m_avgWindow.assign(kAveraged * m_avgLength, kNaN);
    m_avgPos = 0;
    m_avgSinceResum = 0;
    for (int i = 0; i < kAveraged; ++i) {
        m_avgSum[i] = 0.0;
        m_avgCount[i] = 0;
    }
}

double SeriesStore::averageNext(int which, double raw)
{
    double *window = m_avgWindow.data() + static_cast<std::size_t>(which) * m_avgLength;
    double &slot = window[m_avgPos];
    if (std::isfinite(slot)) { // the value leaving the window
        m_avgSum[which] -= slot;
        --m_avgCount[which];
    }
    slot = std::isfinite(raw) ? raw : kNaN;
    if (std::isfinite(slot)) {
        m_avgSum[which] += slot;
        ++m_avgCount[which];
    }
    return m_avgCount[which] > 0 ? m_avgSum[which] / static_cast<double>(m_avgCount[which]) : kNaN;
}

void SeriesStore::clear()
{
    m_head = 0;
    m_size = 0;
    m_appended = 0;
    m_history.clear();
    resetAverages();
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

void SeriesStore::appendRow(double t, const double *in)
{
    // The derived channels: the moving averages, advanced by this sample.
    double values[kChannelCount];
    std::copy(in, in + kChannelCount, values);
    for (int i = 0; i < kAveraged; ++i)
        values[kAveragedMean[i]] = averageNext(i, in[kAveragedRaw[i]]);
    m_avgPos = m_avgPos + 1 == m_avgLength ? 0 : m_avgPos + 1;
    // Sums of a long run drift by rounding: recompute them exactly once per window length
    // (amortised O(1) per sample).
    if (++m_avgSinceResum >= std::max<std::size_t>(m_avgLength, 256)) {
        m_avgSinceResum = 0;
        for (int i = 0; i < kAveraged; ++i) {
            const double *window = m_avgWindow.data() + static_cast<std::size_t>(i) * m_avgLength;
            double sum = 0.0;
            for (std::size_t j = 0; j < m_avgLength; ++j)
                if (std::isfinite(window[j]))
                    sum += window[j];
            m_avgSum[i] = sum;
        }
    }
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
    const std::uint64_t seq = m_appended;
    for (int c = 0; c < kChannelCount; ++c) {
        const float v = static_cast<float>(values[c]);
        m_values[static_cast<std::size_t>(c) * m_capacity + slot] = v;
        BlockStat &b = block(seq, c);
        if (seq % kBlock == 0)
            b = BlockStat{};
        if (std::isfinite(v))
            b.add(seq, v);
    }
    ++m_appended;
}

bool SeriesStore::minMax(int channel, std::size_t lo, std::size_t hi, std::size_t &iMin,
                         float &vMin, std::size_t &iMax, float &vMax) const
{
    bool any = false;
    auto take = [&](std::size_t i, float v, std::size_t j, float w) {
        if (!any || v < vMin) {
            vMin = v;
            iMin = i;
        }
        if (!any || w > vMax) {
            vMax = w;
            iMax = j;
        }
        any = true;
    };
    auto scan = [&](std::size_t a, std::size_t b) {
        for (std::size_t i = a; i < b; ++i) {
            const float v = value(channel, i);
            if (std::isfinite(v))
                take(i, v, i, v);
        }
    };
    const std::size_t h = historyPoints();
    hi = std::min(hi, size());
    if (lo >= hi)
        return false;
    if (lo < h) {
        scan(lo, std::min(hi, h));
        lo = h;
    }
    if (lo >= hi)
        return any;
    // Window part: sequence numbers of logical indices lo..hi-1.
    const std::uint64_t first = m_appended - m_size; // sequence of logical index h
    std::uint64_t s = first + (lo - h);
    const std::uint64_t end = first + (hi - h);
    auto index = [&](std::uint64_t seq) { return h + static_cast<std::size_t>(seq - first); };
    while (s < end) {
        const std::uint64_t blockEnd = (s / kBlock + 1) * kBlock;
        if (s % kBlock == 0 && blockEnd <= end) { // a whole block inside the range
            const BlockStat &b = block(s, channel);
            if (b.sMin != ~0ull)
                take(index(b.sMin), b.vMin, index(b.sMax), b.vMax);
            s = blockEnd;
        } else { // part of a block: a straight scan of the column, then one take()
            const std::uint64_t stop = std::min(blockEnd, end);
            const float *column = m_values.data() + static_cast<std::size_t>(channel) * m_capacity;
            // At most two contiguous pieces of the ring (it may wrap inside the range).
            while (s < stop) {
                const std::size_t p = physical(static_cast<std::size_t>(s - first));
                const std::size_t n =
                    static_cast<std::size_t>(std::min<std::uint64_t>(stop - s, m_capacity - p));
                std::size_t a = 0, b = 0;
                float partMin = 0.0f, partMax = 0.0f;
                if (spanMinMax(column + p, n, a, partMin, b, partMax))
                    take(index(s + a), partMin, index(s + b), partMax);
                s += n;
            }
        }
    }
    return any;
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
