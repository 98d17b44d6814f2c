#pragma once
// Parameters of the RIASMC controller (docs/parameters.md, "controller.type = riasmc";
// docs/algorithm.md, "Parameters") and their validation. Every refusal names the parameter, the
// value and the valid range; a refused parameter set never reaches a running controller.

#include "core/poly.h"

#include <limits>
#include <optional>
#include <string>

namespace riasmc {

/// Why a parameter value was refused.
struct ParamError
{
    std::string name;   ///< parameter name as in the spec ("epsilon", "gamma", ...)
    std::string value;  ///< the refused value as text
    std::string valid;  ///< the valid range, as text
    std::string detail; ///< optional extra explanation (e.g. the offending root)
    /// "epsilon = 2.5 is out of range: valid is 0 < epsilon <= 2"; prefix names a key path.
    std::string message(const std::string &prefix = "") const;
};

/// The paper's Section V values are the defaults. Each member is a row of
/// riasmcParamTable() (core/param_table.h). Trivially copyable (fixed-capacity polynomials) so that
/// a change can be handed to the control thread without allocation.
struct RiasmcParams
{
    int na = 2;
    int nb = 2;
    double epsilon = 1.5;                 ///< adaptation gain, 0 < epsilon <= 2 (Lemma 1)
    double chiBar = 1.05;                 ///< compensation threshold, > 1 (eq. 21)
    Poly gamma{1.0, -0.8, 0.16};          ///< desired closed-loop polynomial, stable
    Poly theta0{0.2, 0.2, -1.5, 0.5};     ///< [b1..bnb, a1..ana]
    double sigma0 = 0.0;                  ///< initial bound estimate, >= 0
    double r0 = 1.0;                      ///< initial normaliser, > 0
    bool fixedWeights = false;            ///< Section VI-C: skip the Diophantine solve
    Poly pFixed{1.035, -0.5125, -0.5144}; ///< fixed P
    Poly qFixed{0.01};                    ///< fixed Q' (Q = Q' (1 - z^-1))
    double uMin = -std::numeric_limits<double>::infinity();
    double uMax = std::numeric_limits<double>::infinity();
};

/// Full validation (not real-time safe: computes polynomial roots): each row of
/// riasmcParamTable() (core/param_table.h), then the checks across rows.
std::optional<ParamError> validate(const RiasmcParams &params);

/// Shortest text that reads back to the same double ("0.1", "1e-05", "inf", "nan").
std::string formatNumber(double value);
/// "[1, -0.8, 0.16]"
std::string formatPoly(const Poly &p);

} // namespace riasmc
