// Physics of the simulated SMA rig (core/sma_plant.h), checked against what the equations
// imply, computed here from the parameters, not against the plant's own helpers.

#include "core/sma_plant.h"

#include <QtTest>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

// Proves that advance()/output() never touch the heap.
#include "../common/counting_allocator.h"

using namespace riasmc;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Samples for a duration in seconds at the plant's rate.
long samples(const SmaPlant &plant, double seconds)
{
    return std::lround(seconds / plant.samplePeriod());
}

SmaParams quietParams()
{
    SmaParams p;
    p.noiseStd = 0.0;
    p.quantBits = 0;
    return p;
}

// Static load stress and the stress-shifted austenite start, from the spec's formulas.
double loadStress(const SmaParams &p)
{
    return p.loadKg * p.gravity / (kPi * p.diameter * p.diameter / 4.0);
}

struct Point
{
    double temperature, x;
};

// x on a recorded branch at temperature t (linear interpolation; the branch is monotonic in T).
double xAt(const std::vector<Point> &branch, double t)
{
    for (std::size_t i = 1; i < branch.size(); ++i) {
        const Point &a = branch[i - 1], &b = branch[i];
        if ((a.temperature - t) * (b.temperature - t) <= 0.0 && a.temperature != b.temperature) {
            const double w = (t - a.temperature) / (b.temperature - a.temperature);
            return a.x + w * (b.x - a.x);
        }
    }
    return std::numeric_limits<double>::quiet_NaN();
}

} // namespace

class TestSmaPlant : public QObject
{
    Q_OBJECT

private slots:
    void steadyTemperature_data();
    void steadyTemperature();
    void noContractionBelowAusteniteStart();
    void heatingAndCoolingTraceAHysteresisLoop();
    void minorLoopStaysInsideMajorLoop();
    void reversalsInsideTheBandsKeepXiContinuous();
    void hotStartCoolsMonotonically();
    void fullStrokeIsMaxStrainTimesLength();
    void extremeInputsNeverGiveNaN();
    void addedLoadStretchesTheWire();
    void forcePulseMovesTheLoadAndReleases();
    void lateralDisturbanceIsNonGaussianAndConfined();
    void seedMakesRunsReproducible();
    void extraColumns();
    void validationNamesParameterValueAndRange();
    void heavyLoadWarnsButIsAccepted();
    void advanceDoesNotAllocate();
};

void TestSmaPlant::steadyTemperature_data()
{
    QTest::addColumn<double>("current");
    QTest::addColumn<double>("convection");
    QTest::newRow("0.1 A") << 0.1 << 45.0;
    QTest::newRow("0.25 A") << 0.25 << 45.0;
    QTest::newRow("0.4 A") << 0.4 << 45.0;
    QTest::newRow("0.3 A, h 30") << 0.3 << 30.0;
    QTest::newRow("0.4 A, h 65") << 0.4 << 65.0;
}

void TestSmaPlant::steadyTemperature()
{
    QFETCH(double, current);
    QFETCH(double, convection);
    SmaParams p = quietParams();
    p.convection = convection;
    SmaPlant plant(p);
    // Thermal time constant rho A_c c_p / (h A_s) <= 11 s (h = 30), up to ~4x longer inside the
    // band (latent heat); 200 s leaves an exponential residue far below 0.01 %.
    for (long k = 0; k < samples(plant, 200.0); ++k)
        plant.advance(current);
    const double expected = p.ambientTemperature + current * current * p.resistancePerMetre /
                                                       (p.convection * kPi * p.diameter);
    const double measured = plant.trueState().temperature;
    // 0.5 % of the rise above ambient (stricter than 0.5 % of the temperature itself).
    QVERIFY2(std::fabs(measured - expected) <= 0.005 * (expected - p.ambientTemperature),
             qPrintable(QString("T = %1, expected %2").arg(measured).arg(expected)));
}

