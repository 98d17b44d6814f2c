#include "core/diophantine.h"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <cmath>

namespace riasmc {

using SylvesterMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSylvester, kMaxSylvester>;
using SylvesterVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSylvester, 1>;

DiophantineSolution solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma)
{
    DiophantineSolution out;
    const int na = a.size() - 1;
    const int nb = b.size();
    const int dq = nb > 2 ? nb - 2 : 0;
    const int n = (na + 1) + (dq + 1);
    if (na < 1 || nb < 1 || n > kMaxSylvester || gamma.size() > n)
        return out;

    const Poly aBar = a * Poly{1.0, -1.0};
    SylvesterMatrix m = SylvesterMatrix::Zero(n, n);
    for (int j = 0; j <= na; ++j)
        for (int i = 0; i < nb && i + j < n; ++i)
            m(i + j, j) = b[i];
    for (int c = 0; c <= dq; ++c)
        for (int i = 0; i < aBar.size() && i + c < n; ++i)
            m(i + c, na + 1 + c) = aBar[i];

    SylvesterVector rhs(n);
    for (int i = 0; i < n; ++i)
        rhs(i) = gamma[i];

    Eigen::JacobiSVD<SylvesterMatrix, Eigen::ColPivHouseholderQRPreconditioner> svd(
        m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto &sv = svd.singularValues();
    const double largest = sv(0);
    const double smallest = sv(n - 1);
    out.rcond = (largest > 0.0 && std::isfinite(largest)) ? smallest / largest : 0.0;
    if (!(out.rcond >= kMinRcond))
        return out;

    const SylvesterVector x = svd.solve(rhs);
    out.p.resize(na + 1);
    for (int j = 0; j <= na; ++j)
        out.p.coef(j) = x(j);
    out.qPrime.resize(dq + 1);
    for (int c = 0; c <= dq; ++c)
        out.qPrime.coef(c) = x(na + 1 + c);
    out.q = out.qPrime * Poly{1.0, -1.0};
    out.ok = out.p.isFinite() && out.q.isFinite();
    return out;
}

} // namespace riasmc
