#include "core/flc_controller.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace riasmc {

namespace {

constexpr double kPi = 3.14159265358979323846;

} // namespace

namespace {

/// The checks across rows (the observer's and the reference model's poles against the
/// sample period, the current limits against the model), and of the members no row covers.
std::optional<ParamError> flcCrossCheck(const FlcParams &p)
{
    auto err = [](const std::string &name, double value, const std::string &valid) {
        return ParamError{"flc." + name, formatNumber(value), valid, {}};
    };
    const double nyquist = kPi / p.nominal.samplePeriod;
    if (!(p.observerPole < nyquist))
        return err("observer_pole", p.observerPole, "(0, pi/sample_period) rad/s");
    if (!(p.referencePole < nyquist))
        return err("reference_pole", p.referencePole,
                   "[0, pi/sample_period) rad/s (0 = no reference model)");
    if (!(std::isfinite(p.currentMin) && p.currentMin >= 0.0))
        return err("current_min", p.currentMin, "[0, current_max) A");
    if (!(std::isfinite(p.currentMax) && p.currentMax > p.currentMin &&
          p.currentMax <= p.nominal.maxCurrent))
        return err("current_max", p.currentMax, "(current_min, nominal.max_current] A");
    if (!(std::isfinite(p.betaFloorFraction) && p.betaFloorFraction > 0.0 &&
          p.betaFloorFraction <= 1.0))
        return err("beta_floor_fraction", p.betaFloorFraction, "(0, 1]");
    if (!(std::isfinite(p.fallbackGain) && p.fallbackGain > 0.0 && p.fallbackGain <= 100.0))
        return err("fallback_gain", p.fallbackGain, "(0, 100] 1/s");
    if (!(std::isfinite(p.fallbackDeadband) && p.fallbackDeadband >= 0.0 &&
          p.fallbackDeadband <= 0.1))
        return err("fallback_deadband", p.fallbackDeadband, "[0, 0.1] m");
    return std::nullopt;
}

ParamTableOf<FlcParams> *buildFlcTable()
{
    using P = FlcParams;
    auto *t = new ParamTableOf<P>("flc", P{}, flcCrossCheck);
    const double inf = std::numeric_limits<double>::infinity();
    t->array("flc.poles", "closed-loop poles p1, p2, p3", &P::poles)
        .range(0.0, 1000.0, true, false)
        .validText("three poles, each in (0, 1000] rad/s (a stable real pole s = -p)")
        .inUnit("rad/s")
        .helpText("closed-loop poles of the linearised chain: s = -p_i");
    t->number("flc.observer_pole", "observer pole", &P::observerPole)
        .range(0.0, inf, true, false)
        .validText("(0, pi/sample_period) rad/s")
        .inUnit("rad/s")
        .helpText("triple pole of the velocity/acceleration observer");
    t->number("flc.reference_pole", "reference-model pole (0: none)", &P::referencePole)
        .range(0.0, inf)
        .validText("[0, pi/sample_period) rad/s (0 = no reference model)")
        .inUnit("rad/s")
        .helpText("triple pole of the reference model (0: the set-point as it is)");
    // The limits are the preset's controller.u_min / u_max when finite (the RIASMC's keys).
    t->finiteOrDefault("u_min", "u_min (current)", &P::currentMin)
        .range(0.0, inf)
        .infinite()
        .inUnit("A")
        .helpText("lowest current (-inf: the default 0 A)");
    t->finiteOrDefault("u_max", "u_max (current)", &P::currentMax)
        .range(-inf, inf)
        .infinite()
        .inUnit("A")
        .helpText("highest current, at most the model's maximum (inf: the default 0.4 A)");
    return t;
}

} // namespace

const ParamTableOf<FlcParams> &flcParamTable()
{
    static const ParamTableOf<FlcParams> *table = buildFlcTable();
    return *table;
}

std::optional<std::string> validateFlcParams(const FlcParams &p)
{
    if (auto err = validateSmaParams(p.nominal, nullptr))
        return "flc.nominal: " + *err;
    if (auto e = flcParamTable().validateParams(p))
        return e->message();
    return std::nullopt;
}

FlcController::FlcController(const FlcParams &params) : BaselineController(flcParamTable(), params)
{
    if (auto err = validateFlcParams(m_params))
        throw std::invalid_argument(*err);
    const SmaParams &n = m_params.nominal;
    m_areaCross = kPi * n.diameter * n.diameter / 4.0;
    m_perimeter = kPi * n.diameter;
    m_heatCapacity = n.density * m_areaCross;
    m_lengthAustenite = smaAusteniteLength(n);
    m_damping = smaDamping(n);
    m_mass = n.loadKg;
    m_stress0 = m_mass * n.gravity / m_areaCross;
    m_temps = smaShiftedTemperatures(n, m_stress0);

    configureGains();

    // beta_peak: nominal major heating branch (xi_M = 1) at the middle of the band.
    {
        const SmaBranch major{true, 1.0};
        const double tMid = 0.5 * (m_temps.as + m_temps.af);
        m_branch = major;
        m_temperature = tMid;
        double alpha = 0.0, beta = 0.0;
        evaluateModel(0.0, 0.0, &alpha, &beta);
        m_betaMin = m_params.betaFloorFraction * beta;
    }
    reset();
}

