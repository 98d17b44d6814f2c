#include "core/params.h"

#include "core/diophantine.h"
#include "core/param_table.h"
#include "core/sample.h"

#include <charconv>
#include <cmath>
#include <complex>
#include <limits>

namespace riasmc {

std::string ParamError::message(const std::string &prefix) const
{
    std::string text = prefix + name + " = " + value + " is invalid: valid is " + valid;
    if (!detail.empty())
        text += " (" + detail + ")";
    return text;
}

std::string formatNumber(double value)
{
    if (std::isnan(value))
        return "nan";
    if (std::isinf(value))
        return value > 0 ? "inf" : "-inf";
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, value);
    return std::string(buf, res.ptr);
}

std::string formatPoly(const Poly &p)
{
    std::string s = "[";
    for (int i = 0; i < p.size(); ++i)
        s += (i ? ", " : "") + formatNumber(p[i]);
    return s + "]";
}

namespace {

ParamError err(const std::string &name, const std::string &value, const std::string &valid,
               const std::string &detail = {})
{
    return ParamError{name, value, valid, detail};
}

} // namespace

namespace {

/// The checks across rows (sizes that depend on na, nb; Gamma's roots; the limits' order).
std::optional<ParamError> crossCheck(const RiasmcParams &p)
{
    const int n = sylvesterSize(p.na, p.nb);
    if (p.gamma.size() < 1 || p.gamma.size() > n)
        return err("gamma", formatPoly(p.gamma),
                   "1 to " + std::to_string(n) + " coefficients [g0, g1, ..] for na = " +
                       std::to_string(p.na) + ", nb = " + std::to_string(p.nb));
    if (p.gamma[0] == 0.0)
        return err("gamma", formatPoly(p.gamma), "a polynomial with gamma[0] != 0",
                   "gamma[0] is t1, the coefficient that multiplies u(k) in the control law");
    double worst = 0.0;
    if (!p.gamma.isStable(&worst))
        return err("gamma", formatPoly(p.gamma),
                   "a stable polynomial (all roots of z^n Gamma(z^-1) strictly inside the unit "
                   "circle)",
                   "largest root modulus " + formatNumber(worst));
    if (p.theta0.size() != p.na + p.nb)
        return err("theta0", formatPoly(p.theta0),
                   std::to_string(p.na + p.nb) + " finite values [b1..b" + std::to_string(p.nb) +
                       ", a1..a" + std::to_string(p.na) + "]");
    if (!(p.uMin < p.uMax))
        return err("u_min", formatNumber(p.uMin),
                   "u_min < u_max (u_max = " + formatNumber(p.uMax) + ")");
    return std::nullopt;
}

ParamTableOf<RiasmcParams> *buildRiasmcTable()
{
    using P = RiasmcParams;
    auto *t = new ParamTableOf<P>("riasmc", P{}, crossCheck);
    const std::string orders = std::to_string(kMaxOrder);
    const double inf = std::numeric_limits<double>::infinity();
    t->integer("na", "na (order of Â)", &P::na)
        .range(1, kMaxOrder)
        .validText("an integer in 1.." + orders)
        .helpText("model order na; a change resets the controller");
    t->integer("nb", "nb (order of B̂)", &P::nb)
        .range(1, kMaxOrder)
        .validText("an integer in 1.." + orders)
        .helpText("model order nb; a change resets the controller");
    t->number("epsilon", "ε (gain)", &P::epsilon)
        .symbolText("ε")
        .range(0.0, 2.0, true, false)
        .validText("0 < epsilon <= 2 (Lemma 1)")
        .helpText("adaptation gain ε, 0 < ε ≤ 2 (Lemma 1)");
    t->number("chi_bar", "χ̄ (threshold)", &P::chiBar)
        .symbolText("χ̄")
        .range(1.0, inf, true, false)
        .validText("a finite number > 1")
        .helpText("compensation threshold χ̄ > 1 (eq. 21)");
    t->polynomial("gamma", "Γ", &P::gamma)
        .symbolText("Γ")
        .asPolynomial()
        .range(-inf, inf)
        .validText("finite coefficients")
        .helpText("desired closed-loop polynomial Γ(z⁻¹) = g0 + g1 z⁻¹ + …, stable")
        .usedIn(kModeOnline, "Γ is not used with fixed weights: it only shapes the online "
                             "(Diophantine) weights. Choose online weights to use it.");
    t->polynomial("theta0", "θ̂(0)", &P::theta0)
        .symbolText("θ̂(0)")
        .range(-inf, inf)
        .validText("finite values [b1..bnb, a1..ana]")
        .helpText("initial estimate θ̂(0) = b1..bnb, a1..ana (takes effect at the next reset)");
    t->number("sigma0", "σ̂(0)", &P::sigma0)
        .symbolText("σ̂(0)")
        .range(0.0, inf)
        .validText("a finite number >= 0")
        .helpText("initial bound estimate σ̂(0) ≥ 0 (takes effect at the next reset)");
    t->number("r0", "r(0)", &P::r0)
        .symbolText("r(0)")
        .range(0.0, inf, true, false)
        .validText("a finite number > 0")
        .helpText("initial normaliser r(0) > 0 (takes effect at the next reset)");
    t->choice("weights", "Weights", &P::fixedWeights, {"online", "fixed"}, true)
        .labels({"online (Diophantine, eq. 18)", "fixed P̂, Q̂′ (Section VI-C)"})
        .helpText("online: P̂, Q̂′ solved from Γ each cycle (eq. 18); fixed: the given P̂, Q̂′ "
                  "(Section VI-C)");
    const int maxP = kMaxWeights - 1;
    t->polynomial("p_fixed", "fixed P̂", &P::pFixed)
        .symbolText("P̂")
        .elements(1, maxP)
        .range(-inf, inf)
        .validText("1 to " + std::to_string(maxP) + " finite coefficients [p0, p1, ..]")
        .helpText("fixed P̂ = p0, p1, …")
        .usedIn(kModeFixed, "P̂ and Q̂′ are not used with online weights: they are solved "
                            "from Γ each cycle. Choose fixed weights to set them.");
    t->polynomial("q_fixed", "fixed Q̂′", &P::qFixed)
        .symbolText("Q̂′")
        .elements(1, maxP - 1)
        .range(-inf, inf)
        .validText("1 to " + std::to_string(maxP - 1) + " finite coefficients of Q' [q'0, ..]")
        .helpText("fixed Q̂′ = q0, … (Q̂ = Q̂′ (1 − z⁻¹))")
        .usedIn(kModeFixed, "P̂ and Q̂′ are not used with online weights: they are solved "
                            "from Γ each cycle. Choose fixed weights to set them.");
    t->number("u_min", "u_min", &P::uMin)
        .range(-inf, inf)
        .infinite()
        .validText("a number (or -inf) below u_max")
        .helpText("lower input limit (-inf or empty: none)");
    t->number("u_max", "u_max", &P::uMax)
        .range(-inf, inf)
        .infinite()
        .validText("a number (or inf) above u_min")
        .helpText("upper input limit (inf or empty: none)");
    return t;
}

} // namespace

const ParamTableOf<RiasmcParams> &riasmcParamTable()
{
    static const ParamTableOf<RiasmcParams> *table = buildRiasmcTable();
    return *table;
}

std::optional<ParamError> validate(const RiasmcParams &p)
{
    return riasmcParamTable().validateParams(p);
}

} // namespace riasmc
