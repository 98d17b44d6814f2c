#include "core/adaptation_health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace riasmc {

namespace {

constexpr const char *kColumnNames[AdaptationHealth::kColumns] = {
    "health_update", "health_excitation", "health_variation", "health_drift",
    "health_sigma",  "health_rcond",      "health_warning"};

bool positive(double v)
{
    return std::isfinite(v) && v > 0.0;
}

double fmin(double a, double b)
{
    return std::isnan(a) ? b : (std::isnan(b) ? a : std::min(a, b));
}
double fmax(double a, double b)
{
    return std::isnan(a) ? b : (std::isnan(b) ? a : std::max(a, b));
}

} // namespace

HealthSettings healthSettingsFor(double samplePeriod)
{
    HealthSettings s;
    s.samplePeriod = samplePeriod;
    s.windowSeconds = std::max(2.0, 40.0 * samplePeriod);
    s.starveSeconds = std::max(8.0, 160.0 * samplePeriod);
    return s;
}

const char *healthSettingsError(const HealthSettings &s)
{
    if (!positive(s.samplePeriod))
        return "health: the sample period must be > 0 s";
    if (!positive(s.windowSeconds) || s.windowSeconds < AdaptationHealth::kBlocks * s.samplePeriod)
        return "health: the window must be > 0 s and hold at least 20 samples";
    if (!positive(s.starveSeconds) || s.starveSeconds < s.windowSeconds)
        return "health: the starving time must be at least the window";
    if (!(s.minVariation >= 0.0 && s.minVariation < 1.0))
        return "health: the variation threshold must be in [0, 1)";
    if (!positive(s.maxDrift) || !positive(s.maxSigmaGrowth))
        return "health: the drift and sigma growth thresholds must be > 0";
    if (!(s.minRcond >= 0.0 && s.minRcond < 1.0))
        return "health: the rcond threshold must be in [0, 1)";
    return nullptr;
}

AdaptationHealth::AdaptationHealth(const HealthSettings &settings) : m_settings(settings)
{
    if (const char *why = healthSettingsError(settings))
        throw std::invalid_argument(why);
    m_blockLength =
        std::max(1L, std::lround(settings.windowSeconds / (kBlocks * settings.samplePeriod)));
    reset();
}

const char *AdaptationHealth::columnName(int i) const
{
    return i >= 0 && i < kColumns ? kColumnNames[i] : "";
}

void AdaptationHealth::reset()
{
    m_n = m_nb = m_na = 0;
    std::fill(std::begin(m_yHist), std::end(m_yHist), 0.0);
    std::fill(std::begin(m_uHist), std::end(m_uHist), 0.0);
    for (Block &b : m_blocks)
        b = Block{};
    m_open = 0;
    m_closed = 0;
    m_update = m_excitation = m_variation = m_drift = m_sigmaGrowth = m_rcond = kNaN;
    m_warnings = 0;
    m_lowSince = -1.0;
    m_samples = m_updates = m_windows = 0;
    m_minExcitation = m_minVariation = m_maxDrift = m_maxSigma = m_minRcond = kNaN;
    std::fill(std::begin(m_variationBins), std::end(m_variationBins), 0L);
    std::fill(std::begin(m_raised), std::end(m_raised), 0L);
    std::fill(std::begin(m_first), std::end(m_first), -1.0);
    m_textHead = m_textCount = 0;
}

