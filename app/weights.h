#pragma once
// The RIASMC's weight modes (controller.weights) and the placement Gamma built from the model.
//
//   online  eq. 18 solved at every step from the current estimate theta (paper Section III)
//   fixed   the given P = controller.p_fixed, Q' = controller.q_fixed (paper Section VI-C)
//   placed  eq. 18 solved once, from theta(0) = controller.theta0 with the placement Gamma,
//           and those weights held fixed: the online weights at k = 0, frozen
//
// The placement Gamma is controller.placement_gamma (default: controller.gamma), or, with
// controller.placement_radius = r, one built from the model: Â's fast roots (|z| < 0.9)
// kept where they are (no gain is spent on moving them) and the other roots, up to order
// na + 1, placed at r (a critically damped slow part). The old controller.type values stay
// valid: riasmc-fixed = weights fixed, riasmc-fixed-placed = weights placed, and
// riasmc-fixed-model = weights placed with placement_radius 0.985.
//
// Threading: any thread (pure functions).

#include "core/params.h"
#include "core/poly.h"

#include <QString>
#include <optional>

namespace riasmc::app {

/// Roots of Â inside this radius count as fast: a model-placement Gamma keeps them.
constexpr double kFastRootRadius = 0.9;
/// The radius of riasmc-fixed-model's slow roots.
constexpr double kModelPlacementRadius = 0.985;

/// Â = 1 + a1 z^-1 + .. of theta0 = [b1..bnb, a1..ana].
Poly modelA(const RiasmcParams &params);
/// B̂ = b1 + b2 z^-1 + .. of theta0.
Poly modelB(const RiasmcParams &params);

/// Gamma of order na + 1 with Â's fast roots kept and the others at radius (0 <= r < 1).
Poly modelPlacementGamma(const RiasmcParams &params, double radius);

struct PlacedWeights
{
    Poly p, qPrime;
};
/// eq. 18 solved once from theta0 with gamma; nullopt when it has no well-conditioned
/// solution.
std::optional<PlacedWeights> placeWeights(const RiasmcParams &params, const Poly &gamma);

} // namespace riasmc::app
