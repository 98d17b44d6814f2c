#pragma once
// Calibration of the simulated SMA rig (core/sma_plant.h) to recordings of a real one: the
// plant's physical parameters that make its free-run simulation, driven by the recorded
// current, reproduce the recorded displacement (output error, not one-step prediction).
//
//   cost(theta) = sum over recordings r of  mean_k (y_r(k) - y_sim,r(k; theta))^2 / var(y_r)
//
// y_sim is the plant without noise, quantisation or disturbances, started from the
// recording's initial state: at rest (the wire at the ambient temperature) when the recording
// starts with a rest period (u ~ 0 for restSeconds), else at an estimated initial temperature
// (one more parameter per recording). The search is NLopt's (app or test code drives
// fitSmaPlant()); the polish is Levenberg-Marquardt on the same residuals, and the 95 %
// intervals come from the Fisher information at the optimum, J^T J / s^2 per recording
// (s^2 the recording's residual variance), inverted: a parameter whose interval spans more
// than its bounds' width, or that lies in the (near-)null space of the information, is
// reported as not identifiable from these recordings.
//
// The calibration experiment (SmaExperiment) is a schedule of the current: steps between
// levels, then PRBS bits around operating points, always inside [0, maxCurrent].
//
// Threading: plain functions; fitSmaPlant() uses `jobs` worker threads of its own and polls
// `stop` (any thread may set it). Not real-time safe.

#include "core/sma_plant.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace riasmc {

/// A calibration experiment: a current schedule, open loop. The steps come first (each held
/// for its duration), then the PRBS segments (bias +- amplitude, one bit per bitSeconds, from
/// a seeded maximal-length sequence).
struct SmaExperiment
{
    struct Step
    {
        double current = 0.0;  ///< A
        double duration = 1.0; ///< s
    };
    struct Prbs
    {
        double bias = 0.3;       ///< A
        double amplitude = 0.03; ///< A
        double duration = 10.0;  ///< s
        double bitSeconds = 0.5; ///< s per bit
    };
    std::vector<Step> steps;
    std::vector<Prbs> prbs;
    std::uint64_t seed = 1;

    /// The shipped experiment (resources/presets/sma-calibration.json): 3 s rest, 0.40 A for
    /// 22 s (a contraction from cold), 0 A for 12 s (cooling through the band), 0.40 A for
    /// 8 s, a PRBS of 0.35 +- 0.05 A with 1 s bits for 15 s: 60 s in all.
    static SmaExperiment standard();
    /// The total length in s.
    double duration() const;
    /// The current at time t (s); 0 after the end. Real-time safe.
    double currentAt(double t) const;
    /// The refusal (naming the field, the value and what is valid) or nullopt: currents within
    /// [0, maxCurrent], durations > 0, bits >= one sample.
    std::optional<std::string> validate(double maxCurrent) const;
};

/// One fittable parameter of the SMA plant.
struct SmaCalibParam
{
    std::string key;  ///< the plant.* key (without "plant.") that run takes
    std::string name; ///< for reports: "convection h"
    std::string unit;
    double SmaParams::*member = nullptr;
    double lo = 0.0, hi = 0.0; ///< the search bounds
    bool byDefault = false;    ///< fitted unless --fit says otherwise
};

/// Every parameter calibrate can fit, with its bounds (those of the plant's parameter table
/// where it has one). The defaults: convection, resistance, the four transformation
/// temperatures, the load and the sensor zero; the ambient temperature is held (it shifts
/// every temperature of the model together with the transformation temperatures: the data
/// cannot tell them apart; see docs/calibration-guide.md).
const std::vector<SmaCalibParam> &smaCalibParams();
/// The parameter of a key (with or without "plant."), or nullptr.
const SmaCalibParam *findSmaCalibParam(const std::string &key);

/// One recording: the applied current and the measured displacement, sample by sample
/// (u(k) applied after y(k) was measured, as in a run CSV).
struct SmaRecording
{
    std::string name;
    std::vector<double> u, y;
    double samplePeriod = 0.005;
};

/// Why a recording cannot be used (naming it), or nullopt: fewer than 2 samples, a
/// non-finite value (the sample), a constant input, shorter than minSeconds.
std::optional<std::string> checkSmaRecording(const SmaRecording &r, double minSeconds);
/// The plant's slowest time constant (the thermal one, rho A_c c_p / (h pi d)) in s.
double smaSlowestTimeConstant(const SmaParams &params);
/// The first seconds of the recording during which u stays at (or below) 1 mA: its rest.
double smaRestSeconds(const SmaRecording &r);

