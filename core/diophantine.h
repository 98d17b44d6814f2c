#pragma once
// The pole-placement (Diophantine) equation of the paper's eq. 18 with Remark 5:
//
//   Gamma(z^-1) = P(z^-1) B(z^-1) + Q'(z^-1) (1 - z^-1) A(z^-1)
//
// with A = 1 + a1 z^-1 + .. + a_na z^-na, B = b1 + b2 z^-1 + .. + b_nb z^-(nb-1),
// deg P = na, deg Q' = max(nb - 2, 0). Writing Abar = A (1 - z^-1), the coefficients of
// z^0 .. z^-(n-1), n = (na + 1) + (deg Q' + 1), give the square Sylvester system
//
//   M [p0 .. p_na, q'0 .. q'_dq]^T = [gamma_0 .. gamma_(n-1)]^T
//
// whose column j <= na is B shifted down by j rows and whose column na+1+i is Abar
// shifted down by i rows. M is singular exactly when B and Abar share a root (for
// example B(1) = 0). Real-time safe: fixed-capacity Eigen matrices, no heap.

#include "core/poly.h"

namespace riasmc {

constexpr int kMaxSylvester = 14; ///< n <= (6 + 1) + (4 + 1) = 12 for na, nb <= 6

/// Size n of the Sylvester system for the given orders.
inline int sylvesterSize(int na, int nb)
{
    return (na + 1) + ((nb > 2 ? nb - 2 : 0) + 1);
}

struct DiophantineSolution
{
    Poly p;             ///< P, na + 1 coefficients
    Poly qPrime;        ///< Q', deg Q' + 1 coefficients
    Poly q;             ///< Q = Q' (1 - z^-1)
    double rcond = 0.0; ///< smallest / largest singular value of M
    bool ok = false;    ///< false: singular or ill-conditioned, or a non-finite result
};

/// Reciprocal condition number below which the solve is refused (weights held).
constexpr double kMinRcond = 1e-10;

/// Solves the equation above. gamma is padded with zeros to n coefficients; it must have
/// at most n. a and b must have na + 1 and nb coefficients.
DiophantineSolution solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma);

} // namespace riasmc