void TestSmaPlant::noContractionBelowAusteniteStart()
{
    const SmaParams p = quietParams();
    const double asShifted = p.austeniteStart + loadStress(p) / p.stressCoeffAustenite;
    // Currents whose steady temperature is 2 K below / 3 K above A_s'.
    const double perimeter = kPi * p.diameter;
    auto currentFor = [&](double t) {
        return std::sqrt((t - p.ambientTemperature) * p.convection * perimeter /
                         p.resistancePerMetre);
    };
    SmaPlant below(p);
    double maxX = -1.0;
    for (long k = 0; k < samples(below, 120.0); ++k) {
        below.advance(currentFor(asShifted - 2.0));
        maxX = std::max(maxX, below.trueState().x);
    }
    QVERIFY(below.trueState().temperature < asShifted);
    QCOMPARE(below.trueState().xi, 1.0);
    // Not even the mechanical ringing: nothing changes the wire's length below A_s'.
    QVERIFY2(std::fabs(maxX) < 1e-9, qPrintable(QString("max x = %1 m").arg(maxX)));

    // The same run 3 K above A_s' does contract (so the check above can fail).
    SmaPlant above(p);
    for (long k = 0; k < samples(above, 120.0); ++k)
        above.advance(currentFor(asShifted + 3.0));
    QVERIFY(above.trueState().x > 0.5e-3);
}

void TestSmaPlant::heatingAndCoolingTraceAHysteresisLoop()
{
    const SmaParams p = quietParams();
    SmaPlant plant(p);
    std::vector<Point> heating, cooling;
    for (long k = 0; k < samples(plant, 60.0); ++k) {
        plant.advance(0.4);
        heating.push_back({plant.trueState().temperature, plant.trueState().x});
    }
    for (long k = 0; k < samples(plant, 90.0); ++k) {
        plant.advance(0.0);
        cooling.push_back({plant.trueState().temperature, plant.trueState().x});
    }
    // Probe temperatures across both shifted bands: A_s' ~ 79.7, A_f' ~ 89.7, M_s' ~ 63.7,
    // M_f' ~ 53.7 (500 g). The loop is ~26 K wide, so at every probe the cooling branch is
    // at least 1 mm more contracted than the heating branch.
    int probes = 0;
    for (double t = 56.0; t <= 88.0; t += 4.0) {
        const double xh = xAt(heating, t);
        const double xc = xAt(cooling, t);
        QVERIFY2(std::isfinite(xh) && std::isfinite(xc), qPrintable(QString("T = %1").arg(t)));
        QVERIFY2(xc - xh > 1e-3,
                 qPrintable(QString("T = %1: heating %2, cooling %3").arg(t).arg(xh).arg(xc)));
        ++probes;
    }
    QVERIFY(probes >= 8);
    // Closed loop: back to the start length within the mechanical ringing.
    QVERIFY(std::fabs(plant.trueState().x) < 1e-6);
}

void TestSmaPlant::minorLoopStaysInsideMajorLoop()
{
    const SmaParams p = quietParams();
    std::vector<Point> heating, cooling;
    {
        SmaPlant major(p);
        for (long k = 0; k < samples(major, 60.0); ++k) {
            major.advance(0.4);
            heating.push_back({major.trueState().temperature, major.trueState().x});
        }
        for (long k = 0; k < samples(major, 90.0); ++k) {
            major.advance(0.0);
            cooling.push_back({major.trueState().temperature, major.trueState().x});
        }
    }
    const double stroke = heating.back().x;
    // Minor loop: heat until half the stroke, cool into the cooling band (58 degC), heat
    // again to 86 degC, cool down. Every point lies between the two major branches; the
    // tolerance 20 um covers the quasi-static lag of the wire-mass mode (velocity <= 2 mm/s
    // times its ~10 ms response) and the different heating rates of the two runs.
    SmaPlant plant(p);
    int phase = 0;
    long k = 0;
    int checked = 0;
    bool reversedInsideBand = false;
    double xiAtReversal = -1.0;
    while (phase < 4 && k < samples(plant, 300.0)) {
        const SmaState s = plant.trueState();
        if (phase == 0 && s.x >= 0.5 * stroke) {
            phase = 1;
            xiAtReversal = s.xi;
        } else if (phase == 1 && s.temperature <= 58.0) {
            phase = 2;
            reversedInsideBand = s.xi > xiAtReversal + 0.05; // re-martensited on the way
        } else if (phase == 2 && s.temperature >= 86.0) {
            phase = 3;
        } else if (phase == 3 && s.temperature <= p.ambientTemperature + 5.0) {
            phase = 4;
        }
        plant.advance(phase == 0 || phase == 2 ? 0.4 : 0.0);
        ++k;
        const SmaState n = plant.trueState();
        const double lower = xAt(heating, n.temperature);
        const double upper = xAt(cooling, n.temperature);
        if (std::isfinite(lower) && std::isfinite(upper)) {
            QVERIFY2(n.x >= lower - 20e-6 && n.x <= upper + 20e-6,
                     qPrintable(QString("t = %1, T = %2: x = %3 outside [%4, %5]")
                                    .arg(plant.time())
                                    .arg(n.temperature)
                                    .arg(n.x)
                                    .arg(lower)
                                    .arg(upper)));
            ++checked;
        }
    }
    QCOMPARE(phase, 4);
    QVERIFY(reversedInsideBand);
    QVERIFY(checked > 1000);
}

