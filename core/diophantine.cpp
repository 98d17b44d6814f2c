#include "core/diophantine.h"

#include <cmath>
#include <utility>

namespace riasmc {

namespace {

/// The Sylvester matrix of order N, row-major, factorised in place by Gaussian elimination
/// with partial pivoting (P M = L U, unit L below the diagonal, U on and above it).
/// N is a template parameter so that every loop of the small sizes is unrolled.
template <int N> struct SylvesterLu
{
    double m[N][N];
    int perm[N];        ///< row perm[i] of M is row i of P M
    double invPivot[N]; ///< 1 / U_ii
    double norm1;       ///< ||M||_1 (largest column sum), before the factorisation
    bool singular;      ///< an exactly zero (or non-finite) pivot

    void factor()
    {
        norm1 = 0.0;
        for (int j = 0; j < N; ++j) {
            double col = 0.0;
            for (int i = 0; i < N; ++i)
                col += std::abs(m[i][j]);
            norm1 = col > norm1 ? col : norm1;
        }
        singular = !(norm1 > 0.0) || !std::isfinite(norm1);
        for (int i = 0; i < N; ++i)
            perm[i] = i;
        if (singular)
            return;
        for (int c = 0; c < N; ++c) {
            int best = c;
            double bestAbs = std::abs(m[c][c]);
            for (int i = c + 1; i < N; ++i) {
                const double v = std::abs(m[i][c]);
                if (v > bestAbs) {
                    bestAbs = v;
                    best = i;
                }
            }
            if (!(bestAbs > 0.0)) {
                singular = true;
                return;
            }
            if (best != c) {
                for (int j = 0; j < N; ++j)
                    std::swap(m[c][j], m[best][j]);
                std::swap(perm[c], perm[best]);
            }
            const double inv = 1.0 / m[c][c];
            invPivot[c] = inv;
            for (int i = c + 1; i < N; ++i) {
                const double f = m[i][c] * inv;
                m[i][c] = f;
                for (int j = c + 1; j < N; ++j)
                    m[i][j] -= f * m[c][j];
            }
        }
    }

    /// x = M^-1 b (b given in the original row order).
    void solve(const double *b, double *x) const
    {
        for (int i = 0; i < N; ++i) {
            double v = b[perm[i]];
            for (int j = 0; j < i; ++j)
                v -= m[i][j] * x[j];
            x[i] = v;
        }
        for (int i = N - 1; i >= 0; --i) {
            double v = x[i];
            for (int j = i + 1; j < N; ++j)
                v -= m[i][j] * x[j];
            x[i] = v * invPivot[i];
        }
    }

    /// 1 / (||M||_1 ||M^-1||_1), with ||M^-1||_1 computed exactly from the inverse (all N
    /// columns solved at once, row by row, so that the inner loops run over contiguous
    /// columns: cheap at these sizes, and no estimate that could be fooled).
    double rcond() const
    {
        if (singular)
            return 0.0;
        double inv[N][N]; // M^-1 = U^-1 L^-1 P, by forward then backward substitution
        // Forward: L Y = P I, row i of Y = row i of P - sum_j<i L_ij Y_j.
        double y[N][N];
        for (int i = 0; i < N; ++i) {
            for (int c = 0; c < N; ++c)
                y[i][c] = perm[i] == c ? 1.0 : 0.0;
            for (int j = 0; j < i; ++j) {
                const double l = m[i][j];
                for (int c = 0; c < N; ++c)
                    y[i][c] -= l * y[j][c];
            }
        }
        // Backward: U X = Y.
        for (int i = N - 1; i >= 0; --i) {
            for (int c = 0; c < N; ++c)
                inv[i][c] = y[i][c];
            for (int j = i + 1; j < N; ++j) {
                const double u = m[i][j];
                for (int c = 0; c < N; ++c)
                    inv[i][c] -= u * inv[j][c];
            }
            for (int c = 0; c < N; ++c)
                inv[i][c] *= invPivot[i];
        }
        double colSum[N] = {};
        for (int i = 0; i < N; ++i)
            for (int c = 0; c < N; ++c)
                colSum[c] += std::abs(inv[i][c]);
        double invNorm = 0.0;
        for (int c = 0; c < N; ++c)
            invNorm = colSum[c] > invNorm ? colSum[c] : invNorm;
        const double r = 1.0 / (norm1 * invNorm);
        return std::isfinite(r) ? r : 0.0;
    }
};

template <int N>
void solveOrder(const Poly &b, const Poly &aBar, const Poly &gamma, int na, int dq,
                DiophantineSolution &out)
{
    SylvesterLu<N> lu;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j)
            lu.m[i][j] = 0.0;
    for (int j = 0; j <= na; ++j)
        for (int i = 0; i < b.size() && i + j < N; ++i)
            lu.m[i + j][j] = b[i];
    for (int c = 0; c <= dq; ++c)
        for (int i = 0; i < aBar.size() && i + c < N; ++i)
            lu.m[i + c][na + 1 + c] = aBar[i];
    lu.factor();
    out.rcond = lu.rcond();
    if (!(out.rcond >= kMinRcond))
        return;
    double rhs[N], x[N];
    for (int i = 0; i < N; ++i)
        rhs[i] = gamma[i];
    lu.solve(rhs, x);
    out.p.resize(na + 1);
    for (int j = 0; j <= na; ++j)
        out.p.coef(j) = x[j];
    out.qPrime.resize(dq + 1);
    for (int c = 0; c <= dq; ++c)
        out.qPrime.coef(c) = x[na + 1 + c];
    // Q = Q' (1 - z^-1)
    out.q.resize(dq + 2);
    out.q.coef(0) = out.qPrime[0];
    for (int c = 1; c <= dq + 1; ++c)
        out.q.coef(c) = out.qPrime[c] - out.qPrime[c - 1];
    out.ok = out.p.isFinite() && out.q.isFinite();
}

} // namespace

