#include "core/paired_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace riasmc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// P(Z >= z) of the standard normal.
double normalUpper(double z)
{
    return 0.5 * std::erfc(z / std::sqrt(2.0));
}

} // namespace

double quantileOf(std::vector<double> v, double q)
{
    if (v.empty())
        return kNaN;
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

Interval bootstrapMedianInterval(const std::vector<double> &values, double level, int resamples,
                                 std::uint64_t seed)
{
    if (values.empty())
        return {kNaN, kNaN};
    std::mt19937_64 rng(seed);
    const std::size_t n = values.size();
    std::vector<double> medians, draw(n);
    medians.reserve(static_cast<std::size_t>(resamples));
    for (int b = 0; b < resamples; ++b) {
        for (std::size_t i = 0; i < n; ++i)
            draw[i] = values[static_cast<std::size_t>(rng() % n)]; // n << 2^64: bias negligible
        medians.push_back(quantileOf(draw, 0.5));
    }
    const double tail = (1.0 - level) / 2.0;
    return {quantileOf(medians, tail), quantileOf(medians, 1.0 - tail)};
}

double wilcoxonSignedRankP(const std::vector<double> &differences)
{
    std::vector<double> d;
    for (double x : differences)
        if (x != 0.0 && !std::isnan(x))
            d.push_back(x);
    const std::size_t n = d.size();
    if (n == 0)
        return 1.0;
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return std::abs(d[a]) < std::abs(d[b]); });
    // Average ranks of equal |d|, and the tie correction sum(t^3 - t).
    std::vector<double> rank(n);
    double tieSum = 0.0;
    bool ties = false;
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j + 1 < n && std::abs(d[order[j + 1]]) == std::abs(d[order[i]]))
            ++j;
        const double r = (static_cast<double>(i) + static_cast<double>(j)) / 2.0 + 1.0;
        for (std::size_t k = i; k <= j; ++k)
            rank[order[k]] = r;
        const double t = static_cast<double>(j - i + 1);
        if (t > 1) {
            ties = true;
            tieSum += t * t * t - t;
        }
        i = j + 1;
    }
    double wPlus = 0.0;
    for (std::size_t i = 0; i < n; ++i)
        if (d[i] > 0)
            wPlus += rank[i];
    const double nn = static_cast<double>(n);
    const double mean = nn * (nn + 1.0) / 4.0;
    const bool zeros = n < differences.size();
    if (n <= 50 && !ties && !zeros) {
        // Exact: the number of subsets of {1..n} with each rank sum.
        const int total = static_cast<int>(n * (n + 1) / 2);
        std::vector<double> count(static_cast<std::size_t>(total) + 1, 0.0);
        count[0] = 1.0;
        for (int r = 1; r <= static_cast<int>(n); ++r)
            for (int s = total; s >= r; --s)
                count[static_cast<std::size_t>(s)] += count[static_cast<std::size_t>(s - r)];
        const double all = std::ldexp(1.0, static_cast<int>(n));
        const int w = static_cast<int>(std::lround(wPlus));
        double lower = 0.0, upper = 0.0;
        for (int s = 0; s <= total; ++s) {
            if (s <= w)
                lower += count[static_cast<std::size_t>(s)];
            if (s >= w)
                upper += count[static_cast<std::size_t>(s)];
        }
        return std::min(1.0, 2.0 * std::min(lower, upper) / all);
    }
    const double var = nn * (nn + 1.0) * (2.0 * nn + 1.0) / 24.0 - tieSum / 48.0;
    if (!(var > 0.0))
        return 1.0;
    const double z = std::abs(wPlus - mean) / std::sqrt(var);
    return std::min(1.0, 2.0 * normalUpper(z));
}

PairedSummary pairedSummary(const std::vector<double> &candidate,
                            const std::vector<double> &reference)
{
    PairedSummary s;
    std::vector<double> ratio, logRatio;
    const std::size_t n = std::min(candidate.size(), reference.size());
    int wins = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double c = candidate[i], r = reference[i];
        const bool ok = std::isfinite(c) && std::isfinite(r) && c > 0.0 && r > 0.0;
        const double x = ok ? c / r : std::numeric_limits<double>::infinity();
        ratio.push_back(x);
        logRatio.push_back(ok ? std::log(x) : std::numeric_limits<double>::max());
        wins += x < 1.0 ? 1 : 0;
    }
    s.n = static_cast<int>(n);
    if (n == 0)
        return s;
    s.median = quantileOf(ratio, 0.5);
    s.p90 = quantileOf(ratio, 0.9);
    s.worst = *std::max_element(ratio.begin(), ratio.end());
    s.medianCi = bootstrapMedianInterval(ratio);
    s.winRate = static_cast<double>(wins) / static_cast<double>(n);
    s.pValue = wilcoxonSignedRankP(logRatio);
    return s;
}

} // namespace riasmc
