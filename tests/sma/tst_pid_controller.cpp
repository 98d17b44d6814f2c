// The PID baseline (core/pid_controller.h): the law's properties on a trivial plant, then
// regulation of the simulated SMA rig.

#include "core/pid_controller.h"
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

class TestPidController : public QObject
{
    Q_OBJECT

private slots:
    void proportionalAndIntegralAct();
    void derivativeActsOnTheMeasurementOnly();
    void backCalculationBoundsTheIntegral();
    void conditionalIntegrationFreezesWhenSaturated();
    void overrideFeedsTheAntiWindup();
    void regulatesSmaRigToFiveMillimetres_data();
    void regulatesSmaRigToFiveMillimetres();
    void garbageInStaysInLimits();
    void validationNamesParameterValueAndRange();
    void stepDoesNotAllocate();
};

void TestPidController::proportionalAndIntegralAct()
{
    PidParams p;
    p.kp = 2.0;
    p.ki = 0.5;
    p.kd = 0.0;
    p.uMin = -100.0;
    p.uMax = 100.0;
    p.bias = 1.0;
    p.samplePeriod = 0.1;
    PidController pid(p);
    // Constant error 1: u(k) = bias + kp + ki Ts k (the integral lags one step).
    for (int k = 0; k < 10; ++k) {
        const double u = pid.step(0.0, 1.0);
        QVERIFY(std::fabs(u - (1.0 + 2.0 + 0.5 * 0.1 * k)) < 1e-12);
    }
    pid.reset();
    QCOMPARE(pid.step(1.0, 1.0), 1.0); // zero error: the bias alone
}

void TestPidController::derivativeActsOnTheMeasurementOnly()
{
    PidParams p;
    p.kp = 0.0;
    p.ki = 0.0;
    p.kd = 1.0;
    p.derivativeTau = 0.02;
    p.uMin = -100.0;
    p.uMax = 100.0;
    PidController pid(p);
    QCOMPARE(pid.step(0.0, 0.0), 0.0);
    QCOMPARE(pid.step(0.0, 5.0), 0.0); // a set-point step: no derivative kick
    // A measurement step of 1: -kd/(Tf + Ts), then decaying by Tf/(Tf + Ts) per sample.
    const double ts = p.samplePeriod, tf = p.derivativeTau;
    double expected = -1.0 / (tf + ts);
    QVERIFY(std::fabs(pid.step(1.0, 5.0) - expected) < 1e-12);
    for (int k = 0; k < 5; ++k) {
        expected *= tf / (tf + ts);
        QVERIFY(std::fabs(pid.step(1.0, 5.0) - expected) < 1e-12);
    }
}

void TestPidController::backCalculationBoundsTheIntegral()
{
    PidParams p;
    p.kp = 1.0;
    p.ki = 2.0;
    p.kd = 0.0;
    p.trackingTime = 0.5;
    p.uMin = 0.0;
    p.uMax = 1.0;
    PidController pid(p);
    // Unreachable set-point: e = 10 for 60 s. Fixed point of
    // I += Ts (ki e + (u_max - (kp e + I))/Tt): I = u_max - kp e + Tt ki e.
    for (int k = 0; k < 12000; ++k)
        QCOMPARE(pid.step(0.0, 10.0), 1.0);
    const double fixed = 1.0 - 1.0 * 10.0 + 0.5 * 2.0 * 10.0;
    QVERIFY2(std::fabs(pid.integral() - fixed) < 1e-6, qPrintable(QString::number(pid.integral())));
    // Without it the integral would be ki e t = 1200; so when the set-point is met again the
    // output leaves the limit at once instead of after minutes of unwinding.
    int stepsAtLimit = 0;
    while (pid.step(10.0, 10.0) >= 1.0 && stepsAtLimit < 10000)
        ++stepsAtLimit;
    QVERIFY2(stepsAtLimit <= 1, qPrintable(QString::number(stepsAtLimit)));
}

void TestPidController::conditionalIntegrationFreezesWhenSaturated()
{
    PidParams p;
    p.kp = 0.05;
    p.ki = 1.0;
    p.kd = 0.0;
    p.trackingTime = 0.0;
    p.uMin = 0.0;
    p.uMax = 1.0;
    PidController pid(p);
    double integralAtSaturation = -1.0;
    for (int k = 0; k < 4000; ++k) {
        const double u = pid.step(0.0, 10.0);
        if (u >= 1.0 && integralAtSaturation < 0.0)
            integralAtSaturation = pid.integral();
    }
    QVERIFY(integralAtSaturation >= 0.0);
    // It may integrate for the one step that crossed the limit, never after.
    QVERIFY(pid.integral() <= integralAtSaturation + p.ki * p.samplePeriod * 10.0 + 1e-12);
    // An error of the other sign unwinds it even while saturated.
    const double before = pid.integral();
    pid.step(20.0, 10.0);
    pid.step(20.0, 10.0);
    QVERIFY(pid.integral() < before);
}

