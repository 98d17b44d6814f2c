// The Diophantine solve of step 9: P B + Q'(1 - z^-1) A = Gamma for random coprime B, A of
// every order pair, and the held weights for a common factor.
#include "core/diophantine.h"
#include "core/riasmc_controller.h"

#include <Eigen/SVD>
#include <QtTest>
#include <random>

using namespace riasmc;

namespace {

/// The Sylvester matrix of diophantine.h, built here independently of the solver.
Eigen::MatrixXd sylvester(const Poly &a, const Poly &b)
{
    const int na = a.size() - 1, nb = b.size(), dq = nb > 2 ? nb - 2 : 0;
    const int n = sylvesterSize(na, nb);
    const Poly aBar = a * Poly{1.0, -1.0};
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (int j = 0; j <= na; ++j)
        for (int i = 0; i < nb && i + j < n; ++i)
            m(i + j, j) = b[i];
    for (int c = 0; c <= dq; ++c)
        for (int i = 0; i < aBar.size() && i + c < n; ++i)
            m(i + c, na + 1 + c) = aBar[i];
    return m;
}

/// sigma_min / sigma_max: the 2-norm reciprocal condition number (the solver's former test).
double svdRcond(const Eigen::MatrixXd &m)
{
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
    const auto &sv = svd.singularValues();
    return sv(sv.size() - 1) / sv(0);
}

/// Monic-in-z polynomial c0 (z - r1)(z - r2).. as coefficients of z^-i.
Poly fromRoots(const std::vector<double> &roots, double lead)
{
    Poly p{lead};
    for (double r : roots)
        p = p * Poly{1.0, -r};
    return p;
}

} // namespace

class TestDiophantine : public QObject
{
    Q_OBJECT
private slots:
    void paperCaseByHand()
    {
        // Section V true plant, Gamma = (1 - 0.4 z^-1)^2: n = 4 unknowns p0, p1, p2, q0.
        const Poly a{1.0, -2.0, 0.8}, b{0.25, 0.3}, gamma{1.0, -0.8, 0.16};
        const DiophantineSolution s = solveDiophantine(a, b, gamma);
        QVERIFY(s.ok);
        QCOMPARE(s.p.size(), 3);
        QCOMPARE(s.qPrime.size(), 1);
        const Poly lhs = s.p * b + s.q * a;
        QVERIFY(Poly::maxAbsDifference(lhs, gamma) <= 1e-12);
        QCOMPARE(s.q[0], -s.q[1]); // Q = q0 (1 - z^-1)
    }

    void randomCoprimeAllOrders()
    {
        std::mt19937_64 rng(20261212);
        std::uniform_real_distribution<double> rootDist(-1.6, 1.6), gammaRoot(-0.9, 0.9),
            lead(0.2, 2.0);
        int solved = 0;
        for (int na = 1; na <= 6; ++na) {
            for (int nb = 1; nb <= 6; ++nb) {
                for (int trial = 0; trial < 20; ++trial) {
                    // Real roots kept apart from each other and from z = 1 so that B and
                    // A (1 - z^-1) are coprime with margin (the solve is well conditioned).
                    std::vector<double> ra, rb;
                    auto farFrom = [](double r, const std::vector<double> &others) {
                        for (double o : others)
                            if (std::abs(r - o) < 0.15)
                                return false;
                        return std::abs(r - 1.0) >= 0.15;
                    };
                    while (int(ra.size()) < na) {
                        const double r = rootDist(rng);
                        if (farFrom(r, ra))
                            ra.push_back(r);
                    }
                    while (int(rb.size()) < nb - 1) {
                        const double r = rootDist(rng);
                        if (farFrom(r, ra) && farFrom(r, rb))
                            rb.push_back(r);
                    }
                    const Poly a = fromRoots(ra, 1.0);
                    const Poly b = fromRoots(rb, lead(rng) * (trial % 2 ? -1.0 : 1.0));
                    const int n = sylvesterSize(na, nb);
                    std::vector<double> rg;
                    const int ng = 1 + int(rng() % n); // Gamma of any length 1..n
                    for (int i = 0; i < ng - 1; ++i)
                        rg.push_back(gammaRoot(rng));
                    const Poly gamma = fromRoots(rg, 1.0);
                    const DiophantineSolution s = solveDiophantine(a, b, gamma);
                    QVERIFY2(
                        s.ok,
                        qPrintable(QString("na=%1 nb=%2 rcond=%3").arg(na).arg(nb).arg(s.rcond)));
                    const Poly lhs = s.p * b + s.q * a;
                    const double residual = Poly::maxAbsDifference(lhs, gamma);
                    QVERIFY2(residual <= 1e-10,
                             qPrintable(
                                 QString("na=%1 nb=%2 residual %3").arg(na).arg(nb).arg(residual)));
                    QVERIFY(std::abs(s.q.valueAtOne()) <= 1e-12); // Q(1) = 0 (Remark 5)
                    QCOMPARE(s.p.size(), na + 1);
                    QCOMPARE(s.qPrime.size(), (nb > 2 ? nb - 2 : 0) + 1);
                    ++solved;
                }
            }
        }
        QCOMPARE(solved, 36 * 20);
    }

