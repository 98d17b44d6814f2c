#include "core/poly.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace riasmc {

Poly::Poly(std::initializer_list<double> coefficients)
{
    assert(coefficients.size() <= static_cast<size_t>(kCapacity));
    for (double c : coefficients)
        m_c[m_size++] = c;
}

Poly Poly::fromArray(const double *coefficients, int count)
{
    Poly p;
    p.resize(count);
    for (int i = 0; i < count; ++i)
        p.m_c[i] = coefficients[i];
    return p;
}

Poly Poly::fromVector(const std::vector<double> &coefficients)
{
    return fromArray(coefficients.data(), static_cast<int>(coefficients.size()));
}

void Poly::resize(int n)
{
    assert(n >= 0 && n <= kCapacity);
    for (int i = m_size; i < n; ++i)
        m_c[i] = 0.0;
    m_size = n;
}

std::vector<double> Poly::toVector() const
{
    return std::vector<double>(m_c.begin(), m_c.begin() + m_size);
}

double Poly::valueAtOne() const
{
    double sum = 0.0;
    for (int i = 0; i < m_size; ++i)
        sum += m_c[i];
    return sum;
}

bool Poly::isFinite() const
{
    for (int i = 0; i < m_size; ++i)
        if (!std::isfinite(m_c[i]))
            return false;
    return true;
}

Poly Poly::operator*(const Poly &other) const
{
    Poly r;
    if (m_size == 0 || other.m_size == 0)
        return r;
    r.resize(m_size + other.m_size - 1);
    for (int i = 0; i < m_size; ++i)
        for (int j = 0; j < other.m_size; ++j)
            r.m_c[i + j] += m_c[i] * other.m_c[j];
    return r;
}

Poly Poly::operator+(const Poly &other) const
{
    Poly r;
    r.resize(std::max(m_size, other.m_size));
    for (int i = 0; i < r.m_size; ++i)
        r.m_c[i] = (*this)[i] + other[i];
    return r;
}

Poly Poly::operator-(const Poly &other) const
{
    return *this + other.scaled(-1.0);
}

Poly Poly::scaled(double factor) const
{
    Poly r = *this;
    for (int i = 0; i < m_size; ++i)
        r.m_c[i] *= factor;
    return r;
}

double Poly::maxAbsDifference(const Poly &a, const Poly &b)
{
    double worst = 0.0;
    const int n = std::max(a.size(), b.size());
    for (int i = 0; i < n; ++i)
        worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
}

std::vector<std::complex<double>> polynomialRoots(std::vector<double> c)
{
    while (!c.empty() && c.front() == 0.0)
        c.erase(c.begin());
    std::vector<std::complex<double>> result;
    const int m = static_cast<int>(c.size()) - 1;
    if (m < 1)
        return result;
    // Companion matrix of c0 z^m + c1 z^(m-1) + ... + cm, normalised by c0.
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(m, m);
    for (int j = 0; j < m; ++j)
        companion(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
    for (int i = 1; i < m; ++i)
        companion(i, i - 1) = 1.0;
    Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, false);
    const auto &values = solver.eigenvalues();
    for (int i = 0; i < m; ++i)
        result.push_back(values(i));
    return result;
}

std::vector<std::complex<double>> Poly::roots() const
{
    if (m_size <= 1 || m_c[0] == 0.0)
        return {};
    return polynomialRoots(toVector());
}

bool Poly::isStable(double *maxModulus) const
{
    double worst = 0.0;
    if (m_size == 0 || m_c[0] == 0.0 || !isFinite()) {
        if (maxModulus)
            *maxModulus = std::numeric_limits<double>::infinity();
        return false;
    }
    for (const auto &root : roots())
        worst = std::max(worst, std::abs(root));
    if (maxModulus)
        *maxModulus = worst;
    return worst < 1.0;
}

} // namespace riasmc
