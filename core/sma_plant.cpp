#include "core/sma_plant.h"

#include "core/plant_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace riasmc {

namespace {

constexpr double kPi = 3.14159265358979323846;

// A refusal for a value outside [lo, hi] (open ends marked by loOpen / hiOpen), or nullopt.
std::optional<ParamError> checkRange(const std::string &name, double value, double lo, double hi,
                                     bool loOpen, bool hiOpen, const char *unit)
{
    const bool ok = std::isfinite(value) && (loOpen ? value > lo : value >= lo) &&
                    (hiOpen ? value < hi : value <= hi);
    if (ok)
        return std::nullopt;
    std::string valid = std::string(loOpen ? "(" : "[") + formatNumber(lo) + ", " +
                        formatNumber(hi) + (hiOpen ? ")" : "]");
    if (unit && *unit)
        valid += std::string(" ") + unit;
    return ParamError{name, formatNumber(value), valid, {}};
}

} // namespace

std::optional<ParamError> smaModelCheck(const SmaParams &p)
{
    if (!(p.austeniteFinish > p.austeniteStart))
        return ParamError{"austenite_finish_c",
                          formatNumber(p.austeniteFinish),
                          "above austenite_start_c = " + formatNumber(p.austeniteStart),
                          {}};
    if (!(p.martensiteStart > p.martensiteFinish))
        return ParamError{"martensite_start_c",
                          formatNumber(p.martensiteStart),
                          "above martensite_finish_c = " + formatNumber(p.martensiteFinish),
                          {}};
    if (!(p.driverMaxCurrent <= p.maxCurrent))
        return ParamError{"driver_max_current",
                          formatNumber(p.driverMaxCurrent),
                          "up to max_current = " + formatNumber(p.maxCurrent) + " A",
                          {}};
    // Mass history: never zero or negative.
    std::vector<SmaLoadEvent> events = p.loadEvents;
    std::stable_sort(events.begin(), events.end(),
                     [](const SmaLoadEvent &a, const SmaLoadEvent &b) { return a.time < b.time; });
    double mass = p.loadKg;
    for (std::size_t i = 0; i < events.size(); ++i) {
        const std::string name = "load_events[" + std::to_string(i) + "]";
        if (auto e = checkRange(name + ".time", events[i].time, 0.0, 1e7, false, false, "s"))
            return e;
        if (auto e = checkRange(name + ".delta_kg", events[i].deltaKg, -100.0, 100.0, false, false,
                                "kg"))
            return e;
        mass += events[i].deltaKg;
        if (!(mass > 0.0))
            return ParamError{name + ".delta_kg", formatNumber(events[i].deltaKg),
                              "a change that leaves a load > 0 kg at every time",
                              "it leaves " + formatNumber(mass) + " kg"};
    }
    for (std::size_t i = 0; i < p.forcePulses.size(); ++i) {
        const SmaForcePulse &f = p.forcePulses[i];
        const std::string name = "force_pulses[" + std::to_string(i) + "]";
        if (auto e = checkRange(name + ".time", f.time, 0.0, 1e7, false, false, "s"))
            return e;
        if (auto e = checkRange(name + ".duration", f.duration, 0.0, 1e7, true, false, "s"))
            return e;
        if (auto e = checkRange(name + ".force", f.force, 0.0, 1000.0, false, false, "N"))
            return e;
        if (f.sign != 1 && f.sign != -1)
            return ParamError{
                name + ".sign", std::to_string(f.sign), "+1 (upward) or -1 (downward)", {}};
    }
    if (p.lateral.enabled) {
        const SmaLateralDisturbance &l = p.lateral;
        const std::optional<ParamError> checks[] = {
            checkRange("lateral.start", l.start, 0.0, 1e7, false, false, "s"),
            checkRange("lateral.end", l.end, l.start, 1e7, true, false, "s (after lateral.start)"),
            checkRange("lateral.std_m", l.filteredStd, 0.0, 0.01, false, false, "m"),
            checkRange("lateral.filter_s", l.filterTau, 0.0, 100.0, true, false, "s"),
            checkRange("lateral.impulse_rate", l.impulseRate, 0.0, 1000.0, false, false, "1/s"),
            checkRange("lateral.impulse_m", l.impulseScale, 0.0, 0.01, false, false, "m"),
            checkRange("lateral.impulse_s", l.impulseTau, 0.0, 100.0, true, false, "s"),
        };
        for (const std::optional<ParamError> &c : checks)
            if (c)
                return c;
    }

    // Fixed-step RK4 must resolve the fastest modes: the wire-mass oscillation (stiffest with
    // austenite and the lightest load) and the thermal rate. omega h <= 1 keeps RK4 well inside
    // its stability region (|lambda h| < 2.8) and accurate.
    const double areaCross = kPi * p.diameter * p.diameter / 4.0;
    const double h = p.samplePeriod / p.substeps;
    const double lengthAustenite = smaAusteniteLength(p);
    double minMass = p.loadKg;
    {
        double m = p.loadKg;
        for (const SmaLoadEvent &e : events) {
            m += e.deltaKg;
            minMass = std::min(minMass, m);
        }
    }
    const double stiffness =
        std::max(p.youngAustenite, p.youngMartensite) * areaCross / lengthAustenite;
    const double omega = std::sqrt(stiffness / minMass);
    const double thermalRate =
        p.convection * kPi * p.diameter / (p.density * areaCross * p.specificHeat);
    if (omega * h > 1.0 || thermalRate * h > 1.0) {
        const double needed = std::ceil(p.samplePeriod * std::max(omega, thermalRate));
        return ParamError{"substeps", std::to_string(p.substeps),
                          ">= " + formatNumber(needed) +
                              " at sample_period_s = " + formatNumber(p.samplePeriod) + " s",
                          "too few for the wire-mass mode of " + formatNumber(omega) +
                              " rad/s and the thermal rate of " + formatNumber(thermalRate) +
                              " 1/s"};
    }
    return std::nullopt;
}

