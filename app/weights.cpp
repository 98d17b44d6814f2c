#include "app/weights.h"

#include "core/diophantine.h"

#include <complex>
#include <vector>

namespace riasmc::app {

Poly modelA(const RiasmcParams &p)
{
    std::vector<double> a(1, 1.0);
    for (int i = 0; i < p.na; ++i)
        a.push_back(p.theta0[p.nb + i]);
    return Poly::fromVector(a);
}

Poly modelB(const RiasmcParams &p)
{
    std::vector<double> b;
    for (int i = 0; i < p.nb; ++i)
        b.push_back(p.theta0[i]);
    return Poly::fromVector(b);
}

Poly modelPlacementGamma(const RiasmcParams &params, double radius)
{
    Poly gamma{1.0};
    int kept = 0;
    std::vector<std::complex<double>> fast;
    for (const std::complex<double> &r : modelA(params).roots())
        if (std::abs(r) < kFastRootRadius)
            fast.push_back(r);
    // Real factors: a real root alone, a complex pair (r, conj r) as one quadratic.
    for (const std::complex<double> &r : fast) {
        if (std::abs(r.imag()) < 1e-12) {
            gamma = gamma * Poly{1.0, -r.real()};
            ++kept;
        } else if (r.imag() > 0.0) {
            gamma = gamma * Poly{1.0, -2.0 * r.real(), std::norm(r)};
            kept += 2;
        }
    }
    for (int i = kept; i < params.na + 1; ++i)
        gamma = gamma * Poly{1.0, -radius};
    return gamma;
}

std::optional<PlacedWeights> placeWeights(const RiasmcParams &params, const Poly &gamma)
{
    const DiophantineSolution d = solveDiophantine(modelA(params), modelB(params), gamma);
    if (!d.ok)
        return std::nullopt;
    return PlacedWeights{d.p, d.qPrime};
}

} // namespace riasmc::app
