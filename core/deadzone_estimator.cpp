#include "core/deadzone_estimator.h"

#include <cmath>

namespace riasmc {

void DeadZoneEstimator::reset(const Poly &theta0, double sigma0, double r0)
{
    m_theta = theta0;
    m_sigmaHat = sigma0;
    m_r = r0;
}

DeadZoneEstimator::Step DeadZoneEstimator::update(const double *phi, double y, double epsilon,
                                                  double chiBar)
{
    const int n = m_theta.size();
    Step out;
    double prediction = 0.0, phiNorm2 = 0.0;
    for (int i = 0; i < n; ++i) {
        prediction += phi[i] * m_theta[i];
        phiNorm2 += phi[i] * phi[i];
    }
    const double e = y - prediction; // eq. 12
    m_r += phiNorm2;                 // eq. 13
    const double sigmaPrev = m_sigmaHat;
    const double absE = std::abs(e);
    const double lambda = absE > sigmaPrev ? 1.0 - sigmaPrev / absE : 0.0; // eq. 14
    const double gain = epsilon * lambda / m_r;
    for (int i = 0; i < n; ++i)
        m_theta.coef(i) += gain * phi[i] * e; // eq. 15
    m_sigmaHat = sigmaPrev + gain * absE;     // eq. 16
    double newPrediction = 0.0;
    for (int i = 0; i < n; ++i)
        newPrediction += phi[i] * m_theta[i];
    out.zetaHat = y - newPrediction;                 // eq. 17
    out.chi = absE > chiBar * sigmaPrev ? 0.0 : 1.0; // eq. 21, eta(t-1) = sigma(k-1)
    out.e = e;
    out.lambda = lambda;
    return out;
}

} // namespace riasmc
