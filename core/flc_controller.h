#pragma once
// Feedback-linearisation control (FLC) of the SMA wire, the paper's baseline (Section VI-B,
// eqs. 54-55; docs/plant-models.md, "The FLC baseline"). Built on the NOMINAL mechanism model
// (FlcParams::nominal: 500 g, nominal h); it never sees the simulated plant's state.
//
// Model, x1 = T - T_amb, x2 = x, x3 = v, auxiliary input u^ = I^2 (0 <= u^ <= I_max^2 = 0.16):
//   x1' = (u^ R' - h A_s x1) / C(T),          C = rho A_c c_eff(T)
//   x2' = x3
//   x3' = f3 = (A_c sigma(x2, xi(T)) - m g - b x3) / m
// Differentiating y = x2 three times gives relative degree 3, y''' = alpha(x) + beta(x) u^:
//   g1    = (A_c/m) (d sigma/d xi) (d xi/d T)
//   alpha = g1 (-h A_s x1)/C - (A_c E(xi)/(m L_A)) x3 - (b/m) x3'
//   beta  = g1 R' / C                         (>= 0; zero outside the transformation band)
// with d sigma/d xi = (E_M - E_A) s - E(xi) eps_L evaluated at the static strain
// s = sigma_0/E(xi) (sigma_0 = m g / A_c, quasi-static wire stress; the measured length with a
// mismatched xi would give a meaningless strain).
//
// Law: with e = y - r and the reference model r (below),
//   v  = r''' - k2 (y'' - r'') - k1 (y' - r') - k0 (y - r),
//   s^3 + k2 s^2 + k1 s + k0 = (s + p1)(s + p2)(s + p3)   (FlcParams::poles, rad/s, > 0)
//   u^ = (v - alpha) / max(beta, beta_min),   I = sqrt(clamp(u^, I_min^2, I_max^2)).
// beta_min = betaFloorFraction * beta_peak (beta_peak: the nominal major heating branch at
// mid-band); the division never sees less than beta_min.
//
// Fallback where beta < beta_min (outside the transformation band y''' does not depend on u^,
// so the law above would only amplify the noise of alpha): a thermal law moves the observed
// temperature to the entrance of the band that the error asks for,
//   T* = max(A_s' + 0.1 (A_f' - A_s'), T^ + 2 K)  if y* - y > fallbackDeadband  (heat)
//   T* = min(M_s' - 0.1 (M_s' - M_f'), T^ - 2 K)  if y* - y < -fallbackDeadband (cool)
//   T* = T^                        otherwise                      (hold the temperature)
//   u^ = (h A_s x1 + C fallbackGain (T* - T^)) / R', clamped as above,
// (the 2 K step leaves the flat part of a branch reversed inside a band, where beta = 0 too),
// and the reference model is held at [y, 0, 0] so that the motion starts smoothly from where
// the wire is when the band is reached.
//
// Estimates (my design):
//  - T (so xi, dxi/dT and the branch memory) from an open-loop observer: the nominal thermal
//    model and Liang-Rogers kinetics driven by the APPLIED current, integrated by RK4 with the
//    nominal substeps, the branch re-anchored once per substep (as in SmaPlant). It starts at
//    nominal.initialTemperature (set it to the bias steady temperature when starting warm).
//  - z = [y, y', y''] from a discrete Luenberger observer of the linearised chain y''' = v_a,
//    v_a = alpha + beta u^_applied (the model's prediction for the applied input), exact ZOH:
//      z-(k+1) = Phi z+(k) + Gamma v_a(k),  z+(k) = z-(k) + K (y(k) - z-_1(k)),
//      Phi = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]], Gamma = [T^3/6, T^2/2, T],
//    K = Phi^-1 L, L by Ackermann so that Phi - L C has a triple eigenvalue exp(-p_o T)
//    (FlcParams::observerPole, rad/s). It starts at [y(0), 0, 0].
//  - Reference model (FlcParams::referencePole p_r > 0): r''' = p_r^3 (y* - r) - 3 p_r^2 r'
//    - 3 p_r r'' (triple pole), one RK4 step per sample with y* = yRefNext, starting at
//    [y(0), 0, 0]; it supplies r, r', r'', r''' so that a set-point step asks for a smooth
//    motion. referencePole = 0: r = y*, derivatives zero.
//
// Tuning (simulated 500 g plant, nominal model = plant): poles {1, 1.5, 2}, reference pole 0.3,
// observer pole 20 settle at 5 mm from a 0.3 A bias with < 0.1 mm overshoot (8 noise seeds:
// MAD <= 0.07 mm). fallbackDeadband 0.15 mm: a smaller one turns a 0.07 mm overshoot into a
// full cooling traverse of the ~20 K hysteresis and a ~10 s limit cycle. The law is very
// sensitive: alpha contains -omega^2 y' (omega^2 ~ 2e4 s^-2, the wire-mass mode), so a small
// error of the velocity estimate outweighs the pole-placed feedback; faster poles or observer
// stall at the band edge. With a heavier load than nominal the band of the real wire lies
// higher than the observer's (+3.9 K at 700 g, +9.5 K at 1 kg) and there is no integral
// action: at 700 g the output creeps (3.2 mm after 40 s for a 5 mm set-point), at 1 kg it
// stays near 0. That is the degradation under load changes the paper reports, in the extreme.
//
// Threading: construct/reset off the loop or at a cycle boundary; step(), fillSample(),
// overrideLastInput() are real-time safe (no allocation, no locks, no I/O).

