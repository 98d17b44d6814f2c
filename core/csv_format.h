#pragma once
// The run CSV (riasmc-algorithm.md, "Recorded columns"): one row per step k,
//
//   k, t, y_ref, y, u, e, lambda, sigma_hat, zeta_hat, chi, s, b1..b<nb>, a1..a<na>,
//   p0..p<np-1>, q0..q<nq-1>, R, flags, <plant/device columns>, <timing columns>
//
// Numbers are written in the shortest form that reads back to the same double
// (std::to_chars); NaN as "nan". flags is a '|'-separated list of flag names (empty when
// nothing happened). Header lines starting with '#' come first (metadata), then the
// column names.
//
// Threading: appendCsvRow() does not allocate while the string has 2 kB of spare capacity.

#include "core/sample.h"

#include <cstdint>
#include <string>
#include <vector>

namespace riasmc {

struct CsvLayout
{
    int nb = 0, na = 0, np = 0, nq = 0;
    std::vector<std::string> extraNames; ///< plant / device columns
    bool timing = false;                 ///< append wake_latency_us, compute_us
};

/// Layout from a first sample (its nb, na, np, nq, nExtra) and the extra names.
CsvLayout layoutFor(const Sample &first, std::vector<std::string> extraNames, bool timing);

std::string csvHeader(const CsvLayout &layout);
/// Appends one row (with a trailing '\n').
void appendCsvRow(std::string &out, const Sample &sample, const CsvLayout &layout);
/// "weights_held|clamped"
std::string flagsText(std::uint32_t flags);
/// Inverse of flagsText (unknown names ignored).
std::uint32_t parseFlags(const std::string &text);
/// Appends the shortest round-trip form of v.
void appendNumber(std::string &out, double v);

} // namespace riasmc
