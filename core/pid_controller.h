#pragma once
// PID baseline with derivative on the measurement, a first-order derivative filter, output
// limits and anti-windup (back-calculation, or conditional integration when trackingTime = 0).
//
// With e(k) = r(k) - y(k), r(k) = yRefNext (the set-point the step aims at), Ts the sample
// period:
//   P(k) = Kp e(k)
//   D(k) = Tf/(Tf + Ts) D(k-1) - Kd/(Tf + Ts) (y(k) - y(k-1))   (backward Euler of
//          -Kd s/(Tf s + 1) y; D(0) = 0; Tf = 0 gives the plain difference)
//   v(k) = bias + P(k) + I(k) + D(k),   u(k) = clamp(v(k), uMin, uMax)
//   I(k+1) = I(k) + Ki Ts e(k) + (Ts/Tt) (u_applied(k) - v(k))      (back-calculation, Tt > 0)
//   I(k+1) = I(k) + Ki Ts e(k)  only if v(k) is inside the limits or e(k) drives it back
//                                                                   (conditional, Tt = 0)
// u_applied is u(k) or the value given to overrideLastInput(); the integral update is done at
// the start of the next step, so it always uses what the plant really received.
//
// Threading: construct/reset off the loop or at a cycle boundary; step(), fillSample(),
// overrideLastInput() are real-time safe (no allocation, no locks, no I/O).

#include "core/baseline_controller.h"

#include <optional>
#include <string>

namespace riasmc {

/// Defaults: tuned on the simulated SMA rig (A per m), 5 mm from a 0.3 A bias: < 0.1 mm
/// overshoot at 500 g and 700 g.
struct PidParams
{
    double kp = 15.0;            ///< proportional gain (u units per y unit)
    double ki = 1.0;             ///< integral gain, 1/s times kp units
    double kd = 5.0;             ///< derivative gain, s times kp units
    double derivativeTau = 0.05; ///< s, derivative filter time constant Tf (>= 0)
    double trackingTime = 1.0;   ///< s, back-calculation Tt (0 = conditional integration)
    double bias = 0.0;           ///< feed-forward added to the output (e.g. a bias current)
    double uMin = 0.0;           ///< output limits (SMA rig: 0..0.4 A)
    double uMax = 0.4;
    double samplePeriod = 0.005; ///< s
};

/// The PID's parameter table (core/param_table.h): the gains, the filter, the anti-windup
/// and the limits (controller.u_min, controller.u_max); samplePeriod comes from the plant.
const ParamTableOf<PidParams> &pidParamTable();

/// Refusal naming the parameter, its value and the valid range, or nullopt: the table's
/// rows, then the checks across them. Not real-time safe.
std::optional<std::string> validatePidParams(const PidParams &params);

class PidController : public BaselineController<PidParams>
{
public:
    /// Throws std::invalid_argument (validatePidParams message) on bad params. Not RT safe.
    explicit PidController(const PidParams &params = PidParams());

    const char *typeName() const override { return "pid"; }
    /// Real-time safe. Returns u within [uMin, uMax]; a NaN measurement holds the last u.
    double step(double y, double yRefNext) override;
    /// Real-time safe.
    void reset() override;

    // Live parameters (TabledController): the new gains act from the next step, the
    // integral carries over (a bumpless change).

    /// Integral term I(k) of the last step (monitoring). Real-time safe.
    double integral() const { return m_integral; }

private:
    double m_integral = 0.0;
    double m_derivative = 0.0;
    double m_lastError = 0.0;
    double m_lastUnclamped = 0.0;
};

} // namespace riasmc