const char *AdaptationHealth::observe(Sample &sample)
{
    const bool estimator =
        sample.nb > 0 && sample.na > 0 && sample.nb <= kMaxOrder && sample.na <= kMaxOrder;
    if (!estimator) {
        m_update = m_excitation = m_variation = m_drift = m_sigmaGrowth = m_rcond = kNaN;
    } else {
        if (sample.nb != m_nb || sample.na != m_na) {
            const int textCount = m_textCount, textHead = m_textHead;
            if (m_n > 0)
                reset(); // new orders: a new estimator (the controller was reset)
            m_textCount = textCount;
            m_textHead = textHead;
            m_nb = sample.nb;
            m_na = sample.na;
            m_n = m_nb + m_na;
        }
        // phi(k) from the inputs and measurements before this sample (eq. 9).
        double phi[kMaxTheta];
        for (int i = 0; i < m_nb; ++i)
            phi[i] = m_uHist[i];
        for (int j = 0; j < m_na; ++j)
            phi[m_nb + j] = -m_yHist[j];
        Block &b = m_blocks[m_open];
        for (int i = 0; i < m_n; ++i) {
            b.sum[i] += phi[i];
            for (int j = i; j < m_n; ++j)
                b.m[i][j] += phi[i] * phi[j];
        }
        ++b.samples;
        ++m_samples;
        if (sample.lambda > 0.0) {
            ++b.updates;
            ++m_updates;
        }
        if (sample.flags & kFlagWeightsHeld)
            ++b.held;
        if (std::isfinite(sample.rcond)) {
            b.minRcond = fmin(b.minRcond, sample.rcond);
            m_minRcond = fmin(m_minRcond, sample.rcond);
        }
        for (int i = kMaxOrder - 1; i > 0; --i) {
            m_yHist[i] = m_yHist[i - 1];
            m_uHist[i] = m_uHist[i - 1];
        }
        m_yHist[0] = sample.y;
        m_uHist[0] = sample.u;
        if (b.samples >= m_blockLength)
            closeBlock(sample);
    }

    const double values[kColumns] = {m_update,
                                     m_excitation,
                                     m_variation,
                                     m_drift,
                                     m_sigmaGrowth,
                                     m_rcond,
                                     estimator ? double(m_warnings) : kNaN};
    for (int i = 0; i < kColumns && sample.nExtra < kMaxExtra; ++i)
        sample.extra[sample.nExtra++] = values[i];

    if (m_textCount == 0)
        return nullptr;
    std::snprintf(m_out, sizeof m_out, "%s", m_texts[m_textHead]);
    m_textHead = (m_textHead + 1) % kTexts;
    --m_textCount;
    return m_out;
}

