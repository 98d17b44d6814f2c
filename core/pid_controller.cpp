#include "core/pid_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace riasmc {

namespace {

/// The checks across rows, and of the members no row covers.
std::optional<ParamError> pidCrossCheck(const PidParams &p)
{
    if (!(std::isfinite(p.samplePeriod) && p.samplePeriod > 0.0 && p.samplePeriod <= 10.0))
        return ParamError{"pid.sample_period", formatNumber(p.samplePeriod), "(0, 10] s", {}};
    if (!(p.uMax > p.uMin))
        return ParamError{"pid.u_max",
                          formatNumber(p.uMax),
                          "u_max > u_min (u_min = " + formatNumber(p.uMin) + ")",
                          {}};
    if (!(p.bias >= p.uMin && p.bias <= p.uMax))
        return ParamError{"pid.bias", formatNumber(p.bias), "[u_min, u_max]", {}};
    return std::nullopt;
}

ParamTableOf<PidParams> *buildPidTable()
{
    using P = PidParams;
    auto *t = new ParamTableOf<P>("pid", P{}, pidCrossCheck);
    const double inf = std::numeric_limits<double>::infinity();
    t->number("pid.kp", "K_p (proportional gain)", &P::kp)
        .range(0.0, inf)
        .inUnit("u/y")
        .helpText("proportional gain (output units per measurement unit; SMA rig: A/m)");
    t->number("pid.ki", "K_i (integral gain)", &P::ki)
        .range(0.0, inf)
        .inUnit("1/s · K_p units")
        .helpText("integral gain");
    t->number("pid.kd", "K_d (derivative gain)", &P::kd)
        .range(0.0, inf)
        .inUnit("s · K_p units")
        .helpText("derivative gain (derivative on the measurement)");
    t->number("pid.derivative_tau", "T_f (derivative filter)", &P::derivativeTau)
        .range(0.0, 1e4)
        .inUnit("s")
        .helpText("derivative filter time constant (0: plain difference)");
    t->number("pid.tracking_time", "T_t (anti-windup, 0: conditional)", &P::trackingTime)
        .range(0.0, 1e4)
        .inUnit("s")
        .helpText("back-calculation tracking time (0: conditional integration)");
    t->number("pid.bias", "bias (feed-forward)", &P::bias)
        .inUnit("u")
        .helpText("feed-forward added to the output (e.g. a bias current), in [u_min, u_max]");
    t->number("u_min", "u_min", &P::uMin)
        .inUnit("u")
        .helpText("lower output limit (SMA rig default 0 A)");
    t->number("u_max", "u_max", &P::uMax)
        .inUnit("u")
        .helpText("upper output limit (SMA rig default 0.4 A), > u_min");
    return t;
}

} // namespace

const ParamTableOf<PidParams> &pidParamTable()
{
    static const ParamTableOf<PidParams> *table = buildPidTable();
    return *table;
}

std::optional<std::string> validatePidParams(const PidParams &p)
{
    if (auto e = pidParamTable().validateParams(p))
        return e->message();
    return std::nullopt;
}

PidController::PidController(const PidParams &params) : BaselineController(pidParamTable(), params)
{
    if (auto err = validatePidParams(m_params))
        throw std::invalid_argument(*err);
    reset();
}

void PidController::reset()
{
    m_integral = 0.0;
    m_derivative = 0.0;
    m_lastError = 0.0;
    m_lastUnclamped = m_params.bias;
    resetRecord(m_params.bias);
}

double PidController::step(double y, double yRefNext)
{
    const PidParams &p = m_params;
    if (!std::isfinite(y) || !std::isfinite(yRefNext))
        return lastInput(); // nothing sensible to compute from: hold
    const double ts = p.samplePeriod;
    const bool first = beginStep(yRefNext);
    const double yPrev = first ? y : lastY();
    if (!first) {
        // Integral update for the previous step, with the input that was really applied.
        if (p.trackingTime > 0.0) {
            m_integral +=
                p.ki * ts * m_lastError + ts / p.trackingTime * (lastInput() - m_lastUnclamped);
        } else {
            const bool inside = m_lastUnclamped >= p.uMin && m_lastUnclamped <= p.uMax;
            const bool unwinding = (m_lastUnclamped > p.uMax && m_lastError < 0.0) ||
                                   (m_lastUnclamped < p.uMin && m_lastError > 0.0);
            if (inside || unwinding)
                m_integral += p.ki * ts * m_lastError;
        }
    }
    const double error = yRefNext - y;
    const double tf = p.derivativeTau;
    m_derivative = tf / (tf + ts) * m_derivative - p.kd / (tf + ts) * (y - yPrev);
    const double unclamped = p.bias + p.kp * error + m_integral + m_derivative;
    const double u = std::clamp(unclamped, p.uMin, p.uMax);

    m_lastError = error;
    m_lastUnclamped = unclamped;
    return endStep(y, yRefNext, u);
}

} // namespace riasmc