/// The plant for a simulation: the scenario's disturbances and the sensor filter removed.
SmaParams smaDeterministic(SmaParams params);
/// The sensor's expected reading of a displacement x: E[quantise(x + noise)] + sensorZero for
/// the plant's noise_std and quant_bits (a noisy quantiser reads, on average, a little off x,
/// depending on where x lies between two levels; a fit to the raw x would take that bias
/// for a sensor zero); x + sensorZero without noise or quantisation.
double smaExpectedReading(const SmaParams &params, double x);
/// Free-run simulation: y_sim(k), the expected reading (smaExpectedReading) of the
/// deterministic plant driven by the recorded u (u(k) applied after y_sim(k)).
/// Returns false (y cleared) if params are invalid.
bool simulateSma(const SmaParams &params, const std::vector<double> &u, std::vector<double> &y);

/// Fit figures of one recording.
struct SmaFitFigures
{
    std::string name;
    double nrmse = 0.0;       ///< rms(y - y_sim) / std(y)
    double fitPercent = 0.0;  ///< 100 (1 - ||y - y_sim|| / ||y - mean y||)
    double rms = 0.0;         ///< rms(y - y_sim), m
    double residualStd = 0.0; ///< std of the residual
    double residualMean = 0.0;
    double initialTemperature = 0.0; ///< the state it started from
    bool fromRest = false;           ///< initial state taken from the rest period
};

struct SmaCalibOptions
{
    std::vector<std::string> fit; ///< keys; empty: those with byDefault
    int starts = 4;               ///< multistart: the base values and starts-1 draws
    int jobs = 1;                 ///< worker threads
    std::uint64_t seed = 1;
    int maxEvaluations = 600;  ///< per start (NLopt)
    double restSeconds = 2.0;  ///< a rest at least this long gives the initial state
    int polishIterations = 40; ///< Levenberg-Marquardt iterations at most
    const std::atomic<bool> *stop = nullptr;
    /// Called (from the calling thread) after each start finishes: (done, total, best cost).
    std::function<void(int, int, double)> progress;
};

struct SmaCalibEstimate
{
    std::string key, name, unit;
    double value = 0.0, initial = 0.0;
    double lo = 0.0, hi = 0.0;         ///< bounds
    double stdError = 0.0;             ///< from the Fisher information
    double ci95Lo = 0.0, ci95Hi = 0.0; ///< value -+ 1.96 stdError
    bool identifiable = true;          ///< false: named as not identifiable
    bool atBound = false;              ///< the estimate sits on a bound
    std::string why;                   ///< when not identifiable
};

struct SmaCalibResult
{
    bool ok = false;
    bool interrupted = false;
    std::string error;
    SmaParams params; ///< the base with the estimates in
    std::vector<SmaCalibEstimate> estimates;
    std::vector<std::vector<double>> correlation; ///< estimates x estimates
    std::vector<SmaFitFigures> fit;               ///< per recording (the fitted ones)
    std::vector<SmaFitFigures> baseFit;           ///< the same with the base (uncalibrated)
    double cost = 0.0, baseCost = 0.0;
    long evaluations = 0;
    double residualStd = 0.0; ///< pooled residual std over the recordings, m
};

/// The search function: minimise f over the box [0,1]^n from x0, at most maxEval calls,
/// stopping when *stop becomes true. Returns the best point and its value. (NLopt's BOBYQA in
/// the app; any bounded local optimiser works.)
using SmaLocalSearch =
    std::function<double(const std::function<double(const std::vector<double> &)> &f,
                         std::vector<double> &x, int maxEval, const std::atomic<bool> *stop)>;

/// Fits the parameters to the recordings, starting from base. search is the local optimiser.
SmaCalibResult fitSmaPlant(const SmaParams &base, const std::vector<SmaRecording> &recordings,
                           const SmaCalibOptions &options, const SmaLocalSearch &search);

/// The figures of params on one recording (initial state as fitSmaPlant takes it; the
/// initial temperature estimated when the recording has no rest).
SmaFitFigures smaFitFigures(const SmaParams &params, const SmaRecording &r, double restSeconds,
                            std::vector<double> *ySim = nullptr);

} // namespace riasmc