DiophantineSolution solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma)
{
    DiophantineSolution out;
    solveDiophantine(a, b, gamma, out);
    return out;
}

void solveDiophantine(const Poly &a, const Poly &b, const Poly &gamma, DiophantineSolution &out)
{
    out.ok = false;
    out.rcond = 0.0;
    const int na = a.size() - 1;
    const int nb = b.size();
    const int dq = nb > 2 ? nb - 2 : 0;
    const int n = (na + 1) + (dq + 1);
    if (na < 1 || nb < 1 || n > kMaxSylvester || gamma.size() > n)
        return;
    // Abar = A (1 - z^-1)
    Poly aBar;
    aBar.resize(na + 2);
    aBar.coef(0) = a[0];
    for (int i = 1; i <= na + 1; ++i)
        aBar.coef(i) = a[i] - a[i - 1];
    switch (n) {
    case 3:
        solveOrder<3>(b, aBar, gamma, na, dq, out);
        break;
    case 4:
        solveOrder<4>(b, aBar, gamma, na, dq, out);
        break;
    case 5:
        solveOrder<5>(b, aBar, gamma, na, dq, out);
        break;
    case 6:
        solveOrder<6>(b, aBar, gamma, na, dq, out);
        break;
    case 7:
        solveOrder<7>(b, aBar, gamma, na, dq, out);
        break;
    case 8:
        solveOrder<8>(b, aBar, gamma, na, dq, out);
        break;
    case 9:
        solveOrder<9>(b, aBar, gamma, na, dq, out);
        break;
    case 10:
        solveOrder<10>(b, aBar, gamma, na, dq, out);
        break;
    case 11:
        solveOrder<11>(b, aBar, gamma, na, dq, out);
        break;
    case 12:
        solveOrder<12>(b, aBar, gamma, na, dq, out);
        break;
    case 13:
        solveOrder<13>(b, aBar, gamma, na, dq, out);
        break;
    case 14:
        solveOrder<14>(b, aBar, gamma, na, dq, out);
        break;
    default:
        break; // n < 3 cannot occur (na >= 1)
    }
}

} // namespace riasmc