void FlcController::configureGains()
{
    const SmaParams &n = m_params.nominal;
    const double p1 = m_params.poles[0], p2 = m_params.poles[1], p3 = m_params.poles[2];
    m_k[2] = p1 + p2 + p3;
    m_k[1] = p1 * p2 + p1 * p3 + p2 * p3;
    m_k[0] = p1 * p2 * p3;

    // Observer of the triple integrator, exact ZOH discretisation.
    const double ts = n.samplePeriod;
    Eigen::Matrix3d phi;
    phi << 1.0, ts, 0.5 * ts * ts, 0.0, 1.0, ts, 0.0, 0.0, 1.0;
    const Eigen::Vector3d gamma(ts * ts * ts / 6.0, 0.5 * ts * ts, ts);
    const Eigen::RowVector3d c(1.0, 0.0, 0.0);
    Eigen::Matrix3d obs;
    obs.row(0) = c;
    obs.row(1) = c * phi;
    obs.row(2) = c * phi * phi;
    // Desired characteristic polynomial (z - zo)^3 evaluated at Phi (Ackermann).
    const double zo = std::exp(-m_params.observerPole * ts);
    const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d a = phi - zo * eye;
    const Eigen::Matrix3d charPoly = a * a * a;
    const Eigen::Vector3d l = charPoly * obs.inverse() * Eigen::Vector3d(0.0, 0.0, 1.0);
    const Eigen::Vector3d k = phi.inverse() * l;
    for (int i = 0; i < 3; ++i) {
        m_gamma[i] = gamma(i);
        m_gain[i] = k(i);
        for (int j = 0; j < 3; ++j)
            m_phi[i][j] = phi(i, j);
    }
}

void FlcController::reset()
{
    m_branch = SmaBranch{true, 1.0};
    m_temperature = m_params.nominal.initialTemperature;
    m_xi = smaBranchXi(m_branch, m_temps, m_temperature, nullptr);
    for (int i = 0; i < 3; ++i) {
        m_z[i] = 0.0;
        m_ref[i] = 0.0;
    }
    m_alpha = 0.0;
    m_beta = 0.0;
    m_fallback = false;
    resetRecord(0.0);
}

void FlcController::evaluateModel(double velocity, double acceleration, double *alpha, double *beta)
{
    const SmaParams &n = m_params.nominal;
    double dXidT = 0.0;
    m_xi = smaBranchXi(m_branch, m_temps, m_temperature, &dXidT);
    const double e = m_xi * n.youngMartensite + (1.0 - m_xi) * n.youngAustenite;
    const double staticStrain = m_stress0 / e;
    const double dSigmaDXi =
        (n.youngMartensite - n.youngAustenite) * staticStrain - e * n.maxStrain;
    const double cap = m_heatCapacity * (n.specificHeat + n.latentHeat * std::fabs(dXidT));
    const double g1 = m_areaCross / m_mass * dSigmaDXi * dXidT;
    const double x1 = m_temperature - n.ambientTemperature;
    *alpha = g1 * (-n.convection * m_perimeter * x1) / cap -
             m_areaCross * e / (m_mass * m_lengthAustenite) * velocity -
             m_damping / m_mass * acceleration;
    *beta = std::max(0.0, g1 * n.resistancePerMetre / cap);
}

void FlcController::propagateTemperature(double current)
{
    const SmaParams &n = m_params.nominal;
    const double currentSq = current * current;
    const double h = n.samplePeriod / n.substeps;
    auto rate = [&](double t) {
        double dXidT = 0.0;
        smaBranchXi(m_branch, m_temps, t, &dXidT);
        const double cap = m_heatCapacity * (n.specificHeat + n.latentHeat * std::fabs(dXidT));
        return (currentSq * n.resistancePerMetre -
                n.convection * m_perimeter * (t - n.ambientTemperature)) /
               cap;
    };
    for (int i = 0; i < n.substeps; ++i) {
        double k1 = rate(m_temperature);
        const bool heating = k1 > 0.0;
        if (std::fabs(k1) > 1e-9 && heating != m_branch.heating) {
            const double xi = smaBranchXi(m_branch, m_temps, m_temperature, nullptr);
            m_branch = smaReanchor(heating, m_temps, m_temperature, xi);
            k1 = rate(m_temperature); // the slope on the new branch
        }
        const double k2 = rate(m_temperature + 0.5 * h * k1);
        const double k3 = rate(m_temperature + 0.5 * h * k2);
        const double k4 = rate(m_temperature + h * k3);
        m_temperature += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        m_temperature = std::clamp(m_temperature, -273.15, kMeltingPoint);
    }
    m_xi = smaBranchXi(m_branch, m_temps, m_temperature, nullptr);
}