    void commonFactorIsRefused()
    {
        // B(1) = 0: B = 0.5 (1 - z^-1) shares the root z = 1 with A (1 - z^-1).
        const Poly a{1.0, -1.5, 0.7}, b{0.5, -0.5}, gamma{1.0, -0.8, 0.16};
        const DiophantineSolution s = solveDiophantine(a, b, gamma);
        QVERIFY(!s.ok);
        QVERIFY(s.rcond < kMinRcond);
        // A shared root of A and B away from 1.
        const Poly a2 = Poly{1.0, -0.5} * Poly{1.0, 0.3};
        const Poly b2 = Poly{0.2} * Poly{1.0, -0.5};
        QVERIFY(!solveDiophantine(a2, b2, gamma).ok);
    }

    void nearlyCommonFactorTripsTheConditioningCheck()
    {
        // B = b0 (1 - (r + delta) z^-1) against A with the root r: a common factor as delta
        // goes to 0. The solver's 1-norm rcond must follow the SVD's sigma_min / sigma_max
        // within the factor n that separates the two norms, stay solvable while the matrix
        // is comfortably regular, and refuse (weights held) once it is numerically singular:
        // the threshold kMinRcond keeps its meaning.
        for (int na : {1, 2, 4}) {
            for (int nb : {2, 3, 5}) {
                const int n = sylvesterSize(na, nb);
                bool tripped = false, solvedClose = false;
                for (int e = 1; e <= 15; ++e) {
                    const double delta = std::pow(10.0, -e);
                    const double r = 0.6;
                    std::vector<double> ra{r}, rb{r + delta};
                    for (int i = 1; i < na; ++i)
                        ra.push_back(-0.3 - 0.25 * i);
                    for (int i = 1; i < nb - 1; ++i)
                        rb.push_back(0.2 + 0.3 * i);
                    const Poly a = fromRoots(ra, 1.0), b = fromRoots(rb, 0.8);
                    const Poly gamma{1.0, -0.8, 0.16};
                    const DiophantineSolution s = solveDiophantine(a, b, gamma);
                    const double reference = svdRcond(sylvester(a, b));
                    const QString where = QString("na=%1 nb=%2 delta=1e-%3: rcond %4, svd %5")
                                              .arg(na)
                                              .arg(nb)
                                              .arg(e)
                                              .arg(s.rcond)
                                              .arg(reference);
                    if (reference > 1e-14) // below, the SVD itself is at rounding level
                        QVERIFY2(s.rcond >= reference / (4.0 * n) && s.rcond <= reference * n,
                                 qPrintable(where));
                    if (reference > n * kMinRcond * 10.0) {
                        QVERIFY2(s.ok, qPrintable(where));
                        const Poly lhs = s.p * b + s.q * a;
                        QVERIFY2(Poly::maxAbsDifference(lhs, gamma) <= 1e-6, qPrintable(where));
                        solvedClose = solvedClose || delta <= 1e-4;
                    }
                    if (reference < kMinRcond / (10.0 * n)) {
                        QVERIFY2(!s.ok && s.rcond < kMinRcond, qPrintable(where));
                        tripped = true;
                    }
                }
                QVERIFY2(tripped, qPrintable(QString("na=%1 nb=%2 never tripped").arg(na).arg(nb)));
                QVERIFY(solvedClose);
            }
        }
    }

