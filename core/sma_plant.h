#pragma once
// The simulated SMA rig of the paper's Section VI: a NiTi (Flexinol) wire heated by a current,
// lifting a hanging load, displacement read by a potentiometer. Described in docs/plant-models.md.
//
// State: wire temperature T, displacement x (contraction lifts the load: positive; x = 0 at the
// length of the cold, fully martensitic wire under the initial load, which is the start length
// for the default initial temperature), velocity v, martensite fraction xi (1 = martensite) with
// the memory of the branch being followed.
//
// Per metre of wire, with A_c = pi d^2/4 and A_s = pi d (perimeter):
//
//   thermal:     rho A_c c_eff(T) dT/dt = I^2 R' - h A_s (T - T_amb),
//                c_eff = c_p + dH |dxi/dT|               (latent heat inside the band)
//   heating:     xi = (xi_M/2) [cos(a_A (T - A_s')) + 1]          A_s' < T < A_f'
//                (xi = xi_M below A_s', 0 above A_f')
//   cooling:     xi = ((1 - xi_A)/2) cos(a_M (T - M_f')) + (1 + xi_A)/2   M_f' < T < M_s'
//                (xi = xi_A above M_s', 1 below M_f')
//   a_A = pi/(A_f - A_s), a_M = pi/(M_s - M_f), X' = X + sigma_s/C_X where sigma_s is the static
//   load stress m g / A_c (stressFilterTau = 0) or the wire stress low-pass filtered with
//   stressFilterTau (default). Feeding the instantaneous stress back would make the loop stiff.
//   minor loops: at a reversal of sign(dT/dt) the entered branch is re-anchored so that xi is
//                continuous: heating xi_M = 2 xi/(k_A + 1), k_A = cos(a_A (T - A_s')); cooling
//                xi_A = (2 xi - (1 + k_M))/(1 - k_M), k_M = cos(a_M (T - M_f')); outside the
//                band the anchor is xi itself. xi is a function of T on the branch, so it is
//                held while T does not move. The branch memory (and the filtered stress) are
//                updated once per accepted RK4 substep, never inside the stages.
//   constitutive: E(xi) = xi E_M + (1 - xi) E_A,
//                 sigma = max(0, E(xi) (L/L_A - 1 - eps_L xi)),  L = L_ref - x
//   mechanics:   m x'' = A_c sigma - m g - b x' + F_ext(t),  b = 2 zeta sqrt(k_A m_0),
//                k_A = E_A A_c / L_A (austenite wire stiffness), m_0 the initial load
//   reference:   L_A = L_ref / (1 + eps_L + sigma_0/E_M), sigma_0 = m_0 g / A_c, L_ref = L0.
//   sensor:      y = quantise(filter(x + d_lateral(t) + noise)), clamped to the potentiometer
//                range [sensorOffset, sensorOffset + sensorStroke], plus sensorZero (the
//                reading at x = 0 of a rig's sensor; 0 by default).
//
// Integration: fixed-step RK4, `substeps` per sample period, the current held over the sample.
// The input current is clamped to [0, maxCurrent]; a NaN input counts as 0 A. The temperature
// saturates at kMeltingPoint (the model knows nothing of a wire burning through); so no finite
// input gives NaN.
//
// Threading: construct and reset() off the loop (or at a cycle boundary); output(), advance(),
// time() and the extra*() accessors are real-time safe (no allocation, no locks, no I/O).

#include "core/params.h"
#include "core/plant.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace riasmc {

/// A change of the hanging mass at a given time (a load added or removed).
struct SmaLoadEvent
{
    double time = 0.0;    ///< s
    double deltaKg = 0.0; ///< kg, positive = added
};

/// A force pulse on the load: F_ext = sign * force during [time, time + duration).
struct SmaForcePulse
{
    double time = 0.0;     ///< s
    double duration = 0.1; ///< s
    double force = 1.0;    ///< N, magnitude (>= 0)
    int sign = -1;         ///< +1 upward (with the contraction), -1 downward
};

/// A lateral force on the load over [start, end): seen as continuous non-Gaussian noise on the
/// measured output, d = c + s, with c a first-order filtered Gaussian process (std, time
/// constant) and s impulsive components: Poisson arrivals (rate per second) of spikes with
/// Laplace-distributed amplitude (scale) decaying with impulseTau. Seeded by SmaParams::seed.
struct SmaLateralDisturbance
{
    bool enabled = false;
    double start = 10.0;          ///< s
    double end = 30.0;            ///< s
    double filteredStd = 0.1e-3;  ///< m, stationary std of c
    double filterTau = 0.2;       ///< s
    double impulseRate = 2.0;     ///< 1/s
    double impulseScale = 0.2e-3; ///< m, Laplace scale of a spike amplitude
    double impulseTau = 0.05;     ///< s
};

