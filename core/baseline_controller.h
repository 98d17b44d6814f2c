#pragma once
// The base of the baseline controllers (the FLC, the PID): a tabled controller
// (core/controller.h) that keeps the record of its last step and reports it.
//
// Threading: as core/controller.h; everything here is real-time safe.

#include "core/controller.h"
#include "core/sample.h"

#include <cmath>

namespace riasmc {

/// A baseline controller (the FLC, the PID): a tabled controller that reports its last step
/// itself. It keeps y(k), the set-point y*(k) (what the step before aimed at; the first
/// step's own target) and u(k), the input the plant received: what step() returned, or what
/// overrideLastInput() said was applied. step() calls beginStep() first and endStep() last,
/// reset() calls resetRecord().
template <class P> class BaselineController : public TabledController<P>
{
public:
    /// Fills y, yRef (y*(k)) and u; the RIASMC estimator fields stay NaN. Real-time safe.
    void fillSample(Sample &sample) const final
    {
        sample.y = m_y;
        sample.yRef = m_yRef;
        sample.u = m_u;
    }
    /// Real-time safe: a finite value, through limitApplied(), becomes u(k); the next step
    /// builds on it. A non-finite one is ignored.
    void overrideLastInput(double applied) final
    {
        if (std::isfinite(applied))
            m_u = limitApplied(applied);
    }

protected:
    using TabledController<P>::TabledController;

    /// What overrideLastInput() keeps of a finite applied value (real-time safe).
    virtual double limitApplied(double applied) const { return applied; }

    /// No step yet; u is the input before the first step (real-time safe).
    void resetRecord(double u)
    {
        m_started = false;
        m_y = m_yRef = m_yRefNext = 0.0;
        m_u = u;
    }
    /// Start of a step aiming at yRefNext: y*(k) becomes the last step's target (this
    /// step's on the first step). True on the first step after construction or reset.
    bool beginStep(double yRefNext)
    {
        const bool first = !m_started;
        m_started = true;
        m_yRef = first ? yRefNext : m_yRefNext;
        return first;
    }
    /// End of a step: records y(k), its target y*(k+1) and u(k); returns u.
    double endStep(double y, double yRefNext, double u)
    {
        m_y = y;
        m_yRefNext = yRefNext;
        m_u = u;
        return u;
    }

    bool started() const { return m_started; }
    double lastY() const { return m_y; }
    double lastInput() const { return m_u; }         ///< u(k) as the plant received it
    double lastTarget() const { return m_yRefNext; } ///< y*(k+1) of the last step

private:
    bool m_started = false;
    double m_y = 0.0, m_yRef = 0.0, m_yRefNext = 0.0, m_u = 0.0;
};

} // namespace riasmc
