// Lemma 1: with |zeta| <= sigma and 0 < eps <= 2, V = |theta_hat - theta|^2 +
// (sigma_hat - sigma)^2 never increases, whatever the data.
#include "core/deadzone_estimator.h"

#include <QtTest>
#include <random>

using namespace riasmc;

namespace {

double lyapunov(const DeadZoneEstimator &est, const std::vector<double> &theta, double sigma)
{
    double v = 0.0;
    for (size_t i = 0; i < theta.size(); ++i)
        v += std::pow(est.theta()[int(i)] - theta[i], 2);
    return v + std::pow(est.sigmaHat() - sigma, 2);
}

/// Runs the estimator on ARX data y = phi^T theta + zeta with |zeta| <= zetaBound; returns
/// the largest increase of V seen (relative to V).
double worstIncrease(int na, int nb, double eps, double zetaBound, std::uint64_t seed, int *updates)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> coef(-1.0, 1.0), signal(-3.0, 3.0), unit(-1.0, 1.0);
    const int n = na + nb;
    std::vector<double> theta(n);
    for (double &t : theta)
        t = coef(rng);
    Poly theta0;
    theta0.resize(n);
    for (int i = 0; i < n; ++i)
        theta0.coef(i) = coef(rng) * 2.0;
    DeadZoneEstimator est;
    est.reset(theta0, 0.0, 1.0);
    double worst = -INFINITY;
    for (int k = 0; k < 2000; ++k) {
        // Random regressors (the lemma holds for any data, in or out of a loop).
        double phi[kMaxTheta];
        const double scale = (k % 100 == 0) ? 50.0 : 1.0; // occasional large excitation
        for (int i = 0; i < n; ++i)
            phi[i] = signal(rng) * scale;
        double y = zetaBound * unit(rng);
        for (int i = 0; i < n; ++i)
            y += phi[i] * theta[i];
        const double before = lyapunov(est, theta, zetaBound);
        const auto step = est.update(phi, y, eps, 1.05);
        const double after = lyapunov(est, theta, zetaBound);
        if (step.lambda > 0)
            ++*updates;
        worst = std::max(worst, (after - before) / std::max(1.0, before));
    }
    return worst;
}

} // namespace

class TestEstimator : public QObject
{
    Q_OBJECT
private slots:
    void lemma1_data()
    {
        QTest::addColumn<double>("eps");
        QTest::addColumn<double>("zetaBound");
        for (double eps : {0.1, 0.3, 1.0, 1.5, 2.0}) {
            QTest::addRow("eps=%g zeta=0", eps) << eps << 0.0;
            QTest::addRow("eps=%g |zeta|<=0.05", eps) << eps << 0.05;
        }
    }
    void lemma1()
    {
        QFETCH(double, eps);
        QFETCH(double, zetaBound);
        for (int na = 1; na <= 6; na += 2)
            for (int nb = 1; nb <= 6; nb += 2)
                for (std::uint64_t seed = 1; seed <= 5; ++seed) {
                    int updates = 0;
                    const double worst =
                        worstIncrease(na, nb, eps, zetaBound, seed * 7919 + na * 31 + nb, &updates);
                    // Rounding of doubles only: V is O(10), so 1e-12 relative is far below any
                    // real increase the update could make.
                    QVERIFY2(worst <= 1e-12, qPrintable(QString("na=%1 nb=%2 seed=%3 increase %4")
                                                            .arg(na)
                                                            .arg(nb)
                                                            .arg(seed)
                                                            .arg(worst)));
                    QVERIFY(updates > 0); // the property was exercised, not vacuous
                }
    }
    void epsilonAboveTwoCanIncreaseV()
    {
        // The bound of Lemma 1 is tight: with eps = 3.5 some updates overshoot and V grows.
        int updates = 0;
        const double worst = worstIncrease(2, 2, 3.5, 0.0, 42, &updates);
        QVERIFY(worst > 1e-6);
    }
    void deadZoneStopsAdaptation()
    {
        // |e| <= sigma_prev: lambda = 0, theta and sigma unchanged, chi = 1.
        DeadZoneEstimator est;
        est.reset(Poly{0.2, 0.2, -1.5, 0.5}, 0.5, 1.0);
        const double phi[] = {0.1, 0.1, -0.1, 0.0};
        const double y = 0.1 * 0.2 + 0.1 * 0.2 + 0.15 + 0.3; // e = 0.3 < 0.5
        const auto step = est.update(phi, y, 1.5, 1.05);
        QCOMPARE(step.lambda, 0.0);
        QCOMPARE(step.chi, 1.0);
        QCOMPARE(est.sigmaHat(), 0.5);
        QCOMPARE(est.theta()[0], 0.2);
        QVERIFY(std::abs(step.zetaHat - step.e) < 1e-15);  // eq. 17 with theta unchanged
        QVERIFY(std::abs(est.r() - (1.0 + 0.03)) < 1e-15); // eq. 13
    }
    void handComputedUpdate()
    {
        // One update by hand: theta0 = [0.5, -0.5], sigma0 = 0.1, r0 = 1, eps = 1.
        DeadZoneEstimator est;
        est.reset(Poly{0.5, -0.5}, 0.1, 1.0);
        const double phi[] = {1.0, -2.0};
        const auto step = est.update(phi, 2.0, 1.0, 1.05);
        // e = 2 - (0.5 + 1) = 0.5; r = 1 + 5 = 6; lambda = 1 - 0.1/0.5 = 0.8
        QVERIFY(std::abs(step.e - 0.5) < 1e-15);
        QVERIFY(std::abs(est.r() - 6.0) < 1e-15);
        QVERIFY(std::abs(step.lambda - 0.8) < 1e-15);
        // theta = theta0 + 0.8 * phi * 0.5 / 6
        QVERIFY(std::abs(est.theta()[0] - (0.5 + 0.8 * 0.5 / 6)) < 1e-15);
        QVERIFY(std::abs(est.theta()[1] - (-0.5 - 2 * 0.8 * 0.5 / 6)) < 1e-15);
        QVERIFY(std::abs(est.sigmaHat() - (0.1 + 0.8 * 0.5 / 6)) < 1e-15);
        // chi: |e| = 0.5 > 1.05 * 0.1 -> 0
        QCOMPARE(step.chi, 0.0);
        const double zeta = 2.0 - (est.theta()[0] * 1.0 + est.theta()[1] * -2.0);
        QVERIFY(std::abs(step.zetaHat - zeta) < 1e-15);
    }
};

QTEST_GUILESS_MAIN(TestEstimator)
#include "tst_estimator.moc"
