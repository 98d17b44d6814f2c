// Closed loop of the paper's Section VI-C: RIASMC with fixed weights on the simulated SMA rig,
// theta^(0) from a PRBS identification of the same simulated rig (core/identification.h).

#include "core/diophantine.h"
#include "core/identification.h"
#include "core/riasmc_controller.h"
#include "core/sma_plant.h"

#include <QtTest>

#include <cmath>
#include <complex>

using namespace riasmc;

namespace {

/// theta^(0): PRBS +-0.02 A around 0.34 A (inside the band at 500 g), 60 s after a 60 s
/// warm-up, RLS as in the paper (no removal of the operating point).
bool identifiedTheta(std::vector<double> &theta, std::string *err)
{
    std::vector<double> u, y;
    IdentificationResult id;
    if (!exciteSmaPlant(SmaParams(), SmaExcitation(), u, y, err) ||
        !identifyArx(u, y, IdentificationOptions(), id, err))
        return false;
    theta = id.rls.theta;
    return true;
}

RiasmcParams fixedWeights(const std::vector<double> &theta, const Poly &p, const Poly &q)
{
    RiasmcParams rp;
    rp.fixedWeights = true;
    rp.pFixed = p;
    rp.qFixed = q;
    rp.epsilon = 0.3;
    rp.chiBar = 1.01;
    rp.gamma = Poly{1.0, -0.97};
    rp.theta0 = Poly::fromVector(theta);
    rp.uMin = 0.0;
    rp.uMax = 0.4;
    return rp;
}

struct LoadStepRun
{
    double holdDev = 0.0;      ///< max |y - 5 mm| over 25..40 s
    double afterLoadDev = 0.0; ///< max |y - 5 mm| over 65..80 s (+200 g at 40 s)
    double totalVariation = 0.0;
    bool inLimits = true;
};

/// Preheated at 0.3 A for 60 s, then regulated at 5 mm for 80 s; +200 g at 40 s.
LoadStepRun regulateThroughALoadStep(const RiasmcParams &rp)
{
    SmaParams sp;
    sp.loadEvents.push_back({60.0 + 40.0, 0.2});
    SmaPlant plant(sp);
    for (int k = 0; k < 12000; ++k)
        plant.advance(0.3);
    RiasmcController controller(rp);
    const double setPoint = 0.005;
    LoadStepRun run;
    double last = 0.3;
    for (int k = 0; k < 16000; ++k) {
        const double current = controller.step(plant.output(), setPoint);
        run.inLimits = run.inLimits && std::isfinite(current) && current >= 0.0 && current <= 0.4;
        run.totalVariation += std::fabs(current - last);
        last = current;
        plant.advance(current);
        const double t = (k + 1) * plant.samplePeriod();
        const double dev = std::fabs(plant.output() - setPoint);
        if (t >= 25.0 && t < 40.0)
            run.holdDev = std::max(run.holdDev, dev);
        if (t >= 65.0)
            run.afterLoadDev = std::max(run.afterLoadDev, dev);
    }
    return run;
}

} // namespace

class TestSmaRiasmc : public QObject
{
    Q_OBJECT

private slots:
    void fixedWeightsRegulateAndRejectALoadStep();
    void poleplacedFixedWeightsRejectTheLoadStepByChattering();
    void modelBasedSmoothFixedWeightsRejectTheLoadStep();
};

void TestSmaRiasmc::fixedWeightsRegulateAndRejectALoadStep()
{
    std::vector<double> theta;
    std::string err;
    QVERIFY2(identifiedTheta(theta, &err), err.c_str());
    // The same structure as the paper's [-0.00934, 0.00921, -0.499, -0.499]: a near-integrator
    // A (a1 ~ a2 ~ -0.5) and a small B.
    QVERIFY(std::fabs(theta[2] + 0.5) < 0.1 && std::fabs(theta[3] + 0.5) < 0.1);

    // The paper's fixed weights (Section VI-C).
    const RiasmcParams rp = fixedWeights(theta, Poly{1.035, -0.5125, -0.5144}, Poly{0.01});
    const auto invalid = validate(rp);
    QVERIFY2(!invalid, invalid ? invalid->message().c_str() : "");
    const LoadStepRun run = regulateThroughALoadStep(rp);
    QVERIFY(run.inLimits);
    qInfo("theta0 = [%g, %g, %g, %g]; max |y - 5 mm|: %.3f mm (25..40 s), %.3f mm (65..80 s, "
          "after +200 g at 40 s); TV(u) %.2f A",
          theta[0], theta[1], theta[2], theta[3], run.holdDev * 1e3, run.afterLoadDev * 1e3,
          run.totalVariation);
    // 0.1 mm: the spec's requirement (2 % of the set-point, ~16 potentiometer steps).
    QVERIFY2(run.holdDev < 0.1e-3,
             qPrintable(QString("max |y - 5 mm| over 25..40 s: %1 mm").arg(run.holdDev * 1e3)));
    // Observed: after the +200 g step the loop falls into a hysteresis limit cycle, y between
    // about 4.56 and 5.13 mm with a period of about 15 s (max |y - 5 mm| over 65..80 s =
    // 0.33 mm). Why: with chi = 1 these weights make a velocity-form PI (Delta u ~ 0.81 e -
    // 1.03 Delta y(k) - 0.51 Delta y(k-1), over q0 = 0.01), and at 140 MPa the wire only moves
    // above ~83 C on heating and below ~66 C on cooling. A 0.13 mm overshoot must be undone by
    // cooling through that 17 K gap, the integral keeps the current falling meanwhile, and
    // the wire then drops 0.5 mm at once; the same on the way up. Tried (docs/sma-results.md):
    // theta0 from RLS, batch LS, the paper's, other plant seeds and epsilon (0.05..1) all give
    // 0.32..0.45 mm; PI-like weights with other integral and derivative parts give 0.04 to
    // 1.2 mm with no setting good both before and after the step. Pole-placed weights (next
    // test) do return within 0.1 mm, by switching the current 0..0.4 A; weights that keep the
    // model's fast pole (last test) do so with a smooth current. Reported, not loosened.
    QEXPECT_FAIL("",
                 "RIASMC-fixed with the paper's weights does not return within 0.1 mm after "
                 "+200 g (hysteresis limit cycle, 0.33 mm seen)",
                 Continue);
    QVERIFY2(
        run.afterLoadDev < 0.1e-3,
        qPrintable(QString("max |y - 5 mm| over 65..80 s: %1 mm").arg(run.afterLoadDev * 1e3)));
}

