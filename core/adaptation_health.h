#pragma once
// The adaptation's health: how well the dead-zone estimator (eqs. 12-17) and the pole
// placement (eq. 18) of a RIASMC run are doing, computed beside the loop from the samples the
// controller fills (Sample::lambda, theta, sigmaHat, rcond, y, u). It watches; it never acts on
// the output. Columns (docs/csv-format.md):
//
//   health_update      share of the window's samples in which the dead zone let the estimator
//                      update (lambda > 0), 0..1
//   health_excitation  smallest eigenvalue of the window's second-moment matrix of the
//                      regressor phi(k) = [u(k-1)..u(k-nb), -y(k-1)..-y(k-na)], normalised by
//                      its diagonal (so it does not depend on the units of u and y): 1 for
//                      regressor components that vary independently, 0 when phi stays on a
//                      line, 0..1. It tells which directions of theta the window can
//                      identify at all; sampled fast (the SMA rig at 200 Hz) neighbouring lags
//                      are nearly equal and it stays small even during a set-point step
//   health_variation   the share of the regressor's energy in its variation over the window:
//                      the mean over phi's components of var_i / mean(phi_i^2), 0..1; about
//                      (noise / level)^2 on a constant reference without disturbance, 1e-3 and
//                      more while a step, a load change or a disturbance moves the loop. The
//                      starving warning is judged on it
//   health_drift       theta's relative drift rate over the window, |theta(k) - theta(k-W)| /
//                      (|theta(k)| W), 1/s
//   health_sigma       sigma_hat's growth rate over the window, (sigma(k) - sigma(k-W)) / W,
//                      unit of y per s
//   health_rcond       reciprocal condition number (1-norm) of the Sylvester matrix of the
//                      last pole-placement solve; nan with fixed weights (no solve)
//   health_warning     the warnings in force, a sum of 1 (starved), 2 (drifting), 4 (placement
//                      near singular)
//
// The window is kBlocks blocks of windowSeconds / kBlocks; the figures are those of the last
// completed window and change at each block's end (every 0.1 s by default). Warnings, each
// an event when it is raised and when it clears:
//   starved   the variation below minVariation for starveSeconds
//   drifting  the drift rate above maxDrift, or sigma_hat grown within one window by more than
//             maxSigmaGrowth times the window's RMS of y (the dead zone swallowing the signal)
//   placement the solve's rcond below minRcond, or the weights held (kFlagWeightsHeld), in a
//             whole window
// Nothing is judged before the first window is complete, and drifting not in the first window
// (sigma_hat rises from sigma_hat(0) = 0 as the estimator starts). A controller without an
// estimator (nb = 0 in its samples: the FLC, the PID) gets nan columns and no warning.
//
// Threading: construct off the loop; observe() and reset() real-time safe (fixed-size
// state, no allocation, no locks, no I/O).

#include "core/sample.h"
#include "core/sample_monitor.h"

#include <cstdint>

namespace riasmc {

struct HealthSettings
{
    double samplePeriod = 0.005; ///< s, the loop's
    double windowSeconds = 2.0;  ///< s, the window of every figure
    double starveSeconds = 8.0;  ///< s of low excitation that make the estimator starved
    double minVariation = 5e-6;  ///< health_variation below this: no excitation
    double maxDrift = 1.0;       ///< 1/s, relative theta drift rate
    /// sigma_hat's growth over one window against the window's RMS of y
    double maxSigmaGrowth = 0.5;
    double minRcond = 1e-6; ///< the placement's rcond below this: near singular
};

/// The limits for a loop of this period: a window of max(2 s, 40 samples), starving after
/// max(8 s, 160 samples) (the Section V example counts time in samples), the rest as above.
HealthSettings healthSettingsFor(double samplePeriod);

/// Whether the settings are usable; the reason (naming the value) when not.
const char *healthSettingsError(const HealthSettings &s);

/// Bits of health_warning.
enum HealthWarning : std::uint32_t
{
    kHealthStarved = 1u << 0,
    kHealthDrifting = 1u << 1,
    kHealthPlacement = 1u << 2,
};

/// The run's health in a few figures (for --metrics), over the judged windows.
struct HealthSummary
{
    long windows = 0;              ///< windows judged
    double updateShare = kNaN;     ///< share of all samples with lambda > 0
    double minExcitation = kNaN;   ///< lowest windowed excitation
    double minVariation = kNaN;    ///< lowest windowed variation
    double medianVariation = kNaN; ///< of the judged windows (to the histogram's bin)
    double maxDrift = kNaN;        ///< 1/s, highest windowed drift rate
    double maxSigmaGrowth = kNaN;  ///< unit of y per s
    double minRcond = kNaN;        ///< lowest rcond of a solve (nan: none)
    long warnings[3] = {0, 0, 0};  ///< times each warning was raised (starved, drifting,
                                   ///< placement)
    double firstWarning[3] = {-1.0, -1.0, -1.0}; ///< s, when each was first raised, or -1
};

class AdaptationHealth final : public SampleMonitor
{
public:
    static constexpr int kBlocks = 20;
    static constexpr int kColumns = 7;

