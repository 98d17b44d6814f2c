#include "app/commands_tune.h"

#include "app/calibrate.h"
#include "app/cli_options.h"
#include "app/commands.h"
#include "app/file_names.h"
#include "app/json_reader.h"
#include "app/output_paths.h"
#include "app/run_config.h"
#include "app/tune.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QTextStream>
#include <atomic>
#include <cmath>
#include <csignal>
#include <thread>

namespace riasmc::app {

namespace {

std::atomic<bool> g_tuneStop{false};

extern "C" void onTuneSignal(int)
{
    g_tuneStop.store(true);
}

QJsonObject readJsonFile(const QString &path, const QString &what)
{
    return readJsonObjectFile(path, what + QLatin1Char(' ') + printableName(path));
}

QString readText(const QString &path, const QString &what)
{
    return QString::fromUtf8(
        readInputFile(path, what + QLatin1Char(' ') + printableName(path), 1024LL * 1024 * 1024));
}

int intOption(const CommandOptions &p, const QString &name, int fallback, int lo, int hi)
{
    if (!p.isSet(name))
        return fallback;
    bool ok = false;
    const int v = p.value(name).toInt(&ok);
    if (!ok || v < lo || v > hi)
        throw ConfigError{
            QStringLiteral("--") + name + QLatin1Char(' ') + p.value(name) +
            QStringLiteral(" is invalid: valid is an integer %1 .. %2").arg(lo).arg(hi)};
    return v;
}

/// The plan file: the settings, the evaluations done, the batch to do next.
QJsonObject planJson(const TuneSettings &s, const std::vector<TuneRow> &rows, const DriveResult &d)
{
    QJsonArray done, todo;
    for (const TuneRow &r : rows)
        done.append(evaluationsLine(s, r));
    for (std::size_t i = 0; i < d.todo.size(); ++i) {
        QJsonArray x;
        for (double v : d.todo[i])
            x.append(QString::number(v, 'g', 17));
        todo.append(QJsonObject{{QStringLiteral("id"), static_cast<double>(d.todoIds[i])},
                                {QStringLiteral("x"), x}});
    }
    return QJsonObject{{QStringLiteral("riasmc_tuner_plan"), 1},
                       {QStringLiteral("settings"), s.toJson()},
                       {QStringLiteral("generation"), d.generation},
                       {QStringLiteral("done"), done},
                       {QStringLiteral("todo"), todo}};
}

struct Plan
{
    TuneSettings settings;
    std::vector<TuneRow> done;
    std::vector<std::vector<double>> todo;
    std::vector<long> todoIds;
    int generation = 0;
};

Plan readPlan(const QString &path)
{
    const QJsonObject j = readJsonFile(path, QStringLiteral("--plan"));
    if (j.value(QStringLiteral("riasmc_tuner_plan")).toInt() != 1)
        throw ConfigError{QStringLiteral("--plan ") + path +
                          QStringLiteral(": not a plan written by riasmc-tuner tune --write-plan")};
    Plan p;
    p.settings = TuneSettings::fromJson(j.value(QStringLiteral("settings")).toObject());
    QString text = evaluationsHeader(p.settings) + QLatin1Char('\n');
    for (const QJsonValue &v : j.value(QStringLiteral("done")).toArray())
        text += v.toString() + QLatin1Char('\n');
    p.done = readEvaluations(p.settings, text, path);
    p.generation = j.value(QStringLiteral("generation")).toInt();
    for (const QJsonValue &v : j.value(QStringLiteral("todo")).toArray()) {
        const QJsonObject o = v.toObject();
        std::vector<double> x;
        for (const QJsonValue &e : o.value(QStringLiteral("x")).toArray())
            x.push_back(e.toString().toDouble());
        if (x.size() != p.settings.space.dims.size())
            throw ConfigError{QStringLiteral("--plan ") + path +
                              QStringLiteral(": a point of the wrong size")};
        const QJsonValue id = o.value(QStringLiteral("id"));
        if (!id.isDouble() || id.toDouble() != std::floor(id.toDouble()) || id.toDouble() < 0)
            throw ConfigError{QStringLiteral("--plan ") + path +
                              QStringLiteral(": a point to do without an integer id")};
        const long n = static_cast<long>(id.toDouble());
        if (std::find(p.todoIds.begin(), p.todoIds.end(), n) != p.todoIds.end() ||
            std::any_of(p.done.begin(), p.done.end(), [n](const TuneRow &r) { return r.id == n; }))
            throw ConfigError{QStringLiteral("--plan ") + path +
                              QStringLiteral(": evaluation id %1 is given twice").arg(n)};
        p.todo.push_back(x);
        p.todoIds.push_back(n);
    }
    if (!j.value(QStringLiteral("todo")).isArray())
        throw ConfigError{QStringLiteral("--plan ") + path +
                          QStringLiteral(": no \"todo\" list of points to evaluate")};
    return p;
}

} // namespace

QString tuneHelpText()
{
    return QStringLiteral(
        "  riasmc-tuner tune --preset NAME|FILE.json [--preset ...] --budget N [options]\n"
        "                                            search controller settings "
        "(docs/tuning-guide.md)\n"
        "  --space SPACE.json        the search space (default: built in per controller type)\n"
        "  --variations K            plant variations per scenario in the search (default 3)\n"
        "  --robust worst|Q          what counts over the variations: the worst (default) or a\n"
        "                            quantile Q in (0, 1)\n"
        "  --seeds K                 plant seeds per variation, the same for every candidate\n"
        "                            (default 1)\n"
        "  --seed-stat mean|median|worst|Q   what counts over a variation's K seeds (default\n"
        "                            mean)\n"
        "  --plant PLANT.json        tune on this plant (e.g. what calibrate wrote): its plant\n"
        "                            parameters replace each scenario's; the scenario's\n"
        "                            disturbance schedules stay\n"
        "  --variations-from PLANT.json   the box's load and h from the 95 % intervals of a\n"
        "                            calibrated preset's calibration section\n"
        "  --box load=LO:HI,h=LO:HI,noise=LO:HI   the box the training and validation\n"
        "                            variations lie in, factors on the preset's values\n"
        "                            (default load=0.9:1.1,h=0.8:1.2,noise=1:2)\n"
        "  --test-seed S             the test set's seed (default 1): its seeds are never used\n"
        "                            by the search or the pick\n"
        "  --test-seeds N            test-set seeds, each on the nominal plant and the box's 8\n"
        "                            corners (default 30; 0: no test set)\n"
        "  --pick knee|accuracy|smooth   the point of the Pareto front to pick (default knee)\n"
        "  --out BEST.json           the picked settings as a preset (run and the GUI load it)\n"
        "  --report DIR              DIR/report.md, DIR/pareto.png, DIR/evaluations.csv\n"
        "  --jobs N                  worker threads (default: the cores)\n"
        "  --seed S                  the search's seed (default 1): same seed, same result\n"
        "  --method nsga2|cmaes|moead|lhs   the search: NSGA-II (pagmo2, default), CMA-ES\n"
        "                            (pagmo2, on log(accuracy) + 0.25 log(smoothness)), MOEA/D\n"
        "                            (pagmo2, one candidate at a time: no plans) or a Latin\n"
        "                            hypercube of --budget points\n"
        "  --population P            population of nsga2, cmaes, moead (a multiple of 4; default\n"
        "                            from the budget)\n"
        "  --max-accuracy A          bound: candidates with accuracy above A rank behind all\n"
        "                            within the bounds, and the pick is made within them\n"
        "  --max-smoothness S        the same for smoothness (e.g. 1.1 and 0.1: within 10 % of\n"
        "                            the paper's RMSE at a tenth of its TV(u))\n"
        "  --rescore R               validation variations, where the pick is made (default\n"
        "                            max(variations, 4))\n"
        "  --set KEY=VALUE           override a value of every scenario (repeatable)\n"
        "  --allow-unsettled         a set-point scenario need not settle (2 % band) to count\n"
        "  --write-plan PLAN.json    write the first batch as a plan, run nothing\n"
        "  --plan PLAN.json --shard I/N --out SHARD.csv   evaluate shard I of N of the plan's "
        "batch\n"
        "  --plan PLAN.json --merge SHARD.csv ... [--write-plan NEXT.json] [--out BEST.json]\n"
        "                            [--report DIR]   merge a batch; the next batch goes to "
        "NEXT.json\n"
        "                            until the budget is spent, then the outputs are written\n");
}

namespace {

/// tune's outputs (--out, --report DIR's three files, --write-plan) checked together before
/// anything runs: each must be writable and no two the same file (--out DIR/evaluations.csv
/// with --report DIR replaced the table with BEST.json). The report folder is made here.
void checkTuneOutputs(const CommandOptions &p)
{
    QList<OutputFile> files;
    if (p.isSet(QStringLiteral("report"))) {
        const QString dir = p.value(QStringLiteral("report"));
        if (QFileInfo(dir).exists() && !QFileInfo(dir).isDir())
            throw ConfigError{QStringLiteral("--report ") + dir +
                              QStringLiteral(": is not a folder; give a folder for the report")};
        if (!QDir().mkpath(dir))
            throw ConfigError{QStringLiteral("--report ") + dir +
                              QStringLiteral(": cannot create the folder")};
        const QDir d(dir);
        files.append(
            {QStringLiteral("--report"),
             d.filePath(QStringLiteral("evaluations.csv")),
             false,
             {d.filePath(QStringLiteral("report.md")), d.filePath(QStringLiteral("pareto.png"))}});
    }
    if (p.isSet(QStringLiteral("out")))
        files.append({QStringLiteral("--out"), p.value(QStringLiteral("out")), false, {}});
    if (p.isSet(QStringLiteral("write-plan")))
        files.append(
            {QStringLiteral("--write-plan"), p.value(QStringLiteral("write-plan")), false, {}});
    checkOutputFiles(files);
}

/// --plant: the plant section of a preset (a calibrated plant); only an SMA plant.
QJsonObject tunePlant(const QString &path)
{
    const QJsonObject plant = loadPreset(path).value(QStringLiteral("plant")).toObject();
    if (plant.value(QStringLiteral("type")).toString() != QLatin1String("sma"))
        throw ConfigError{QStringLiteral("tune: --plant ") + path +
                          QStringLiteral(": its plant.type is '") +
                          plant.value(QStringLiteral("type")).toString() +
                          QStringLiteral("': --plant takes an SMA plant (plant.type = \"sma\")")};
    return plant;
}

/// The scenario's preset with the plant's parameters in place of its own; the scenario's
/// disturbance schedules (load events, force pulses, lateral) stay the scenario's.
QJsonObject withPlant(QJsonObject preset, const QJsonObject &plant, const QString &path)
{
    QJsonObject own = preset.value(QStringLiteral("plant")).toObject();
    if (own.value(QStringLiteral("type")).toString() != QLatin1String("sma"))
        throw ConfigError{QStringLiteral("tune: --plant ") + path + QStringLiteral(": scenario ") +
                          preset.value(QStringLiteral("name")).toString() +
                          QStringLiteral(" does not simulate the SMA rig")};
    static const QStringList schedules = {
        QStringLiteral("load_events"), QStringLiteral("force_pulses"), QStringLiteral("lateral")};
    for (auto it = plant.begin(); it != plant.end(); ++it)
        if (!schedules.contains(it.key()))
            own.insert(it.key(), it.value());
    preset.insert(QStringLiteral("plant"), own);
    return preset;
}

/// --variations-from: the box's load and h as the calibration's 95 % intervals, as factors
/// on the estimates (the noise range stays the default).
VariationBox boxFromCalibration(const QString &path)
{
    const CalibrationSummary c = calibrationSummary(loadPreset(path));
    if (!c.found)
        throw ConfigError{QStringLiteral("tune: --variations-from ") + path +
                          QStringLiteral(": no calibration section (write one with "
                                         "`riasmc-tuner calibrate ... --out PLANT.json`)")};
    VariationBox box;
    auto range = [&](const QString &key, VariationBox::Range &r) {
        for (const CalibrationSummary::Interval &iv : c.intervals)
            if (iv.key == key) {
                if (!iv.identifiable || !(iv.value > 0.0) || !(iv.hi >= iv.lo))
                    throw ConfigError{QStringLiteral("tune: --variations-from ") + path +
                                      QStringLiteral(": ") + key +
                                      QStringLiteral(" has no usable 95 % interval")};
                r.centre = (iv.lo + iv.hi) / (2.0 * iv.value);
                r.half = (iv.hi - iv.lo) / (2.0 * iv.value);
                return;
            }
        throw ConfigError{QStringLiteral("tune: --variations-from ") + path +
                          QStringLiteral(": the calibration did not fit ") + key};
    };
    range(QStringLiteral("plant.load_kg"), box.load);
    range(QStringLiteral("plant.convection"), box.convection);
    return box;
}

} // namespace

int commandTune(const QStringList &args)
{
    CommandOptions p(QStringLiteral("tune"), {"budget",         "space",        "variations",
                                              "robust",         "pick",         "out",
                                              "report",         "jobs",         "seed",
                                              "method",         "population",   "rescore",
                                              "write-plan",     "plan",         "shard",
                                              "merge",          "max-accuracy", "max-smoothness",
                                              "seeds",          "seed-stat",    "test-seed",
                                              "test-seeds",     "box",          "plant",
                                              "variations-from"},
                     {"preset", "set"}, {"help", "allow-unsettled"});
    p.parse(args); // a refusal: ConfigError, exit 2 (runCommandLine)
    if (p.isSet(QStringLiteral("help"))) {
        out() << tuneHelpText();
        out().flush();
        return kExitOk;
    }
    const bool merge = p.isSet(QStringLiteral("merge"));
    const bool shard = p.isSet(QStringLiteral("shard"));
    const bool planIn = p.isSet(QStringLiteral("plan"));
    if (!p.positional().isEmpty() && !merge)
        return usageError(QStringLiteral("tune: unexpected argument '") + p.positional().first() +
                          QStringLiteral("' (see --help)"));
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = intOption(p, QStringLiteral("jobs"), cores, 1, 1024);
    if ((merge || shard) && !planIn)
        throw ConfigError{QStringLiteral("tune: --shard and --merge need --plan PLAN.json")};
    if (merge && shard)
        throw ConfigError{QStringLiteral("tune: --shard and --merge exclude each other")};
    if (planIn) {
        for (const char *o : {"preset",         "budget",         "space", "variations",
                              "robust",         "pick",           "seed",  "method",
                              "population",     "rescore",        "set",   "allow-unsettled",
                              "max-accuracy",   "max-smoothness", "seeds", "seed-stat",
                              "test-seed",      "test-seeds",     "box",   "plant",
                              "variations-from"})
            if (p.isSet(QLatin1String(o)))
                throw ConfigError{QStringLiteral("tune: --") + QLatin1String(o) +
                                  QStringLiteral(" comes from the plan: not with --plan")};
        if (!merge && !shard)
            throw ConfigError{QStringLiteral("tune: --plan needs --shard I/N or --merge")};
    }
    std::signal(SIGINT, onTuneSignal);
    std::signal(SIGTERM, onTuneSignal);

    if (shard) {
        const Plan plan = readPlan(p.value(QStringLiteral("plan")));
        const QStringList parts = p.value(QStringLiteral("shard")).split(QLatin1Char('/'));
        bool ok1 = false, ok2 = false;
        const int i = parts.size() == 2 ? parts[0].toInt(&ok1) : -1;
        const int n = parts.size() == 2 ? parts[1].toInt(&ok2) : 0;
        if (!ok1 || !ok2 || n < 1 || i < 0 || i >= n)
            throw ConfigError{QStringLiteral("--shard ") + p.value(QStringLiteral("shard")) +
                              QStringLiteral(" is invalid: expected I/N with 0 <= I < N")};
        if (!p.isSet(QStringLiteral("out")))
            throw ConfigError{QStringLiteral("tune: --shard needs --out SHARD.csv")};
        checkOutputFiles({{QStringLiteral("--out"), p.value(QStringLiteral("out")), false, {}}});
        std::vector<std::vector<double>> pts;
        std::vector<long> ids;
        for (std::size_t k = 0; k < plan.todo.size(); ++k)
            if (static_cast<int>(k % static_cast<std::size_t>(n)) == i) {
                pts.push_back(plan.todo[k]);
                ids.push_back(plan.todoIds[k]);
            }
        TuneRunner runner(plan.settings);
        const std::vector<TuneRow> rows = runner.evaluate(
            pts, ids, plan.generation, variations(plan.settings, 0, plan.settings.variations), jobs,
            &g_tuneStop);
        if (g_tuneStop.load())
            return usageError(QStringLiteral("tune: interrupted: shard not written"));
        QString csv = evaluationsHeader(plan.settings) + QLatin1Char('\n');
        for (const TuneRow &r : rows)
            csv += evaluationsLine(plan.settings, r) + QLatin1Char('\n');
        QString error;
        if (!writeOutputFile(p.value(QStringLiteral("out")), csv.toUtf8(), &error))
            throw ConfigError{QStringLiteral("--out ") + error};
        err() << "tune: shard " << i << "/" << n << ": " << rows.size()
              << " evaluations written to " << p.value(QStringLiteral("out")) << "\n";
        err().flush();
        return kExitOk;
    }

    TuneSettings settings;
    std::vector<TuneRow> known;
    if (merge) {
        Plan plan = readPlan(p.value(QStringLiteral("plan")));
        settings = plan.settings;
        known = plan.done;
        QStringList files = p.values(QStringLiteral("merge")) + p.positional();
        std::map<long, TuneRow> got;
        for (const QString &f : files)
            for (TuneRow &r :
                 readEvaluations(settings, readText(f, QStringLiteral("--merge")), f)) {
                if (got.count(r.id))
                    throw ConfigError{
                        QStringLiteral("--merge: evaluation %1 is in two shards").arg(r.id)};
                got[r.id] = r;
            }
        QStringList missing;
        for (std::size_t k = 0; k < plan.todo.size(); ++k) {
            auto it = got.find(plan.todoIds[k]);
            if (it == got.end()) {
                missing << QString::number(plan.todoIds[k]);
                continue;
            }
            if (it->second.x != plan.todo[k])
                throw ConfigError{QStringLiteral("--merge: evaluation %1 is not this plan's point")
                                      .arg(it->first)};
            known.push_back(it->second);
            got.erase(it);
        }
        if (!missing.isEmpty())
            throw ConfigError{QStringLiteral("--merge: the shards lack evaluations ") +
                              missing.mid(0, 10).join(QStringLiteral(", ")) +
                              (missing.size() > 10 ? QStringLiteral(", …") : QString()) +
                              QStringLiteral(" (%1 of %2): a shard is missing")
                                  .arg(missing.size())
                                  .arg(plan.todo.size())};
        if (!got.empty())
            throw ConfigError{QStringLiteral("--merge: evaluation %1 is not in this plan")
                                  .arg(got.begin()->first)};
    } else {
        const QStringList presets = p.values(QStringLiteral("preset"));
        if (presets.isEmpty())
            throw ConfigError{QStringLiteral("tune: give at least one --preset")};
        if (!p.isSet(QStringLiteral("budget")))
            throw ConfigError{QStringLiteral("tune: --budget N is required")};
        settings.budget = intOption(p, QStringLiteral("budget"), 200, 1, 1000000);
        QJsonObject plant; // --plant: the plant parameters every scenario takes
        if (p.isSet(QStringLiteral("plant")))
            plant = tunePlant(p.value(QStringLiteral("plant")));
        for (const QString &name : presets) {
            QJsonObject preset = loadPreset(name);
            if (!plant.isEmpty())
                preset = withPlant(preset, plant, p.value(QStringLiteral("plant")));
            for (const QString &s : p.values(QStringLiteral("set")))
                applyOverride(preset, s);
            buildRunConfig(preset);
            settings.scenarios.push_back(preset);
            settings.scenarioNames << preset.value(QStringLiteral("name"))
                                          .toString(QFileInfo(name).completeBaseName());
        }
        QJsonObject spaceJson;
        if (p.isSet(QStringLiteral("space")))
            spaceJson = readJsonFile(p.value(QStringLiteral("space")), QStringLiteral("--space"));
        settings.space =
            parseSpace(spaceJson,
                       valueAt(settings.scenarios.front(), QStringLiteral("controller.type"))
                           .toString(QStringLiteral("riasmc")),
                       gammaPoleLimit(settings.scenarios));
        settings.variations = intOption(p, QStringLiteral("variations"), 3, 1, 1000);
        settings.rescore = intOption(p, QStringLiteral("rescore"), 0, 1, 1000);
        settings.seeds = intOption(p, QStringLiteral("seeds"), 1, 1, 100);
        settings.testSeeds = intOption(p, QStringLiteral("test-seeds"), 30, 0, 10000);
        if (p.isSet(QStringLiteral("box")) && p.isSet(QStringLiteral("variations-from")))
            throw ConfigError{QStringLiteral("tune: --box and --variations-from both set the "
                                             "variation box: give one")};
        if (p.isSet(QStringLiteral("box")))
            settings.box = VariationBox::parse(p.value(QStringLiteral("box")));
        if (p.isSet(QStringLiteral("variations-from")))
            settings.box = boxFromCalibration(p.value(QStringLiteral("variations-from")));
        if (p.isSet(QStringLiteral("test-seed"))) {
            bool ok = false;
            settings.testSeed = p.value(QStringLiteral("test-seed")).toULongLong(&ok);
            if (!ok || settings.testSeed > 4000000000ULL)
                throw ConfigError{
                    QStringLiteral("--test-seed ") + p.value(QStringLiteral("test-seed")) +
                    QStringLiteral(" is invalid: valid is an integer 0 .. 4000000000")};
        }
        if (p.isSet(QStringLiteral("seed-stat"))) {
            const QString r = p.value(QStringLiteral("seed-stat"));
            bool ok = true;
            settings.seedQuantile = r == QLatin1String("mean")     ? -1.0
                                    : r == QLatin1String("median") ? 0.5
                                    : r == QLatin1String("worst")  ? 1.0
                                                                   : r.toDouble(&ok);
            if (!ok || !(settings.seedQuantile == -1.0 ||
                         (settings.seedQuantile >= 0 && settings.seedQuantile <= 1)))
                throw ConfigError{QStringLiteral("--seed-stat ") + r +
                                  QStringLiteral(" is invalid: valid is mean, median, worst or a "
                                                 "quantile in [0, 1]")};
        }
        settings.population = intOption(p, QStringLiteral("population"), 0, 8, 100000);
        settings.pick = p.value(QStringLiteral("pick")).isEmpty() ? QStringLiteral("knee")
                                                                  : p.value(QStringLiteral("pick"));
        settings.method = p.isSet(QStringLiteral("method")) ? p.value(QStringLiteral("method"))
                                                            : QStringLiteral("nsga2");
        if (p.isSet(QStringLiteral("seed"))) {
            bool ok = false;
            settings.seed = p.value(QStringLiteral("seed")).toULongLong(&ok);
            if (!ok || settings.seed > 4000000000ULL)
                throw ConfigError{
                    QStringLiteral("--seed ") + p.value(QStringLiteral("seed")) +
                    QStringLiteral(" is invalid: valid is an integer 0 .. 4000000000")};
        }
        if (p.isSet(QStringLiteral("robust"))) {
            const QString r = p.value(QStringLiteral("robust"));
            bool ok = false;
            settings.quantile = r == QLatin1String("worst") ? 1.0 : r.toDouble(&ok);
            if (r != QLatin1String("worst") &&
                (!ok || !(settings.quantile > 0 && settings.quantile < 1)))
                throw ConfigError{
                    QStringLiteral("--robust ") + r +
                    QStringLiteral(" is invalid: valid is worst or a quantile in (0, 1)")};
        }
        settings.requireSettling = !p.isSet(QStringLiteral("allow-unsettled"));
        for (const auto &[name, bound] :
             {std::pair{"max-accuracy", &settings.bounds.accuracy},
              std::pair{"max-smoothness", &settings.bounds.smoothness}}) {
            if (!p.isSet(QLatin1String(name)))
                continue;
            bool ok = false;
            *bound = p.value(QLatin1String(name)).toDouble(&ok);
            if (!ok || !(*bound > 0.0) || !std::isfinite(*bound))
                throw ConfigError{QStringLiteral("--") + QLatin1String(name) + QLatin1Char(' ') +
                                  p.value(QLatin1String(name)) +
                                  QStringLiteral(" is invalid: valid is a number > 0 (relative to "
                                                 "the paper's online settings)")};
        }
        settings.validate();
        if (p.isSet(QStringLiteral("write-plan")) && !methodTakesPlans(settings.method))
            throw ConfigError{QStringLiteral("--method ") + settings.method +
                              QStringLiteral(" evaluates one candidate after the other: "
                                             "--write-plan needs nsga2, cmaes or lhs")};
    }
    const QString writePlan = p.value(QStringLiteral("write-plan"));
    if (!writePlan.isEmpty() && QFileInfo::exists(writePlan))
        throw ConfigError{QStringLiteral("--write-plan ") + writePlan +
                          QStringLiteral(": exists (a plan is never replaced: give a new name)")};
    checkTuneOutputs(p); // every output, before the first evaluation

    TuneRunner runner(settings);
    long proposed = 0;
    // BEST.json and the report from every row known so far; an interrupted search says so.
    auto writeOutputs = [&](bool interrupted) {
        TuneOutputs outputs;
        outputs.bestPath = p.value(QStringLiteral("out"));
        outputs.reportDir = p.value(QStringLiteral("report"));
        outputs.interrupted = interrupted;
        outputs.proposed = proposed;
        QString summary, error;
        if (pickRow(known, settings.pick, settings.bounds) < 0) {
            // Nothing to pick: no BEST.json, and an older one is not this search's result.
            err() << "riasmc-tuner: tune: no feasible candidate among " << known.size()
                  << " evaluations"
                  << (outputs.bestPath.isEmpty()
                          ? QString()
                          : QStringLiteral(": nothing was written to --out ") + outputs.bestPath +
                                (QFileInfo::exists(outputs.bestPath)
                                     ? QStringLiteral(" (the file there is an older one)")
                                     : QString()))
                  << (outputs.reportDir.isEmpty()
                          ? QString()
                          : QStringLiteral("; the report in ") + outputs.reportDir +
                                QStringLiteral(" lists the evaluations"))
                  << "\n";
            outputs.bestPath.clear();
            if (!writeTuneOutputs(runner, known, jobs, outputs, &summary, &error))
                err() << "riasmc-tuner: " << error << "\n";
            err().flush();
            return kExitFault;
        }
        if (!writeTuneOutputs(runner, known, jobs, outputs, &summary, &error)) {
            err() << "riasmc-tuner: " << error << "\n";
            err().flush();
            return kExitFault;
        }
        out() << "tune: " << summary << "\n";
        out().flush();
        return interrupted ? kExitFault : kExitOk;
    };
    if (!writePlan.isEmpty() || merge) {
        const DriveResult d = driveTune(runner, known, 0, nullptr);
        if (!d.complete) {
            if (writePlan.isEmpty())
                throw ConfigError{QStringLiteral("tune: the budget is not spent: --merge needs "
                                                 "--write-plan NEXT.json for the next batch")};
            QString error;
            if (!writeOutputFile(
                    writePlan,
                    QJsonDocument(planJson(settings, d.rows, d)).toJson(QJsonDocument::Compact),
                    &error))
                throw ConfigError{QStringLiteral("--write-plan ") + error};
            out() << "plan " << writePlan << ": generation " << d.generation << ", "
                  << d.todo.size() << " evaluations to do (" << d.rows.size() << " done of "
                  << settings.budget << ")\n";
            out().flush();
            return kExitOk;
        }
        known = d.rows;
        proposed = d.proposed;
    } else {
        QElapsedTimer clock;
        clock.start();
        int lastShown = -1;
        auto progress = [&](const std::vector<TuneRow> &rows) {
            const int n = static_cast<int>(rows.size());
            if (n == lastShown)
                return;
            lastShown = n;
            const int best = pickRow(rows, settings.pick, settings.bounds);
            const double elapsed = clock.elapsed() / 1000.0;
            const double eta = elapsed / std::max(1, n) * std::max(0, settings.budget - n);
            err() << "tune: " << n << "/" << settings.budget << " evaluations";
            if (best >= 0)
                err() << ", best (" << settings.pick << "): accuracy "
                      << QString::number(rows[static_cast<std::size_t>(best)].accuracy, 'g', 4)
                      << " smoothness "
                      << QString::number(rows[static_cast<std::size_t>(best)].smoothness, 'g', 4);
            err() << ", " << durationText(elapsed) << " elapsed, ETA " << durationText(eta) << "\n";
            err().flush();
        };
        const DriveResult d = driveTune(runner, {}, jobs, &g_tuneStop, progress);
        known = d.rows;
        proposed = d.interrupted ? 0 : d.proposed;
        if (d.interrupted) {
            err() << "tune: interrupted: writing the report of the " << known.size()
                  << " evaluations done\n";
            err().flush();
        }
        return writeOutputs(d.interrupted);
    }
    return writeOutputs(false);
}

} // namespace riasmc::app
