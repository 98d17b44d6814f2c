#pragma once
// Run metrics (docs/plant-models.md, "The scenarios of the SMA presets"), accumulated sample by
// sample so that the GUI's live figures and the CLI's final ones come from the same code:
//
//   RMSE = sqrt(mean((y - y*)^2)),  MAD = mean(|y - y*|),  IAE = sum |y - y*| Ts,
//   peak error = max |y - y*|,  total variation of u = sum |u(k) - u(k-1)|.
// Every figure is O(1) memory: the accumulator's size does not depend on the run's length.
//
// Step analysis: every change of y* starts a segment, with step size
// h = y*_new - y*_old (the first segment steps from y(first) to y*(first)).
//   overshoot of a segment = max(0, max over the segment of (y - y*_new) sign(h)) / |h|;
//   settling time of a segment = time from the segment start until |y - y*| stays within
//   2 % of |h| to the end of the segment (unsettled if it is outside at the segment's end).
// Overshoot and settling apply to set-point steps only: a segment started by a change of y*,
// or the first segment when y(first) is more than 10 % of |y*(first)| away from y*(first)
// (a start that is already at the set point, as in a regulation run, is no step). The run's
// maximum overshoot is the largest over the step segments (in percent); its settling time
// is the largest over them, or NaN if any never settled. Segments whose |h| is below
// minStep are ignored for both. A run without a set-point step has no overshoot and no
// settling time: both NaN (null in JSON, "—" on screen), and segments = 0.
//
// Threading: add() is real-time safe.

#include <cmath>
#include <limits>

namespace riasmc {

struct Sample;

struct Metrics
{
    long samples = 0;
    double rmse = std::numeric_limits<double>::quiet_NaN();
    double mad = std::numeric_limits<double>::quiet_NaN();
    double iae = 0.0;
    double peakError = std::numeric_limits<double>::quiet_NaN(); ///< max |y - y*|
    /// NaN when the run has no set-point step (segments == 0)
    double maxOvershootPct = std::numeric_limits<double>::quiet_NaN();
    /// s; NaN: not settled, or no set-point step (segments == 0)
    double settlingTime = std::numeric_limits<double>::quiet_NaN();
    int segments = 0; ///< set-point steps analysed
    double totalVariationU = 0.0;
    double uMin = std::numeric_limits<double>::quiet_NaN();
    double uMax = std::numeric_limits<double>::quiet_NaN();
    long nonFinite =
        0; ///< samples whose y or u was NaN/Inf, or whose controller state was (flag non_finite)
};

class MetricsAccumulator
{
public:
    /// Samples before tStart are ignored (e.g. the adaptation transient); Ts for the IAE.
    explicit MetricsAccumulator(double samplePeriod = 1.0, double tStart = 0.0,
                                double minStep = 1e-12);
    void add(const Sample &sample);
    Metrics result() const;
    void reset();

private:
    void closeSegment();
    double m_ts, m_tStart, m_minStep;
    long m_n = 0;
    double m_sumSq = 0.0, m_sumAbs = 0.0, m_peak = 0.0;
    double m_tv = 0.0, m_uPrev = 0.0;
    bool m_haveU = false;
    double m_uMin = 0.0, m_uMax = 0.0;
    long m_nonFinite = 0;
    // current segment
    bool m_inSegment = false;
    double m_refPrev = 0.0, m_segStart = 0.0, m_segStep = 0.0, m_segPeak = 0.0;
    double m_lastOutside = 0.0;
    bool m_everOutside = false, m_outsideNow = false;
    // completed segments
    int m_segments = 0;
    double m_maxOvershoot = 0.0, m_maxSettle = 0.0;
    bool m_unsettled = false;
};

} // namespace riasmc
