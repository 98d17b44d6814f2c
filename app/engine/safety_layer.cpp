#include "app/engine/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace riasmc {

const char *SafetyLayer::checkInput(int status, long k)
{
    if (status != static_cast<int>(LoopIo::Status::Stale)) {
        m_stale = 0;
        return nullptr;
    }
    ++m_stale;
    const int limit = m_config.watchdogCycles;
    if (limit > 0 && m_stale >= limit) {
        std::snprintf(m_fault, sizeof m_fault,
                      "watchdog: no fresh measurement for %d cycles (%.3g s) at k = %ld; outputs "
                      "driven to the safe value",
                      m_stale, m_stale * m_config.samplePeriod, k);
        return m_fault;
    }
    return nullptr;
}

const char *SafetyLayer::checkOutput(double u, Sample &sample, long k)
{
    bool finite = std::isfinite(u);
    const int nTheta = std::clamp(sample.nb + sample.na, 0, kMaxTheta);
    for (int i = 0; i < nTheta; ++i)
        finite = finite && std::isfinite(sample.theta[i]);
    for (int i = 0; i < std::clamp(sample.np, 0, kMaxWeights); ++i)
        finite = finite && std::isfinite(sample.p[i]);
    for (int i = 0; i < std::clamp(sample.nq, 0, kMaxWeights); ++i)
        finite = finite && std::isfinite(sample.q[i]);
    if (finite)
        return nullptr;
    sample.flags |= kFlagNonFinite;
    std::snprintf(m_fault, sizeof m_fault,
                  "controller state went non-finite at k = %ld (u = %g, theta, P or Q NaN/Inf); "
                  "outputs driven to the safe value",
                  k, u);
    return m_fault;
}

double SafetyLayer::filterOutput(double u, Sample &sample, bool eStop)
{
    const SafetyConfig &c = m_config;
    double out = u;
    if (eStop) {
        out = c.safeOutput;
        sample.flags |= kFlagEStop | kFlagSafeOutput;
    } else {
        if (!std::isfinite(out)) {
            out = c.safeOutput;
            sample.flags |= kFlagSafeOutput;
        }
        if (out < c.outputMin || out > c.outputMax) {
            out = std::clamp(out, c.outputMin, c.outputMax);
            sample.flags |= kFlagClamped;
        }
        if (c.slewRate > 0.0 && m_havePrev) {
            const double step = c.slewRate * c.samplePeriod;
            const double limited = std::clamp(out, m_prev - step, m_prev + step);
            if (limited != out) {
                out = limited;
                sample.flags |= kFlagRateLimited;
            }
        }
    }
    m_prev = out;
    m_havePrev = true;
    return out;
}

} // namespace riasmc
