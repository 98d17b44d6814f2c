#pragma once
// Polynomials in the backward shift operator z^-1 with a fixed capacity, so that the
// controller's real-time step never touches the heap.
//
//   p(z^-1) = c[0] + c[1] z^-1 + ... + c[n-1] z^-(n-1)
//
// Threading: plain value type; every method except roots()/isStable() is real-time safe.

#include <array>
#include <complex>
#include <initializer_list>
#include <vector>

namespace riasmc {

class Poly
{
public:
    static constexpr int kCapacity = 24;

    Poly() = default;
    Poly(std::initializer_list<double> coefficients);
    static Poly fromArray(const double *coefficients, int count);
    static Poly fromVector(const std::vector<double> &coefficients);

    int size() const { return m_size; }
    bool empty() const { return m_size == 0; }
    /// Degree ignoring nothing: size() - 1 (an empty polynomial has degree -1).
    int degree() const { return m_size - 1; }
    /// Coefficient of z^-i; 0 outside [0, size()).
    double operator[](int i) const { return (i >= 0 && i < m_size) ? m_c[i] : 0.0; }
    double &coef(int i) { return m_c[i]; }
    const double *data() const { return m_c.data(); }
    /// Resizes to n coefficients (n <= kCapacity); new coefficients are zero.
    void resize(int n);
    std::vector<double> toVector() const;

    /// p(1) = sum of the coefficients.
    double valueAtOne() const;
    /// True if every coefficient is finite.
    bool isFinite() const;

    Poly operator*(const Poly &other) const;
    Poly operator+(const Poly &other) const;
    Poly operator-(const Poly &other) const;
    Poly scaled(double factor) const;
    /// max |a_i - b_i| over the union of both supports.
    static double maxAbsDifference(const Poly &a, const Poly &b);

    /// Roots in z of z^deg p(z^-1) = c0 z^deg + c1 z^(deg-1) + ... (leading zeros of c are
    /// an error: c0 must be non-zero). Trailing zero coefficients give roots at z = 0.
    /// Not real-time safe (allocates).
    std::vector<std::complex<double>> roots() const;
    /// All roots strictly inside the unit circle; maxModulus receives the largest |root|.
    bool isStable(double *maxModulus = nullptr) const;

private:
    std::array<double, kCapacity> m_c{};
    int m_size = 0;
};

/// The one root finder: the roots in z of c[0] z^n + c[1] z^(n-1) + ... + c[n] (the
/// eigenvalues of the companion matrix), any degree; leading zero coefficients are dropped
/// (a lower degree). Not real-time safe (allocates).
std::vector<std::complex<double>> polynomialRoots(std::vector<double> c);

} // namespace riasmc
