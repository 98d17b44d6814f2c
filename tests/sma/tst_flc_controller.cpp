// The FLC baseline (core/flc_controller.h) on the simulated SMA rig.

#include "core/flc_controller.h"
#include "core/sample.h"
#include "core/sma_plant.h"

#include <QtTest>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "../common/counting_allocator.h"

using namespace riasmc;

namespace {

constexpr double kBias = 0.3;       // A: 73 degC, just below the band (500 g)
constexpr double kSetPoint = 0.005; // m

// The plant after 60 s at the bias current (the paper starts from a preheated wire).
SmaPlant warmPlant(std::uint64_t seed)
{
    SmaParams p;
    p.seed = seed;
    SmaPlant plant(p);
    for (int k = 0; k < 12000; ++k)
        plant.advance(kBias);
    return plant;
}

FlcParams warmFlc()
{
    FlcParams f;
    f.nominal.initialTemperature = smaSteadyTemperature(f.nominal, kBias);
    return f;
}

} // namespace

class TestFlcController : public QObject
{
    Q_OBJECT

private slots:
    void regulatesNominalPlantToFiveMillimetres_data();
    void regulatesNominalPlantToFiveMillimetres();
    void fallbackHeatsIntoTheBandAndCoolsOut();
    void overriddenInputDrivesTheObserver();
    void garbageInNeverNaNOut();
    void monitoringFields();
    void validationNamesParameterValueAndRange();
    void stepDoesNotAllocate();
};

void TestFlcController::regulatesNominalPlantToFiveMillimetres_data()
{
    QTest::addColumn<quint64>("seed");
    QTest::newRow("seed 1") << quint64(1);
    QTest::newRow("seed 2") << quint64(2);
    QTest::newRow("seed 3") << quint64(3);
}

void TestFlcController::regulatesNominalPlantToFiveMillimetres()
{
    QFETCH(quint64, seed);
    SmaPlant plant = warmPlant(seed);
    FlcController flc(warmFlc());
    double maxY = -1.0, sumAbs = 0.0;
    int tail = 0;
    for (int k = 0; k < 8000; ++k) { // 40 s
        const double u = flc.step(plant.output(), kSetPoint);
        QVERIFY(std::isfinite(u));
        QVERIFY2(u >= 0.0 && u <= 0.4, qPrintable(QString("k %1: u = %2").arg(k).arg(u)));
        plant.advance(u);
        maxY = std::max(maxY, plant.output());
        if (k >= 6000) { // last 10 s
            sumAbs += std::fabs(plant.output() - kSetPoint);
            ++tail;
        }
    }
    // The nominal model is the plant here, so the FLC should do well: mean absolute error
    // 0.1 mm (2 % of the set-point, ~16 steps of the 12-bit potentiometer) and overshoot
    // 0.3 mm. With the hysteresis an overshoot sticks (cooling back needs ~20 K), so these
    // bounds also say "approached from below without a limit cycle".
    const double mad = sumAbs / tail;
    QVERIFY2(mad < 0.1e-3, qPrintable(QString("MAD %1 mm").arg(mad * 1e3)));
    QVERIFY2(maxY - kSetPoint < 0.3e-3,
             qPrintable(QString("overshoot %1 mm").arg((maxY - kSetPoint) * 1e3)));
}

void TestFlcController::fallbackHeatsIntoTheBandAndCoolsOut()
{
    // Cold wire, observer cold: beta = 0, the thermal fallback must heat at full current until
    // the band is reached (nothing else can move the output).
    SmaPlant plant{SmaParams()};
    FlcController flc{FlcParams()};
    int fullCurrent = 0;
    for (int k = 0; k < 400; ++k) { // 2 s: 22 -> ~45 degC, far below A_s'
        const double u = flc.step(plant.output(), kSetPoint);
        QVERIFY(flc.inFallback());
        fullCurrent += u == 0.4;
        plant.advance(u);
    }
    QCOMPARE(fullCurrent, 400);
    // Hot wire above A_f' asked for less contraction: the fallback cuts the current.
    SmaParams hot;
    hot.initialTemperature = 110.0;
    SmaPlant hotPlant(hot);
    FlcParams f;
    f.nominal.initialTemperature = 110.0;
    FlcController hotFlc(f);
    for (int k = 0; k < 200; ++k) {
        const double u = hotFlc.step(hotPlant.output(), 0.002);
        QCOMPARE(u, 0.0);
        hotPlant.advance(u);
    }
}