double FlcController::step(double y, double yRefNext)
{
    const double ts = m_params.nominal.samplePeriod;
    if (!std::isfinite(y))
        y = started() ? m_z[0] : 0.0; // a lost sample: carry on with the prediction
    if (!std::isfinite(yRefNext))
        yRefNext = started() ? lastTarget() : y;

    if (beginStep(yRefNext)) {
        m_z[0] = y;
        m_z[1] = m_z[2] = 0.0;
        m_ref[0] = y;
        m_ref[1] = m_ref[2] = 0.0;
    } else {
        // Predict with what was applied over the last sample.
        const double applied = lastInput();
        propagateTemperature(applied);
        const double va = m_alpha + m_beta * applied * applied;
        double next[3];
        for (int i = 0; i < 3; ++i)
            next[i] = m_phi[i][0] * m_z[0] + m_phi[i][1] * m_z[1] + m_phi[i][2] * m_z[2] +
                      m_gamma[i] * va;
        for (int i = 0; i < 3; ++i)
            m_z[i] = next[i];
    }
    // Correct with the measurement.
    const double innovation = y - m_z[0];
    for (int i = 0; i < 3; ++i)
        m_z[i] += m_gain[i] * innovation;

    // Reference model and its third derivative for the target y*(k+1).
    double r[3] = {m_ref[0], m_ref[1], m_ref[2]};
    double rJerk = 0.0;
    const double pr = m_params.referencePole;
    if (pr > 0.0) {
        auto jerk = [&](const double *s) {
            return pr * pr * pr * (yRefNext - s[0]) - 3.0 * pr * pr * s[1] - 3.0 * pr * s[2];
        };
        rJerk = jerk(m_ref);
        double k[4][3];
        double s[3];
        auto deriv = [&](const double *st, double *d) {
            d[0] = st[1];
            d[1] = st[2];
            d[2] = jerk(st);
        };
        deriv(m_ref, k[0]);
        for (int i = 0; i < 3; ++i)
            s[i] = m_ref[i] + 0.5 * ts * k[0][i];
        deriv(s, k[1]);
        for (int i = 0; i < 3; ++i)
            s[i] = m_ref[i] + 0.5 * ts * k[1][i];
        deriv(s, k[2]);
        for (int i = 0; i < 3; ++i)
            s[i] = m_ref[i] + ts * k[2][i];
        deriv(s, k[3]);
        for (int i = 0; i < 3; ++i)
            m_ref[i] += ts / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    } else {
        r[0] = yRefNext;
        r[1] = r[2] = 0.0;
    }

    double alpha = 0.0, beta = 0.0;
    evaluateModel(m_z[1], m_z[2], &alpha, &beta);
    const double uHatMin = m_params.currentMin * m_params.currentMin;
    const double uHatMax = m_params.currentMax * m_params.currentMax;
    double uHat = 0.0;
    m_fallback = beta < m_betaMin;
    if (m_fallback) {
        const SmaParams &n = m_params.nominal;
        const double gap = yRefNext - y;
        double target = m_temperature;
        // At least kFallbackStep away from T^: a branch reversed inside a band (beta = 0 on
        // the flat part of the new branch) must be left, not held.
        constexpr double kFallbackStep = 2.0; // K
        if (gap > m_params.fallbackDeadband)
            target = std::max(m_temps.as + 0.1 * (m_temps.af - m_temps.as),
                              m_temperature + kFallbackStep);
        else if (gap < -m_params.fallbackDeadband)
            target = std::min(m_temps.ms - 0.1 * (m_temps.ms - m_temps.mf),
                              m_temperature - kFallbackStep);
        double dXidT = 0.0;
        smaBranchXi(m_branch, m_temps, m_temperature, &dXidT);
        const double cap = m_heatCapacity * (n.specificHeat + n.latentHeat * std::fabs(dXidT));
        uHat = (n.convection * m_perimeter * (m_temperature - n.ambientTemperature) +
                cap * m_params.fallbackGain * (target - m_temperature)) /
               n.resistancePerMetre;
        m_ref[0] = y;
        m_ref[1] = m_ref[2] = 0.0;
    } else {
        const double v =
            rJerk - m_k[2] * (m_z[2] - r[2]) - m_k[1] * (m_z[1] - r[1]) - m_k[0] * (m_z[0] - r[0]);
        uHat = (v - alpha) / std::max(beta, m_betaMin);
    }
    if (!std::isfinite(uHat))
        uHat = lastInput() * lastInput(); // cannot happen with finite inputs; hold if it does
    uHat = std::clamp(uHat, uHatMin, uHatMax);
    const double current = std::sqrt(uHat);

    m_alpha = alpha;
    m_beta = beta;
    return endStep(y, yRefNext, current);
}

double FlcController::limitApplied(double applied) const
{
    return std::clamp(applied, 0.0, m_params.nominal.maxCurrent);
}

} // namespace riasmc