    /// Throws std::invalid_argument when the settings are invalid. Not RT safe.
    explicit AdaptationHealth(const HealthSettings &settings = HealthSettings{});

    int columnCount() const override { return kColumns; }
    const char *columnName(int i) const override;
    const char *observe(Sample &sample) override;
    /// Back to the start of a run (RT safe).
    void reset();

    const HealthSettings &settings() const { return m_settings; }
    /// The figures of the last completed window (nan before the first).
    double updateShare() const { return m_update; }
    double excitation() const { return m_excitation; }
    double variation() const { return m_variation; }
    double drift() const { return m_drift; }
    double sigmaGrowth() const { return m_sigmaGrowth; }
    double rcond() const { return m_rcond; }
    std::uint32_t warnings() const { return m_warnings; }
    HealthSummary summary() const;

private:
    struct Block
    {
        long samples = 0, updates = 0, held = 0;
        double minRcond = kNaN;
        double m[kMaxTheta][kMaxTheta] = {}; ///< sum of phi phi^T (upper triangle)
        double sum[kMaxTheta] = {};          ///< sum of phi
        double theta[kMaxTheta] = {};        ///< theta at the block's end
        double sigma = 0.0;                  ///< sigma_hat at the block's end
    };
    void closeBlock(const Sample &sample);
    void judge(double t);
    void raise(std::uint32_t bit, bool on, double t);

    HealthSettings m_settings;
    long m_blockLength = 1;
    int m_n = 0, m_nb = 0, m_na = 0; ///< the regressor's length and the orders seen
    double m_yHist[kMaxOrder] = {}, m_uHist[kMaxOrder] = {};
    Block m_blocks[kBlocks + 1]; ///< a ring: kBlocks completed and one open
    int m_open = 0;              ///< index of the open block
    long m_closed = 0;           ///< blocks completed
    double m_variation = kNaN, m_sigmaRelative = 0.0;
    double m_update = kNaN, m_excitation = kNaN, m_drift = kNaN, m_sigmaGrowth = kNaN,
           m_rcond = kNaN;
    std::uint32_t m_warnings = 0;
    double m_lowSince = -1.0; ///< s, since when the excitation is low (-1: it is not)
    // Summary.
    long m_samples = 0, m_updates = 0, m_windows = 0;
    double m_minExcitation = kNaN, m_minVariation = kNaN, m_maxDrift = kNaN, m_maxSigma = kNaN,
           m_minRcond = kNaN;
    static constexpr int kBins = 64; ///< log10 variation bins over [-16, 0]
    long m_variationBins[kBins] = {};
    long m_raised[3] = {0, 0, 0};
    double m_first[3] = {-1.0, -1.0, -1.0};
    // Events waiting to be returned, one per observe().
    static constexpr int kTexts = 4;
    char m_texts[kTexts][200] = {};
    int m_textHead = 0, m_textCount = 0;
    char m_out[200] = {};
};

/// Smallest eigenvalue of the symmetric n x n matrix a (upper triangle read), n <= kMaxTheta,
/// by cyclic Jacobi rotations on a copy. RT safe.
double smallestEigenvalue(const double (&a)[kMaxTheta][kMaxTheta], int n);

} // namespace riasmc