std::optional<std::string> validateSmaParams(const SmaParams &p, std::string *warning)
{
    if (auto e = smaParamTable().validateParams(p))
        return e->message(smaParamTable().prefix());
    if (warning) {
        warning->clear();
        const double areaCross = kPi * p.diameter * p.diameter / 4.0;
        double mass = p.loadKg, maxMass = mass;
        std::vector<SmaLoadEvent> events = p.loadEvents;
        std::stable_sort(
            events.begin(), events.end(),
            [](const SmaLoadEvent &a, const SmaLoadEvent &b) { return a.time < b.time; });
        for (const SmaLoadEvent &e : events) {
            mass += e.deltaKg;
            maxMass = std::max(maxMass, mass);
        }
        const double maxStress = maxMass * p.gravity / areaCross;
        if (maxStress > kSmaRecommendedStress) {
            auto g6 = [](double v) { // six digits, as the warning always said them
                char text[32];
                std::snprintf(text, sizeof text, "%.6g", v);
                return std::string(text);
            };
            *warning = "plant.load_kg: a load of " + g6(maxMass) + " kg gives " +
                       g6(maxStress / 1e6) +
                       " MPa, above the recommended maximum of 172 MPa (Dynalloy)";
        }
    }
    return std::nullopt;
}

SmaShiftedTemperatures smaShiftedTemperatures(const SmaParams &p, double stress)
{
    SmaShiftedTemperatures t;
    t.as = p.austeniteStart + stress / p.stressCoeffAustenite;
    t.af = p.austeniteFinish + stress / p.stressCoeffAustenite;
    t.ms = p.martensiteStart + stress / p.stressCoeffMartensite;
    t.mf = p.martensiteFinish + stress / p.stressCoeffMartensite;
    t.aA = kPi / (t.af - t.as);
    t.aM = kPi / (t.ms - t.mf);
    return t;
}

