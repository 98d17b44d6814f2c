#pragma once
// The dead-zone stochastic-gradient estimator (paper eqs. 12-17, 21; docs/algorithm.md,
// "One step", steps 2-8). Given the regressor phi(k) and the measurement y(k):
//
//   e      = y - phi^T theta_prev                                  (eq. 12)
//   r      = r + phi^T phi                                         (eq. 13)
//   lambda = 1 - sigma_prev/|e| if |e| > sigma_prev, else 0        (eq. 14)
//   theta  = theta_prev + eps lambda phi e / r                     (eq. 15)
//   sigma  = sigma_prev + eps lambda |e| / r                       (eq. 16)
//   zeta   = y - phi^T theta   (new theta)                         (eq. 17)
//   chi    = 0 if |e| > chi_bar sigma_prev, else 1                 (eq. 21)
//
// Lemma 1: for 0 < eps <= 2 and |zeta| <= sigma, V = |theta_hat - theta|^2 +
// (sigma_hat - sigma)^2 never increases.
//
// Threading: real-time safe (fixed capacity, no heap).

#include "core/poly.h"
#include "core/sample.h"

namespace riasmc {

class DeadZoneEstimator
{
public:
    struct Step
    {
        double e = 0.0, lambda = 0.0, zetaHat = 0.0, chi = 0.0;
    };

    /// n = nb + na parameters, theta0 of that length.
    void reset(const Poly &theta0, double sigma0, double r0);
    /// One update with the regressor phi (n values) and the measurement y.
    Step update(const double *phi, double y, double epsilon, double chiBar);

    const Poly &theta() const { return m_theta; }
    double sigmaHat() const { return m_sigmaHat; }
    double r() const { return m_r; }

private:
    Poly m_theta;
    double m_sigmaHat = 0.0;
    double m_r = 1.0;
};

} // namespace riasmc