/// Every parameter of the simulated rig, SI units unless stated (temperatures in deg C).
/// Defaults: docs/plant-models.md, "`sma`: a shape-memory-alloy wire lifting a load".
struct SmaParams
{
    double diameter = 0.25e-3;             ///< m (paper VI-A)
    double length = 0.34;                  ///< m, L0 (paper VI-A)
    double density = 6450.0;               ///< kg/m^3 (Dynalloy)
    double specificHeat = 837.0;           ///< J/(kg K), c_p (Dynalloy)
    double latentHeat = 24.2e3;            ///< J/kg, dH (Dynalloy)
    double resistancePerMetre = 20.0;      ///< Ohm/m, R'
    double convection = 45.0;              ///< W/(m^2 K), h (range 30..65)
    double ambientTemperature = 22.0;      ///< deg C
    double austeniteStart = 70.0;          ///< deg C, stress-free A_s
    double austeniteFinish = 80.0;         ///< deg C, stress-free A_f
    double martensiteStart = 54.0;         ///< deg C, stress-free M_s
    double martensiteFinish = 44.0;        ///< deg C, stress-free M_f
    double stressCoeffAustenite = 10.3e6;  ///< Pa/deg C, C_A
    double stressCoeffMartensite = 10.3e6; ///< Pa/deg C, C_M
    double youngAustenite = 75e9;          ///< Pa, E_A
    double youngMartensite = 28e9;         ///< Pa, E_M
    double maxStrain = 0.04;               ///< eps_L (paper: 4 %)
    double loadKg = 0.5;                   ///< kg, initial hanging mass (paper: 0.5, 0.7, 1.0)
    double dampingRatio = 0.2;             ///< zeta of the wire-mass mode (no published value)
    double gravity = 9.81;                 ///< m/s^2
    double stressFilterTau = 0.5;          ///< s; 0 = static load stress m(t) g / A_c
    double maxCurrent = 2.0;               ///< A, input clamp of the model
    double driverMaxCurrent = 0.4;         ///< A, the rig's current driver: u in 0..0.4 A

    double noiseStd = 2e-6;       ///< m, potentiometer white noise (0 = none)
    int quantBits = 12;           ///< ADC bits over the sensor stroke (0 = none)
    double sensorStroke = 0.025;  ///< m, potentiometer range
    double sensorOffset = -0.005; ///< m, lower end of the range relative to x = 0
    double sensorFilterTau = 0.0; ///< s, first-order sensor filter (0 = none)
    /// m, the sensor's reading at x = 0 (a rig's potentiometer zero): added to the clamped,
    /// quantised reading
    double sensorZero = 0.0;
    std::uint64_t seed = 1; ///< noise and disturbance seed

    int substeps = 5;                 ///< RK4 substeps per sample (5 at 200 Hz = 1 kHz)
    double samplePeriod = 0.005;      ///< s (200 Hz)
    double initialTemperature = 22.0; ///< deg C; the start is on the major heating branch

    std::vector<SmaLoadEvent> loadEvents;
    std::vector<SmaForcePulse> forcePulses;
    SmaLateralDisturbance lateral;
};

/// Dynalloy's recommended maximum stress; above it validateSmaParams() warns.
constexpr double kSmaRecommendedStress = 172e6; // Pa
/// Temperature ceiling of the model (NiTi melts near 1310 deg C).
constexpr double kMeltingPoint = 1310.0;

/// Checks every parameter: each row of smaParamTable() (core/plant_table.h), then
/// smaModelCheck. Returns the refusal (naming plant.KEY, the value and what is valid) or
/// nullopt; a load stress above 172 MPa (initial or after a load event) is written to
/// *warning (if given) without refusing. Not real-time safe (allocates).
std::optional<std::string> validateSmaParams(const SmaParams &params, std::string *warning);
/// The checks across the table's rows: the order of the transformation temperatures, the
/// driver's range within the model's, the disturbance schedules and enough integration
/// substeps for the wire-mass mode. Not real-time safe.
std::optional<ParamError> smaModelCheck(const SmaParams &params);

/// Martensite fraction on one branch of the Liang-Rogers kinetics, and the branch memory.
struct SmaBranch
{
    bool heating = true; ///< following the heating (austenite) branch
    double anchor = 1.0; ///< xi_M on heating, xi_A on cooling
};

/// Transformation temperatures shifted by a stress (the primed ones of the spec).
struct SmaShiftedTemperatures
{
    double as = 0.0, af = 0.0, ms = 0.0, mf = 0.0;
    double aA = 0.0, aM = 0.0; ///< pi / (af - as), pi / (ms - mf): the bands' cosine rates
};

/// Stress-shifted temperatures: X' = X + stress / C_X. Real-time safe.
SmaShiftedTemperatures smaShiftedTemperatures(const SmaParams &params, double stress);
/// xi(T) on the given branch and, if dXidT is given, its slope (<= 0). Real-time safe.
double smaBranchXi(const SmaBranch &branch, const SmaShiftedTemperatures &temps, double t,
                   double *dXidT);
