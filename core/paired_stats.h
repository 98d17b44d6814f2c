#pragma once
// Statistics of a paired comparison (issue: claims on a test set of seeds, not on one draw).
//
// A candidate and a reference run on the same (seed, plant) pairs; the ratios x_i =
// candidate_i / reference_i are summarised by their median, 90th percentile and worst (the
// largest), a bootstrap 95 % interval of the median (percentile method, a fixed seed: the same
// data give the same interval), the win rate (the share with x_i < 1) and the two-sided
// Wilcoxon signed-rank test of log x_i against 0 (Wilcoxon's treatment of zeros: dropped;
// the exact distribution for n <= 50 without ties or zeros, else the normal approximation
// with the tie correction and no continuity correction, as scipy.stats.wilcoxon does; SciPy
// 1.10 keeps the exact distribution with ties, where this takes the approximation).
//
// Threading: pure functions.

#include <cstdint>
#include <vector>

namespace riasmc {

/// The value at quantile q in [0, 1] of values, linear between order statistics (q = 1: the
/// largest, 0.5: the median); NaN for no values.
double quantileOf(std::vector<double> values, double q);

/// The bootstrap percentile interval of the median at level (e.g. 0.95), from `resamples`
/// resamples drawn with a generator seeded by seed; {NaN, NaN} for no values.
struct Interval
{
    double lo, hi;
};
Interval bootstrapMedianInterval(const std::vector<double> &values, double level = 0.95,
                                 int resamples = 2000, std::uint64_t seed = 1);

/// Two-sided p-value of the Wilcoxon signed-rank test that the differences are centred on 0;
/// 1 when no difference is non-zero.
double wilcoxonSignedRankP(const std::vector<double> &differences);

struct PairedSummary
{
    int n = 0;
    double median = 0, p90 = 0, worst = 0; ///< of the ratios
    Interval medianCi{0, 0};               ///< bootstrap 95 %
    double winRate = 0;                    ///< share of ratios < 1
    double pValue = 1;                     ///< Wilcoxon signed-rank on log(ratio)
};
/// The summary of candidate / reference over pairs (the vectors have the same length; a pair
/// with a non-finite or non-positive value counts as a loss with ratio +inf).
PairedSummary pairedSummary(const std::vector<double> &candidate,
                            const std::vector<double> &reference);

} // namespace riasmc