void TestPidController::overrideFeedsTheAntiWindup()
{
    PidParams p;
    p.kp = 0.0;
    p.ki = 1.0;
    p.kd = 0.0;
    p.trackingTime = 0.1;
    p.uMin = -10.0;
    p.uMax = 10.0;
    PidController a(p), b(p);
    for (int k = 0; k < 2000; ++k) {
        a.step(0.0, 1.0);
        b.step(0.0, 1.0);
        b.overrideLastInput(0.0); // the safety layer held the output at 0
    }
    // b's back-calculation saw u_applied = 0: its integral is bounded near Tt ki e = 0.1;
    // a's grew unchecked inside the limits (ki e t = 10 at the limit).
    QVERIFY2(std::fabs(b.integral() - 0.1) < 1e-3, qPrintable(QString::number(b.integral())));
    QVERIFY(a.integral() > 5.0);
}

void TestPidController::regulatesSmaRigToFiveMillimetres_data()
{
    QTest::addColumn<double>("load");
    QTest::newRow("500 g") << 0.5;
    QTest::newRow("700 g") << 0.7;
}

void TestPidController::regulatesSmaRigToFiveMillimetres()
{
    QFETCH(double, load);
    const double bias = 0.3, setPoint = 0.005;
    SmaParams sp;
    sp.loadKg = load;
    SmaPlant plant(sp);
    for (int k = 0; k < 12000; ++k) // 60 s at the bias: preheated, just below the band
        plant.advance(bias);
    PidParams p; // defaults, tuned for the rig
    p.bias = bias;
    PidController pid(p);
    double maxY = -1.0, sumAbs = 0.0;
    int tail = 0;
    for (int k = 0; k < 8000; ++k) { // 40 s
        const double u = pid.step(plant.output(), setPoint);
        QVERIFY(std::isfinite(u));
        QVERIFY(u >= 0.0 && u <= 0.4);
        plant.advance(u);
        maxY = std::max(maxY, plant.output());
        if (k >= 6000) {
            sumAbs += std::fabs(plant.output() - setPoint);
            ++tail;
        }
    }
    // Same bounds as the FLC test: MAD over the last 10 s 0.1 mm (2 %), overshoot 0.3 mm; an
    // overshoot larger than that sticks for many seconds because of the hysteresis.
    const double mad = sumAbs / tail;
    QVERIFY2(mad < 0.1e-3, qPrintable(QString("MAD %1 mm").arg(mad * 1e3)));
    QVERIFY2(maxY - setPoint < 0.3e-3,
             qPrintable(QString("overshoot %1 mm").arg((maxY - setPoint) * 1e3)));
}

void TestPidController::garbageInStaysInLimits()
{
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    PidController pid{PidParams()};
    for (double y : {0.0, 1e300, -1e300, inf, -inf, nan, 0.01}) {
        for (double r : {0.005, nan, inf, -1e300}) {
            const double u = pid.step(y, r);
            QVERIFY(std::isfinite(u));
            QVERIFY(u >= 0.0 && u <= 0.4);
        }
    }
    QCOMPARE(QString(pid.typeName()), QString("pid"));
    Sample s;
    pid.fillSample(s);
    QVERIFY(std::isnan(s.e) && std::isnan(s.sigmaHat));
}

void TestPidController::validationNamesParameterValueAndRange()
{
    struct Case
    {
        void (*edit)(PidParams &);
        const char *text;
    };
    const Case cases[] = {
        {[](PidParams &p) { p.kp = -1.0; }, "pid.kp = -1"},
        {[](PidParams &p) { p.ki = std::nan(""); }, "pid.ki = nan"},
        {[](PidParams &p) { p.samplePeriod = 0.0; }, "pid.sample_period = 0"},
        {[](PidParams &p) { p.uMax = -1.0; }, "pid.u_max = -1"},
        {[](PidParams &p) { p.derivativeTau = -0.1; }, "pid.derivative_tau = -0.1"},
        {[](PidParams &p) { p.bias = 0.5; }, "pid.bias = 0.5"},
    };
    for (const Case &c : cases) {
        PidParams p;
        c.edit(p);
        const auto err = validatePidParams(p);
        QVERIFY(err.has_value());
        QVERIFY2(QString::fromStdString(*err).contains(c.text), err->c_str());
        QVERIFY2(QString::fromStdString(*err).contains("valid"), err->c_str());
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, PidController{p});
    }
    QVERIFY(!validatePidParams(PidParams()).has_value());
}

void TestPidController::stepDoesNotAllocate()
{
    PidController pid{PidParams()};
    Sample s;
    g_allocations = 0;
    g_counting = true;
    double sink = 0.0;
    for (int k = 0; k < 5000; ++k) {
        sink += pid.step(0.001 * (k % 7), 0.005);
        pid.overrideLastInput(0.2);
        pid.fillSample(s);
    }
    pid.reset();
    g_counting = false;
    QCOMPARE(g_allocations.load(), 0L);
    QVERIFY(std::isfinite(sink));
}

QTEST_GUILESS_MAIN(TestPidController)
#include "tst_pid_controller.moc"