/// The branch entered at temperature t with fraction xi, re-anchored so that xi is continuous.
/// Real-time safe.
SmaBranch smaReanchor(bool heating, const SmaShiftedTemperatures &temps, double t, double xi);
/// Steady wire temperature at a constant current: T_amb + I^2 R' / (h A_s). Real-time safe.
double smaSteadyTemperature(const SmaParams &params, double current);
/// L_A = L0 / (1 + eps_L + sigma_0/E_M), sigma_0 = m_0 g / A_c (stress-free austenite length).
double smaAusteniteLength(const SmaParams &params);
/// b = 2 zeta sqrt(k_A m_0), k_A = E_A A_c / L_A: the damper of the wire-mass mode, N s/m.
double smaDamping(const SmaParams &params);

/// The true state of the simulated wire (what the sensor does not show).
struct SmaState
{
    double temperature = 0.0; ///< deg C
    double xi = 1.0;          ///< martensite fraction
    double x = 0.0;           ///< m, displacement (contraction positive)
    double v = 0.0;           ///< m/s
};

class SmaPlant : public Plant
{
public:
    /// Throws std::invalid_argument with validateSmaParams()'s message if the params are
    /// refused. Not real-time safe.
    explicit SmaPlant(const SmaParams &params = SmaParams());

    const SmaParams &params() const { return m_params; }

    const char *typeName() const override { return "sma"; }
    double samplePeriod() const override { return m_params.samplePeriod; }
    /// Initial state, time 0, random generator restarted from the seed. Real-time safe.
    void reset() override;
    /// Measured displacement y(k) in m. Real-time safe.
    double output() const override { return m_output; }
    /// Holds the current u (A, clamped to [0, maxCurrent], NaN -> 0) over one sample period.
    /// Real-time safe.
    void advance(double u) override;
    double time() const override { return static_cast<double>(m_k) * m_params.samplePeriod; }
    const char *outputUnit() const override { return "m"; }
    const char *inputUnit() const override { return "A"; }
    const char *outputName() const override { return "displacement"; }
    const char *inputName() const override { return "current"; }
    /// The current driver's range, 0 .. driverMaxCurrent.
    double inputMin() const override { return 0.0; }
    double inputMax() const override { return m_params.driverMaxCurrent; }

    /// Columns: T_C, xi, stress_MPa, load_kg, x_true_m, i_A. Real-time safe.
    int extraCount() const override;
    const char *extraName(int i) const override;
    double extraValue(int i) const override;

    /// The true state at the current sample. Real-time safe.
    SmaState trueState() const { return m_state; }
    /// Wire stress in Pa at the current sample. Real-time safe.
    double wireStress() const { return m_stress; }
    /// Hanging mass in kg at the current sample (initial load plus the events so far).
    double currentLoad() const { return m_mass; }
    /// Branch currently followed (for tests of the hysteresis memory).
    SmaBranch branch() const { return m_branch; }
    /// Static equilibrium displacement for a fraction xi under a mass (quasi-static stroke).
    double equilibriumDisplacement(double xi, double massKg) const;
    /// Steady temperature at a constant current (smaSteadyTemperature with these params).
    double steadyTemperature(double current) const
    {
        return smaSteadyTemperature(m_params, current);
    }

private:
    struct Derivative
    {
        double dT, dx, dv;
    };
    Derivative derivative(double temperature, double x, double v, double currentSq,
                          double force) const;
    void substep(double currentSq, double tStart, double h);
    double externalForce(double t) const;
    double massAt(double t) const;
    double stressOf(double x, double xi) const;
    void updateLateral();
    void updateOutput();
    double uniform();  // (0, 1)
    double gaussian(); // N(0, 1)

    SmaParams m_params;
    // Derived constants.
    double m_areaCross = 0.0;    // A_c
    double m_perimeter = 0.0;    // A_s
    double m_heatCapacity = 0.0; // rho A_c, per metre
    double m_lengthAustenite = 0.0;
    double m_damping = 0.0; // b
    double m_lsb = 0.0;
    double m_stressFilterGain = 0.0; // 1 - exp(-h / stressFilterTau), h = one substep
    double m_sensorFilterGain = 0.0; // 1 - exp(-samplePeriod / sensorFilterTau)

    long m_k = 0;
    SmaState m_state;
    SmaBranch m_branch;
    SmaShiftedTemperatures m_temps;
    double m_shiftStress = 0.0;
    double m_stress = 0.0;
    double m_mass = 0.0;
    double m_current = 0.0;
    double m_filtered = 0.0; // sensor filter state
    double m_lateralC = 0.0;
    double m_lateralS = 0.0;
    double m_output = 0.0;
    std::uint64_t m_rng = 0;
    bool m_haveSpare = false;
    double m_spare = 0.0;
};

} // namespace riasmc