void TestSmaPlant::reversalsInsideTheBandsKeepXiContinuous()
{
    // Re-anchoring at a reversal keeps xi continuous. On a branch |dxi/dT| <= anchor a / 2 with
    // a = pi/(X_f - X_s) and an anchor below 2 here, so between samples |dxi| <= a |dT|; a
    // branch entered without re-anchoring would jump by ~xi/2 in mid-band.
    const SmaParams p = quietParams();
    const double aA = kPi / (p.austeniteFinish - p.austeniteStart);
    const double aM = kPi / (p.martensiteStart - p.martensiteFinish);
    const double msShifted = p.martensiteStart + loadStress(p) / p.stressCoeffMartensite;
    const double mfShifted = p.martensiteFinish + loadStress(p) / p.stressCoeffMartensite;
    auto run = [&](SmaPlant &plant, double current, auto until, int *reversals) {
        bool heatingBefore = plant.branch().heating;
        for (long k = 0; k < samples(plant, 120.0); ++k) {
            const SmaState before = plant.trueState();
            if (until(before))
                return true;
            plant.advance(current);
            const SmaState after = plant.trueState();
            const double bound =
                std::max(aA, aM) * std::fabs(after.temperature - before.temperature);
            if (std::fabs(after.xi - before.xi) > bound + 1e-12) {
                qWarning("t = %g: xi %g -> %g, T %g -> %g", plant.time(), before.xi, after.xi,
                         before.temperature, after.temperature);
                return false;
            }
            *reversals += plant.branch().heating != heatingBefore;
            heatingBefore = plant.branch().heating;
        }
        return false;
    };
    int reversals = 0;
    // Heating band: heat to mid-stroke, cool 0.5 s (still above M_s'), heat again.
    SmaPlant plant(p);
    QVERIFY(run(
        plant, 0.4, [](const SmaState &s) { return s.xi <= 0.5; }, &reversals));
    const double tBack = plant.time() + 0.5;
    QVERIFY(run(
        plant, 0.0, [&](const SmaState &) { return plant.time() >= tBack; }, &reversals));
    QVERIFY(plant.trueState().temperature > msShifted + 5.0);
    QVERIFY(run(
        plant, 0.4, [](const SmaState &s) { return s.xi <= 0.2; }, &reversals));
    // Cooling band: from the hot wire cool to the middle of the band, heat 0.5 s, cool again.
    QVERIFY(run(
        plant, 0.4, [](const SmaState &s) { return s.temperature >= 105.0; }, &reversals));
    const double mid = 0.5 * (msShifted + mfShifted);
    QVERIFY(run(
        plant, 0.0, [&](const SmaState &s) { return s.temperature <= mid; }, &reversals));
    const double xiMid = plant.trueState().xi;
    QVERIFY(xiMid > 0.2 && xiMid < 0.8);
    const double tHeat = plant.time() + 0.5;
    QVERIFY(run(
        plant, 0.4, [&](const SmaState &) { return plant.time() >= tHeat; }, &reversals));
    QVERIFY(run(
        plant, 0.0, [&](const SmaState &s) { return s.temperature <= mid - 3.0; }, &reversals));
    QVERIFY(plant.trueState().xi > xiMid); // transforming again on the re-anchored branch
    QVERIFY(reversals >= 4);
}

