#include "core/params.h"

#include "core/diophantine.h"
#include "core/sample.h"

#include <charconv>
#include <cmath>
#include <complex>

namespace riasmc {

std::string ParamError::message(const std::string &prefix) const
{
    std::string text = prefix + name + " = " + value + " is invalid: valid is " + valid;
    if (!detail.empty())
        text += " (" + detail + ")";
    return text;
}

RiasmcParams paperSection5Params()
{
    return RiasmcParams{};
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

bool finite(double v)
{
    return std::isfinite(v);
}

} // namespace

std::optional<ParamError> validate(const RiasmcParams &p)
{
    if (p.na < 1 || p.na > kMaxOrder)
        return err("na", std::to_string(p.na), "an integer in 1..6");
    if (p.nb < 1 || p.nb > kMaxOrder)
        return err("nb", std::to_string(p.nb), "an integer in 1..6");
    if (!(p.epsilon > 0.0 && p.epsilon <= 2.0))
        return err("epsilon", formatNumber(p.epsilon), "0 < epsilon <= 2 (Lemma 1)");
    if (!(p.chiBar > 1.0) || !finite(p.chiBar))
        return err("chi_bar", formatNumber(p.chiBar), "a finite number > 1");

    const int n = sylvesterSize(p.na, p.nb);
    if (p.gamma.size() < 1 || p.gamma.size() > n)
        return err("gamma", formatPoly(p.gamma),
                   "1 to " + std::to_string(n) + " coefficients [g0, g1, ..] for na = " +
                       std::to_string(p.na) + ", nb = " + std::to_string(p.nb));
    if (!p.gamma.isFinite())
        return err("gamma", formatPoly(p.gamma), "finite coefficients");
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
    if (!p.theta0.isFinite())
        return err("theta0", formatPoly(p.theta0), "finite values");
    if (!(p.sigma0 >= 0.0) || !finite(p.sigma0))
        return err("sigma0", formatNumber(p.sigma0), "a finite number >= 0");
    if (!(p.r0 > 0.0) || !finite(p.r0))
        return err("r0", formatNumber(p.r0), "a finite number > 0");

    const int maxP = kMaxWeights - 1;
    if (p.pFixed.size() < 1 || p.pFixed.size() > maxP || !p.pFixed.isFinite())
        return err("p_fixed", formatPoly(p.pFixed),
                   "1 to " + std::to_string(maxP) + " finite coefficients [p0, p1, ..]");
    if (p.qFixed.size() < 1 || p.qFixed.size() > maxP - 1 || !p.qFixed.isFinite())
        return err("q_fixed", formatPoly(p.qFixed),
                   "1 to " + std::to_string(maxP - 1) + " finite coefficients of Q' [q'0, ..]");
    if (std::isnan(p.uMin))
        return err("u_min", formatNumber(p.uMin), "a number (or -inf) below u_max");
    if (std::isnan(p.uMax))
        return err("u_max", formatNumber(p.uMax), "a number (or inf) above u_min");
    if (!(p.uMin < p.uMax))
        return err("u_min", formatNumber(p.uMin),
                   "u_min < u_max (u_max = " + formatNumber(p.uMax) + ")");
    return std::nullopt;
}

} // namespace riasmc