    void controllerHoldsWeightsOnNearlyCommonFactor()
    {
        // theta0 with B = 0.3 (1 - (0.5 + 1e-13) z^-1) and a root of A at 0.5: the first
        // solve is numerically singular, the weights are held and nothing is NaN.
        RiasmcParams p;
        const Poly b = Poly{0.3} * Poly{1.0, -(0.5 + 1e-13)};
        const Poly a = Poly{1.0, -0.5} * Poly{1.0, 0.2};
        p.theta0 = Poly{b[0], b[1], a[1], a[2]};
        RiasmcController c(p);
        QVERIFY(!c.state().haveWeights);
        QVERIFY(c.state().rcond < kMinRcond);
        c.step(0.0, 1.0);
        Sample s;
        c.fillSample(s);
        QVERIFY(s.flags & kFlagWeightsHeld);
        QVERIFY(std::isfinite(s.u));
    }

    void controllerHoldsWeightsOnCommonFactor()
    {
        // theta0 with B(1) = 0 (b1 = -b2): the first solve fails, then the estimate moves
        // away from the common factor; nothing may be NaN and the flag must be raised.
        RiasmcParams p;
        p.theta0 = Poly{0.2, -0.2, -1.5, 0.5};
        RiasmcController c(p);
        QVERIFY(!c.state().haveWeights);
        bool sawHeld = false;
        for (int k = 0; k < 50; ++k) {
            const double u = c.step(k < 25 ? 0.0 : 1.0, 1.0);
            QVERIFY(std::isfinite(u));
            Sample s;
            c.fillSample(s);
            sawHeld = sawHeld || (s.flags & kFlagWeightsHeld);
            for (int i = 0; i < s.np; ++i)
                QVERIFY(std::isfinite(s.p[i]));
            for (int i = 0; i < s.nq; ++i)
                QVERIFY(std::isfinite(s.q[i]));
            QVERIFY(std::isfinite(s.R));
        }
        QVERIFY(sawHeld);
    }

    void heldWeightsKeepLastGood()
    {
        // na = nb = 1: theta = [b1, a1], and B = b1 shares every root with A(1 - z^-1) when
        // b1 = 0. Choose y(k) so that the update of eq. 15 lands exactly on b1 = 0:
        // delta b1 = eps lambda u(k-1) e / r = -b1 with lambda e = e - sigma sign(e).
        RiasmcParams p;
        p.na = 1;
        p.nb = 1;
        p.gamma = Poly{1.0, -0.5};
        p.theta0 = Poly{0.5, -0.9};
        p.epsilon = 1.0;
        RiasmcController c(p);
        c.step(0.2, 1.0);
        QVERIFY(c.state().haveWeights);
        const Poly pBefore = c.state().p, qBefore = c.state().q;
        const RiasmcState &st = c.state();
        const double phiU = st.uHist[0], phiY = -st.yHist[0];
        QVERIFY(std::abs(phiU) > 1e-6);
        const double rNew = st.r + phiU * phiU + phiY * phiY;
        const double c0 = -st.theta[0] * rNew / (p.epsilon * phiU); // = lambda e
        const double e = c0 + (c0 > 0 ? st.sigmaHat : -st.sigmaHat);
        const double y = phiU * st.theta[0] + phiY * st.theta[1] + e;
        const double u = c.step(y, 1.0);
        QVERIFY(std::abs(c.state().theta[0]) < 1e-12);
        Sample s;
        c.fillSample(s);
        QVERIFY(s.flags & kFlagWeightsHeld);
        QVERIFY(std::isfinite(u));
        QCOMPARE(Poly::maxAbsDifference(c.state().p, pBefore), 0.0);
        QCOMPARE(Poly::maxAbsDifference(c.state().q, qBefore), 0.0);
        // The refusal of an invalid parameter set keeps the weights as they are, too.
        RiasmcParams bad = p;
        bad.gamma = Poly{1.0, -2.5};
        QVERIFY(c.setParams(bad).has_value());
        QCOMPARE(Poly::maxAbsDifference(c.state().p, pBefore), 0.0);
    }
};

QTEST_GUILESS_MAIN(TestDiophantine)
#include "tst_diophantine.moc"