void AdaptationHealth::closeBlock(const Sample &sample)
{
    Block &closing = m_blocks[m_open];
    for (int i = 0; i < m_n; ++i)
        closing.theta[i] = sample.theta[i];
    closing.sigma = sample.sigmaHat;
    ++m_closed;
    const int ring = kBlocks + 1;
    const int oldest = (m_open + 1) % ring; // the block before the window: its end starts it
    if (m_closed > kBlocks) {
        // The window: the kBlocks blocks ending with the one just closed.
        double m[kMaxTheta][kMaxTheta] = {};
        double sum[kMaxTheta] = {};
        long samples = 0, updates = 0, held = 0;
        double minRcond = kNaN;
        for (int w = 0; w < kBlocks; ++w) {
            const Block &b = m_blocks[(m_open + ring - w) % ring];
            samples += b.samples;
            updates += b.updates;
            held += b.held;
            minRcond = fmin(minRcond, b.minRcond);
            for (int i = 0; i < m_n; ++i) {
                sum[i] += b.sum[i];
                for (int j = i; j < m_n; ++j)
                    m[i][j] += b.m[i][j];
            }
        }
        // The variation: each component's variance against its mean square.
        double variation = 0.0;
        for (int i = 0; i < m_n; ++i) {
            const double mean = sum[i] / double(samples), meanSquare = m[i][i] / double(samples);
            variation += meanSquare > 0.0
                             ? std::clamp((meanSquare - mean * mean) / meanSquare, 0.0, 1.0)
                             : 0.0;
        }
        m_variation = variation / m_n;
        // Normalised by the diagonal: a correlation-like matrix, free of the units.
        double scale[kMaxTheta];
        bool dead = false;
        for (int i = 0; i < m_n; ++i) {
            dead = dead || !(m[i][i] > 0.0) || !std::isfinite(m[i][i]);
            scale[i] = dead ? 0.0 : 1.0 / std::sqrt(m[i][i]);
        }
        if (dead) {
            m_excitation = 0.0; // a component of phi was zero all window
        } else {
            for (int i = 0; i < m_n; ++i)
                for (int j = i; j < m_n; ++j)
                    m[i][j] *= scale[i] * scale[j];
            m_excitation = std::max(0.0, smallestEigenvalue(m, m_n));
        }
        m_update = samples > 0 ? double(updates) / double(samples) : kNaN;
        const double window = double(samples) * m_settings.samplePeriod;
        const Block &start = m_blocks[oldest];
        double d2 = 0.0, n2 = 0.0;
        for (int i = 0; i < m_n; ++i) {
            const double d = closing.theta[i] - start.theta[i];
            d2 += d * d;
            n2 += closing.theta[i] * closing.theta[i];
        }
        const double norm = n2 > 0.0 ? std::sqrt(n2) : 1.0;
        m_drift = std::sqrt(d2) / (norm * window);
        m_sigmaGrowth = (closing.sigma - start.sigma) / window;
        const double rmsY = std::sqrt(m[m_nb][m_nb] / double(samples));
        m_sigmaRelative = rmsY > 0.0 ? (closing.sigma - start.sigma) / rmsY : 0.0;
        m_rcond = minRcond;
        judge(sample.t);
        // The placement's warning needs the held count of the window, judged here.
        const bool nearSingular =
            held > 0 || (std::isfinite(minRcond) && minRcond < m_settings.minRcond);
        raise(kHealthPlacement, nearSingular, sample.t);
    }
    // Open the next block (the oldest, whose end was the window's start).
    m_open = oldest;
    Block &next = m_blocks[m_open];
    next.samples = next.updates = next.held = 0;
    next.minRcond = kNaN;
    for (int i = 0; i < m_n; ++i) {
        next.sum[i] = 0.0;
        for (int j = i; j < m_n; ++j)
            next.m[i][j] = 0.0;
    }
}

void AdaptationHealth::judge(double t)
{
    ++m_windows;
    m_minExcitation = fmin(m_minExcitation, m_excitation);
    m_minVariation = fmin(m_minVariation, m_variation);
    m_maxDrift = fmax(m_maxDrift, m_drift);
    m_maxSigma = fmax(m_maxSigma, m_sigmaGrowth);
    const double lg = m_variation > 0.0 ? std::log10(m_variation) : -16.0;
    const int bin = std::clamp(int((lg + 16.0) / 16.0 * kBins), 0, kBins - 1);
    ++m_variationBins[bin];

    const double window = double(kBlocks * m_blockLength) * m_settings.samplePeriod;
    const bool low = !(m_variation >= m_settings.minVariation);
    if (!low)
        m_lowSince = -1.0;
    else if (m_lowSince < 0.0)
        m_lowSince = std::max(0.0, t - window); // the window was low all through
    const bool starved = (m_warnings & kHealthStarved)
                             ? !(m_variation >= 2.0 * m_settings.minVariation)
                             : low && t - m_lowSince >= m_settings.starveSeconds - 1e-9;
    raise(kHealthStarved, starved, t);

    const bool drifting =
        (m_warnings & kHealthDrifting)
            ? (m_drift > 0.5 * m_settings.maxDrift ||
               m_sigmaRelative > 0.5 * m_settings.maxSigmaGrowth)
            : (m_drift > m_settings.maxDrift || m_sigmaRelative > m_settings.maxSigmaGrowth);
    raise(kHealthDrifting, drifting && m_windows > kBlocks, t);
}

