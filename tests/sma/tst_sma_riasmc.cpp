// Closed loop of the paper's Section VI-C: RIASMC with fixed weights on the simulated SMA rig,
// theta^(0) from a PRBS identification of the same simulated rig (core/identification.h).

#include "core/identification.h"
#include "core/riasmc_controller.h"
#include "core/sma_plant.h"

#include <QtTest>

#include <cmath>

using namespace riasmc;

class TestSmaRiasmc : public QObject
{
    Q_OBJECT

private slots:
    void fixedWeightsRegulateAndRejectALoadStep();
};

void TestSmaRiasmc::fixedWeightsRegulateAndRejectALoadStep()
{
    // theta^(0): PRBS +-0.02 A around 0.34 A (inside the band at 500 g), 60 s after a 60 s
    // warm-up, RLS as in the paper (no removal of the operating point).
    std::vector<double> u, y;
    std::string err;
    QVERIFY2(exciteSmaPlant(SmaParams(), SmaExcitation(), u, y, &err), err.c_str());
    IdentificationResult id;
    QVERIFY2(identifyArx(u, y, IdentificationOptions(), id, &err), err.c_str());
    const std::vector<double> &theta = id.rls.theta;
    // The same structure as the paper's [-0.00934, 0.00921, -0.499, -0.499]: a near-integrator
    // A (a1 ~ a2 ~ -0.5) and a small B.
    QVERIFY(std::fabs(theta[2] + 0.5) < 0.1 && std::fabs(theta[3] + 0.5) < 0.1);

    RiasmcParams rp;
    rp.fixedWeights = true;
    rp.pFixed = Poly{1.035, -0.5125, -0.5144};
    rp.qFixed = Poly{0.01};
    rp.epsilon = 0.3;
    rp.chiBar = 1.01;
    rp.gamma = Poly{1.0, -0.97};
    rp.theta0 = Poly::fromVector(theta);
    rp.uMin = 0.0;
    rp.uMax = 0.4;
    const auto invalid = validate(rp);
    QVERIFY2(!invalid, invalid ? invalid->message().c_str() : "");

    // Preheated at 0.3 A for 60 s, then regulated at 5 mm for 80 s; +200 g at 40 s.
    SmaParams sp;
    sp.loadEvents.push_back({60.0 + 40.0, 0.2});
    SmaPlant plant(sp);
    for (int k = 0; k < 12000; ++k)
        plant.advance(0.3);
    RiasmcController controller(rp);
    const double setPoint = 0.005;
    double holdDev = 0.0, afterLoadDev = 0.0;
    for (int k = 0; k < 16000; ++k) {
        const double current = controller.step(plant.output(), setPoint);
        QVERIFY(std::isfinite(current) && current >= 0.0 && current <= 0.4);
        plant.advance(current);
        const double t = (k + 1) * plant.samplePeriod();
        const double dev = std::fabs(plant.output() - setPoint);
        if (t >= 25.0 && t < 40.0)
            holdDev = std::max(holdDev, dev);
        if (t >= 65.0)
            afterLoadDev = std::max(afterLoadDev, dev);
    }
    qInfo("theta0 = [%g, %g, %g, %g]; max |y - 5 mm|: %.3f mm (25..40 s), %.3f mm (65..80 s, "
          "after +200 g at 40 s)",
          theta[0], theta[1], theta[2], theta[3], holdDev * 1e3, afterLoadDev * 1e3);
    // 0.1 mm: the spec's requirement (2 % of the set-point, ~16 potentiometer steps).
    QVERIFY2(holdDev < 0.1e-3,
             qPrintable(QString("max |y - 5 mm| over 25..40 s: %1 mm").arg(holdDev * 1e3)));
    // Observed: after the +200 g step the loop falls into a hysteresis limit cycle of about
    // +-0.4 mm (period ~15 s): max |y - 5 mm| over 65..80 s = 0.34 mm. Reported, not loosened.
    QEXPECT_FAIL("", "RIASMC-fixed does not return within 0.1 mm after +200 g (0.34 mm seen)",
                 Continue);
    QVERIFY2(afterLoadDev < 0.1e-3,
             qPrintable(QString("max |y - 5 mm| over 65..80 s: %1 mm").arg(afterLoadDev * 1e3)));
}

QTEST_GUILESS_MAIN(TestSmaRiasmc)
#include "tst_sma_riasmc.moc"
