#include "core/sma_calibration.h"

#include "core/plant_table.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

namespace riasmc {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v)
{
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

// The maximal-length sequence x^7 + x^6 + 1 (period 127), started from a seed-derived state.
int prbsBit(std::uint64_t seed, long index)
{
    unsigned state = static_cast<unsigned>((seed * 0x9E3779B97F4A7C15ull) >> 57) & 0x7Fu;
    if (state == 0)
        state = 0x5Bu;
    const long steps = index % 127;
    for (long i = 0; i < steps; ++i) {
        const unsigned bit = ((state >> 6) ^ (state >> 5)) & 1u;
        state = ((state << 1) | bit) & 0x7Fu;
    }
    return (state & 1u) ? 1 : -1;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// The experiment

SmaExperiment SmaExperiment::standard()
{
    SmaExperiment e;
    // Rest (the initial state), a full contraction from cold, cooling, then levels across the
    // transformation band: its temperatures, the heat balance and the stroke.
    e.steps = {{0.0, 3.0}, {0.40, 22.0}, {0.0, 12.0}, {0.40, 8.0}};
    // PRBS around an operating point inside the band: the dynamics near where a controller
    // works, crossing both branches.
    e.prbs = {{0.35, 0.05, 15.0, 1.0}};
    e.seed = 1;
    return e;
}

double SmaExperiment::duration() const
{
    double d = 0.0;
    for (const Step &s : steps)
        d += s.duration;
    for (const Prbs &p : prbs)
        d += p.duration;
    return d;
}

double SmaExperiment::currentAt(double t) const
{
    double start = 0.0;
    for (const Step &s : steps) {
        if (t < start + s.duration)
            return s.current;
        start += s.duration;
    }
    long segment = 0;
    for (const Prbs &p : prbs) {
        if (t < start + p.duration) {
            const long bit = static_cast<long>(std::floor((t - start) / p.bitSeconds + 1e-9));
            return p.bias + p.amplitude * prbsBit(seed + static_cast<std::uint64_t>(segment), bit);
        }
        start += p.duration;
        ++segment;
    }
    return 0.0;
}

std::optional<std::string> SmaExperiment::validate(double maxCurrent) const
{
    if (steps.empty() && prbs.empty())
        return std::string("controller.excitation: no steps and no prbs: give at least one");
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const std::string n = "controller.excitation.steps[" + std::to_string(i) + "]";
        if (!(steps[i].current >= 0.0 && steps[i].current <= maxCurrent))
            return n + " current = " + num(steps[i].current) + " A is outside 0.." +
                   num(maxCurrent) + " A (controller.u_max)";
        if (!(steps[i].duration > 0.0 && steps[i].duration <= 1e6))
            return n + " duration = " + num(steps[i].duration) + " s: valid 0 < duration <= 1e6";
    }
    for (std::size_t i = 0; i < prbs.size(); ++i) {
        const std::string n = "controller.excitation.prbs[" + std::to_string(i) + "]";
        const Prbs &p = prbs[i];
        if (!(p.amplitude >= 0.0) || !(p.bias - p.amplitude >= 0.0) ||
            !(p.bias + p.amplitude <= maxCurrent))
            return n + " bias " + num(p.bias) + " +- amplitude " + num(p.amplitude) +
                   " A leaves 0.." + num(maxCurrent) + " A (controller.u_max)";
        if (!(p.duration > 0.0 && p.duration <= 1e6))
            return n + " duration = " + num(p.duration) + " s: valid 0 < duration <= 1e6";
        if (!(p.bitSeconds > 0.0 && p.bitSeconds <= p.duration))
            return n + " bit_s = " + num(p.bitSeconds) + " s: valid 0 < bit_s <= duration";
    }
    return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// The parameters

namespace {

std::vector<SmaCalibParam> withTableUnits(std::vector<SmaCalibParam> params)
{
    const ParamTableOf<SmaParams> &table = smaParamTable();
    for (SmaCalibParam &p : params)
        if (const int row = table.find(p.key); row >= 0)
            p.unit = table.spec(row).unit;
    return params;
}

} // namespace

const std::vector<SmaCalibParam> &smaCalibParams()
{
    // Keys, members and units are the plant table's rows (tst_sma_calibration checks it);
    // the bounds here are the search's, inside each row's valid range.
    static const std::vector<SmaCalibParam> params = withTableUnits({
        {"convection", "convection h", "W/(m^2 K)", &SmaParams::convection, 10.0, 150.0, true},
        {"resistance_per_m", "wire resistance R'", "Ohm/m", &SmaParams::resistancePerMetre, 5.0,
         60.0, true},
        {"austenite_start_c", "austenite start A_s", "degC", &SmaParams::austeniteStart, 30.0,
         110.0, true},
        {"austenite_finish_c", "austenite finish A_f", "degC", &SmaParams::austeniteFinish, 35.0,
         120.0, true},
        {"martensite_start_c", "martensite start M_s", "degC", &SmaParams::martensiteStart, 25.0,
         110.0, true},
        {"martensite_finish_c", "martensite finish M_f", "degC", &SmaParams::martensiteFinish, 20.0,
         100.0, true},
        {"load_kg", "load m", "kg", &SmaParams::loadKg, 0.05, 2.0, true},
        {"sensor_zero_m", "sensor zero", "m", &SmaParams::sensorZero, -0.02, 0.02, true},
        {"ambient_c", "ambient temperature", "degC", &SmaParams::ambientTemperature, 0.0, 45.0,
         false},
        {"max_strain", "maximum strain eps_L", "", &SmaParams::maxStrain, 0.01, 0.08, false},
        {"damping_ratio", "damping ratio zeta", "", &SmaParams::dampingRatio, 0.01, 2.0, false},
        {"young_austenite", "Young's modulus E_A", "Pa", &SmaParams::youngAustenite, 20e9, 150e9,
         false},
        {"young_martensite", "Young's modulus E_M", "Pa", &SmaParams::youngMartensite, 10e9, 80e9,
         false},
    });
    return params;
}

const SmaCalibParam *findSmaCalibParam(const std::string &key)
{
    const std::string k = key.rfind("plant.", 0) == 0 ? key.substr(6) : key;
    for (const SmaCalibParam &p : smaCalibParams())
        if (p.key == k)
            return &p;
    return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Recordings and simulation

double smaSlowestTimeConstant(const SmaParams &p)
{
    const double areaCross = kPi * p.diameter * p.diameter / 4.0;
    return p.density * areaCross * p.specificHeat / (p.convection * kPi * p.diameter);
}

double smaRestSeconds(const SmaRecording &r)
{
    std::size_t k = 0;
    while (k < r.u.size() && std::abs(r.u[k]) <= 1e-3)
        ++k;
    return static_cast<double>(k) * r.samplePeriod;
}

std::optional<std::string> checkSmaRecording(const SmaRecording &r, double minSeconds)
{
    if (r.u.size() != r.y.size())
        return r.name + ": u and y have different lengths";
    if (r.u.size() < 2)
        return r.name + ": " + std::to_string(r.u.size()) + " samples: at least 2 are needed";
    for (std::size_t k = 0; k < r.u.size(); ++k) {
        if (!std::isfinite(r.u[k]))
            return r.name + ": u at sample " + std::to_string(k) + " is " + num(r.u[k]) +
                   ": every u and y must be a finite number";
        if (!std::isfinite(r.y[k]))
            return r.name + ": y at sample " + std::to_string(k) + " is " + num(r.y[k]) +
                   ": every u and y must be a finite number";
    }
    const auto [lo, hi] = std::minmax_element(r.u.begin(), r.u.end());
    if (*hi - *lo <= 1e-9)
        return r.name + ": u is constant (" + num(*lo) +
               " A): a recording without excitation cannot calibrate the plant";
    const double seconds = static_cast<double>(r.u.size()) * r.samplePeriod;
    if (seconds < minSeconds)
        return r.name + ": " + num(seconds) + " s long, shorter than the plant's slowest time " +
               "constant (" + num(minSeconds) + " s, the wire's thermal one): record longer";
    return std::nullopt;
}

SmaParams smaDeterministic(SmaParams p)
{
    p.sensorFilterTau = 0.0;
    p.loadEvents.clear();
    p.forcePulses.clear();
    p.lateral = SmaLateralDisturbance{};
    return p;
}

double smaExpectedReading(const SmaParams &p, double x)
{
    double reading = x;
    if (p.quantBits > 0 && p.noiseStd > 0.0) {
        const double q = p.sensorStroke / std::ldexp(1.0, p.quantBits);
        const double s = p.noiseStd / q;
        if (s >= 0.05) {
            // E[round(z + n)], n ~ N(0, s^2): the levels within 6 s of z.
            const double z = (x - p.sensorOffset) / q;
            const double span = 6.0 * s + 1.0;
            double expected = 0.0;
            double below =
                0.5 * std::erfc(-((std::floor(z - span) - 0.5 - z) / s) / std::sqrt(2.0));
            for (double j = std::floor(z - span); j <= std::ceil(z + span); j += 1.0) {
                const double upTo = 0.5 * std::erfc(-((j + 0.5 - z) / s) / std::sqrt(2.0));
                expected += j * (upTo - below);
                below = upTo;
            }
            reading = p.sensorOffset + expected * q;
        }
    }
    return reading + p.sensorZero;
}

bool simulateSma(const SmaParams &params, const std::vector<double> &u, std::vector<double> &y)
{
    y.clear();
    if (validateSmaParams(params, nullptr))
        return false;
    SmaParams p = smaDeterministic(params);
    // The plant gives the true displacement (no noise, no quantisation, a range that does not
    // clamp); the reading is then the sensor's expected one.
    p.noiseStd = 0.0;
    p.quantBits = 0;
    p.sensorZero = 0.0;
    p.sensorOffset = -0.5;
    p.sensorStroke = 1.0;
    SmaPlant plant(p);
    y.resize(u.size());
    for (std::size_t k = 0; k < u.size(); ++k) {
        y[k] = smaExpectedReading(params, plant.trueState().x);
        plant.advance(u[k]);
    }
    return true;
}

namespace {

struct Stats
{
    double mean = 0.0, var = 0.0;
};

Stats statsOf(const std::vector<double> &v)
{
    Stats s;
    for (double x : v)
        s.mean += x;
    s.mean /= static_cast<double>(v.size());
    for (double x : v)
        s.var += (x - s.mean) * (x - s.mean);
    s.var /= static_cast<double>(v.size());
    return s;
}

/// The problem: parameters in [0,1]^n over their bounds, then initial temperatures of the
/// recordings without a rest (bounds ambient..150 degC).
class Problem
{
public:
    Problem(const SmaParams &base, const std::vector<SmaRecording> &recs,
            std::vector<const SmaCalibParam *> fit, double restSeconds)
        : m_base(smaDeterministic(base)), m_recs(recs), m_fit(std::move(fit))
    {
        for (std::size_t r = 0; r < recs.size(); ++r) {
            const bool rest = smaRestSeconds(recs[r]) >= restSeconds;
            m_rest.push_back(rest);
            if (!rest)
                m_t0Index.push_back(static_cast<int>(m_fit.size() + m_t0Count++));
            else
                m_t0Index.push_back(-1);
            const Stats s = statsOf(recs[r].y);
            m_var.push_back(s.var > 0.0 ? s.var : 1e-12);
        }
    }
    int size() const { return static_cast<int>(m_fit.size()) + m_t0Count; }
    int fitted() const { return static_cast<int>(m_fit.size()); }
    const SmaCalibParam &param(int i) const { return *m_fit[i]; }
    bool rest(std::size_t r) const { return m_rest[r]; }

    double lo(int i) const { return i < fitted() ? m_fit[i]->lo : 0.0; }
    double hi(int i) const { return i < fitted() ? m_fit[i]->hi : 150.0; }
    double toValue(int i, double z) const { return lo(i) + z * (hi(i) - lo(i)); }
    double toUnit(int i, double v) const { return (v - lo(i)) / (hi(i) - lo(i)); }

    /// The plant parameters for recording r at the values v (physical units).
    SmaParams paramsFor(const std::vector<double> &v, std::size_t r) const
    {
        SmaParams p = m_base;
        for (int i = 0; i < fitted(); ++i)
            p.*(m_fit[i]->member) = v[i];
        p.initialTemperature = m_t0Index[r] >= 0 ? std::max(v[m_t0Index[r]], p.ambientTemperature)
                                                 : p.ambientTemperature;
        return p;
    }
    SmaParams paramsOut(const std::vector<double> &v) const
    {
        SmaParams p = paramsFor(v, 0);
        p.initialTemperature = m_base.initialTemperature;
        return p;
    }
    /// Simulated outputs for recording r; false when the parameters are invalid.
    bool simulate(const std::vector<double> &v, std::size_t r, std::vector<double> &y) const
    {
        return simulateSma(paramsFor(v, r), m_recs[r].u, y);
    }
    /// Normalised cost: sum over recordings of MSE / var(y).
    double cost(const std::vector<double> &v, std::vector<double> &scratch) const
    {
        double c = 0.0;
        for (std::size_t r = 0; r < m_recs.size(); ++r) {
            if (!simulate(v, r, scratch))
                return 1e3 + penalty(v);
            const std::vector<double> &y = m_recs[r].y;
            double sse = 0.0;
            for (std::size_t k = 0; k < y.size(); ++k)
                sse += (y[k] - scratch[k]) * (y[k] - scratch[k]);
            c += sse / static_cast<double>(y.size()) / m_var[r];
        }
        return std::isfinite(c) ? c : 1e3;
    }
    /// How far invalid orderings are (A_f <= A_s, M_s <= M_f): guides the search back.
    double penalty(const std::vector<double> &v) const
    {
        SmaParams p = paramsFor(v, 0);
        return std::max(0.0, p.austeniteStart - p.austeniteFinish + 0.5) +
               std::max(0.0, p.martensiteFinish - p.martensiteStart + 0.5);
    }
    const std::vector<SmaRecording> &recs() const { return m_recs; }
    double var(std::size_t r) const { return m_var[r]; }
    int t0Index(std::size_t r) const { return m_t0Index[r]; }

private:
    SmaParams m_base;
    const std::vector<SmaRecording> &m_recs;
    std::vector<const SmaCalibParam *> m_fit;
    std::vector<bool> m_rest;
    std::vector<int> m_t0Index;
    int m_t0Count = 0;
    std::vector<double> m_var;
};

/// Residual vector (y - y_sim) / sqrt(N var) over all recordings; false when invalid.
bool residuals(const Problem &pb, const std::vector<double> &v, Eigen::VectorXd &res)
{
    std::size_t total = 0;
    for (const SmaRecording &r : pb.recs())
        total += r.y.size();
    res.resize(static_cast<Eigen::Index>(total));
    std::vector<double> y;
    Eigen::Index at = 0;
    for (std::size_t r = 0; r < pb.recs().size(); ++r) {
        if (!pb.simulate(v, r, y))
            return false;
        const double w = 1.0 / std::sqrt(static_cast<double>(y.size()) * pb.var(r));
        for (std::size_t k = 0; k < y.size(); ++k)
            res[at++] = (pb.recs()[r].y[k] - y[k]) * w;
    }
    return res.allFinite();
}

/// The difference step of the Jacobian, per parameter's bounds' width: large enough to step
/// over the simulation's fine-scale roughness (the fixed-step integration and the hysteresis
/// branch switching make y_sim piecewise smooth at tiny scales; 1e-5 of the width gave
/// Jacobians that stalled Levenberg-Marquardt far from the optimum).
constexpr double kJacobianStep = 1e-3;

/// Jacobian of the simulated outputs (physical units, unweighted) by central differences,
/// columns in parallel.
bool jacobian(const Problem &pb, const std::vector<double> &v, int jobs, Eigen::MatrixXd &jac)
{
    std::size_t total = 0;
    for (const SmaRecording &r : pb.recs())
        total += r.y.size();
    const int n = pb.size();
    jac.resize(static_cast<Eigen::Index>(total), n);
    std::atomic<bool> bad{false};
    std::atomic<int> next{0};
    auto work = [&] {
        std::vector<double> yp, ym;
        for (int i = next++; i < n; i = next++) {
            const double step = kJacobianStep * (pb.hi(i) - pb.lo(i));
            std::vector<double> vp = v, vm = v;
            vp[i] += step;
            vm[i] -= step;
            Eigen::Index at = 0;
            for (std::size_t r = 0; r < pb.recs().size(); ++r) {
                if (!pb.simulate(vp, r, yp) || !pb.simulate(vm, r, ym)) {
                    bad = true;
                    return;
                }
                for (std::size_t k = 0; k < yp.size(); ++k)
                    jac(at++, i) = (yp[k] - ym[k]) / (2.0 * step);
            }
        }
    };
    std::vector<std::thread> threads;
    for (int j = 1; j < std::max(1, jobs); ++j)
        threads.emplace_back(work);
    work();
    for (std::thread &t : threads)
        t.join();
    return !bad && jac.allFinite();
}

} // namespace

SmaFitFigures smaFitFigures(const SmaParams &params, const SmaRecording &r, double restSeconds,
                            std::vector<double> *ySimOut)
{
    SmaFitFigures f;
    f.name = r.name;
    SmaParams p = smaDeterministic(params);
    f.fromRest = smaRestSeconds(r) >= restSeconds;
    std::vector<double> ySim;
    if (f.fromRest) {
        p.initialTemperature = p.ambientTemperature;
        simulateSma(p, r.u, ySim);
    } else {
        // The initial temperature that fits best (a scan, then a golden-section search).
        auto sse = [&](double t0) {
            SmaParams q = p;
            q.initialTemperature = t0;
            std::vector<double> y;
            if (!simulateSma(q, r.u, y))
                return std::numeric_limits<double>::infinity();
            double s = 0.0;
            for (std::size_t k = 0; k < y.size(); ++k)
                s += (r.y[k] - y[k]) * (r.y[k] - y[k]);
            return s;
        };
        double best = p.ambientTemperature, bestCost = sse(best);
        for (double t = p.ambientTemperature + 5.0; t <= 150.0; t += 5.0) {
            const double c = sse(t);
            if (c < bestCost) {
                bestCost = c;
                best = t;
            }
        }
        double a = std::max(p.ambientTemperature, best - 5.0), b = best + 5.0;
        const double g = 0.5 * (std::sqrt(5.0) - 1.0);
        for (int i = 0; i < 25; ++i) {
            const double c = b - g * (b - a), d = a + g * (b - a);
            if (sse(c) < sse(d))
                b = d;
            else
                a = c;
        }
        p.initialTemperature = 0.5 * (a + b);
        simulateSma(p, r.u, ySim);
    }
    f.initialTemperature = p.initialTemperature;
    const Stats sy = statsOf(r.y);
    double sse = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < r.y.size(); ++k) {
        const double e = r.y[k] - (k < ySim.size() ? ySim[k] : 0.0);
        sse += e * e;
        sum += e;
    }
    const double n = static_cast<double>(r.y.size());
    f.rms = std::sqrt(sse / n);
    f.residualMean = sum / n;
    f.residualStd = std::sqrt(std::max(0.0, sse / n - f.residualMean * f.residualMean));
    f.nrmse = sy.var > 0.0 ? f.rms / std::sqrt(sy.var) : 0.0;
    f.fitPercent = 100.0 * (1.0 - f.nrmse);
    if (ySimOut)
        *ySimOut = std::move(ySim);
    return f;
}

SmaCalibResult fitSmaPlant(const SmaParams &base, const std::vector<SmaRecording> &recordings,
                           const SmaCalibOptions &options, const SmaLocalSearch &search)
{
    SmaCalibResult result;
    result.params = base;
    std::vector<const SmaCalibParam *> fit;
    if (options.fit.empty()) {
        for (const SmaCalibParam &p : smaCalibParams())
            if (p.byDefault)
                fit.push_back(&p);
    } else {
        for (const std::string &key : options.fit) {
            const SmaCalibParam *p = findSmaCalibParam(key);
            if (!p) {
                result.error = "--fit " + key + ": not a parameter calibrate can fit";
                return result;
            }
            if (std::find(fit.begin(), fit.end(), p) == fit.end())
                fit.push_back(p);
        }
    }
    if (recordings.empty()) {
        result.error = "no recording";
        return result;
    }
    Problem pb(base, recordings, fit, options.restSeconds);
    const int n = pb.size();

    // The starting points: the base values (clamped into the bounds), then seeded draws.
    std::vector<double> z0(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double v =
            i < pb.fitted() ? base.*(pb.param(i).member) : base.ambientTemperature + 20.0;
        z0[i] = std::clamp(pb.toUnit(i, v), 0.0, 1.0);
    }
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int starts = std::max(1, options.starts);
    std::vector<std::vector<double>> points{z0};
    for (int s = 1; s < starts; ++s) {
        std::vector<double> z(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) // around the base: half the box, so the draws stay physical
            z[i] = std::clamp(z0[i] + 0.5 * (unit(rng) - 0.5), 0.0, 1.0);
        points.push_back(z);
    }

    auto toValues = [&](const std::vector<double> &z) {
        std::vector<double> v(z.size());
        for (int i = 0; i < n; ++i)
            v[i] = pb.toValue(i, z[i]);
        return v;
    };
    std::atomic<long> evaluations{0};
    std::vector<double> costs(points.size(), std::numeric_limits<double>::infinity());
    std::mutex mutex;
    std::atomic<int> next{0}, done{0};
    int reported = 0;
    // One loop for every thread; the calling thread (reports) also reports progress between
    // its starts.
    auto work = [&](bool reports) {
        std::vector<double> scratch;
        for (int s = next++; s < static_cast<int>(points.size()); s = next++) {
            if (options.stop && options.stop->load())
                return;
            std::vector<double> z = points[s];
            auto f = [&](const std::vector<double> &zz) {
                ++evaluations;
                return pb.cost(toValues(zz), scratch);
            };
            const double c = search(f, z, options.maxEvaluations, options.stop);
            std::lock_guard<std::mutex> lock(mutex);
            points[s] = z;
            costs[s] = c;
            ++done;
            if (reports && options.progress) {
                reported = done;
                options.progress(reported, starts, *std::min_element(costs.begin(), costs.end()));
            }
        }
    };
    {
        std::vector<std::thread> threads;
        const int jobs = std::min(std::max(1, options.jobs), starts);
        for (int j = 1; j < jobs; ++j)
            threads.emplace_back(work, false);
        work(true);
        for (std::thread &t : threads)
            t.join();
        if (options.progress && reported != done)
            options.progress(done, starts, *std::min_element(costs.begin(), costs.end()));
    }
    if (options.stop && options.stop->load())
        result.interrupted = true;
    const std::size_t bestStart =
        static_cast<std::size_t>(std::min_element(costs.begin(), costs.end()) - costs.begin());
    if (!std::isfinite(costs[bestStart])) {
        result.error = result.interrupted ? "interrupted before a start finished"
                                          : "no start gave a valid plant";
        return result;
    }
    std::vector<double> v = toValues(points[bestStart]);

    // Levenberg-Marquardt polish on the weighted residuals, inside the bounds.
    Eigen::VectorXd res;
    residuals(pb, v, res);
    double sse = res.squaredNorm();
    double mu = 1e-3;
    for (int it = 0; it < options.polishIterations && !(options.stop && options.stop->load());
         ++it) {
        Eigen::MatrixXd jac;
        if (!jacobian(pb, v, options.jobs, jac))
            break;
        evaluations += 2 * n * static_cast<long>(recordings.size());
        // Weighted: rows of recording r scaled as the residuals; scaled columns (the range).
        Eigen::Index at = 0;
        for (std::size_t r = 0; r < recordings.size(); ++r) {
            const double w =
                1.0 / std::sqrt(static_cast<double>(recordings[r].y.size()) * pb.var(r));
            const auto rows = static_cast<Eigen::Index>(recordings[r].y.size());
            jac.middleRows(at, rows) *= w;
            at += rows;
        }
        Eigen::VectorXd scale(n);
        for (int i = 0; i < n; ++i) {
            scale[i] = pb.hi(i) - pb.lo(i);
            jac.col(i) *= scale[i];
        }
        const Eigen::MatrixXd jtj = jac.transpose() * jac;
        const Eigen::VectorXd g = jac.transpose() * res;
        bool improved = false, converged = false;
        for (int tries = 0; tries < 8; ++tries) {
            Eigen::MatrixXd a = jtj;
            a.diagonal() += mu * (jtj.diagonal().array() + 1e-12).matrix();
            const Eigen::VectorXd dz = a.ldlt().solve(g);
            std::vector<double> cand = v;
            for (int i = 0; i < n; ++i)
                cand[i] = std::clamp(v[i] + dz[i] * scale[i], pb.lo(i), pb.hi(i));
            Eigen::VectorXd rc;
            ++evaluations;
            if (residuals(pb, cand, rc) && rc.squaredNorm() < sse) {
                const double gain = sse - rc.squaredNorm();
                v = cand;
                res = rc;
                sse = rc.squaredNorm();
                mu = std::max(mu / 3.0, 1e-9);
                improved = true;
                converged = gain < 1e-7 * sse;
                break;
            }
            mu *= 4.0;
        }
        if (!improved || converged)
            break;
    }

    // The Fisher information at the optimum, A = sum_r J_r^T J_r / s_r^2, and the sandwich
    // A^-1 B A^-1 with B from the scores J_k e_k / s_r^2 summed over blocks of kBlockSeconds:
    // the residuals of a quantised sensor are correlated while the wire rests (the same
    // quantisation error for seconds), which the plain inverse of A would take for
    // independent samples and give intervals too narrow.
    constexpr double kBlockSeconds = 2.0;
    // An eigenvalue of the (scaled) information this far below the largest is a direction
    // the recordings do not see. The difference Jacobian steps over the simulation's
    // fine-scale roughness, which leaves a floor in an exactly unseen direction (T_amb with
    // the four transformation temperatures: about 1e-6 of the largest eigenvalue, measured in
    // tst_sma_calibration); a gain below about 1/300 of the strongest direction's counts as
    // unseen.
    constexpr double kDegenerate = 1e-8;
    Eigen::MatrixXd jac;
    Eigen::MatrixXd fisher = Eigen::MatrixXd::Zero(n, n), meat = Eigen::MatrixXd::Zero(n, n);
    bool haveJac = jacobian(pb, v, options.jobs, jac);
    evaluations += 2 * n * static_cast<long>(recordings.size());
    std::vector<double> ySim;
    double pooledSse = 0.0;
    std::size_t pooledN = 0;
    {
        Eigen::Index at = 0;
        for (std::size_t r = 0; r < recordings.size(); ++r) {
            pb.simulate(v, r, ySim);
            double s = 0.0;
            for (std::size_t k = 0; k < ySim.size(); ++k)
                s += (recordings[r].y[k] - ySim[k]) * (recordings[r].y[k] - ySim[k]);
            pooledSse += s;
            pooledN += ySim.size();
            const double dof = std::max(1.0, static_cast<double>(ySim.size()) - n);
            const double s2 = std::max(s / dof, 1e-30);
            const auto rows = static_cast<Eigen::Index>(recordings[r].y.size());
            if (haveJac) {
                const Eigen::MatrixXd jr = jac.middleRows(at, rows);
                fisher += jr.transpose() * jr / s2;
                const auto block = std::max<Eigen::Index>(
                    1, static_cast<Eigen::Index>(kBlockSeconds / recordings[r].samplePeriod));
                for (Eigen::Index b0 = 0; b0 < rows; b0 += block) {
                    Eigen::VectorXd score = Eigen::VectorXd::Zero(n);
                    for (Eigen::Index k = b0; k < std::min(rows, b0 + block); ++k)
                        score +=
                            jr.row(k).transpose() * ((recordings[r].y[static_cast<std::size_t>(k)] -
                                                      ySim[static_cast<std::size_t>(k)]) /
                                                     s2);
                    meat += score * score.transpose();
                }
            }
            at += rows;
        }
    }
    result.residualStd =
        std::sqrt(pooledSse / static_cast<double>(std::max<std::size_t>(1, pooledN)));
    // In scaled coordinates (each parameter over its bounds' width), so that the eigenvalues
    // compare.
    Eigen::VectorXd scale(n);
    for (int i = 0; i < n; ++i)
        scale[i] = pb.hi(i) - pb.lo(i);
    const Eigen::MatrixXd fs = scale.asDiagonal() * fisher * scale.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(fs);
    const Eigen::VectorXd lambda = eig.eigenvalues();
    const double lmax = lambda.size() ? std::max(lambda.maxCoeff(), 1e-300) : 1.0;
    std::vector<bool> nullDir(static_cast<std::size_t>(n), false);
    Eigen::VectorXd inv(n);
    for (int j = 0; j < n; ++j) {
        const bool degenerate = !(lambda[j] > lmax * kDegenerate) || !haveJac;
        inv[j] = degenerate ? 0.0 : 1.0 / lambda[j];
        if (degenerate)
            for (int i = 0; i < n; ++i)
                if (std::abs(eig.eigenvectors()(i, j)) > 0.1)
                    nullDir[i] = true;
    }
    const Eigen::MatrixXd fisherInvScaled =
        eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    const Eigen::MatrixXd meatScaled = scale.asDiagonal() * meat * scale.asDiagonal();
    const Eigen::MatrixXd covScaled = fisherInvScaled * meatScaled * fisherInvScaled;
    // The larger of the two variances: the sandwich's (correlated residuals) and the plain
    // inverse information's (the sandwich vanishes along a direction the data do not see,
    // where the scores vanish too).
    Eigen::MatrixXd cov = scale.asDiagonal() * covScaled * scale.asDiagonal();
    const Eigen::MatrixXd plain = scale.asDiagonal() * fisherInvScaled * scale.asDiagonal();
    for (int i = 0; i < n; ++i)
        if (plain(i, i) > cov(i, i)) {
            const double f = std::sqrt(plain(i, i) / std::max(cov(i, i), 1e-300));
            cov.row(i) *= f;
            cov.col(i) *= f;
        }
    const int p = pb.fitted();

    result.params = pb.paramsOut(v);
    // The outputs keep the base's sensor model.
    result.params.noiseStd = base.noiseStd;
    result.params.quantBits = base.quantBits;
    result.params.sensorFilterTau = base.sensorFilterTau;
    result.params.sensorOffset = base.sensorOffset;
    result.params.sensorStroke = base.sensorStroke;
    result.params.seed = base.seed;
    result.correlation.assign(static_cast<std::size_t>(p),
                              std::vector<double>(static_cast<std::size_t>(p), 0.0));
    for (int i = 0; i < p; ++i)
        for (int j = 0; j < p; ++j) {
            const double d = std::sqrt(cov(i, i) * cov(j, j));
            result.correlation[i][j] = (i == j) ? 1.0 : (d > 0.0 ? cov(i, j) / d : 0.0);
        }
    // Parameters the recordings see only together: a direction of (almost) no information,
    // or a correlation so close to +-1 that only a combination is determined (the roughness
    // of the simulation at tiny scales blurs an exact null direction into that).
    constexpr double kCorrelated = 0.995;
    for (int i = 0; i < p; ++i)
        for (int j = 0; j < p; ++j)
            if (i != j && std::abs(result.correlation[i][j]) > kCorrelated)
                nullDir[i] = nullDir[j] = true;
    for (int i = 0; i < p; ++i) {
        SmaCalibEstimate e;
        e.key = pb.param(i).key;
        e.name = pb.param(i).name;
        e.unit = pb.param(i).unit;
        e.value = v[i];
        e.initial = base.*(pb.param(i).member);
        e.lo = pb.lo(i);
        e.hi = pb.hi(i);
        e.stdError = std::sqrt(std::max(0.0, cov(i, i)));
        e.ci95Lo = e.value - 1.96 * e.stdError;
        e.ci95Hi = e.value + 1.96 * e.stdError;
        const double width = e.hi - e.lo;
        e.atBound =
            std::abs(e.value - e.lo) < 1e-6 * width || std::abs(e.value - e.hi) < 1e-6 * width;
        if (nullDir[i]) {
            e.identifiable = false;
            // Name the parameters it moves together with.
            std::string with;
            for (int j = 0; j < p; ++j)
                if (j != i && nullDir[j])
                    with += (with.empty() ? "" : ", ") + pb.param(j).key;
            e.why = "the recordings do not determine it" +
                    (with.empty() ? std::string() : " separately from " + with);
            e.stdError = std::numeric_limits<double>::infinity();
            e.ci95Lo = -e.stdError;
            e.ci95Hi = e.stdError;
        } else if (2.0 * 1.96 * e.stdError > width) {
            e.identifiable = false;
            e.why = "its 95 % interval is wider than its bounds (" + num(e.lo) + " .. " +
                    num(e.hi) + ")";
        }
        result.estimates.push_back(e);
    }
    std::vector<double> scratch;
    result.cost = pb.cost(v, scratch);
    for (const SmaRecording &r : recordings) {
        result.fit.push_back(smaFitFigures(result.params, r, options.restSeconds));
        result.baseFit.push_back(smaFitFigures(base, r, options.restSeconds));
    }
    for (const SmaFitFigures &f : result.baseFit)
        result.baseCost += f.nrmse * f.nrmse;
    result.evaluations = evaluations;
    result.ok = true;
    return result;
}

} // namespace riasmc