#include "core/baseline_controller.h"
#include "core/sma_plant.h"

#include <optional>
#include <string>

namespace riasmc {

struct FlcParams
{
    SmaParams nominal;                 ///< nominal model (defaults: 500 g, h = 45)
    double poles[3] = {1.0, 1.5, 2.0}; ///< closed-loop poles p_i (rad/s): s = -p_i
    double observerPole = 20.0;        ///< rad/s, triple pole of the z observer
    double referencePole = 0.3;        ///< rad/s, 0 = no reference model
    double currentMin = 0.0;           ///< A
    double currentMax = 0.4;           ///< A (u^ <= 0.16)
    double betaFloorFraction = 0.05;   ///< beta_min / beta_peak, in (0, 1]
    double fallbackGain = 2.0;         ///< 1/s, thermal law outside the band
    double fallbackDeadband = 0.15e-3; ///< m, |y* - y| below which the fallback holds T
};

/// The FLC's parameter table (core/param_table.h): the poles and the current limits; the
/// nominal model and the fallback's constants are not rows (they come with the plant).
const ParamTableOf<FlcParams> &flcParamTable();

/// Refusal naming the parameter, its value and the valid range, or nullopt: the nominal
/// model, the table's rows, then the checks across them. Not real-time safe.
std::optional<std::string> validateFlcParams(const FlcParams &params);

class FlcController : public BaselineController<FlcParams>
{
public:
    /// Throws std::invalid_argument (validateFlcParams message) on bad params. Not RT safe.
    explicit FlcController(const FlcParams &params = FlcParams());

    const char *typeName() const override { return "flc"; }
    /// Real-time safe. Returns the current I in A, within [currentMin, currentMax].
    double step(double y, double yRefNext) override;
    /// Real-time safe.
    void reset() override;
    // overrideLastInput() (BaselineController): the observer is driven by the applied
    // current from the next step on.

    /// Monitoring (real-time safe): observer temperature, martensite fraction, beta, z^.
    double observedTemperature() const { return m_temperature; }
    double observedXi() const { return m_xi; }
    double lastBeta() const { return m_beta; }
    /// True if the last step used the thermal fallback (beta < beta_min).
    bool inFallback() const { return m_fallback; }
    double velocityEstimate() const { return m_z[1]; }
    double referenceEstimate() const { return m_ref[0]; }

protected:
    /// New poles recompute the gains; the observer's state carries over (real-time safe).
    void paramsApplied() override { configureGains(); }
    /// An applied current within [0, nominal.maxCurrent].
    double limitApplied(double applied) const override;

private:
    void configureGains(); ///< the law's and the observer's gains from the poles (RT safe)
    void propagateTemperature(double current);
    void evaluateModel(double velocity, double acceleration, double *alpha, double *beta);

    // Nominal constants.
    double m_areaCross = 0.0, m_perimeter = 0.0, m_heatCapacity = 0.0;
    double m_lengthAustenite = 0.0, m_damping = 0.0, m_mass = 0.0, m_stress0 = 0.0;
    SmaShiftedTemperatures m_temps;
    double m_k[3] = {};      // k0, k1, k2
    double m_phi[3][3] = {}; // observer transition
    double m_gamma[3] = {};
    double m_gain[3] = {}; // current-form observer gain K
    double m_betaMin = 0.0;

    // State (the last step's y, y*, I: BaselineController).
    double m_temperature = 0.0;
    double m_xi = 1.0;
    SmaBranch m_branch;
    double m_z[3] = {};
    double m_ref[3] = {};
    double m_alpha = 0.0, m_beta = 0.0;
    bool m_fallback = false;
};

} // namespace riasmc
