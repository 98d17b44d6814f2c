// The tuner (app/tune.h) and the weight modes (app/weights.h): the modes as preset keys, the
// in-process evaluation against a real `run`, the search spaces and their refusals, and the
// real `riasmc-tuner tune` binary: deterministic for a seed, its outputs read back (JSON,
// CSV, PNG), shards merged equal to one process, Ctrl-C keeping what was done.
#include "../common/tuner_process.h"
#include "app/compare.h"
#include "app/run_config.h"
#include "app/runner.h"
#include "app/tune.h"
#include "app/tune_eval.h"
#include "app/tune_space.h"
#include "app/weights.h"

#include <QDir>
#include <QFile>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <csignal>
#include <set>

using namespace riasmc;
using namespace riasmc::app;

namespace {

/// A short scenario (4 s, metrics from 1 s) so that a tune test stays small.
QStringList shortScenario()
{
    return {QStringLiteral("--set"), QStringLiteral("scenario.duration_s=4"),
            QStringLiteral("--set"), QStringLiteral("scenario.metrics_from_s=1")};
}

QByteArray readAll(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

bool writeFile(const QString &path, const QByteArray &bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
}

test::ProcessResult tuner(const QStringList &args)
{
    return test::runTuner(args, 300000);
}

} // namespace

class TestTune : public QObject
{
    Q_OBJECT

private slots:
    void tunesOnACalibratedPlant();
    void weightModesAsKeys();
    void legacyTypesKeepWorking();
    void weightModeConflictsRefused();
    void evaluationMatchesRun();
    void evaluationsCsvEqualsRunOfBestForEverySmaScenario_data();
    void evaluationsCsvEqualsRunOfBestForEverySmaScenario();
    void seedsAreCommonAndTheThreeSetsDisjoint();
    void reportHasTheTestSetStatistics();
    void compareOnATestSet();
    void defaultSpaces();
    void badSpacesRefused_data();
    void badSpacesRefused();
    void candidatesAreStable();
    void lowModelOrderFitsTheDefaultGamma();
    void badOptionsRefused();
    void tuneDeterministicAndOutputs();
    void repeatedCandidatesRunOnceAndAreCounted();
    void quantileCountsWhereAsked();
    void otherMethods_data();
    void otherMethods();
    void boundsRankAndPick();
    void tunedRiasmcMeetsTheTargetOnUnseenVariations();
    void referencesAreThePapersForEveryController();
    void shardsMergeToTheSameRows_data();
    void shardsMergeToTheSameRows();
    void interruptKeepsTheReport();
};

void TestTune::weightModesAsKeys()
{
    QJsonObject p = loadPreset(QStringLiteral("sma-load-200g"));
    applyOverride(p, QStringLiteral("controller.type=riasmc"));
    RunConfig online = buildRunConfig(p);
    QCOMPARE(online.weights, QStringLiteral("online"));
    QVERIFY(!online.riasmc.fixedWeights);

    applyOverride(p, QStringLiteral("controller.weights=placed"));
    RunConfig placed = buildRunConfig(p);
    QVERIFY(placed.riasmc.fixedWeights);
    // eq. 18 with theta0 and Gamma = 1 - 0.97 z^-1: P ~ [2.65e4, 85, -2.51e4] (sma-results.md)
    QVERIFY2(std::abs(placed.riasmc.pFixed[0] - 2.65e4) < 0.01 * 2.65e4,
             qPrintable(QString::number(placed.riasmc.pFixed[0])));
    QVERIFY(std::abs(placed.riasmc.pFixed[2] + 2.51e4) < 0.01 * 2.51e4);

    applyOverride(p, QStringLiteral("controller.placement_radius=0.985"));
    RunConfig model = buildRunConfig(p);
    // Gamma keeps the model's fast pole (-0.498) and puts the slow pair at 0.985; the weights
    // solve eq. 18 with it: P B + Q' (1 - z^-1) A = Gamma.
    const Poly g = modelPlacementGamma(model.riasmc, 0.985);
    QCOMPARE(g.size(), 4);
    int atRadius = 0;
    bool fast = false;
    for (const auto &r : g.roots()) {
        fast = fast || std::abs(r.real() + 0.498) < 0.01;
        atRadius += std::abs(r.real() - 0.985) < 1e-4 ? 1 : 0;
    }
    QVERIFY(fast);
    QCOMPARE(atRadius, 2);
    const Poly lhs = model.riasmc.pFixed * modelB(model.riasmc) +
                     model.riasmc.qFixed * Poly{1.0, -1.0} * modelA(model.riasmc);
    for (int i = 0; i < g.size(); ++i)
        QVERIFY2(std::abs(lhs[i] - g[i]) < 1e-9, qPrintable(QString::number(i)));

    // A given placement Gamma: the weights solve eq. 18 with it.
    applyOverride(p, QStringLiteral("controller.placement_radius=null"));
    applyOverride(p, QStringLiteral("controller.placement_gamma=[1,-1.48,-0.0099,0.49005]"));
    RunConfig given = buildRunConfig(p);
    const auto w = placeWeights(given.riasmc, Poly{1, -1.48, -0.0099, 0.49005});
    QVERIFY(w.has_value());
    QCOMPARE(given.riasmc.pFixed[0], w->p[0]);
    // fixed: the preset's P, Q' as given
    applyOverride(p, QStringLiteral("controller.weights=fixed"));
    QCOMPARE(buildRunConfig(p).riasmc.pFixed[0], 1.035);
}

void TestTune::legacyTypesKeepWorking()
{
    const QJsonObject base = loadPreset(QStringLiteral("sma-load-200g"));
    QJsonObject a = base, b = base;
    applyOverride(a, QStringLiteral("controller.type=riasmc-fixed-model"));
    for (const QString &o : controllerOverrides(QStringLiteral("riasmc-fixed-model")))
        applyOverride(b, o);
    const RunConfig ca = buildRunConfig(a), cb = buildRunConfig(b);
    QCOMPARE(ca.weights, QStringLiteral("placed"));
    QCOMPARE(ca.riasmc.pFixed[0], cb.riasmc.pFixed[0]);
    QCOMPARE(ca.riasmc.qFixed[0], cb.riasmc.qFixed[0]);
    QJsonObject c = base;
    applyOverride(c, QStringLiteral("controller.type=riasmc-fixed"));
    QVERIFY(buildRunConfig(c).riasmc.fixedWeights);
    QCOMPARE(buildRunConfig(c).riasmc.pFixed[0], 1.035);
    // `run` accepts the old names too
    const test::ProcessResult r =
        tuner({QStringLiteral("run"), QStringLiteral("--preset"), QStringLiteral("sma-load-200g"),
               QStringLiteral("--set"), QStringLiteral("controller.type=riasmc-fixed-placed"),
               QStringLiteral("--set"), QStringLiteral("scenario.duration_s=1")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
}

void TestTune::tunesOnACalibratedPlant()
{
    // --plant: the calibrated plant's parameters replace the scenario's, its schedules stay;
    // --variations-from: the box's load and h are the calibration's 95 % intervals.
    QTemporaryDir dir;
    const QString plant = dir.filePath("my-rig.json");
    QVERIFY(writeFile(plant, QByteArray(R"({"name": "my-rig", "description": "calibrated",
        "plant": {"type": "sma", "convection": 77, "load_kg": 0.61, "load_events": [[1, 0.5]]},
        "calibration": {"residual_std_m": 1e-5, "residual_mean_m": 0, "estimates": {
          "plant.load_kg": {"value": 0.61, "identifiable": true, "ci95": [0.59, 0.63]},
          "plant.convection": {"value": 77, "identifiable": true, "ci95": [70, 84]}}}})")));
    const QStringList search{"tune",
                             "--preset",
                             "sma-load-200g",
                             "--method",
                             "lhs",
                             "--budget",
                             "3",
                             "--variations",
                             "1",
                             "--rescore",
                             "1",
                             "--test-seeds",
                             "0",
                             "--set",
                             "scenario.duration_s=4",
                             "--set",
                             "scenario.metrics_from_s=1",
                             "--allow-unsettled"};
    const test::ProcessResult t =
        tuner(search + QStringList{"--plant", plant, "--variations-from", plant, "--out",
                                   dir.filePath("best.json"), "--report", dir.filePath("r")});
    QVERIFY2(t.code == 0, qPrintable(t.err));
    const QJsonObject p = QJsonDocument::fromJson(readAll(dir.filePath("best.json")))
                              .object()
                              .value("plant")
                              .toObject();
    QCOMPARE(p.value("convection").toDouble(), 77.0);
    QCOMPARE(p.value("load_kg").toDouble(), 0.61);
    // The scenario's load events, not the calibrated preset's.
    QCOMPARE(p.value("load_events").toArray().first().toArray().first().toDouble(), 10.0);
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    QVERIFY2(report.contains(QStringLiteral("load × 0.9672–1.033, h × 0.9091–1.091")),
             qPrintable(report.left(800)));

    // Refused before anything runs: a plant that is not the SMA rig's, a preset without a
    // calibration section, --box with --variations-from.
    const QString bare = dir.filePath("bare.json");
    QVERIFY(writeFile(bare, QByteArray(R"({"name": "bare", "description": "no calibration",
        "plant": {"type": "sma"}})")));
    const struct
    {
        QStringList args;
        const char *says;
    } bad[] = {
        {{"--plant", "paper-section5"}, "--plant takes an SMA plant"},
        {{"--variations-from", bare}, "no calibration section"},
        {{"--variations-from", plant, "--box", "load=0.9:1.1"}, "give one"},
    };
    for (const auto &b : bad) {
        const test::ProcessResult r = tuner(search + b.args);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(QLatin1String(b.says)), qPrintable(r.err));
    }
}

void TestTune::weightModeConflictsRefused()
{
    QJsonObject p = loadPreset(QStringLiteral("sma-load-200g"));
    applyOverride(p, QStringLiteral("controller.weights=online")); // type riasmc-fixed
    try {
        buildRunConfig(p);
        QFAIL("a contradiction was accepted");
    } catch (const ConfigError &e) {
        QVERIFY2(e.message.contains(QStringLiteral("contradicts")), qPrintable(e.message));
    }
    applyOverride(p, QStringLiteral("controller.type=riasmc"));
    applyOverride(p, QStringLiteral("controller.weights=placed"));
    applyOverride(p, QStringLiteral("controller.placement_radius=0.99"));
    applyOverride(p, QStringLiteral("controller.placement_gamma=[1,-0.9]"));
    QVERIFY_THROWS_EXCEPTION(ConfigError, buildRunConfig(p));
    applyOverride(p, QStringLiteral("controller.placement_gamma=null"));
    applyOverride(p, QStringLiteral("controller.placement_radius=1.2"));
    QVERIFY_THROWS_EXCEPTION(ConfigError, buildRunConfig(p));
    applyOverride(p, QStringLiteral("controller.placement_radius=null"));
    applyOverride(p, QStringLiteral("controller.weights=sometimes"));
    QVERIFY_THROWS_EXCEPTION(ConfigError, buildRunConfig(p));
}

void TestTune::evaluationMatchesRun()
{
    // The tuner's in-process evaluation gives the metrics of a real run (engine thread,
    // plugin device) of the same configuration, for online and placed weights and the FLC.
    for (const QString &type :
         {QStringLiteral("riasmc"), QStringLiteral("riasmc-fixed-model"), QStringLiteral("flc")}) {
        QJsonObject p = loadPreset(QStringLiteral("sma-load-200g"));
        applyOverride(p, QStringLiteral("controller.type=") + type);
        applyOverride(p, QStringLiteral("scenario.duration_s=12"));
        const RunConfig config = buildRunConfig(p);
        const Evaluation e = evaluateScenario(config);
        QVERIFY2(e.ok, qPrintable(e.message));
        RunOptions o;
        o.collect = false;
        const RunResult r = executeRun(config, o);
        QVERIFY2(r.status == RunResult::Status::Ok, qPrintable(r.message));
        QCOMPARE(e.metrics.samples, r.metrics.samples);
        QCOMPARE(e.metrics.rmse, r.metrics.rmse);
        QCOMPARE(e.metrics.totalVariationU, r.metrics.totalVariationU);
        QCOMPARE(e.metrics.uMax, r.metrics.uMax);
        QVERIFY(e.metrics.rmse > 0 && e.metrics.rmse < 0.01);
    }
    QJsonObject hw = loadPreset(QStringLiteral("sma-load-200g"));
    applyOverride(hw, QStringLiteral("device.type=serial"));
    try { // a refusal, as every refusal: ConfigError naming the key and what is valid
        evaluateScenario(buildRunConfig(hw));
        QFAIL("a hardware device was evaluated");
    } catch (const ConfigError &e) {
        QVERIFY2(e.message.contains(QStringLiteral("device.type = \"serial\"")) &&
                     e.message.contains(QStringLiteral("simulated plants only")),
                 qPrintable(e.message));
    }
}

void TestTune::evaluationsCsvEqualsRunOfBestForEverySmaScenario_data()
{
    QTest::addColumn<QString>("preset");
    for (const char *p : {"sma-load-200g", "sma-load-500g", "sma-stochastic", "sma-setpoint-500g",
                          "sma-setpoint-700g", "sma-force-pulses"})
        QTest::newRow(p) << QString::fromLatin1(p);
}

void TestTune::evaluationsCsvEqualsRunOfBestForEverySmaScenario()
{
    // One run path: the pick's metrics in evaluations.csv are those `run --preset BEST.json`
    // reports on the same plant (the nominal one: one variation), to the last digit, with a
    // slew-rate limit that binds (the tuner once left it out) and the watchdog on.
    QFETCH(QString, preset);
    QTemporaryDir dir;
    const QStringList set{"--set", "scenario.duration_s=4", "--set", "scenario.metrics_from_s=1",
                          "--set", "safety.slew_rate=0.1",  "--set", "safety.watchdog_cycles=3"};
    // The limit binds: the same candidate without it gives other metrics.
    QJsonObject p = loadPreset(preset);
    for (int i = 1; i < set.size(); i += 2)
        applyOverride(p, set[i]);
    QJsonObject unlimited = p;
    applyOverride(unlimited, QStringLiteral("safety.slew_rate=0"));
    const Evaluation limited = evaluateScenario(buildRunConfig(p));
    QVERIFY2(limited.ok, qPrintable(limited.message));
    const Evaluation unlimitedRun = evaluateScenario(buildRunConfig(unlimited));
    QVERIFY(limited.metrics.rmse != unlimitedRun.metrics.rmse ||
            limited.metrics.totalVariationU != unlimitedRun.metrics.totalVariationU);

    const test::ProcessResult t =
        tuner(QStringList{"tune", "--preset", preset, "--method", "lhs", "--budget", "4",
                          "--variations", "1", "--rescore", "1", "--seed", "3",
                          // 4 s at 0.1 A/s settle no set-point: the metrics are compared, not
                          // the settling (--allow-unsettled keeps every candidate feasible)
                          "--allow-unsettled", "--out", dir.filePath("best.json"), "--report",
                          dir.filePath("r")} +
              set);
    QVERIFY2(t.code == 0, qPrintable(t.err));
    const QJsonObject best = QJsonDocument::fromJson(readAll(dir.filePath("best.json"))).object();
    const QString description = best.value(QStringLiteral("description")).toString();
    const QRegularExpressionMatch m =
        QRegularExpression(QStringLiteral("evaluation (\\d+) of")).match(description);
    QVERIFY2(m.hasMatch(), qPrintable(description));
    const QList<QByteArray> lines =
        readAll(dir.filePath("r/evaluations.csv")).trimmed().split('\n');
    const QList<QByteArray> header = lines.front().split(',');
    const int rmseAt = static_cast<int>(header.indexOf(preset.toUtf8() + " rmse_m"));
    const int tvAt = static_cast<int>(header.indexOf(preset.toUtf8() + " tv_u_per_s"));
    QVERIFY(rmseAt > 0 && tvAt > 0);
    QList<QByteArray> row;
    for (const QByteArray &l : lines)
        if (l.startsWith(m.captured(1).toUtf8() + ','))
            row = l.split(',');
    QVERIFY(!row.isEmpty());

    const test::ProcessResult run =
        tuner({"run", "--preset", dir.filePath("best.json"), "--metrics", dir.filePath("m.json")});
    QVERIFY2(run.code == 0, qPrintable(run.err));
    const QJsonObject metrics = QJsonDocument::fromJson(readAll(dir.filePath("m.json"))).object();
    const double rmse = metrics.value(QStringLiteral("rmse")).toDouble();
    QVERIFY2(row[rmseAt].toDouble() == rmse,
             qPrintable(QString::fromUtf8(row[rmseAt]) + " != " + QString::number(rmse, 'g', 17)));
    // TV(u) per second of the metrics window (4 s - 1 s, the last sample at 4 s - Ts).
    const RunConfig config = buildRunConfig(best);
    const double ts = 0.005;
    const double window = (static_cast<double>(cycleCount(config, ts)) - 1.0) * ts - 1.0;
    const double tv = metrics.value(QStringLiteral("total_variation_u")).toDouble() / window;
    QVERIFY2(row[tvAt].toDouble() == tv,
             qPrintable(QString::fromUtf8(row[tvAt]) + " != " + QString::number(tv, 'g', 17)));
}

void TestTune::seedsAreCommonAndTheThreeSetsDisjoint()
{
    TuneSettings s;
    s.scenarioNames << QStringLiteral("sma-load-200g");
    s.scenarios.push_back(loadPreset(QStringLiteral("sma-load-200g")));
    const std::vector<Variation> one = variations(s, 0, 4);
    s.seeds = 3;
    const std::vector<Variation> three = variations(s, 0, 4);
    QCOMPARE(three.size(), std::size_t(12));
    // Replicate 0 is the one-seed set (so --seeds 1 searches as before); the others add seeds
    // on the same plant condition.
    for (std::size_t i = 0; i < one.size(); ++i) {
        QCOMPARE(three[3 * i].seed, one[i].seed);
        for (int j = 0; j < 3; ++j) {
            const Variation &v = three[3 * i + static_cast<std::size_t>(j)];
            QCOMPARE(v.index, one[i].index);
            QCOMPARE(v.replicate, j);
            QCOMPARE(v.load, one[i].load);
            QCOMPARE(v.convection, one[i].convection);
            QCOMPARE(v.noise, one[i].noise);
        }
    }
    // Training, validation and test seeds are disjoint.
    std::set<quint64> training, validation;
    for (const Variation &v : variations(s, 0, 50))
        training.insert(v.seed);
    for (const Variation &v : variations(s, 1, 50)) {
        QVERIFY(!training.count(v.seed));
        validation.insert(v.seed);
    }
    const std::vector<Variation> test = testVariations(s);
    QCOMPARE(test.size(), std::size_t(30 * 9)); // >= 30 seeds by default, 9 plant conditions
    std::set<quint64> testSeeds;
    for (const Variation &v : test) {
        QVERIFY(!training.count(v.seed) && !validation.count(v.seed));
        testSeeds.insert(v.seed);
    }
    QCOMPARE(testSeeds.size(), std::size_t(30));
    QCOMPARE(test[1].load, 0.9); // the box's first corner: light load, high h, doubled noise
    QCOMPARE(test[1].convection, 1.2);
    QCOMPARE(test[1].noise, 2.0);
    // The user's test seed draws other seeds; the same one, the same.
    TuneSettings other = s;
    other.testSeed = 2;
    QVERIFY(testVariations(other).front().seed != test.front().seed);
    QCOMPARE(testVariations(s).front().seed, test.front().seed);

    // Common random numbers: a candidate's K seeds are the same for every candidate, and its
    // score per condition is their mean (one seed: that run).
    TuneRunner runner(s);
    QJsonObject p = s.scenarios.front();
    applyOverride(p, QStringLiteral("scenario.duration_s=4"));
    applyOverride(p, QStringLiteral("scenario.metrics_from_s=1"));
    const std::vector<Variation> two = [&] {
        TuneSettings t = s;
        t.seeds = 2;
        return variations(t, 0, 1);
    }();
    const TuneRow row = runner.evaluatePreset({p}, two, 2);
    QCOMPARE(row.runs.front().size(), std::size_t(2));
    const double mean = (row.runs[0][0].rmse + row.runs[0][1].rmse) / 2.0;
    QVERIFY(row.runs[0][0].rmse != row.runs[0][1].rmse); // two noise draws
    QCOMPARE(row.scores.front().rmse, mean);
}

void TestTune::reportHasTheTestSetStatistics()
{
    QTemporaryDir dir;
    const QStringList args{"tune",
                           "--preset",
                           "sma-load-200g",
                           "--budget",
                           "8",
                           "--method",
                           "lhs",
                           "--variations",
                           "2",
                           "--seeds",
                           "2",
                           "--rescore",
                           "2",
                           "--test-seeds",
                           "3",
                           "--test-seed",
                           "11",
                           "--report",
                           dir.filePath("r"),
                           "--set",
                           "scenario.duration_s=4",
                           "--set",
                           "scenario.metrics_from_s=1"};
    const test::ProcessResult r = tuner(args);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    for (const QString &text :
         {QStringLiteral("**training** (the search's scores) 2 plant variations per scenario, 2 "
                         "seeds each, the same for every candidate; the mean over them counts"),
          QStringLiteral("**test** (the headline, used for neither) 3 seeds drawn from test "
                         "seed 11"),
          QStringLiteral("## Test set (the headline)"), QStringLiteral("27 runs per scenario"),
          QStringLiteral("Made on the validation set."),
          QStringLiteral("| scenario | median ratio [95 % CI] | p90 | worst | win rate | p |")})
        QVERIFY2(report.contains(text), qPrintable(text + "\n---\n" + report));
    // One row per scenario with the median, its interval and the p-value.
    const QRegularExpression line(QStringLiteral(
        "\\| sma-load-200g \\| [0-9.]+ \\[[0-9.]+, [0-9.]+\\] \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ "
        "% \\| [0-9.<]+"));
    QVERIFY2(line.match(report).hasMatch(), qPrintable(report));
    QVERIFY2(r.out.contains(QStringLiteral("test sma-load-200g: median ratio")), qPrintable(r.out));
    // --seeds and the test set are refused out of range, naming the value.
    const test::ProcessResult bad =
        tuner({"tune", "--preset", "sma-load-200g", "--budget", "8", "--seeds", "0"});
    QCOMPARE(bad.code, 2);
    QVERIFY2(bad.err.contains(QStringLiteral("--seeds 0 is invalid")), qPrintable(bad.err));
}

void TestTune::compareOnATestSet()
{
    // compare --test-seeds: every controller on the same (seed, plant) pairs as the paper's
    // online settings, with the paired statistics, and the first against each other one.
    const test::ProcessResult r =
        tuner({"compare", "--preset", "sma-load-200g", "--controllers", "tuned-riasmc,pid",
               "--test-seeds", "2", "--test-seed", "5", "--jobs", "2", "--set",
               "scenario.duration_s=12", "--set", "scenario.metrics_from_s=2"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QStringLiteral("2 plant seeds drawn from test seed 5")) &&
                 r.out.contains(QStringLiteral("18 runs per scenario and controller")),
             qPrintable(r.out));
    for (const char *c : {"tuned-riasmc", "pid"})
        QVERIFY2(
            QRegularExpression(QStringLiteral("\\| sma-load-200g \\| %1 \\| [0-9.]+ \\[[0-9.]+, "
                                              "[0-9.]+\\] \\|")
                                   .arg(QLatin1String(c)))
                .match(r.out)
                .hasMatch(),
            qPrintable(r.out));
    QVERIFY2(r.out.contains(QStringLiteral("| sma-load-200g | pid | ")) &&
                 r.out.contains(QStringLiteral("tuned-riasmc against each other controller")),
             qPrintable(r.out));
    const test::ProcessResult bad =
        tuner({"compare", "--preset", "sma-load-200g", "--test-seeds", "0"});
    QCOMPARE(bad.code, 2);
    QVERIFY2(bad.err.contains(QStringLiteral("--test-seeds 0 is invalid")), qPrintable(bad.err));
}

void TestTune::defaultSpaces()
{
    const TuneSpace r = defaultSpace(QStringLiteral("riasmc"));
    QStringList keys;
    for (const SpaceDim &d : r.dims)
        keys << d.key;
    QCOMPARE(keys,
             (QStringList{"epsilon", "chi_bar", "weights", "gamma.real[0]", "gamma.pair[0].radius",
                          "gamma.pair[0].angle", "placement_radius"}));
    QCOMPARE(defaultSpace(QStringLiteral("flc")).dims.size(), std::size_t(5));
    QCOMPARE(defaultSpace(QStringLiteral("pid")).dims.size(), std::size_t(3));
    // the space's JSON reads back to the same space
    const TuneSpace back = parseSpace(r.toJson(), QStringLiteral("riasmc"));
    QCOMPARE(back.dims.size(), r.dims.size());
    QCOMPARE(back.toJson(), r.toJson());
    // a number fixes a parameter; one string fixes the weight mode
    const TuneSpace fixedEps = parseSpace(QJsonObject{{"epsilon", 0.3}, {"weights", "online"}},
                                          QStringLiteral("riasmc-fixed"));
    QCOMPARE(fixedEps.dims.size(), r.dims.size() - 2);
    const QJsonObject d = decodePoint(fixedEps, std::vector<double>(fixedEps.dims.size(), 0.5));
    QCOMPARE(d.value("epsilon").toDouble(), 0.3);
    QCOMPARE(d.value("weights").toString(), QStringLiteral("online"));
}

void TestTune::badSpacesRefused_data()
{
    QTest::addColumn<QByteArray>("space");
    QTest::addColumn<QString>("message");
    QTest::newRow("empty range") << QByteArray(R"({"epsilon": [1.5, 0.5]})") << "range is empty";
    QTest::newRow("point range") << QByteArray(R"({"epsilon": [0.5, 0.5]})") << "range is empty";
    QTest::newRow("epsilon above 2") << QByteArray(R"({"epsilon": [0.5, 2.5]})") << "epsilon <= 2";
    QTest::newRow("unstable real pole")
        << QByteArray(R"({"gamma": {"real": [[-0.5, 1.2]], "pairs": []}})") << "stable Gamma";
    QTest::newRow("unstable radius")
        << QByteArray(
               R"({"gamma": {"real": [], "pairs": [{"radius": [0.9, 1.0], "angle": [0, 1]}]}})")
        << "stable Gamma";
    QTest::newRow("unknown key") << QByteArray(R"({"epsilom": [0.1, 1]})")
                                 << "unknown key 'epsilom'";
    QTest::newRow("unknown family")
        << QByteArray(R"({"controller": "lqr"})") << "riasmc, flc or pid";
    QTest::newRow("negative gain")
        << QByteArray(R"({"controller": "pid", "pid.kp": [-1, 10]})") << "gain >= 0";
    QTest::newRow("bad weights") << QByteArray(R"({"weights": ["online", "maybe"]})")
                                 << "online, fixed or placed";
    QTest::newRow("log range at 0")
        << QByteArray(R"({"controller": "pid", "pid.kd": {"range": [0, 1], "log": true}})")
        << "log range needs lo > 0";
    QTest::newRow("nothing to tune")
        << QByteArray(R"({"controller": "pid", "pid.kp": 1, "pid.ki": 1, "pid.kd": 0})")
        << "nothing to tune";
}

void TestTune::badSpacesRefused()
{
    QFETCH(QByteArray, space);
    QFETCH(QString, message);
    QTemporaryDir dir;
    const QString path = dir.filePath(QStringLiteral("space.json"));
    QVERIFY(writeFile(path, space));
    const test::ProcessResult r = tuner(QStringList{
        QStringLiteral("tune"), QStringLiteral("--preset"), QStringLiteral("sma-load-200g"),
        QStringLiteral("--budget"), QStringLiteral("8"), QStringLiteral("--space"), path,
        QStringLiteral("--report"), dir.filePath(QStringLiteral("r"))});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(message), qPrintable(r.err));
    QVERIFY(!QFileInfo::exists(dir.filePath(QStringLiteral("r")))); // nothing ran
}

void TestTune::candidatesAreStable()
{
    // Every point of the default space gives a valid (stable) controller on the SMA preset.
    const TuneSpace s = defaultSpace(QStringLiteral("riasmc"));
    const QJsonObject base = loadPreset(QStringLiteral("sma-setpoint-500g"));
    for (int i = 0; i < 200; ++i) {
        std::vector<double> x;
        for (std::size_t j = 0; j < s.dims.size(); ++j)
            x.push_back(std::fmod(0.6180339887 * (i + 1) * (j + 1), 1.0));
        QJsonObject p = base;
        for (const QString &o : pointOverrides(s, decodePoint(s, x)))
            applyOverride(p, o);
        try {
            buildRunConfig(p);
        } catch (const ConfigError &e) {
            QFAIL(qPrintable(e.message));
        }
    }
}

void TestTune::lowModelOrderFitsTheDefaultGamma()
{
    // na = nb = 1 allows deg Gamma <= 2: the default space keeps its slow pair alone, and a
    // space with more poles is refused before anything runs, naming the limit.
    QTemporaryDir dir;
    const QStringList base{QStringLiteral("tune"),
                           QStringLiteral("--preset"),
                           QStringLiteral("sma-load-200g"),
                           QStringLiteral("--set"),
                           QStringLiteral("controller.na=1"),
                           QStringLiteral("--set"),
                           QStringLiteral("controller.nb=1"),
                           QStringLiteral("--set"),
                           QStringLiteral("controller.theta0=[1.43e-05,-0.99965]"),
                           QStringLiteral("--set"),
                           QStringLiteral("scenario.duration_s=12"),
                           QStringLiteral("--budget"),
                           QStringLiteral("8"),
                           QStringLiteral("--variations"),
                           QStringLiteral("1")};
    const QString online = dir.filePath(QStringLiteral("online.json")); // no "gamma" in it
    QVERIFY(writeFile(online, R"({"weights": "online"})"));
    const QString ok = dir.filePath(QStringLiteral("ok"));
    const test::ProcessResult r = tuner(
        base + QStringList{QStringLiteral("--space"), online, QStringLiteral("--report"), ok});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QStringList rows =
        QString::fromUtf8(readAll(ok + QStringLiteral("/evaluations.csv"))).split('\n');
    const int poles = rows.front().split(',').indexOf(QStringLiteral("gamma_poles"));
    QVERIFY(poles > 0);
    QVERIFY(rows.size() > 8);
    for (int i = 1; i <= 8; ++i) { // one pair each ("radius@angle"), no real pole
        const QString g = rows[i].split(',').value(poles);
        QVERIFY2(g.count('@') == 1 && !g.contains(' '), qPrintable(rows[i]));
    }

    const QString space = dir.filePath(QStringLiteral("space.json"));
    QVERIFY(writeFile(space, R"({"gamma": {"real": [[-0.9, 0.9]], "pairs": [{"radius": )"
                             R"([0.85, 0.99], "angle": [0, 0.6]}]}})"));
    const QString refused = dir.filePath(QStringLiteral("refused"));
    const test::ProcessResult e = tuner(
        base + QStringList{QStringLiteral("--space"), space, QStringLiteral("--report"), refused});
    QCOMPARE(e.code, 2);
    QVERIFY2(e.err.contains(QStringLiteral("has 3 poles, and na = 1, nb = 1 allow at most 2")),
             qPrintable(e.err));
    QVERIFY(!QFileInfo::exists(refused));
}

void TestTune::badOptionsRefused()
{
    const QStringList base{QStringLiteral("tune"), QStringLiteral("--preset"),
                           QStringLiteral("sma-load-200g")};
    struct Case
    {
        QStringList args;
        QString message;
    };
    const std::vector<Case> cases = {
        {{}, "--budget N is required"},
        {{"--budget", "0"}, "--budget 0 is invalid"},
        {{"--budget", "10", "--method", "annealing"}, "--method annealing is invalid"},
        {{"--budget", "10", "--max-accuracy", "0"}, "--max-accuracy 0 is invalid"},
        {{"--budget", "10", "--max-smoothness", "x"}, "--max-smoothness x is invalid"},
        {{"--budget", "16", "--method", "moead", "--write-plan", "p.json"},
         "--write-plan needs nsga2, cmaes or lhs"},
        {{"--budget", "10", "--pick", "best"}, "--pick best is invalid"},
        {{"--budget", "10", "--robust", "1.5"}, "--robust 1.5 is invalid"},
        {{"--budget", "4"}, "at least one population"},
        {{"--budget", "10", "--bogus"}, "Unknown option"},
        {{"--budget", "10", "--shard", "0/2"}, "need --plan"},
        {{"--budget", "10", "--set", "plant.load_kg=-1"}, "plant.load_kg"},
    };
    for (const Case &c : cases) {
        const test::ProcessResult r = tuner(base + c.args);
        QVERIFY2(r.code == 2, qPrintable(c.args.join(' ') + ": " + r.err));
        QVERIFY2(r.err.contains(c.message, Qt::CaseInsensitive), qPrintable(r.err));
    }
}

void TestTune::tuneDeterministicAndOutputs()
{
    QTemporaryDir dir;
    const QStringList args = QStringList{QStringLiteral("tune"),
                                         QStringLiteral("--preset"),
                                         QStringLiteral("sma-load-200g"),
                                         QStringLiteral("--preset"),
                                         QStringLiteral("sma-stochastic"),
                                         QStringLiteral("--budget"),
                                         QStringLiteral("16"),
                                         QStringLiteral("--population"),
                                         QStringLiteral("8"),
                                         QStringLiteral("--variations"),
                                         QStringLiteral("2"),
                                         QStringLiteral("--rescore"),
                                         QStringLiteral("2"),
                                         QStringLiteral("--seed"),
                                         QStringLiteral("7")}; // the whole scenarios: in a
    // few seconds every candidate saturates alike and NSGA-II breeds repeated points
    const test::ProcessResult a =
        tuner(args + QStringList{"--jobs", "2", "--out", dir.filePath("a.json"), "--report",
                                 dir.filePath("a")});
    QVERIFY2(a.code == 0, qPrintable(a.err));
    QVERIFY2(a.err.contains(QStringLiteral("16/16 evaluations")), qPrintable(a.err));
    QVERIFY(a.err.contains(QStringLiteral("ETA")));
    const test::ProcessResult b =
        tuner(args + QStringList{"--jobs", "1", "--out", dir.filePath("b.json"), "--report",
                                 dir.filePath("b")});
    QVERIFY2(b.code == 0, qPrintable(b.err));
    const QByteArray csvA = readAll(dir.filePath("a/evaluations.csv"));
    QCOMPARE(csvA, readAll(dir.filePath("b/evaluations.csv"))); // same seed, any threads
    QCOMPARE(readAll(dir.filePath("a.json")), readAll(dir.filePath("b.json")));
    const QList<QByteArray> lines = csvA.trimmed().split('\n');
    QCOMPARE(lines.size(), 17); // header + 16 evaluations
    QVERIFY(lines[0].startsWith("id,generation,x0,"));
    QVERIFY(lines[0].contains("sma-stochastic rmse_m"));
    QVERIFY(lines.last().startsWith("15,1,"));
    // BEST.json is a preset `run` accepts
    const test::ProcessResult run =
        tuner({QStringLiteral("run"), QStringLiteral("--preset"), dir.filePath("a.json")});
    QVERIFY2(run.code == 0, qPrintable(run.err));
    const QString report = QString::fromUtf8(readAll(dir.filePath("a/report.md")));
    QVERIFY(report.contains(QStringLiteral("## Pick (knee)")));
    QVERIFY(report.contains(QStringLiteral("Validation (2 variations)")));
    QVERIFY(report.contains(QStringLiteral("## Pareto front")));
    QVERIFY2(report.contains(QStringLiteral("- Evaluations: 16 (")) &&
                 !report.contains(QStringLiteral("proposed")), // no repeat here
             qPrintable(report.left(800)));
    QImage png(dir.filePath("a/pareto.png"));
    QVERIFY(!png.isNull());
    QCOMPARE(png.width(), 1000);
    // a different seed searches other points
    QStringList other = args;
    other[other.indexOf(QStringLiteral("--seed")) + 1] = QStringLiteral("8");
    const test::ProcessResult c = tuner(other + QStringList{"--report", dir.filePath("c")});
    QVERIFY2(c.code == 0, qPrintable(c.err));
    QVERIFY(readAll(dir.filePath("c/evaluations.csv")) != csvA);
}

void TestTune::repeatedCandidatesRunOnceAndAreCounted()
{
    // 3 s of the rig: every candidate saturates alike, and NSGA-II proposes a point again. It
    // runs once, and the report says how many the search proposed.
    QTemporaryDir dir;
    const QStringList args{"tune",
                           "--preset",
                           "sma-load-200g",
                           "--set",
                           "scenario.duration_s=3",
                           "--set",
                           "scenario.metrics_from_s=1",
                           "--budget",
                           "32",
                           "--population",
                           "8",
                           "--variations",
                           "1",
                           "--rescore",
                           "1",
                           "--seed",
                           "7",
                           "--report",
                           dir.filePath("r")};
    const test::ProcessResult r = tuner(args);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QList<QByteArray> lines =
        readAll(dir.filePath("r/evaluations.csv")).trimmed().split('\n');
    const int evaluated = static_cast<int>(lines.size()) - 1;
    QVERIFY2(evaluated < 32 && evaluated > 8, qPrintable(QString::number(evaluated)));
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    QVERIFY2(report.contains(QStringLiteral("- Evaluations: %1 (").arg(evaluated)) &&
                 report.contains(QStringLiteral("the search proposed 32 candidates, and a "
                                                "repeat runs once")),
             qPrintable(report.left(800)));
}

void TestTune::quantileCountsWhereAsked()
{
    // --robust Q: the Q quantile over the variations counts, not the worst case, and the
    // report names what counted (it said "worst" whatever counted).
    TuneSettings s;
    s.scenarioNames << QStringLiteral("sma-load-200g");
    QJsonObject p = loadPreset(QStringLiteral("sma-load-200g"));
    applyOverride(p, QStringLiteral("scenario.duration_s=12"));
    s.scenarios.push_back(p);
    s.space = defaultSpace(QStringLiteral("riasmc"));
    const std::vector<Variation> vars = variations(s, 0, 3);
    s.quantile = 1.0;
    const ScenarioScore worst = TuneRunner(s).evaluatePreset({p}, vars, 2).scores.front();
    s.quantile = 0.5;
    const ScenarioScore median = TuneRunner(s).evaluatePreset({p}, vars, 2).scores.front();
    QCOMPARE(worst.rmseMedian, median.rmseMedian); // the same three runs
    QCOMPARE(median.rmse, median.rmseMedian);
    QVERIFY2(worst.rmse > median.rmse,
             qPrintable(QStringLiteral("worst %1, median %2").arg(worst.rmse).arg(median.rmse)));

    QTemporaryDir dir;
    const test::ProcessResult r =
        tuner({"tune", "--preset", "sma-load-200g", "--set", "scenario.duration_s=12", "--budget",
               "8", "--variations", "3", "--rescore", "3", "--robust", "0.5", "--test-seeds", "0",
               "--report", dir.filePath("r")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    for (const char *text :
         {"1 seed each, the 0.5 quantile over the variations", "Training set (0.5 quantile)",
          "validation RMSE [mm] 0.5 quantile / median",
          "the validation set's 0.5 quantile against the paper's"})
        QVERIFY2(report.contains(QLatin1String(text)), text);
    QVERIFY(!report.contains(QStringLiteral("worst")));
}

void TestTune::otherMethods_data()
{
    QTest::addColumn<QString>("method");
    QTest::newRow("cmaes") << QStringLiteral("cmaes");
    QTest::newRow("moead") << QStringLiteral("moead");
}

// CMA-ES and MOEA/D through the module: the same seed gives the same evaluations on any
// number of threads, a generation after the other within the budget, and the search improves
// on its random initial population.
void TestTune::otherMethods()
{
    QFETCH(QString, method);
    QTemporaryDir dir;
    const QStringList args = QStringList{"tune",
                                         "--preset",
                                         "sma-load-200g",
                                         "--budget",
                                         "32",
                                         "--population",
                                         "8",
                                         "--method",
                                         method,
                                         "--variations",
                                         "1",
                                         "--rescore",
                                         "1",
                                         "--seed",
                                         "5"}; // the whole
    // scenario: in a few seconds every candidate saturates alike, and no search can improve
    const test::ProcessResult a =
        tuner(args + QStringList{"--jobs", "2", "--out", dir.filePath("a.json"), "--report",
                                 dir.filePath("a")});
    QVERIFY2(a.code == 0, qPrintable(a.err));
    const test::ProcessResult b =
        tuner(args + QStringList{"--jobs", "1", "--out", dir.filePath("b.json"), "--report",
                                 dir.filePath("b")});
    QVERIFY2(b.code == 0, qPrintable(b.err));
    const QByteArray csv = readAll(dir.filePath("a/evaluations.csv"));
    QCOMPARE(csv, readAll(dir.filePath("b/evaluations.csv")));
    QCOMPARE(readAll(dir.filePath("a.json")), readAll(dir.filePath("b.json")));
    QVERIFY(QString::fromUtf8(readAll(dir.filePath("a/report.md")))
                .contains(QStringLiteral("method ") + method));

    TuneSettings settings;
    settings.scenarioNames << QStringLiteral("sma-load-200g");
    settings.space = defaultSpace(QStringLiteral("riasmc"));
    const std::vector<TuneRow> rows =
        readEvaluations(settings, QString::fromUtf8(csv), QStringLiteral("a"));
    // moead may breed a child twice (the cache answers it): at least the initial population
    // and most of the budget, never more.
    QVERIFY2(rows.size() >= 24 && rows.size() <= 32, qPrintable(QString::number(rows.size())));
    int lastGeneration = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        QCOMPARE(rows[i].id, static_cast<long>(i));
        QVERIFY(rows[i].generation >= lastGeneration); // generation after generation
        lastGeneration = rows[i].generation;
        for (double x : rows[i].x)
            QVERIFY(x >= 0.0 && x <= 1.0);
    }
    QCOMPARE(lastGeneration, 3);
    // Better than chance: the best point bred by the search beats the initial population's
    // median (cmaes on its scalar; moead: a child on the final Pareto front).
    auto scalar = [](const TuneRow &r) {
        return r.feasible ? std::log(r.accuracy) + 0.25 * std::log(r.smoothness) : 1e9;
    };
    std::vector<double> initial;
    double bred = 1e300;
    for (const TuneRow &r : rows)
        if (r.generation == 0)
            initial.push_back(scalar(r));
        else
            bred = std::min(bred, scalar(r));
    std::sort(initial.begin(), initial.end());
    if (method == QLatin1String("cmaes")) {
        QVERIFY2(bred < initial[initial.size() / 2],
                 qPrintable(QStringLiteral("%1 against %2").arg(bred).arg(initial[4])));
    } else {
        bool childOnFront = false;
        for (int i : paretoFront(rows))
            childOnFront = childOnFront || rows[static_cast<std::size_t>(i)].generation > 0;
        QVERIFY(childOnFront);
    }
    // BEST.json runs
    const test::ProcessResult run =
        tuner({QStringLiteral("run"), QStringLiteral("--preset"), dir.filePath("a.json")});
    QVERIFY2(run.code == 0, qPrintable(run.err));
}

// --max-accuracy / --max-smoothness: a point outside ranks behind every point within, and the
// pick is made among those within.
void TestTune::boundsRankAndPick()
{
    TuneBounds none;
    QCOMPARE(none.violation(5.0, 5.0), 0.0);
    TuneBounds b;
    b.accuracy = 1.1;
    b.smoothness = 0.1;
    QCOMPARE(b.violation(1.0, 0.05), 0.0);
    QVERIFY(std::abs(b.violation(2.2, 0.05) - std::log(2.0)) < 1e-12);
    QVERIFY(std::abs(b.violation(2.2, 0.4) - std::log(8.0)) < 1e-12);
    auto row = [](long id, double a, double s) {
        TuneRow r;
        r.id = id;
        r.accuracy = a;
        r.smoothness = s;
        r.feasible = true;
        return r;
    };
    // A front of five points; only the middle two lie within the bounds.
    const std::vector<TuneRow> rows{row(0, 0.5, 1.0), row(1, 0.8, 0.3), row(2, 1.0, 0.09),
                                    row(3, 1.05, 0.02), row(4, 3.0, 0.001)};
    QCOMPARE(pickRow(rows, QStringLiteral("accuracy")), 0);
    QCOMPARE(pickRow(rows, QStringLiteral("accuracy"), b), 2);
    QCOMPARE(pickRow(rows, QStringLiteral("smooth"), b), 3);
    const int knee = pickRow(rows, QStringLiteral("knee"), b);
    QVERIFY(knee == 2 || knee == 3);
    // nothing within: the pick falls back to the whole front
    TuneBounds tight;
    tight.accuracy = 0.1;
    QCOMPARE(pickRow(rows, QStringLiteral("accuracy"), tight), 0);

    // In a search: with bounds, the points bred later crowd into them.
    QTemporaryDir dir;
    const QStringList args = QStringList{"tune",
                                         "--preset",
                                         "sma-load-200g",
                                         "--budget",
                                         "32",
                                         "--population",
                                         "8",
                                         "--variations",
                                         "1",
                                         "--rescore",
                                         "1",
                                         "--seed",
                                         "2",
                                         "--jobs",
                                         "2",
                                         "--max-smoothness",
                                         "0.1",
                                         "--report",
                                         dir.filePath("r"),
                                         "--out",
                                         dir.filePath("best.json")};
    const test::ProcessResult r = tuner(args);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    QVERIFY2(report.contains(QStringLiteral("- Bounds: accuracy ≤ —, smoothness ≤ 0.1")),
             qPrintable(report));
    TuneSettings settings;
    settings.scenarioNames << QStringLiteral("sma-load-200g");
    settings.space = defaultSpace(QStringLiteral("riasmc"));
    const std::vector<TuneRow> got = readEvaluations(
        settings, QString::fromUtf8(readAll(dir.filePath("r/evaluations.csv"))), "r");
    TuneBounds smooth;
    smooth.smoothness = 0.1;
    // The pick is made on the validation set among the training front's points within the
    // bounds; the report names the training set's own pick when it differs.
    const int trainingPick = pickRow(got, QStringLiteral("knee"), smooth);
    QVERIFY(trainingPick >= 0);
    const QRegularExpressionMatch picked =
        QRegularExpression(QStringLiteral("## Pick \\(knee\\): evaluation (\\d+)")).match(report);
    QVERIFY2(picked.hasMatch(), qPrintable(report));
    const int pick = picked.captured(1).toInt();
    QVERIFY2(got[static_cast<std::size_t>(pick)].smoothness <= 0.1,
             qPrintable(QString::number(got[static_cast<std::size_t>(pick)].smoothness)));
    const std::vector<int> front = paretoFront(got);
    QVERIFY(std::find(front.begin(), front.end(), pick) != front.end());
    if (pick != trainingPick)
        QVERIFY(report.contains(
            QStringLiteral("The training set alone would have picked evaluation %1.")
                .arg(trainingPick)));
    // The preset names the pick by the same number as the report and evaluations.csv's id.
    const QString description = QJsonDocument::fromJson(readAll(dir.filePath("best.json")))
                                    .object()
                                    .value(QStringLiteral("description"))
                                    .toString();
    QVERIFY2(description.contains(QStringLiteral("(evaluation %1 of 32,").arg(pick)),
             qPrintable(description));

    // Bounds nothing meets: the report says the pick is made among all.
    const test::ProcessResult unmet =
        tuner({"tune", "--preset", "sma-load-200g", "--set", "scenario.duration_s=12", "--budget",
               "8", "--population", "8", "--variations", "1", "--rescore", "1", "--jobs", "2",
               "--max-accuracy", "0.001", "--report", dir.filePath("none")});
    QVERIFY2(unmet.code == 0, qPrintable(unmet.err));
    const QString noneReport = QString::fromUtf8(readAll(dir.filePath("none/report.md")));
    QVERIFY2(
        noneReport.contains(QStringLiteral("(no evaluation within; the pick is made among all)")),
        qPrintable(noneReport));
}

// The issue's target, on the shipped tuned-riasmc (the pick of the tune command in
// docs/tuning-guide.md), scored as the tune report scores its pick: within 10 % of the paper's
// online RMSE (nominal plant) and at most a tenth of its TV(u), on each scenario of the
// tuning set. It holds on the nominal plant and on the median of 9 plant variations the search
// never used (stream 1 of seed 1); on the worst of them it does not (docs/sma-results.md:
// the worst unseen sensor-noise draw costs even the paper's own settings 12-21 %), an
// expected failure that turns into an unexpected pass when a pick meets it.
void TestTune::tunedRiasmcMeetsTheTargetOnUnseenVariations()
{
    TuneSettings s;
    s.seed = 1;
    for (const char *name : {"sma-load-200g", "sma-stochastic", "sma-setpoint-500g"}) {
        s.scenarioNames << QLatin1String(name);
        s.scenarios.push_back(loadPreset(QLatin1String(name)));
    }
    s.space = defaultSpace(QStringLiteral("riasmc"));
    TuneRunner runner(s);
    const References refs = runner.references();
    std::vector<QJsonObject> tuned;
    for (QJsonObject p : s.scenarios) {
        for (const QString &o : tunedOverrides(QStringLiteral("tuned-riasmc")))
            applyOverride(p, o);
        tuned.push_back(p);
    }
    const std::vector<Variation> unseen = variations(s, 1, 9);
    for (const Variation &v : unseen) { // never the search's: other seeds, inside the box
        QVERIFY(v.seed >= 200000);
        QVERIFY(std::abs(v.load - 1.0) <= 0.1 && std::abs(v.convection - 1.0) <= 0.2);
        QVERIFY(v.noise >= 1.0 && v.noise <= 2.0);
    }
    const TuneRow nominal = runner.evaluatePreset(tuned, variations(s, 0, 1), 2);
    const TuneRow r = runner.evaluatePreset(tuned, unseen, 2);
    QVERIFY2(nominal.feasible, qPrintable(nominal.note));
    QVERIFY2(r.feasible, qPrintable(r.note));
    bool worstMet = true;
    for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
        const double rr = r.scores[i].rmse / refs.rmse[i];
        const double tr = r.scores[i].tvPerS / refs.tvPerS[i];
        qInfo("%s: nominal RMSE %.4f mm, TV(u) %.3f A/s; unseen worst / median RMSE %.4f / "
              "%.4f mm (%.3f / %.3f of the paper's %.4f), TV(u) %.3f / %.3f A/s (%.3f of %.3f)",
              qPrintable(s.scenarioNames[static_cast<int>(i)]), nominal.scores[i].rmse * 1e3,
              nominal.scores[i].tvPerS, r.scores[i].rmse * 1e3, r.scores[i].rmseMedian * 1e3, rr,
              r.scores[i].rmseMedian / refs.rmse[i], refs.rmse[i] * 1e3, r.scores[i].tvPerS,
              r.scores[i].tvMedian, tr, refs.tvPerS[i]);
        QVERIFY(nominal.scores[i].rmse <= 1.1 * refs.rmse[i]);
        QVERIFY(nominal.scores[i].tvPerS <= 0.1 * refs.tvPerS[i]);
        QVERIFY(r.scores[i].rmseMedian <= 1.1 * refs.rmse[i]);
        QVERIFY(r.scores[i].tvMedian <= 0.1 * refs.tvPerS[i]);
        QVERIFY(tr <= 0.1); // the worst unseen TV(u) too
        worstMet = worstMet && rr <= 1.1;
    }
    // Against the paper's online settings on the same unseen variations (the worst of each
    // against the worst of each): within 10 % on every scenario.
    std::vector<QJsonObject> paper;
    for (const QJsonObject &p : s.scenarios)
        paper.push_back(paperOnline(p));
    const TuneRow paperUnseen = runner.evaluatePreset(paper, unseen, 2);
    QCOMPARE(paperUnseen.scores.size(), s.scenarios.size()); // (it does not settle: no matter)
    for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
        QVERIFY(std::isfinite(paperUnseen.scores[i].rmse));
        const double likeForLike = r.scores[i].rmse / paperUnseen.scores[i].rmse;
        qInfo("%s: worst unseen RMSE %.3f of the paper's worst on the same variations",
              qPrintable(s.scenarioNames[static_cast<int>(i)]), likeForLike);
        QVERIFY(likeForLike <= 1.1);
    }
    // What the worst case comes from (docs/sma-results.md): over the same unseen seeds with
    // the load, h and noise at their nominal values, the pick meets the whole target; the
    // heavy, fast-cooling wire (load and h high) is what costs it.
    std::vector<Variation> seedsOnly = unseen;
    for (Variation &v : seedsOnly)
        v.load = v.convection = v.noise = 1.0;
    const TuneRow seeds = runner.evaluatePreset(tuned, seedsOnly, 2);
    QVERIFY2(seeds.feasible, qPrintable(seeds.note));
    for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
        qInfo("%s, unseen seeds alone: worst RMSE %.3f of the paper's, TV(u) %.3f",
              qPrintable(s.scenarioNames[static_cast<int>(i)]), seeds.scores[i].rmse / refs.rmse[i],
              seeds.scores[i].tvPerS / refs.tvPerS[i]);
        QVERIFY(seeds.scores[i].rmse <= 1.1 * refs.rmse[i]);
        QVERIFY(seeds.scores[i].tvPerS <= 0.1 * refs.tvPerS[i]);
    }
    QEXPECT_FAIL("",
                 "the worst unseen variation's RMSE exceeds 1.1 times the paper's nominal one "
                 "(docs/sma-results.md: a heavy, fast-cooling wire)",
                 Continue);
    QVERIFY(worstMet);
}

// `tune --set controller.type=flc` tunes the FLC against the same reference as the RIASMC,
// the paper's online settings, not against the untuned FLC.
void TestTune::referencesAreThePapersForEveryController()
{
    auto refsFor = [](const QString &type) {
        TuneSettings s;
        for (const char *name : {"sma-load-200g", "sma-setpoint-500g"}) {
            s.scenarioNames << QLatin1String(name);
            QJsonObject p = loadPreset(QLatin1String(name));
            applyOverride(p, QStringLiteral("scenario.duration_s=12"));
            applyOverride(p, QStringLiteral("controller.type=") + type);
            s.scenarios.push_back(p);
        }
        s.space = defaultSpace(controllerFamily(type));
        TuneRunner runner(s);
        return runner.references();
    };
    const References paper = refsFor(QStringLiteral("riasmc"));
    for (const QString &type :
         {QStringLiteral("flc"), QStringLiteral("pid"), QStringLiteral("riasmc-fixed")}) {
        const References r = refsFor(type);
        for (std::size_t i = 0; i < paper.rmse.size(); ++i) {
            QVERIFY2(r.rmse[i] == paper.rmse[i],
                     qPrintable(type + QStringLiteral(": %1 against the paper's %2")
                                           .arg(r.rmse[i])
                                           .arg(paper.rmse[i])));
            QCOMPARE(r.tvPerS[i], paper.tvPerS[i]);
        }
    }
    // The report names the scenarios' own controller for what it is.
    QTemporaryDir dir;
    const test::ProcessResult r =
        tuner(QStringLiteral("tune --preset sma-load-200g --set controller.type=flc --set "
                             "scenario.duration_s=12 --budget 8 --population 8 --variations 1 "
                             "--rescore 1 --jobs 2 --allow-unsettled --report")
                  .split(QLatin1Char(' '))
              << dir.filePath("r"));
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    QVERIFY2(report.contains(QStringLiteral("untuned flc (the presets' controller)")) &&
                 report.contains(QStringLiteral("Controller: flc")),
             qPrintable(report));
}

void TestTune::shardsMergeToTheSameRows_data()
{
    QTest::addColumn<QString>("method");
    QTest::newRow("nsga2") << QStringLiteral("nsga2");
    QTest::newRow("cmaes") << QStringLiteral("cmaes");
}

void TestTune::shardsMergeToTheSameRows()
{
    QFETCH(QString, method);
    QTemporaryDir dir;
    const QStringList search = QStringList{QStringLiteral("tune"),
                                           QStringLiteral("--method"),
                                           method,
                                           QStringLiteral("--preset"),
                                           QStringLiteral("sma-setpoint-500g"),
                                           QStringLiteral("--budget"),
                                           QStringLiteral("16"),
                                           QStringLiteral("--population"),
                                           QStringLiteral("8"),
                                           QStringLiteral("--variations"),
                                           QStringLiteral("1"),
                                           QStringLiteral("--rescore"),
                                           QStringLiteral("1"),
                                           QStringLiteral("--seed"),
                                           QStringLiteral("3")} +
                               shortScenario();
    const test::ProcessResult one =
        tuner(search + QStringList{"--jobs", "2", "--out", dir.filePath("one.json"), "--report",
                                   dir.filePath("one")});
    QVERIFY2(one.code == 0, qPrintable(one.err));

    QString plan = dir.filePath("plan-0.json");
    const test::ProcessResult w = tuner(search + QStringList{"--write-plan", plan});
    QVERIFY2(w.code == 0, qPrintable(w.err));
    QVERIFY(w.out.contains(QStringLiteral("8 evaluations to do")));
    // a plan is never replaced
    QCOMPARE(tuner(search + QStringList{"--write-plan", plan}).code, 2);
    for (int gen = 0;; ++gen) {
        QStringList shards;
        for (int i = 0; i < 3; ++i) { // 8 points in 3 shards: 3, 3, 2
            const QString out = dir.filePath(QStringLiteral("shard-%1-%2.csv").arg(gen).arg(i));
            const test::ProcessResult s =
                tuner({"tune", "--plan", plan, "--shard", QStringLiteral("%1/3").arg(i), "--jobs",
                       "1", "--out", out});
            QVERIFY2(s.code == 0, qPrintable(s.err));
            shards << out;
        }
        // a shard missing is refused
        const test::ProcessResult partial =
            tuner(QStringList{"tune", "--plan", plan, "--merge"} + shards.mid(0, 2) +
                  QStringList{"--write-plan", dir.filePath("x.json")});
        QCOMPARE(partial.code, 2);
        QVERIFY2(partial.err.contains(QStringLiteral("a shard is missing")),
                 qPrintable(partial.err));
        const QString next = dir.filePath(QStringLiteral("plan-%1.json").arg(gen + 1));
        const test::ProcessResult m =
            tuner(QStringList{"tune", "--plan", plan, "--merge"} + shards +
                  QStringList{"--write-plan", next, "--out", dir.filePath("merged.json"),
                              "--report", dir.filePath("merged")});
        QVERIFY2(m.code == 0, qPrintable(m.err));
        if (!QFileInfo::exists(next))
            break;
        QVERIFY(gen < 3);
        plan = next;
    }
    QCOMPARE(readAll(dir.filePath("merged/evaluations.csv")),
             readAll(dir.filePath("one/evaluations.csv")));
    QCOMPARE(readAll(dir.filePath("merged.json")), readAll(dir.filePath("one.json")));
}

void TestTune::interruptKeepsTheReport()
{
    QTemporaryDir dir;
    QProcess p;
    p.setProgram(QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner"));
    p.setArguments(QStringList{"tune", "--preset", "sma-load-200g", "--budget", "400",
                               "--population", "8", "--variations", "1", "--rescore", "1", "--jobs",
                               "1", "--report", dir.filePath("r")} +
                   shortScenario());
    p.setProcessChannelMode(QProcess::SeparateChannels);
    p.start();
    QVERIFY(p.waitForStarted());
    // Wait for the first generation's progress line, then Ctrl-C.
    QByteArray err;
    QElapsedTimer clock;
    clock.start();
    while (!err.contains("evaluations") && clock.elapsed() < 240000) {
        p.waitForReadyRead(500);
        err += p.readAllStandardError();
    }
    QVERIFY2(err.contains("evaluations"), err.constData());
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(240000));
    err += p.readAllStandardError();
    QCOMPARE(p.exitCode(), 3);
    QVERIFY2(err.contains("interrupted"), err.constData());
    const QString report = QString::fromUtf8(readAll(dir.filePath("r/report.md")));
    QVERIFY(report.contains(QStringLiteral("Interrupted")));
    const QList<QByteArray> lines =
        readAll(dir.filePath("r/evaluations.csv")).trimmed().split('\n');
    QVERIFY(lines.size() >= 9);  // at least the first generation
    QVERIFY(lines.size() < 401); // not the whole budget
}

QTEST_GUILESS_MAIN(TestTune)
#include "tst_tune.moc"
