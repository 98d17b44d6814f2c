#include "core/pid_controller.h"

#include "core/sample.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace riasmc {

namespace {

std::string rangeError(const char *name, double value, const char *range)
{
    std::ostringstream s;
    s.precision(6);
    s << "pid." << name << " = " << value << " is out of range: valid " << range;
    return s.str();
}

} // namespace

std::optional<std::string> validatePidParams(const PidParams &p)
{
    if (!(std::isfinite(p.kp) && p.kp >= 0.0))
        return rangeError("kp", p.kp, "[0, inf)");
    if (!(std::isfinite(p.ki) && p.ki >= 0.0))
        return rangeError("ki", p.ki, "[0, inf)");
    if (!(std::isfinite(p.kd) && p.kd >= 0.0))
        return rangeError("kd", p.kd, "[0, inf)");
    if (!(std::isfinite(p.samplePeriod) && p.samplePeriod > 0.0 && p.samplePeriod <= 10.0))
        return rangeError("sample_period", p.samplePeriod, "(0, 10] s");
    if (!(std::isfinite(p.derivativeTau) && p.derivativeTau >= 0.0 && p.derivativeTau <= 1e4))
        return rangeError("derivative_tau", p.derivativeTau, "[0, 1e4] s");
    if (!(std::isfinite(p.trackingTime) && p.trackingTime >= 0.0 && p.trackingTime <= 1e4))
        return rangeError("tracking_time", p.trackingTime, "[0, 1e4] s (0 = conditional)");
    if (!std::isfinite(p.uMin))
        return rangeError("u_min", p.uMin, "finite, < u_max");
    if (!(std::isfinite(p.uMax) && p.uMax > p.uMin))
        return rangeError("u_max", p.uMax, "finite, > u_min");
    if (!(std::isfinite(p.bias) && p.bias >= p.uMin && p.bias <= p.uMax))
        return rangeError("bias", p.bias, "[u_min, u_max]");
    return std::nullopt;
}

PidController::PidController(const PidParams &params) : m_params(params)
{
    if (auto err = validatePidParams(m_params))
        throw std::invalid_argument(*err);
    reset();
}

void PidController::reset()
{
    m_started = false;
    m_integral = 0.0;
    m_derivative = 0.0;
    m_lastY = 0.0;
    m_lastError = 0.0;
    m_lastUnclamped = m_params.bias;
    m_lastApplied = m_params.bias;
    m_yRef = m_yRefNext = 0.0;
}

double PidController::step(double y, double yRefNext)
{
    const PidParams &p = m_params;
    if (!std::isfinite(y) || !std::isfinite(yRefNext))
        return m_lastApplied; // nothing sensible to compute from: hold
    const double ts = p.samplePeriod;
    if (!m_started) {
        m_started = true;
        m_lastY = y;
        m_yRef = yRefNext;
    } else {
        // Integral update for the previous step, with the input that was really applied.
        if (p.trackingTime > 0.0) {
            m_integral +=
                p.ki * ts * m_lastError + ts / p.trackingTime * (m_lastApplied - m_lastUnclamped);
        } else {
            const bool inside = m_lastUnclamped >= p.uMin && m_lastUnclamped <= p.uMax;
            const bool unwinding = (m_lastUnclamped > p.uMax && m_lastError < 0.0) ||
                                   (m_lastUnclamped < p.uMin && m_lastError > 0.0);
            if (inside || unwinding)
                m_integral += p.ki * ts * m_lastError;
        }
        m_yRef = m_yRefNext;
    }
    const double error = yRefNext - y;
    const double tf = p.derivativeTau;
    m_derivative = tf / (tf + ts) * m_derivative - p.kd / (tf + ts) * (y - m_lastY);
    const double unclamped = p.bias + p.kp * error + m_integral + m_derivative;
    const double u = std::clamp(unclamped, p.uMin, p.uMax);

    m_lastY = y;
    m_lastError = error;
    m_lastUnclamped = unclamped;
    m_lastApplied = u;
    m_yRefNext = yRefNext;
    return u;
}

void PidController::fillSample(Sample &sample) const
{
    sample.y = m_lastY;
    sample.yRef = m_yRef;
    sample.u = m_lastApplied;
}

void PidController::overrideLastInput(double applied)
{
    if (std::isfinite(applied))
        m_lastApplied = applied;
}

} // namespace riasmc
