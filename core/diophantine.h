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
// example B(1) = 0).
//
// The system is solved by Gaussian elimination with partial pivoting (LU), templated on n
// so that the small sizes are unrolled; its conditioning is measured by the reciprocal
// condition number in the 1-norm, rcond = 1 / (||M||_1 ||M^-1||_1), with ||M^-1||_1
// computed exactly from the factors (n triangular solves). It is within a factor n of the
// 2-norm ratio of singular values, so kMinRcond keeps its meaning: below it the matrix is
// numerically singular (B and Abar have a common or nearly common factor) and the weights
// are held. Real-time safe: fixed-size arrays on the stack, no heap.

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
    double rcond = 0.0; ///< 1 / (||M||_1 ||M^-1||_1); 0 when singular
    bool ok = false;    ///< false: singular or ill-conditioned, or a non-finite result
};

/// Reciprocal condition number below which the solve is refused (weights held).
constexpr double kMinRcond = 1e-10;

/// Solves the equation above. gamma is padded with zeros to n coefficients; it must have
/// at most n. a and b must have na + 1 and nb coefficients.
DiophantineSolution solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma);
/// The same into an existing solution (no copy of the result; the loop's form).
void solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma, DiophantineSolution &out);

} // namespace riasmc