void AdaptationHealth::raise(std::uint32_t bit, bool on, double t)
{
    const bool was = (m_warnings & bit) != 0;
    if (on == was)
        return;
    const int which = bit == kHealthStarved ? 0 : bit == kHealthDrifting ? 1 : 2;
    if (on) {
        m_warnings |= bit;
        if (m_raised[which]++ == 0)
            m_first[which] = t;
    } else {
        m_warnings &= ~bit;
    }
    if (m_textCount == kTexts)
        return; // four changes in one block: the columns still say it
    char *text = m_texts[(m_textHead + m_textCount++) % kTexts];
    const std::size_t size = sizeof m_texts[0];
    const HealthSettings &s = m_settings;
    const double window = double(kBlocks * m_blockLength) * s.samplePeriod;
    if (bit == kHealthStarved && on)
        std::snprintf(text, size,
                      "health warning: starved: no excitation for %.3g s (variation %.2g < "
                      "%.2g): theta-hat %s",
                      t - m_lowSince, m_variation, s.minVariation,
                      m_update < 0.01 ? "frozen" : "adapting on noise");
    else if (bit == kHealthStarved)
        std::snprintf(text, size, "health: excitation back (variation %.2g): no longer starved",
                      m_variation);
    else if (bit == kHealthDrifting && on)
        std::snprintf(text, size,
                      "health warning: drifting: theta-hat moves %.3g /s (limit %.3g), sigma-hat "
                      "grew %.3g x the RMS of y in %.3g s (limit %.3g)",
                      m_drift, s.maxDrift, m_sigmaRelative, window, s.maxSigmaGrowth);
    else if (bit == kHealthDrifting)
        std::snprintf(text, size, "health: theta-hat and sigma-hat settled: no longer drifting");
    else if (on)
        std::snprintf(text, size,
                      "health warning: placement near singular: rcond %.2g (limit %.2g)%s", m_rcond,
                      s.minRcond,
                      std::isnan(m_rcond) ? ""
                                          : ": B-hat and A-hat(1-z^-1) nearly "
                                            "share a root");
    else
        std::snprintf(text, size, "health: placement well conditioned again (rcond %.2g)", m_rcond);
}

HealthSummary AdaptationHealth::summary() const
{
    HealthSummary s;
    s.windows = m_windows;
    s.updateShare = m_samples > 0 ? double(m_updates) / double(m_samples) : kNaN;
    s.minExcitation = m_minExcitation;
    s.minVariation = m_minVariation;
    s.maxDrift = m_maxDrift;
    s.maxSigmaGrowth = m_maxSigma;
    s.minRcond = m_minRcond;
    long seen = 0;
    for (int i = 0; i < kBins && m_windows > 0; ++i) {
        seen += m_variationBins[i];
        if (2 * seen >= m_windows) {
            s.medianVariation = std::pow(10.0, -16.0 + (i + 0.5) * 16.0 / kBins);
            break;
        }
    }
    for (int i = 0; i < 3; ++i) {
        s.warnings[i] = m_raised[i];
        s.firstWarning[i] = m_first[i];
    }
    return s;
}

double smallestEigenvalue(const double (&in)[kMaxTheta][kMaxTheta], int n)
{
    double a[kMaxTheta][kMaxTheta];
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j)
            a[i][j] = a[j][i] = in[i][j];
    double scale = 0.0;
    for (int i = 0; i < n; ++i)
        scale += std::abs(a[i][i]);
    for (int sweep = 0; sweep < 50; ++sweep) {
        double off = 0.0;
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j)
                off += a[i][j] * a[i][j];
        if (!(off > 1e-30 * scale * scale))
            break;
        for (int p = 0; p < n; ++p) {
            for (int q = p + 1; q < n; ++q) {
                if (a[p][q] == 0.0)
                    continue;
                const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                const double t = (theta >= 0.0 ? 1.0 : -1.0) /
                                 (std::abs(theta) + std::sqrt(theta * theta + 1.0));
                const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; ++k) {
                    const double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; ++k) {
                    const double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    double lo = a[0][0];
    for (int i = 1; i < n; ++i)
        lo = std::min(lo, a[i][i]);
    return lo;
}

} // namespace riasmc