void TestSmaPlant::hotStartCoolsMonotonically()
{
    SmaParams p = quietParams();
    p.initialTemperature = 120.0;
    SmaPlant plant(p);
    QCOMPARE(plant.trueState().xi, 0.0);
    double previous = plant.trueState().temperature;
    for (long k = 0; k < samples(plant, 120.0); ++k) {
        plant.advance(0.0);
        const double t = plant.trueState().temperature;
        QVERIFY2(t < previous,
                 qPrintable(QString("k = %1: %2 after %3").arg(k).arg(t).arg(previous)));
        QVERIFY(t > p.ambientTemperature);
        previous = t;
    }
    // After ~16 time constants (more in the band) it is close to ambient and martensite again.
    QVERIFY(previous < p.ambientTemperature + 1.0);
    QCOMPARE(plant.trueState().xi, 1.0);
}

void TestSmaPlant::fullStrokeIsMaxStrainTimesLength()
{
    const SmaParams p = quietParams();
    SmaPlant plant(p);
    for (long k = 0; k < samples(plant, 60.0); ++k)
        plant.advance(0.4);
    QCOMPARE(plant.trueState().xi, 0.0);
    const double stroke = plant.trueState().x;
    const double expected = p.maxStrain * p.length;
    // The elastic strains of the two phases under 100 MPa differ by ~0.2 % of L0, i.e. ~5 % of
    // eps_L L0: the spec's tolerance.
    QVERIFY2(std::fabs(stroke - expected) <= 0.05 * expected,
             qPrintable(QString("stroke %1 m, eps_L L0 = %2 m").arg(stroke).arg(expected)));
    // And the measured output shows it (12-bit potentiometer over 25 mm: 6 um steps).
    QVERIFY(std::fabs(plant.output() - stroke) < 10e-6 + 5 * p.noiseStd);
}

void TestSmaPlant::extremeInputsNeverGiveNaN()
{
    const double inf = std::numeric_limits<double>::infinity();
    const double inputs[] = {0.0,
                             1e-300,
                             0.4,
                             -1.0,
                             1e300,
                             -1e300,
                             inf,
                             -inf,
                             std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::max(),
                             0.0,
                             2.0};
    SmaParams p;
    p.forcePulses.push_back({1.0, 0.5, 50.0, 1}); // violent upward pulse: slack wire
    p.lateral.enabled = true;
    p.lateral.start = 0.0;
    p.lateral.end = 100.0;
    SmaPlant plant(p);
    for (int round = 0; round < 40; ++round) {
        for (double u : inputs) {
            for (int k = 0; k < 20; ++k) {
                plant.advance(u);
                const SmaState s = plant.trueState();
                QVERIFY(std::isfinite(plant.output()));
                QVERIFY(std::isfinite(s.temperature) && std::isfinite(s.x) && std::isfinite(s.v) &&
                        std::isfinite(s.xi));
                QVERIFY(s.temperature <= kMeltingPoint);
                QVERIFY(s.xi >= 0.0 && s.xi <= 1.0);
                for (int i = 0; i < plant.extraCount(); ++i)
                    QVERIFY(std::isfinite(plant.extraValue(i)));
            }
        }
    }
}

void TestSmaPlant::addedLoadStretchesTheWire()
{
    SmaParams p = quietParams();
    p.stressFilterTau = 0.0; // static stress: the shift follows the load at once
    p.loadEvents.push_back({1.0, 0.2});
    p.loadEvents.push_back({3.0, -0.2});
    SmaPlant plant(p);
    for (long k = 0; k < samples(plant, 0.9); ++k)
        plant.advance(0.0);
    const double before = plant.trueState().x;
    for (long k = 0; k < samples(plant, 1.5); ++k)
        plant.advance(0.0);
    QCOMPARE(plant.currentLoad(), p.loadKg + 0.2);
    const double loaded = plant.trueState().x;
    // Cold martensite wire: stiffness E_M A_c / L_A, L_A = L0/(1 + eps_L + sigma_0/E_M).
    const double areaCross = kPi * p.diameter * p.diameter / 4.0;
    const double lengthA = p.length / (1.0 + p.maxStrain + loadStress(p) / p.youngMartensite);
    const double expected = -0.2 * p.gravity * lengthA / (p.youngMartensite * areaCross);
    // The damped ringing (zeta 0.2, ~15 Hz) has decayed far below 1 % after 1.5 s.
    QVERIFY2(std::fabs((loaded - before) - expected) <= 0.01 * std::fabs(expected),
             qPrintable(QString("dx %1, expected %2").arg(loaded - before).arg(expected)));
    for (long k = 0; k < samples(plant, 2.0); ++k)
        plant.advance(0.0);
    QCOMPARE(plant.currentLoad(), p.loadKg);
    QVERIFY(std::fabs(plant.trueState().x - before) < 1e-3 * std::fabs(expected));
}

