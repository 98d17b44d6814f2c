#pragma once
// Identification of the ARX model the RIASMC controller starts from (paper Section VI-C;
// docs/plant-models.md, "Initial estimate by identification"), PRBS excitation of the simulated SMA
// rig, and the reader of recorded u, y files. Qt-free.
//
// Model (the controller's convention, docs/algorithm.md):
//   y(k) = phi(k)^T theta,  phi(k) = [u(k-1) .. u(k-nb), -y(k-1) .. -y(k-na)],
//   theta = [b1 .. bnb, a1 .. ana],  A = 1 + a1 z^-1 + .., B = b1 + b2 z^-1 + ..
// used for k = n0 .. N-1, n0 = max(na, nb) (no made-up history before the data).
//
// Recursive least squares (the paper's):
//   theta(k) = theta(k-1) + P(k-1) phi (y - phi^T theta(k-1)) / (1 + phi^T P(k-1) phi)
//   P(k)     = P(k-1) - P(k-1) phi phi^T P(k-1) / (1 + phi^T P(k-1) phi)
// (with a forgetting factor lambda < 1 both P updates are divided by lambda; lambda = 1 is the
// paper's form). P(0) = p0 I, theta(0) given (default zero).
// Batch least squares: theta = argmin sum (y(k) - phi(k)^T theta)^2 (column-pivoting QR); a
// rank-deficient regressor matrix (no persistent excitation) is refused.
//
// Operating point: with removeMeans, u - mean(u) and y - mean(y) are identified, so theta
// describes the deviations around the operating point (u0, y0) = the means. The RIASMC
// controller works on absolute signals; its unmodeled-dynamics estimate zeta^ (eq. 17) then
// absorbs the constant y0 A(1) - u0 B(1). Without removeMeans the same constant is forced
// into theta (biasing it), which is why the option exists.
//
// Fit report: one-step prediction RMSE (measured y in phi), free-run simulation RMSE (the
// model driven by u alone, started from the measured y(0..n0-1)), both over k = n0 .. N-1 and
// in the units of y; the roots in z of z^na A(z^-1) (poles) and of z^(nb-1) B(z^-1) (zeros;
// leading zero coefficients of B, i.e. extra delay, are dropped).
//
// Threading: everything here allocates; none of it is real-time safe. Off the loop only.

#include "core/sma_plant.h"

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

namespace riasmc {

struct ArxFit
{
    int na = 0, nb = 0;
    std::vector<double> theta;               ///< [b1..bnb, a1..ana]
    double predictionRmse = 0.0;             ///< one-step-ahead
    double simulationRmse = 0.0;             ///< free run
    std::vector<std::complex<double>> poles; ///< roots of z^na A(z^-1)
    std::vector<std::complex<double>> zeros; ///< roots of z^(nb-1) B(z^-1)
    int samplesUsed = 0;                     ///< N - n0
    bool meansRemoved = false;
    double uMean = 0.0, yMean = 0.0; ///< operating point (0 if not removed)
};

struct RlsOptions
{
    double p0 = 1e6;            ///< P(0) = p0 I, > 0
    double forgetting = 1.0;    ///< lambda in (0, 1]
    std::vector<double> theta0; ///< empty = zeros; else nb + na values
};

struct IdentificationOptions
{
    int na = 2, nb = 2; ///< 1 .. kMaxOrder (6)
    bool removeMeans = false;
    RlsOptions rls;
};

/// The result of identify(): both estimators on the same data.
struct IdentificationResult
{
    ArxFit rls;
    ArxFit batch;
};

/// Batch least squares. False (and *error) on bad orders, mismatched or too short data, or a
/// rank-deficient regressor matrix.
bool identifyArxBatch(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                      std::vector<double> &theta, std::string *error);
/// Recursive least squares over the whole record; theta is the final estimate.
bool identifyArxRls(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                    const RlsOptions &options, std::vector<double> &theta, std::string *error);
/// Fit report of a given theta on data (u, y) (already centred if the means were removed).
bool evaluateArxFit(const std::vector<double> &u, const std::vector<double> &y, int na, int nb,
                    const std::vector<double> &theta, ArxFit &fit, std::string *error);
/// RLS and batch LS with their fit reports (the CLI `identify` command's engine).
bool identifyArx(const std::vector<double> &u, const std::vector<double> &y,
                 const IdentificationOptions &options, IdentificationResult &result,
                 std::string *error);

/// A pseudo-random binary sequence of +-1, `count` samples, holding each bit for
/// switchSamples samples. Bits from a 31-bit maximal-length LFSR (x^31 + x^28 + 1) whose
/// start state is a hash (splitmix64) of the seed, so every seed gives a dense, non-zero state.
std::vector<double> prbsSequence(int count, int switchSamples, std::uint64_t seed);

/// PRBS current around a bias for the simulated rig.
struct SmaExcitation
{
    double bias = 0.34;            ///< A
    double amplitude = 0.02;       ///< A, u = bias +- amplitude
    double warmUp = 60.0;          ///< s at the bias current before recording
    double duration = 60.0;        ///< s recorded
    double switchingPeriod = 0.25; ///< s per PRBS bit
    std::uint64_t seed = 7;
};

/// Runs a SmaPlant (params) at the bias for warmUp, then applies the PRBS for duration and
/// returns the records u(k) (applied current, A) and y(k) (measured displacement, m), one per
/// sample, u(k) applied after y(k) was measured. False (and *error) on invalid settings.
bool exciteSmaPlant(const SmaParams &params, const SmaExcitation &excitation,
                    std::vector<double> &u, std::vector<double> &y, std::string *error);

/// Reads u and y from a CSV file. The first non-empty, non-'#' line is a header naming the
/// columns "u" and "y" (any order, case-insensitive, other columns ignored: a recorded run
/// works as it is). A file whose first line is data (every field a number) is refused unless
/// both columns are given by number (the overload below). Fields may be double-quoted. Errors
/// name the line and the column (1-based): missing column, extra field (more fields than the
/// header), text in a number, empty file, a directory, a line longer than 1 MiB (a line's
/// memory is bounded: /dev/zero is refused at once).
bool readUyCsv(const std::string &path, std::vector<double> &u, std::vector<double> &y,
               std::string *error);
/// The same with other columns: uColumn and yColumn name header columns (case-insensitive);
/// a positive integer that names no column is a 1-based column number (the only way to pick
/// columns of a file without a header). Errors as above.
bool readUyCsv(const std::string &path, const std::string &uColumn, const std::string &yColumn,
               std::vector<double> &u, std::vector<double> &y, std::string *error);

} // namespace riasmc