double smaBranchXi(const SmaBranch &b, const SmaShiftedTemperatures &tt, double t, double *dXidT)
{
    double xi = 0.0;
    double slope = 0.0;
    if (b.heating) {
        if (t <= tt.as) {
            xi = b.anchor;
        } else if (t >= tt.af) {
            xi = 0.0;
        } else {
            const double aA = tt.aA;
            const double arg = aA * (t - tt.as);
            xi = 0.5 * b.anchor * (std::cos(arg) + 1.0);
            slope = -0.5 * b.anchor * aA * std::sin(arg);
        }
    } else {
        if (t >= tt.ms) {
            xi = b.anchor;
        } else if (t <= tt.mf) {
            xi = 1.0;
        } else {
            const double aM = tt.aM;
            const double arg = aM * (t - tt.mf);
            xi = 0.5 * (1.0 - b.anchor) * std::cos(arg) + 0.5 * (1.0 + b.anchor);
            slope = -0.5 * (1.0 - b.anchor) * aM * std::sin(arg);
        }
    }
    // A re-anchored branch entered near the end of its band can leave [0, 1] away from the
    // reversal point; the fraction itself cannot.
    if (xi < 0.0 || xi > 1.0) {
        xi = std::clamp(xi, 0.0, 1.0);
        slope = 0.0;
    }
    if (dXidT)
        *dXidT = std::min(slope, 0.0);
    return xi;
}

SmaBranch smaReanchor(bool heating, const SmaShiftedTemperatures &tt, double t, double xi)
{
    constexpr double kTiny = 1e-9;
    SmaBranch b;
    b.heating = heating;
    b.anchor = xi;
    if (heating && t > tt.as && t < tt.af) {
        const double kA = std::cos(tt.aA * (t - tt.as));
        if (kA + 1.0 > kTiny)
            b.anchor = 2.0 * xi / (kA + 1.0);
    } else if (!heating && t > tt.mf && t < tt.ms) {
        const double kM = std::cos(tt.aM * (t - tt.mf));
        if (1.0 - kM > kTiny)
            b.anchor = (2.0 * xi - (1.0 + kM)) / (1.0 - kM);
    }
    return b;
}

double smaSteadyTemperature(const SmaParams &p, double current)
{
    const double perimeter = kPi * p.diameter;
    return p.ambientTemperature +
           current * current * p.resistancePerMetre / (p.convection * perimeter);
}

double smaAusteniteLength(const SmaParams &p)
{
    const double areaCross = kPi * p.diameter * p.diameter / 4.0;
    const double stress0 = p.loadKg * p.gravity / areaCross;
    return p.length / (1.0 + p.maxStrain + stress0 / p.youngMartensite);
}

double smaDamping(const SmaParams &p)
{
    const double areaCross = kPi * p.diameter * p.diameter / 4.0;
    const double stiffness = p.youngAustenite * areaCross / smaAusteniteLength(p);
    return 2.0 * p.dampingRatio * std::sqrt(stiffness * p.loadKg);
}

SmaPlant::SmaPlant(const SmaParams &params) : m_params(params)
{
    if (auto err = validateSmaParams(m_params, nullptr))
        throw std::invalid_argument(*err);
    m_areaCross = kPi * m_params.diameter * m_params.diameter / 4.0;
    m_perimeter = kPi * m_params.diameter;
    m_heatCapacity = m_params.density * m_areaCross;
    m_lengthAustenite = smaAusteniteLength(m_params);
    m_damping = smaDamping(m_params);
    m_lsb =
        m_params.quantBits > 0 ? m_params.sensorStroke / std::ldexp(1.0, m_params.quantBits) : 0.0;
    // The filters' gains per substep and per sample (constant: the parameters are).
    const double h = m_params.samplePeriod / m_params.substeps;
    if (m_params.stressFilterTau > 0.0)
        m_stressFilterGain = 1.0 - std::exp(-h / m_params.stressFilterTau);
    if (m_params.sensorFilterTau > 0.0)
        m_sensorFilterGain = 1.0 - std::exp(-m_params.samplePeriod / m_params.sensorFilterTau);
    reset();
}

double SmaPlant::equilibriumDisplacement(double xi, double massKg) const
{
    const double e = xi * m_params.youngMartensite + (1.0 - xi) * m_params.youngAustenite;
    const double stress = massKg * m_params.gravity / m_areaCross;
    const double len = m_lengthAustenite * (1.0 + m_params.maxStrain * xi + stress / e);
    return m_params.length - len;
}

