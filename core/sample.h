#pragma once
// One record per control cycle: everything the recorder writes and the GUI plots.
// A plain, trivially copyable struct of fixed size so that it can travel through the
// lock-free ring without allocation.

#include <cstdint>
#include <limits>

namespace riasmc {

constexpr int kMaxOrder = 6;             ///< largest na, nb supported
constexpr int kMaxTheta = 2 * kMaxOrder; ///< length of theta = nb + na
constexpr int kMaxWeights = 16;          ///< coefficients of P or Q recorded
constexpr int kMaxExtra = 16;            ///< plant / device columns, then the monitors'
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Bits of Sample::flags (text in CSV: see flagsText()).
enum SampleFlag : std::uint32_t
{
    kFlagWeightsHeld = 1u << 0, ///< step 9: singular / ill-conditioned solve, last good P, Q kept
    kFlagClamped = 1u << 1,     ///< step 11: u clamped to [u_min, u_max]
    kFlagInputHeld = 1u << 2,   ///< step 11: |t1| too small, previous input held
    kFlagSafeOutput = 1u << 3,  ///< engine: the safe output was written instead of u
    kFlagEStop = 1u << 4,       ///< engine: e-stop latched
    kFlagStaleInput = 1u << 5,  ///< engine: no fresh measurement this cycle
    kFlagDeviceError = 1u << 6, ///< engine: device reported an error
    kFlagOverrun = 1u << 7,     ///< engine: the cycle missed its deadline
    kFlagRateLimited = 1u << 8, ///< engine: the slew-rate limit changed u
    /// engine: the device's measurement was not finite or outside its declared input range;
    /// the controller was given the last valid one (the y column holds that value)
    kFlagRejectedInput = 1u << 9,
    /// engine: the controller's output or state (theta, P, Q) went non-finite; the safe
    /// output was driven and the run ended as a fault
    kFlagNonFinite = 1u << 10,
};

struct Sample
{
    long k = 0;           ///< sample index
    double t = 0.0;       ///< time of sample k in seconds
    double yRef = 0.0;    ///< y*(k)
    double y = 0.0;       ///< measured y(k)
    double u = 0.0;       ///< applied input u(k) (after limits and safety)
    double e = kNaN;      ///< model error e(k), eq. 12
    double lambda = kNaN; ///< dead-zone weight, eq. 14
    double sigmaHat = kNaN;
    double zetaHat = kNaN;
    double chi = kNaN;  ///< compensation switch, eq. 21
    double s = kNaN;    ///< sliding variable, eq. 19 (weights of step k-1)
    int nb = 0, na = 0; ///< theta = [b1..bnb, a1..ana]
    double theta[kMaxTheta] = {};
    int np = 0, nq = 0; ///< counts of recorded P and (full) Q coefficients
    double p[kMaxWeights] = {};
    double q[kMaxWeights] = {};
    double R = kNaN;
    /// rcond of the last pole-placement solve (eq. 18, core/diophantine.h); nan when there is
    /// none (fixed weights, baselines)
    double rcond = kNaN;
    std::uint32_t flags = 0;

    int nExtra = 0; ///< plant or device columns (names from the source)
    double extra[kMaxExtra] = {};

    // Timing, filled by the engine (0 in unpaced runs).
    double wakeLatencyUs = 0.0; ///< wake-up time minus deadline
    double computeUs = 0.0;     ///< read + step + write
};

} // namespace riasmc