void TestSmaPlant::forcePulseMovesTheLoadAndReleases()
{
    SmaParams p = quietParams();
    p.forcePulses.push_back({1.0, 0.2, 2.0, -1});
    SmaPlant plant(p);
    double minX = 0.0;
    for (long k = 0; k < samples(plant, 3.0); ++k) {
        plant.advance(0.0);
        minX = std::min(minX, plant.trueState().x);
    }
    // 2 N down on a ~4.2 kN/m wire: ~0.5 mm (dynamic overshoot allowed: at least 0.3 mm).
    QVERIFY2(minX < -0.3e-3, qPrintable(QString("min x %1").arg(minX)));
    QVERIFY(std::fabs(plant.trueState().x) < 1e-6);
}

void TestSmaPlant::lateralDisturbanceIsNonGaussianAndConfined()
{
    SmaParams p = quietParams();
    p.lateral.enabled = true;
    p.lateral.start = 5.0;
    p.lateral.end = 65.0;
    p.sensorStroke = 0.05;
    p.sensorOffset = -0.025;
    // Pool the disturbance of several seeds so the sample kurtosis is well estimated
    // (~6000 effectively independent samples; its standard error for a Gaussian is ~0.06).
    std::vector<double> d;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        p.seed = seed;
        SmaPlant plant(p);
        for (long k = 0; k < samples(plant, 70.0); ++k) {
            plant.advance(0.0);
            const double dist = plant.output() - plant.trueState().x;
            if (plant.time() < p.lateral.start || plant.time() >= p.lateral.end)
                QCOMPARE(dist, 0.0);
            else
                d.push_back(dist);
        }
    }
    double mean = 0.0;
    for (double v : d)
        mean += v;
    mean /= static_cast<double>(d.size());
    double m2 = 0.0, m4 = 0.0;
    for (double v : d) {
        m2 += (v - mean) * (v - mean);
        m4 += std::pow(v - mean, 4);
    }
    m2 /= static_cast<double>(d.size());
    m4 /= static_cast<double>(d.size());
    const double kurtosis = m4 / (m2 * m2);
    QVERIFY(std::sqrt(m2) > 0.05e-3);
    // A Gaussian has kurtosis 3; the impulsive part makes the tails heavy.
    QVERIFY2(kurtosis > 4.0, qPrintable(QString("kurtosis %1").arg(kurtosis)));
}

void TestSmaPlant::seedMakesRunsReproducible()
{
    SmaParams p;
    p.noiseStd = 20e-6;
    SmaPlant a(p), b(p);
    p.seed = 2;
    SmaPlant c(p);
    std::vector<double> first;
    bool differs = false;
    for (long k = 0; k < 2000; ++k) {
        a.advance(0.3);
        b.advance(0.3);
        c.advance(0.3);
        QCOMPARE(a.output(), b.output());
        differs = differs || a.output() != c.output();
        first.push_back(a.output());
    }
    QVERIFY(differs);
    a.reset();
    QCOMPARE(a.time(), 0.0);
    for (long k = 0; k < 2000; ++k) {
        a.advance(0.3);
        QCOMPARE(a.output(), first[static_cast<std::size_t>(k)]);
    }
}

void TestSmaPlant::extraColumns()
{
    SmaPlant plant(quietParams());
    QStringList names;
    for (int i = 0; i < plant.extraCount(); ++i)
        names << plant.extraName(i);
    for (const char *n : {"T_C", "xi", "stress_MPa", "load_kg", "x_true_m"})
        QVERIFY2(names.contains(n), n);
    for (long k = 0; k < 3000; ++k)
        plant.advance(0.4);
    const int iT = static_cast<int>(names.indexOf("T_C"));
    const int iX = static_cast<int>(names.indexOf("x_true_m"));
    QCOMPARE(plant.extraValue(iT), plant.trueState().temperature);
    QCOMPARE(plant.extraValue(iX), plant.trueState().x);
    QCOMPARE(QString(plant.typeName()), QString("sma"));
    QCOMPARE(QString(plant.outputUnit()), QString("m"));
    QCOMPARE(QString(plant.inputUnit()), QString("A"));
}