void TestFlcController::overriddenInputDrivesTheObserver()
{
    FlcParams f = warmFlc();
    FlcController a(f), b(f);
    for (int k = 0; k < 1000; ++k) {
        a.step(0.0, kSetPoint); // asks for heat
        b.step(0.0, kSetPoint);
        b.overrideLastInput(0.0); // the engine's safety layer applied 0 A
    }
    // The observer of b saw no current: it cooled; a's was heated.
    QVERIFY(b.observedTemperature() < f.nominal.initialTemperature - 5.0);
    QVERIFY(a.observedTemperature() > f.nominal.initialTemperature + 5.0);
}

void TestFlcController::garbageInNeverNaNOut()
{
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double ys[] = {0.0, 0.005, -1.0, 1.0, 1e300, -1e300, inf, -inf, nan, 0.01};
    const double refs[] = {0.005, 0.0, nan, 1e10, -0.01, inf};
    FlcController flc(warmFlc());
    for (int round = 0; round < 50; ++round) {
        for (double y : ys) {
            for (double r : refs) {
                const double u = flc.step(y, r);
                QVERIFY(std::isfinite(u));
                QVERIFY(u >= 0.0 && u <= 0.4);
                QVERIFY(std::isfinite(flc.observedTemperature()));
                QVERIFY(std::isfinite(flc.velocityEstimate()));
            }
        }
    }
}

void TestFlcController::monitoringFields()
{
    FlcController flc(warmFlc());
    QCOMPARE(QString(flc.typeName()), QString("flc"));
    flc.step(0.001, 0.004);
    const double u = flc.step(0.0012, 0.005);
    Sample s;
    flc.fillSample(s);
    QCOMPARE(s.y, 0.0012);
    QCOMPARE(s.yRef, 0.004); // y*(k), given one step earlier as y*(k+1)
    QCOMPARE(s.u, u);
    QVERIFY(std::isnan(s.e) && std::isnan(s.lambda) && std::isnan(s.sigmaHat) &&
            std::isnan(s.zetaHat) && std::isnan(s.chi) && std::isnan(s.s));
    flc.reset();
    QCOMPARE(flc.observedTemperature(), warmFlc().nominal.initialTemperature);
}

void TestFlcController::validationNamesParameterValueAndRange()
{
    FlcParams f;
    f.poles[1] = -2.0;
    auto err = validateFlcParams(f);
    QVERIFY(err.has_value());
    QVERIFY2(QString::fromStdString(*err).contains("flc.poles = [1, -2, 2]"), err->c_str());
    QVERIFY2(QString::fromStdString(*err).contains("valid"), err->c_str());
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, FlcController{f});

    f = FlcParams();
    f.currentMax = 5.0;
    err = validateFlcParams(f);
    QVERIFY(err && QString::fromStdString(*err).contains("current_max = 5"));
    f = FlcParams();
    f.observerPole = 1000.0; // above pi / 0.005 = 628 rad/s
    err = validateFlcParams(f);
    QVERIFY(err && QString::fromStdString(*err).contains("observer_pole = 1000"));
    f = FlcParams();
    f.nominal.diameter = 0.0;
    err = validateFlcParams(f);
    QVERIFY(err && QString::fromStdString(*err).contains("flc.nominal: plant.diameter_m = 0"));
    QVERIFY(!validateFlcParams(FlcParams()).has_value());
}

void TestFlcController::stepDoesNotAllocate()
{
    SmaPlant plant = warmPlant(5);
    FlcController flc(warmFlc());
    Sample s;
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 2000; ++k) {
        const double u = flc.step(plant.output(), kSetPoint);
        flc.overrideLastInput(u);
        flc.fillSample(s);
        plant.advance(u);
    }
    flc.reset();
    g_counting = false;
    QCOMPARE(g_allocations.load(), 0L);
}

QTEST_GUILESS_MAIN(TestFlcController)
#include "tst_flc_controller.moc"
