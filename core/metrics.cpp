#include "core/metrics.h"

#include "core/sample.h"

#include <algorithm>

namespace riasmc {

MetricsAccumulator::MetricsAccumulator(double samplePeriod, double tStart, double minStep)
    : m_ts(samplePeriod), m_tStart(tStart), m_minStep(minStep)
{
}

void MetricsAccumulator::reset()
{
    *this = MetricsAccumulator(m_ts, m_tStart, m_minStep);
}

void MetricsAccumulator::add(const Sample &s)
{
    if (s.t + 1e-12 < m_tStart)
        return;
    if (!std::isfinite(s.y) || !std::isfinite(s.u) || (s.flags & kFlagNonFinite)) {
        ++m_nonFinite;
        return;
    }
    const double err = s.y - s.yRef;
    ++m_n;
    m_sumSq += err * err;
    m_sumAbs += std::abs(err);
    if (m_haveU) {
        m_tv += std::abs(s.u - m_uPrev);
        m_uMin = std::min(m_uMin, s.u);
        m_uMax = std::max(m_uMax, s.u);
    } else {
        m_uMin = m_uMax = s.u;
    }
    m_uPrev = s.u;
    m_haveU = true;

    // Segments.
    if (!m_inSegment || s.yRef != m_refPrev) {
        if (m_inSegment)
            closeSegment();
        m_inSegment = true;
        m_segStart = s.t;
        m_segStep = (m_n == 1 ? s.yRef - s.y : s.yRef - m_refPrev);
        // The first segment is a step only when y starts away from y* (not a regulation).
        if (m_n == 1 && std::abs(m_segStep) <= 0.1 * std::abs(s.yRef))
            m_segStep = 0.0;
        m_segPeak = 0.0;
        m_everOutside = false;
        m_lastOutside = s.t;
    }
    m_refPrev = s.yRef;
    if (std::abs(m_segStep) >= m_minStep) {
        const double sign = m_segStep > 0 ? 1.0 : -1.0;
        m_segPeak = std::max(m_segPeak, err * sign);
        m_outsideNow = std::abs(err) > 0.02 * std::abs(m_segStep);
        if (m_outsideNow) {
            m_everOutside = true;
            m_lastOutside = s.t;
        }
    }
}

void MetricsAccumulator::closeSegment()
{
    if (!m_inSegment || std::abs(m_segStep) < m_minStep)
        return;
    ++m_segments;
    m_maxOvershoot = std::max(m_maxOvershoot, m_segPeak / std::abs(m_segStep));
    if (m_outsideNow)
        m_unsettled = true;
    else
        m_maxSettle =
            std::max(m_maxSettle, m_everOutside ? m_lastOutside + m_ts - m_segStart : 0.0);
}

Metrics MetricsAccumulator::result() const
{
    Metrics m;
    m.samples = m_n;
    m.nonFinite = m_nonFinite;
    if (m_n > 0) {
        m.rmse = std::sqrt(m_sumSq / static_cast<double>(m_n));
        m.mad = m_sumAbs / static_cast<double>(m_n);
        m.iae = m_sumAbs * m_ts;
        m.uMin = m_uMin;
        m.uMax = m_uMax;
    }
    m.totalVariationU = m_tv;
    // Close the open segment on a copy so that result() can be called at any time.
    MetricsAccumulator copy = *this;
    copy.closeSegment();
    m.segments = copy.m_segments;
    if (copy.m_segments > 0) { // else no set-point step: both stay NaN
        m.maxOvershootPct = 100.0 * copy.m_maxOvershoot;
        m.settlingTime =
            copy.m_unsettled ? std::numeric_limits<double>::quiet_NaN() : copy.m_maxSettle;
    }
    return m;
}

} // namespace riasmc
