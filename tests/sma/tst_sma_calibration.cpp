// The calibration of the SMA plant (core/sma_calibration.h) and the twin (core/sma_twin.h) on
// recordings of a simulated rig whose parameters differ from the defaults, with the sensor's
// noise and quantisation: the experiment stays inside the current limits, bad recordings are
// refused naming what is wrong, the fit finds the rig (held-out error at the noise floor,
// the truth inside the intervals), and the twin flags a load added within 1 s and stays quiet
// on a nominal run.
#include "core/plant_table.h"
#include "core/sma_calibration.h"
#include "core/sma_twin.h"

#include <nlopt.hpp>

#include <QtTest>
#include <cmath>

using namespace riasmc;

namespace {

double bobyqa(const std::function<double(const std::vector<double> &)> &f, std::vector<double> &x,
              int maxEval, const std::atomic<bool> *)
{
    nlopt::opt o(nlopt::LN_BOBYQA, static_cast<unsigned>(x.size()));
    o.set_lower_bounds(std::vector<double>(x.size(), 0.0));
    o.set_upper_bounds(std::vector<double>(x.size(), 1.0));
    o.set_maxeval(maxEval);
    o.set_xtol_rel(1e-6);
    o.set_initial_step(std::vector<double>(x.size(), 0.05));
    o.set_min_objective(
        [](const std::vector<double> &z, std::vector<double> &, void *d) {
            return (*static_cast<const std::function<double(const std::vector<double> &)> *>(d))(z);
        },
        const_cast<void *>(static_cast<const void *>(&f)));
    double v = 0.0;
    try {
        o.optimize(x, v);
    } catch (const std::exception &) {
        v = f(x);
    }
    return v;
}

/// A rig unlike the defaults (each value inside the documented draw ranges).
SmaParams rig()
{
    SmaParams p;
    p.convection = 49.0;
    p.resistancePerMetre = 20.8;
    p.austeniteStart = 68.5;
    p.austeniteFinish = 79.0;
    p.martensiteStart = 55.5;
    p.martensiteFinish = 45.0;
    p.loadKg = 0.55;
    p.sensorZero = 1.3e-3;
    return p;
}

SmaRecording record(const SmaParams &p, std::uint64_t seed, double seconds = 0.0)
{
    SmaExperiment e = SmaExperiment::standard();
    e.seed = seed;
    SmaParams q = p;
    q.seed = seed * 11 + 3;
    SmaPlant plant(q);
    SmaRecording r;
    r.name = "run" + std::to_string(seed);
    const long n = std::lround((seconds > 0.0 ? seconds : e.duration()) / q.samplePeriod);
    for (long k = 0; k < n; ++k) {
        r.y.push_back(plant.output());
        const double u = e.currentAt(std::fmod(k * q.samplePeriod, e.duration()));
        r.u.push_back(u);
        plant.advance(u);
    }
    return r;
}

} // namespace

class TestSmaCalibration : public QObject
{
    Q_OBJECT

private slots:
    void everyFittedParameterIsARowOfThePlantTable()
    {
        // One place per parameter: calibrate's keys, members and units are the plant table's,
        // and its search bounds lie inside the row's valid range (a fit can be run).
        const ParamTableOf<SmaParams> &table = smaParamTable();
        const SmaParams nominal;
        for (const SmaCalibParam &c : smaCalibParams()) {
            const int row = table.find(c.key);
            QVERIFY2(row >= 0, c.key.c_str());
            const ParamSpec &spec = table.spec(row);
            QCOMPARE(c.unit, spec.unit);
            SmaParams probe = nominal;
            probe.*(c.member) += 1.0;
            QCOMPARE(table.values(probe).number(row), nominal.*(c.member) + 1.0);
            for (const double bound : {c.lo, c.hi}) {
                const double v = bound;
                QVERIFY2(!spec.check(&v, 1), (c.key + " bound " + std::to_string(bound)).c_str());
            }
        }
    }

    void experimentStaysInsideTheLimits()
    {
        const SmaExperiment e = SmaExperiment::standard();
        QCOMPARE(e.duration(), 60.0);
        QVERIFY(!e.validate(0.4));
        double lo = 1.0, hi = -1.0;
        int levels = 0;
        double last = -1.0;
        for (double t = 0.0; t < 60.0; t += 0.005) {
            const double u = e.currentAt(t);
            lo = std::min(lo, u);
            hi = std::max(hi, u);
            levels += u != last;
            last = u;
        }
        QCOMPARE(lo, 0.0);
        QCOMPARE(hi, 0.4);
        QVERIFY2(levels > 8, "steps and PRBS switching"); // not one constant current
        QCOMPARE(e.currentAt(60.5), 0.0);                 // after the schedule: 0 A
        SmaExperiment bad = e;
        bad.steps[1].current = 0.5;
        const auto why = bad.validate(0.4);
        QVERIFY(why && why->find("steps[1]") != std::string::npos &&
                why->find("0.5") != std::string::npos);
        bad = e;
        bad.prbs[0].amplitude = 0.1; // 0.35 + 0.1 > 0.4
        QVERIFY(bad.validate(0.4));
    }

