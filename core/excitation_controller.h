#pragma once
// The calibration experiment as a controller (controller.type = "excitation"): open loop, the
// current of an SmaExperiment schedule (core/sma_calibration.h) at the time of each step,
// whatever y is. It runs through the engine like any controller, so the device backends, the
// safety layer (clamp, slew rate), the watchdog and the E-STOP treat it as any run, and the
// recording is a run CSV that `calibrate` reads.
//
// Threading: as core/controller.h; step() is real-time safe (the schedule is built off the
// loop and only read).

#include "core/controller.h"
#include "core/sample.h"
#include "core/sma_calibration.h"

#include <cmath>

namespace riasmc {

class ExcitationController final : public Controller
{
public:
    /// samplePeriod: the loop's Ts (the schedule is in seconds). Not real-time safe.
    ExcitationController(SmaExperiment experiment, double samplePeriod)
        : m_experiment(std::move(experiment)), m_ts(samplePeriod)
    {
    }
    const char *typeName() const override { return "excitation"; }
    double step(double y, double yRefNext) override
    {
        m_y = y;
        m_yRef = m_k == 0 ? yRefNext : m_yRefNext;
        m_yRefNext = yRefNext;
        m_u = m_experiment.currentAt(static_cast<double>(m_k) * m_ts);
        ++m_k;
        return m_u;
    }
    void reset() override
    {
        m_k = 0;
        m_y = m_yRef = m_yRefNext = m_u = 0.0;
    }
    void fillSample(Sample &sample) const override
    {
        sample.y = m_y;
        sample.yRef = m_yRef;
        sample.u = m_u;
    }
    void overrideLastInput(double applied) override
    {
        if (std::isfinite(applied))
            m_u = applied;
    }
    const SmaExperiment &experiment() const { return m_experiment; }

private:
    SmaExperiment m_experiment;
    double m_ts;
    long m_k = 0;
    double m_y = 0.0, m_yRef = 0.0, m_yRefNext = 0.0, m_u = 0.0;
};

} // namespace riasmc