void SmaPlant::reset()
{
    m_k = 0;
    m_rng = m_params.seed ^ 0x9E3779B97F4A7C15ull;
    m_haveSpare = false;
    m_spare = 0.0;
    m_mass = massAt(0.0);
    m_current = 0.0;
    m_shiftStress = m_mass * m_params.gravity / m_areaCross;
    m_temps = smaShiftedTemperatures(m_params, m_shiftStress);
    m_branch = SmaBranch{true, 1.0};
    m_state.temperature = m_params.initialTemperature;
    m_state.xi = smaBranchXi(m_branch, m_temps, m_state.temperature, nullptr);
    m_state.x = equilibriumDisplacement(m_state.xi, m_mass);
    m_state.v = 0.0;
    m_stress = stressOf(m_state.x, m_state.xi);
    m_lateralC = 0.0;
    m_lateralS = 0.0;
    m_filtered = m_state.x;
    updateOutput();
}

double SmaPlant::massAt(double t) const
{
    double m = m_params.loadKg;
    for (const SmaLoadEvent &e : m_params.loadEvents) {
        if (e.time <= t)
            m += e.deltaKg;
    }
    return m;
}

double SmaPlant::externalForce(double t) const
{
    double f = 0.0;
    for (const SmaForcePulse &p : m_params.forcePulses) {
        if (t >= p.time && t < p.time + p.duration)
            f += p.sign * p.force;
    }
    return f;
}

double SmaPlant::stressOf(double x, double xi) const
{
    const double e = xi * m_params.youngMartensite + (1.0 - xi) * m_params.youngAustenite;
    const double len = m_params.length - x;
    const double strain = len / m_lengthAustenite - 1.0 - m_params.maxStrain * xi;
    return std::max(0.0, e * strain);
}

SmaPlant::Derivative SmaPlant::derivative(double temperature, double x, double v, double currentSq,
                                          double force) const
{
    double dXidT = 0.0;
    const double xi = smaBranchXi(m_branch, m_temps, temperature, &dXidT);
    const double cEff = m_params.specificHeat + m_params.latentHeat * std::fabs(dXidT);
    Derivative d;
    d.dT = (currentSq * m_params.resistancePerMetre -
            m_params.convection * m_perimeter * (temperature - m_params.ambientTemperature)) /
           (m_heatCapacity * cEff);
    d.dx = v;
    d.dv = (m_areaCross * stressOf(x, xi) - m_mass * m_params.gravity - m_damping * v + force) /
           m_mass;
    return d;
}

void SmaPlant::substep(double currentSq, double tStart, double h)
{
    // Piecewise-constant inputs over the substep: mass, external force, branch, shift.
    m_mass = massAt(tStart);
    const double force = externalForce(tStart);

    // Branch memory: once per accepted step, from the sign of dT/dt at its start.
    const Derivative d0 = derivative(m_state.temperature, m_state.x, m_state.v, currentSq, force);
    constexpr double kRateDeadband = 1e-9; // K/s: below this the temperature "does not move"
    const bool heating = d0.dT > 0.0;
    // The first stage on the (possibly re-anchored) branch: d0 itself unless re-anchored.
    Derivative k1 = d0;
    if (std::fabs(d0.dT) > kRateDeadband && heating != m_branch.heating) {
        const double xi = smaBranchXi(m_branch, m_temps, m_state.temperature, nullptr);
        m_branch = smaReanchor(heating, m_temps, m_state.temperature, xi);
        k1 = derivative(m_state.temperature, m_state.x, m_state.v, currentSq, force);
    }
    const SmaState s = m_state;
    const Derivative k2 = derivative(s.temperature + 0.5 * h * k1.dT, s.x + 0.5 * h * k1.dx,
                                     s.v + 0.5 * h * k1.dv, currentSq, force);
    const Derivative k3 = derivative(s.temperature + 0.5 * h * k2.dT, s.x + 0.5 * h * k2.dx,
                                     s.v + 0.5 * h * k2.dv, currentSq, force);
    const Derivative k4 =
        derivative(s.temperature + h * k3.dT, s.x + h * k3.dx, s.v + h * k3.dv, currentSq, force);
    m_state.temperature += h / 6.0 * (k1.dT + 2.0 * k2.dT + 2.0 * k3.dT + k4.dT);
    m_state.x += h / 6.0 * (k1.dx + 2.0 * k2.dx + 2.0 * k3.dx + k4.dx);
    m_state.v += h / 6.0 * (k1.dv + 2.0 * k2.dv + 2.0 * k3.dv + k4.dv);
    m_state.temperature = std::clamp(m_state.temperature, -273.15, kMeltingPoint);

    m_state.xi = smaBranchXi(m_branch, m_temps, m_state.temperature, nullptr);
    m_stress = stressOf(m_state.x, m_state.xi);

    // Stress shift of the transformation temperatures, updated after the accepted step.
    if (m_params.stressFilterTau > 0.0) {
        m_shiftStress += m_stressFilterGain * (m_stress - m_shiftStress);
    } else {
        m_shiftStress = massAt(tStart + h) * m_params.gravity / m_areaCross;
    }
    m_temps = smaShiftedTemperatures(m_params, m_shiftStress);
    m_state.xi = smaBranchXi(m_branch, m_temps, m_state.temperature, nullptr);
}