    void badRecordingsAreRefusedNamingWhy()
    {
        SmaRecording r = record(SmaParams(), 1);
        QVERIFY(!checkSmaRecording(r, 7.5));
        SmaRecording c = r;
        std::fill(c.u.begin(), c.u.end(), 0.3);
        QVERIFY(checkSmaRecording(c, 7.5)->find("constant") != std::string::npos);
        SmaRecording n = r;
        n.y[100] = std::nan("");
        QVERIFY(checkSmaRecording(n, 7.5)->find("sample 100") != std::string::npos);
        SmaRecording s = r;
        s.u.resize(1000); // 5 s
        s.y.resize(1000);
        QVERIFY(checkSmaRecording(s, smaSlowestTimeConstant(SmaParams()))->find("slowest") !=
                std::string::npos);
        QVERIFY(smaSlowestTimeConstant(SmaParams()) > 7.0); // rho A c / (h pi d) = 7.5 s
        QCOMPARE(smaRestSeconds(r), 3.0);
    }

    void calibrationFindsTheRig()
    {
        const SmaParams truth = rig();
        const std::vector<SmaRecording> recs = {record(truth, 1), record(truth, 2)};
        SmaCalibOptions o;
        o.starts = 1;
        o.jobs = 2;
        const SmaCalibResult r = fitSmaPlant(SmaParams(), recs, o, bobyqa);
        QVERIFY2(r.ok, r.error.c_str());
        const SmaRecording heldOut = record(truth, 3);
        const SmaFitFigures cal = smaFitFigures(r.params, heldOut, 2.0);
        const SmaFitFigures tru = smaFitFigures(truth, heldOut, 2.0);
        const SmaFitFigures def = smaFitFigures(SmaParams(), heldOut, 2.0);
        qInfo("held-out NRMSE: calibrated %.5f, true model %.5f (ratio %.3f), defaults %.4f",
              cal.nrmse, tru.nrmse, cal.nrmse / tru.nrmse, def.nrmse);
        QVERIFY(cal.nrmse <= 1.2 * tru.nrmse);
        QVERIFY(def.nrmse > 10.0 * cal.nrmse);
        QCOMPARE(static_cast<int>(r.estimates.size()), 8);
        for (const SmaCalibEstimate &e : r.estimates) {
            const double t = truth.*(findSmaCalibParam(e.key)->member);
            qInfo("%-22s %.6g (truth %.6g) 95 %% [%.6g, %.6g] %s", e.key.c_str(), e.value, t,
                  e.ci95Lo, e.ci95Hi, e.identifiable ? "" : e.why.c_str());
            QVERIFY2(e.identifiable, e.key.c_str());
            // One draw: the truth within 3 standard errors (the 95 % coverage over many draws
            // is bench_calibration's).
            QVERIFY2(std::abs(e.value - t) <= 3.0 * e.stdError, e.key.c_str());
        }
        QCOMPARE(r.correlation.size(), r.estimates.size());
        QCOMPARE(r.fit.size(), recs.size());
    }

    void ambientAndTheTransformationTemperaturesAreOneDirection()
    {
        // Shifting T_amb with every transformation temperature changes nothing the recording
        // sees: fitted together they are named as not identifiable.
        const std::vector<SmaRecording> recs = {record(SmaParams(), 1)};
        SmaCalibOptions o;
        o.starts = 1;
        o.maxEvaluations = 40;
        o.polishIterations = 2;
        o.fit = {"ambient_c", "austenite_start_c", "austenite_finish_c", "martensite_start_c",
                 "martensite_finish_c"};
        const SmaCalibResult r = fitSmaPlant(SmaParams(), recs, o, bobyqa);
        QVERIFY2(r.ok, r.error.c_str());
        for (const SmaCalibEstimate &e : r.estimates)
            QVERIFY2(!e.identifiable && e.why.find("separately") != std::string::npos,
                     (e.key + ": " + e.why + " sd " + std::to_string(e.stdError)).c_str());
    }

    void twinFlagsALoadAddedWithinOneSecond()
    {
        SmaParams truth = SmaParams();
        truth.loadEvents = {{30.0, 0.2}};
        SmaTwinSettings s;
        s.params = SmaParams();
        s.residualStd = 2.6e-6;
        SmaTwin twin(s);
        SmaPlant plant(truth);
        const SmaExperiment e = SmaExperiment::standard();
        double first = -1.0;
        for (long k = 0; k < 12000; ++k) {
            Sample sample;
            sample.k = k;
            sample.t = k * 0.005;
            sample.y = plant.output();
            sample.u = e.currentAt(sample.t);
            if (twin.observe(sample) && first < 0.0)
                first = sample.t;
            QCOMPARE(sample.nExtra, 3);
            plant.advance(sample.u);
        }
        qInfo("+200 g at 30 s flagged at %.3f s", first);
        QVERIFY(first >= 30.0 && first <= 31.0);
    }

    void twinIsQuietOnTenNominalMinutes()
    {
        const SmaRecording r = record(SmaParams(), 5, 600.0); // the experiment, ten times
        SmaTwinSettings s;
        s.params = SmaParams();
        s.residualStd = 2.6e-6;
        SmaTwin twin(s);
        double worst = 0.0;
        for (std::size_t k = 0; k < r.u.size(); ++k) {
            Sample sample;
            sample.t = k * 0.005;
            sample.y = r.y[k];
            sample.u = r.u[k];
            QVERIFY2(!twin.observe(sample), "no alarm");
            worst = std::max(worst, std::abs(sample.extra[1]));
        }
        qInfo("600 s nominal: largest |residual| %.2f um, band %.1f um", worst * 1e6,
              twin.band() * 1e6);
        QCOMPARE(twin.alarms(), 0L);
    }
};

QTEST_GUILESS_MAIN(TestSmaCalibration)
#include "tst_sma_calibration.moc"
