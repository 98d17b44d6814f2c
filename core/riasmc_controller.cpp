#include "core/riasmc_controller.h"

#include "core/diophantine.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace riasmc {

namespace {

const Poly kDifference{1.0, -1.0}; // (1 - z^-1)

} // namespace

RiasmcController::RiasmcController(const RiasmcParams &params)
{
    if (auto error = validate(params))
        throw std::invalid_argument(error->message("controller."));
    m_params = params;
    reset();
}

const char *RiasmcController::typeName() const
{
    return m_params.fixedWeights ? "riasmc-fixed" : "riasmc";
}

std::optional<ParamError> RiasmcController::setParams(const RiasmcParams &params)
{
    if (auto error = validate(params))
        return error;
    applyValidated(params);
    return std::nullopt;
}

std::optional<ParamError> RiasmcController::checkParams(const ParamValues &values) const
{
    return riasmcParamTable().validate(values); // every member is a row: nothing else read
}

void RiasmcController::applyParams(const ParamValues &values)
{
    RiasmcParams p = m_params;
    riasmcParamTable().apply(values, p);
    applyValidated(p);
}

void RiasmcController::applyValidated(const RiasmcParams &params)
{
    const bool reshape = params.na != m_params.na || params.nb != m_params.nb;
    m_params = params;
    if (reshape)
        reset();
    else
        m_state.weightsStale = true; // Gamma or the mode may have changed: solve at the next step
}

void RiasmcController::reset()
{
    RiasmcState s;
    s.theta = m_params.theta0;
    s.sigmaHat = m_params.sigma0;
    s.r = m_params.r0;
    m_state = s;
    m_estimator.reset(m_params.theta0, m_params.sigma0, m_params.r0);
    // Weights from theta(0), so that the first step has a "last good" set to fall back on.
    computeWeights(true);
    m_state.flags = 0;
}

int RiasmcController::recordedP() const
{
    return std::max(m_params.na + 1, m_params.pFixed.size());
}

int RiasmcController::recordedQ() const
{
    const int dq = m_params.nb > 2 ? m_params.nb - 2 : 0;
    return std::max(dq + 2, m_params.qFixed.size() + 1);
}

void RiasmcController::computeWeights(bool thetaChanged)
{
    RiasmcState &st = m_state;
    const int nb = m_params.nb, na = m_params.na;
    if (m_params.fixedWeights && !st.weightsStale)
        return; // the fixed P, Q' are in place since the last parameter change
    if (!thetaChanged && !st.weightsStale && !m_params.fixedWeights) {
        // Same theta, same Gamma: the solve would give the last result again.
        if (!st.lastSolveOk)
            st.flags |= kFlagWeightsHeld;
        return;
    }
    st.weightsStale = false;
    if (m_params.fixedWeights) {
        st.p = m_params.pFixed;
        st.qPrime = m_params.qFixed;
        st.q = st.qPrime * kDifference;
        st.haveWeights = true;
        st.rcond = 0.0;
    } else {
        Poly a;
        a.resize(na + 1);
        a.coef(0) = 1.0;
        for (int j = 0; j < na; ++j)
            a.coef(j + 1) = st.theta[nb + j];
        Poly b = Poly::fromArray(st.theta.data(), nb);
        DiophantineSolution &sol = m_solution;
        solveDiophantine(a, b, m_params.gamma, sol);
        st.rcond = sol.rcond;
        st.lastSolveOk = sol.ok;
        if (sol.ok) {
            st.p = sol.p;
            st.qPrime = sol.qPrime;
            st.q = sol.q;
            st.haveWeights = true;
        } else {
            st.flags |= kFlagWeightsHeld;
        }
    }
    if (st.haveWeights)
        st.R = st.p.valueAtOne();
}

