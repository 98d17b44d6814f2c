#pragma once
// The robust indirect adaptive sliding-mode controller (paper Section III, eqs. 12-21),
// step by step as docs/algorithm.md describes it. At step k, with the measured y(k) and the
// reference one step ahead y*(k+1):
//
//   1. phi(k)   = [u(k-1) .. u(k-nb), -y(k-1) .. -y(k-na)]                    (eq. 9)
//   2. e(k)     = y(k) - phi^T theta_prev                                     (eq. 12)
//   3. r        = r + phi^T phi                                               (eq. 13)
//   4. lambda   = 1 - sigma_prev/|e| if |e| > sigma_prev, else 0              (eq. 14)
//   5. theta    = theta_prev + eps lambda phi e / r                           (eq. 15)
//   6. sigma    = sigma_prev + eps lambda |e| / r                             (eq. 16)
//   7. zeta(k)  = y(k) - phi^T theta        (the new theta)                   (eq. 17)
//   8. chi      = 0 if |e| > chi_bar sigma_prev, else 1                       (eq. 21)
//   9. Gamma    = P B + Q' (1 - z^-1) A     (Diophantine, or fixed P, Q')     (eq. 18)
//  10. R = P(1);  P = p0 A + z^-1 S;  T = p0 B + Q
//  11. t1 u(k)  = R y*(k+1) - sum_j s_j y(k-j+1) - p0 chi zeta(k)
//                 - sum_{i>=2} t_i u(k-i+1), clamped to [u_min, u_max]        (eq. 20)
//  12. shift the histories (the applied u enters every later regressor).
//
// The monitoring sliding variable s(k) = P y(k) + Q u(k-1) - R y*(k) (eq. 19) uses the
// weights of step k-1 (s(0) = 0).
//
// If the solve of step 9 is singular or ill-conditioned (rcond < kMinRcond) the last good
// P, Q are kept and kFlagWeightsHeld is raised. Step 9 depends only on theta and Gamma: when
// the dead zone left theta unchanged (lambda = 0) its result is the last one, and the solve
// is skipped (the same weights, flag and rcond as solving again would give); if |t1| is negligible
// the previous input is held (kFlagInputHeld). Nothing here ever emits NaN or Inf.
//
// Threading: construction, validate(), setParams() off the loop; applyValidated(), step(),
// reset(), fillSample() are real-time safe (no heap, no locks).

#include "core/controller.h"
#include "core/deadzone_estimator.h"
#include "core/diophantine.h"
#include "core/params.h"
#include "core/poly.h"
#include "core/sample.h"

#include <cstdint>
#include <optional>

namespace riasmc {

/// Everything carried between steps, and the last step's intermediate values.
struct RiasmcState
{
    static constexpr int kHistory = Poly::kCapacity;
    long k = 0;
    Poly theta; ///< [b1..bnb, a1..ana] after the last step
    double sigmaHat = 0.0;
    double r = 1.0;
    double e = 0.0, lambda = 0.0, zetaHat = 0.0, chi = 0.0, s = 0.0;
    bool haveWeights = false; ///< a good P, Q exists
    Poly p, q, qPrime;        ///< last good weights (Q = Q'(1 - z^-1))
    double R = 0.0;           ///< P(1) of the weights in use
    double t1 = 0.0;
    double yHist[kHistory] = {}; ///< yHist[i] = y(k-1-i)
    double uHist[kHistory] = {}; ///< uHist[i] = u(k-1-i), applied inputs
    double yRefPrev = 0.0;       ///< y*(k) as given at step k-1
    double u = 0.0;              ///< last applied input
    std::uint32_t flags = 0;
    double rcond = 0.0;       ///< of the last Diophantine solve
    bool lastSolveOk = false; ///< the last solve succeeded (its result is in p, q)
    bool weightsStale = true; ///< parameters changed since the last solve
};

class RiasmcController final : public Controller
{
public:
    /// @throws std::invalid_argument with ParamError::message() if params are invalid.
    explicit RiasmcController(const RiasmcParams &params = RiasmcParams{});

    const char *typeName() const override;
    double step(double y, double yRefNext) override;
    void reset() override;
    void fillSample(Sample &sample) const override;
    void overrideLastInput(double applied) override;
    const ParamTable *paramTable() const override { return &riasmcParamTable(); }
    ParamValues paramValues() const override { return riasmcParamTable().values(m_params); }
    std::optional<ParamError> checkParams(const ParamValues &values) const override;
    void applyParams(const ParamValues &values) override;

    /// Validates and applies; on refusal the controller keeps its previous parameters.
    std::optional<ParamError> setParams(const RiasmcParams &params);
    /// Applies parameters already validated by validate() (real-time safe). A change of
    /// na or nb resets the controller; theta0, sigma0 and r0 take effect at the next reset.
    void applyValidated(const RiasmcParams &params);
    const RiasmcParams &params() const { return m_params; }
    const RiasmcState &state() const { return m_state; }

    /// Columns recorded for P and Q (constant for a given na, nb and fixed sizes).
    int recordedP() const;
    int recordedQ() const;

private:
    void computeWeights(bool thetaChanged);
    RiasmcParams m_params;
    RiasmcState m_state;
    DiophantineSolution m_solution; ///< scratch of step 9
    DeadZoneEstimator m_estimator;
};

} // namespace riasmc