void SmaPlant::advance(double u)
{
    double current = std::isfinite(u) ? std::clamp(u, 0.0, m_params.maxCurrent) : 0.0;
    m_current = current;
    const double currentSq = current * current;
    const double h = m_params.samplePeriod / m_params.substeps;
    const double t0 = time();
    for (int i = 0; i < m_params.substeps; ++i)
        substep(currentSq, t0 + i * h, h);
    ++m_k;
    m_mass = massAt(time());
    updateLateral();
    updateOutput();
}

void SmaPlant::updateLateral()
{
    const SmaLateralDisturbance &l = m_params.lateral;
    const double t = time();
    if (!l.enabled || t < l.start || t >= l.end) {
        m_lateralC = 0.0;
        m_lateralS = 0.0;
        return;
    }
    const double ts = m_params.samplePeriod;
    const double a = std::exp(-ts / l.filterTau);
    m_lateralC = a * m_lateralC + std::sqrt(1.0 - a * a) * l.filteredStd * gaussian();
    m_lateralS *= std::exp(-ts / l.impulseTau);
    if (uniform() < l.impulseRate * ts) {
        // Laplace amplitude by inverse transform of a uniform in (-1/2, 1/2).
        const double w = uniform() - 0.5;
        const double amp =
            -l.impulseScale * (w < 0 ? -1.0 : 1.0) * std::log(1.0 - 2.0 * std::fabs(w));
        m_lateralS += amp;
    }
}

void SmaPlant::updateOutput()
{
    double y = m_state.x + m_lateralC + m_lateralS;
    if (m_params.noiseStd > 0.0)
        y += m_params.noiseStd * gaussian();
    if (m_params.sensorFilterTau > 0.0) {
        if (m_k == 0) {
            m_filtered = y;
        } else {
            m_filtered += m_sensorFilterGain * (y - m_filtered);
        }
        y = m_filtered;
    }
    const double lo = m_params.sensorOffset;
    if (m_lsb > 0.0)
        y = lo + std::round((y - lo) / m_lsb) * m_lsb;
    m_output = std::clamp(y, lo, lo + m_params.sensorStroke);
    if (m_params.sensorZero != 0.0) // (-0.0 stays -0.0 without one: the CSVs stay as they were)
        m_output += m_params.sensorZero;
}

double SmaPlant::uniform()
{
    // splitmix64: small, fast, the same sequence on every platform for a given seed.
    m_rng += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = m_rng;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double SmaPlant::gaussian()
{
    if (m_haveSpare) {
        m_haveSpare = false;
        return m_spare;
    }
    const double u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    m_spare = r * std::sin(2.0 * kPi * u2);
    m_haveSpare = true;
    return r * std::cos(2.0 * kPi * u2);
}

int SmaPlant::extraCount() const
{
    return 6;
}

const char *SmaPlant::extraName(int i) const
{
    static const char *const kNames[] = {"T_C", "xi", "stress_MPa", "load_kg", "x_true_m", "i_A"};
    return (i >= 0 && i < 6) ? kNames[i] : "";
}

double SmaPlant::extraValue(int i) const
{
    switch (i) {
    case 0:
        return m_state.temperature;
    case 1:
        return m_state.xi;
    case 2:
        return m_stress / 1e6;
    case 3:
        return m_mass;
    case 4:
        return m_state.x;
    case 5:
        return m_current;
    default:
        return 0.0;
    }
}

} // namespace riasmc