double RiasmcController::step(double y, double yRefNext)
{
    RiasmcState &st = m_state;
    const int nb = m_params.nb, na = m_params.na;
    st.flags = 0;

    // 1. Regressor (eq. 9).
    double phi[kMaxTheta];
    for (int i = 0; i < nb; ++i)
        phi[i] = st.uHist[i];
    for (int j = 0; j < na; ++j)
        phi[nb + j] = -st.yHist[j];

    // Sliding variable of eq. 19 with the weights of step k-1 (monitoring only).
    if (st.k == 0 || !st.haveWeights) {
        st.s = 0.0;
    } else {
        double s = st.p[0] * y;
        for (int j = 1; j < st.p.size(); ++j)
            s += st.p[j] * st.yHist[j - 1];
        for (int i = 0; i < st.q.size(); ++i)
            s += st.q[i] * st.uHist[i];
        st.s = s - st.R * st.yRefPrev;
    }

    // 2-8. Dead-zone estimator (eqs. 12-17, 21).
    const DeadZoneEstimator::Step est =
        m_estimator.update(phi, y, m_params.epsilon, m_params.chiBar);
    bool thetaChanged = false; // (any NaN counts as a change)
    const Poly &theta = m_estimator.theta();
    if (theta.size() == st.theta.size()) {
        // Coefficient by coefficient: a copy of the whole Poly is its full capacity.
        for (int i = 0; i < theta.size(); ++i) {
            const double v = theta.data()[i];
            thetaChanged = thetaChanged || !(v == st.theta.data()[i]);
            st.theta.coef(i) = v;
        }
    } else {
        for (int i = 0; i < nb + na; ++i)
            thetaChanged = thetaChanged || !(theta[i] == st.theta[i]);
        st.theta = theta;
    }
    st.sigmaHat = m_estimator.sigmaHat();
    st.r = m_estimator.r();
    st.e = est.e;
    st.lambda = est.lambda;
    st.zetaHat = est.zetaHat;
    st.chi = est.chi;

    // 9. Weights (eq. 18).
    computeWeights(thetaChanged);

    // 10-11. Control law (eq. 20).
    double u = st.uHist[0];
    if (!st.haveWeights) {
        st.flags |= kFlagInputHeld;
    } else {
        const double p0 = st.p[0];
        // a_j of the new theta (a_0 = 1 is not used).
        auto aHat = [&](int j) { return j >= 1 && j <= na ? st.theta[nb + j - 1] : 0.0; };
        auto bHat = [&](int i) { return i >= 0 && i < nb ? st.theta[i] : 0.0; };
        const int ns = std::max(na, st.p.size() - 1);
        const int nt = std::max(nb, st.q.size());
        double rhs = st.R * yRefNext - p0 * st.chi * st.zetaHat;
        for (int j = 1; j <= ns; ++j) {
            const double sj = st.p[j] - p0 * aHat(j);
            const double yj = j == 1 ? y : st.yHist[j - 2]; // y(k-j+1)
            rhs -= sj * yj;
        }
        double tScale = 0.0;
        for (int i = 2; i <= nt; ++i) {
            const double ti = p0 * bHat(i - 1) + st.q[i - 1];
            rhs -= ti * st.uHist[i - 2]; // u(k-i+1)
            tScale += std::abs(ti);
        }
        const double t1 = p0 * bHat(0) + st.q[0];
        st.t1 = t1;
        // A t1 negligible against the other coefficients makes u meaningless: hold.
        const double coefficientScale = std::abs(p0) + tScale + std::abs(st.R);
        if (!(std::abs(t1) > 1e-12 * coefficientScale) || !std::isfinite(rhs)) {
            st.flags |= kFlagInputHeld;
        } else {
            const double candidate = rhs / t1;
            if (std::isfinite(candidate))
                u = candidate;
            else
                st.flags |= kFlagInputHeld;
        }
    }
    if (!std::isfinite(u))
        u = 0.0;
    if (u < m_params.uMin || u > m_params.uMax) {
        u = std::clamp(u, m_params.uMin, m_params.uMax);
        st.flags |= kFlagClamped;
    }

    // 12. Shift the histories.
    for (int i = RiasmcState::kHistory - 1; i > 0; --i) {
        st.yHist[i] = st.yHist[i - 1];
        st.uHist[i] = st.uHist[i - 1];
    }
    st.yHist[0] = y;
    st.uHist[0] = u;
    st.u = u;
    st.yRefPrev = yRefNext;
    ++st.k;
    return u;
}

void RiasmcController::overrideLastInput(double applied)
{
    m_state.uHist[0] = applied;
    m_state.u = applied;
}

void RiasmcController::fillSample(Sample &out) const
{
    const RiasmcState &st = m_state;
    out.u = st.u;
    out.e = st.e;
    out.lambda = st.lambda;
    out.sigmaHat = st.sigmaHat;
    out.zetaHat = st.zetaHat;
    out.chi = st.chi;
    out.s = st.s;
    out.nb = m_params.nb;
    out.na = m_params.na;
    for (int i = 0; i < m_params.nb + m_params.na; ++i)
        out.theta[i] = st.theta[i];
    out.np = recordedP();
    out.nq = recordedQ();
    for (int i = 0; i < out.np; ++i)
        out.p[i] = st.p[i];
    for (int i = 0; i < out.nq; ++i)
        out.q[i] = st.q[i];
    out.R = st.haveWeights ? st.R : 0.0;
    out.rcond = m_params.fixedWeights ? kNaN : st.rcond;
    out.flags |= st.flags;
}

} // namespace riasmc