void TestSmaRiasmc::poleplacedFixedWeightsRejectTheLoadStepByChattering()
{
    // Fixed weights justified from the identified model: eq. 18 solved once with theta^(0)
    // and the preset's Gamma = 1 - 0.97 z^-1 (the online mode's weights at k = 0, frozen).
    std::vector<double> theta;
    std::string err;
    QVERIFY2(identifiedTheta(theta, &err), err.c_str());
    const Poly a{1.0, theta[2], theta[3]};
    const Poly b{theta[0], theta[1]};
    const DiophantineSolution d = solveDiophantine(a, b, Poly{1.0, -0.97});
    QVERIFY(d.ok);
    // B is tiny in m/A (1e-5), so P is large: the weights of a high-gain loop.
    QVERIFY(std::fabs(d.p[0]) > 1e3);
    const RiasmcParams rp = fixedWeights(theta, d.p, d.qPrime);
    const auto invalid = validate(rp);
    QVERIFY2(!invalid, invalid ? invalid->message().c_str() : "");
    const LoadStepRun run = regulateThroughALoadStep(rp);
    QVERIFY(run.inLimits);
    qInfo("P = [%g, %g, %g], Q' = [%g]; max |y - 5 mm|: %.3f mm (25..40 s), %.3f mm (65..80 s); "
          "TV(u) %.1f A (the current switches between the limits)",
          d.p[0], d.p[1], d.p[2], d.qPrime[0], run.holdDev * 1e3, run.afterLoadDev * 1e3,
          run.totalVariation);
    QVERIFY2(run.holdDev < 0.1e-3, qPrintable(QString("%1 mm").arg(run.holdDev * 1e3)));
    QVERIFY2(run.afterLoadDev < 0.1e-3, qPrintable(QString("%1 mm").arg(run.afterLoadDev * 1e3)));
}

void TestSmaRiasmc::modelBasedSmoothFixedWeightsRejectTheLoadStep()
{
    // Fixed weights designed from the identified model without moving its fast pole: Ahat
    // factors as (1 - z1 z^-1)(1 - z2 z^-1) with z1 ~ 1 (the wire's thermal integrator) and
    // z2 ~ -0.5; eq. 18 solved once with the third-order Gamma = (1 - z2 z^-1)(1 - g z^-1)^2,
    // g = 0.985 (a critically damped pair, time constant ~0.33 s at 200 Hz), keeps z2 and
    // places the slow pair at g. The paper's weights place that pair at ~0.9988 on this model
    // (a ~4 s time constant: too slow for the 17 K hysteresis gap, hence their limit cycle);
    // Gamma = 1 - 0.97 z^-1 (previous test) must move z2 and needs |P| ~ 2.5e4, which turns
    // the potentiometer's noise into 0..0.4 A switching. These weights need ~1.5e3.
    std::vector<double> theta;
    std::string err;
    QVERIFY2(identifiedTheta(theta, &err), err.c_str());
    const Poly a{1.0, theta[2], theta[3]};
    const Poly b{theta[0], theta[1]};
    double fast = 0.0;
    for (const std::complex<double> &r : a.roots())
        if (r.real() < 0.0)
            fast = r.real();
    QVERIFY2(fast < -0.3 && fast > -0.7, qPrintable(QString::number(fast)));
    const double g = 0.985;
    const Poly gamma = Poly{1.0, -fast} * Poly{1.0, -g} * Poly{1.0, -g};
    const DiophantineSolution d = solveDiophantine(a, b, gamma);
    QVERIFY(d.ok);
    const RiasmcParams rp = fixedWeights(theta, d.p, d.qPrime); // preset epsilon and chi_bar
    const auto invalid = validate(rp);
    QVERIFY2(!invalid, invalid ? invalid->message().c_str() : "");
    const LoadStepRun run = regulateThroughALoadStep(rp);
    QVERIFY(run.inLimits);
    qInfo("Gamma roots %g, %g, %g: P = [%g, %g, %g], Q' = [%g]; max |y - 5 mm|: %.3f mm "
          "(25..40 s), %.3f mm (65..80 s, after +200 g at 40 s); TV(u) %.1f A",
          fast, g, g, d.p[0], d.p[1], d.p[2], d.qPrime[0], run.holdDev * 1e3,
          run.afterLoadDev * 1e3, run.totalVariation);
    QVERIFY2(run.holdDev < 0.1e-3, qPrintable(QString("%1 mm").arg(run.holdDev * 1e3)));
    QVERIFY2(run.afterLoadDev < 0.1e-3, qPrintable(QString("%1 mm").arg(run.afterLoadDev * 1e3)));
    // Smooth: no bang-bang (the pole-placed weights above switch 0..0.4 A, TV ~1000 A).
    QVERIFY2(run.totalVariation < 100.0, qPrintable(QString("TV(u) %1 A").arg(run.totalVariation)));
}

QTEST_GUILESS_MAIN(TestSmaRiasmc)
#include "tst_sma_riasmc.moc"