void TestSmaPlant::validationNamesParameterValueAndRange()
{
    struct Case
    {
        const char *name;
        void (*edit)(SmaParams &);
        const char *mustMention;
        const char *value;
    };
    const Case cases[] = {
        {"zero diameter", [](SmaParams &p) { p.diameter = 0.0; }, "diameter", "= 0"},
        {"negative diameter", [](SmaParams &p) { p.diameter = -1e-3; }, "diameter", "-0.001"},
        {"NaN length", [](SmaParams &p) { p.length = std::nan(""); }, "length", "nan"},
        {"A_f below A_s", [](SmaParams &p) { p.austeniteFinish = 60.0; }, "austenite_finish", "60"},
        {"zero load", [](SmaParams &p) { p.loadKg = 0.0; }, "load_kg", "= 0"},
        {"event empties load",
         [](SmaParams &p) {
             p.loadEvents.push_back({5.0, -0.6});
         },
         "load_events[0]", "-0.6"},
        {"bad pulse sign",
         [](SmaParams &p) {
             p.forcePulses.push_back({1.0, 0.1, 1.0, 0});
         },
         "force_pulses[0].sign", "0"},
        {"zero substeps", [](SmaParams &p) { p.substeps = 0; }, "substeps", "0"},
        {"too few substeps",
         [](SmaParams &p) {
             p.substeps = 1;
             p.samplePeriod = 0.02;
         },
         "substeps", "1"},
        {"lateral end before start",
         [](SmaParams &p) {
             p.lateral.enabled = true;
             p.lateral.end = 1.0;
         },
         "lateral.end", "1"},
    };
    for (const Case &c : cases) {
        SmaParams p;
        c.edit(p);
        const std::optional<std::string> err = validateSmaParams(p, nullptr);
        QVERIFY2(err.has_value(), c.name);
        const QString msg = QString::fromStdString(*err);
        QVERIFY2(msg.contains(c.mustMention), qPrintable(QString(c.name) + ": " + msg));
        QVERIFY2(msg.contains(c.value), qPrintable(QString(c.name) + ": " + msg));
        QVERIFY2(msg.contains("valid"), qPrintable(QString(c.name) + ": " + msg));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, SmaPlant{p});
    }
    std::string warning = "stale";
    QVERIFY(!validateSmaParams(SmaParams(), &warning).has_value());
    QVERIFY(warning.empty());
}

void TestSmaPlant::heavyLoadWarnsButIsAccepted()
{
    SmaParams p;
    p.loadKg = 1.0; // 200 MPa on a 0.25 mm wire
    std::string warning;
    QVERIFY(!validateSmaParams(p, &warning).has_value());
    QVERIFY2(QString::fromStdString(warning).contains("172"), warning.c_str());
    SmaPlant plant(p);
    QVERIFY(std::fabs(plant.wireStress() - loadStress(p)) < 1e-6 * loadStress(p));

    // A load event that goes above the limit warns too.
    SmaParams q;
    q.loadEvents.push_back({10.0, 0.5});
    warning.clear();
    QVERIFY(!validateSmaParams(q, &warning).has_value());
    QVERIFY(!warning.empty());
}

void TestSmaPlant::advanceDoesNotAllocate()
{
    SmaParams p;
    p.loadEvents.push_back({0.5, 0.2});
    p.forcePulses.push_back({0.2, 0.1, 1.0, -1});
    p.lateral.enabled = true;
    p.lateral.start = 0.0;
    SmaPlant plant(p);
    double sink = 0.0;
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 2000; ++k) {
        plant.advance(0.35);
        sink += plant.output();
        for (int i = 0; i < plant.extraCount(); ++i)
            sink += plant.extraValue(i);
    }
    plant.reset();
    g_counting = false;
    QCOMPARE(g_allocations.load(), 0L);
    QVERIFY(std::isfinite(sink));
}

QTEST_GUILESS_MAIN(TestSmaPlant)
#include "tst_sma_plant.moc"
