#include "app/tune.h"
#include "app/tune_text.h"

#include "app/output_paths.h"
#include "app/pagmo_search.h"
#include "app/plot_common.h"
#include "app/run_config.h"
#include "app/tune_eval.h"
#include "core/csv_format.h"
#include "core/csv_reader.h"
#include "core/paired_stats.h"
#include "core/sma_plant.h"

#include <QDir>
#include <QFileInfo>
#include <QFont>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QPainter>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <thread>

namespace riasmc::app {

QString g17(double v)
{
    return QString::number(v, 'g', 17);
}

QString g6(double v)
{
    return std::isfinite(v) ? QString::number(v, 'g', 4) : QStringLiteral("—");
}

QString statisticName(double quantile)
{
    return quantile >= 1.0 ? QStringLiteral("worst case")
                           : QStringLiteral("%1 quantile").arg(g6(quantile));
}

namespace {

constexpr double kInfeasible = 1e6;

bool hasSetpoints(const QJsonObject &preset)
{
    const QString type = valueAt(preset, QStringLiteral("scenario.reference.type")).toString();
    return !type.isEmpty() && type != QLatin1String("constant");
}

/// One run of one (candidate, scenario, variation).
struct Job
{
    int candidate, scenario, variation;
};

struct JobResult
{
    bool ok = false;
    bool done = false;
    QString note;
    double rmse = std::numeric_limits<double>::quiet_NaN(); ///< NaN: not run (refused)
    double tvPerS = std::numeric_limits<double>::quiet_NaN();
    double thetaTravel = 0.0, updateShare = 0.0;
};

/// What counts over the K seeds of one plant condition: the mean (q < 0) or the quantile q.
/// One seed: its value, exactly.
double overSeeds(const std::vector<double> &v, double q)
{
    if (v.size() == 1)
        return v.front();
    if (q >= 0.0)
        return quantileOf(v, q);
    double sum = 0.0;
    for (double x : v)
        sum += x;
    return sum / static_cast<double>(v.size());
}

} // namespace

QJsonObject paperOnline(const QJsonObject &preset)
{
    // Whatever controller the scenario names (`tune --set controller.type=flc` tunes the FLC):
    // the objectives of every controller are relative to the same reference, the paper's.
    QJsonObject p = preset;
    applyOverride(p, QStringLiteral("controller.type=riasmc"));
    applyOverride(p, QStringLiteral("controller.weights=online"));
    return p;
}

// ---------------------------------------------------------------------------------------
// Settings

QStringList tuneMethods()
{
    return {QStringLiteral("nsga2"), QStringLiteral("cmaes"), QStringLiteral("moead"),
            QStringLiteral("lhs")};
}

bool methodTakesPlans(const QString &method)
{
    return method != QLatin1String("moead");
}

bool VariationBox::operator==(const VariationBox &o) const
{
    auto same = [](const Range &a, const Range &b) {
        return a.centre == b.centre && a.half == b.half;
    };
    return same(load, o.load) && same(convection, o.convection) && same(noise, o.noise);
}

QString VariationBox::toString() const
{
    auto range = [](const Range &r) {
        return g17(r.centre - r.half) + QLatin1Char(':') + g17(r.centre + r.half);
    };
    return QStringLiteral("load=") + range(load) + QStringLiteral(",h=") + range(convection) +
           QStringLiteral(",noise=") + range(noise);
}

VariationBox VariationBox::parse(const QString &text)
{
    VariationBox b;
    if (text == b.toString())
        return b; // the default, exactly (centre and half as they are)
    for (const QString &part : text.split(QLatin1Char(','))) {
        const QStringList kv = part.split(QLatin1Char('='));
        const QStringList lohi = kv.size() == 2 ? kv[1].split(QLatin1Char(':')) : QStringList();
        bool ok1 = false, ok2 = false;
        const double lo = lohi.size() == 2 ? lohi[0].toDouble(&ok1) : 0.0;
        const double hi = lohi.size() == 2 ? lohi[1].toDouble(&ok2) : 0.0;
        Range *r = kv[0] == QLatin1String("load")    ? &b.load
                   : kv[0] == QLatin1String("h")     ? &b.convection
                   : kv[0] == QLatin1String("noise") ? &b.noise
                                                     : nullptr;
        if (!r || !ok1 || !ok2 || !(lo > 0.0) || !(hi >= lo) || !std::isfinite(hi) || hi > 100.0)
            throw ConfigError{QStringLiteral("--box: '") + part +
                              QStringLiteral("' is invalid: valid is load=LO:HI, h=LO:HI or "
                                             "noise=LO:HI, factors on the preset's value with "
                                             "0 < LO <= HI <= 100 (e.g. load=0.9:1.1)")};
        *r = {(lo + hi) / 2.0, (hi - lo) / 2.0};
    }
    return b;
}

double TuneBounds::violation(double a, double s) const
{
    double v = 0.0;
    if (accuracy > 0.0 && a > accuracy)
        v += std::log(a / accuracy);
    if (smoothness > 0.0 && s > smoothness)
        v += std::log(s / smoothness);
    return v;
}

QJsonObject TuneSettings::toJson() const
{
    QJsonArray sc;
    for (const QJsonObject &s : scenarios)
        sc.append(s);
    return QJsonObject{
        {QStringLiteral("scenario_names"), QJsonArray::fromStringList(scenarioNames)},
        {QStringLiteral("scenarios"), sc},
        {QStringLiteral("space"), space.toJson()},
        {QStringLiteral("budget"), budget},
        {QStringLiteral("variations"), variations},
        {QStringLiteral("rescore"), rescore},
        {QStringLiteral("quantile"), quantile},
        {QStringLiteral("seeds"), seeds},
        {QStringLiteral("seed_quantile"), seedQuantile},
        {QStringLiteral("test_seed"), g17(static_cast<double>(testSeed))},
        {QStringLiteral("test_seeds"), testSeeds},
        {QStringLiteral("box"), box.toString()},
        {QStringLiteral("pick"), pick},
        {QStringLiteral("method"), method},
        {QStringLiteral("seed"), g17(static_cast<double>(seed))},
        {QStringLiteral("population"), population},
        {QStringLiteral("require_settling"), requireSettling},
        {QStringLiteral("max_accuracy"), bounds.accuracy},
        {QStringLiteral("max_smoothness"), bounds.smoothness}};
}

TuneSettings TuneSettings::fromJson(const QJsonObject &j)
{
    TuneSettings s;
    for (const QJsonValue &v : j.value(QStringLiteral("scenario_names")).toArray())
        s.scenarioNames << v.toString();
    for (const QJsonValue &v : j.value(QStringLiteral("scenarios")).toArray())
        s.scenarios.push_back(v.toObject());
    if (s.scenarios.empty() ||
        s.scenarios.size() != static_cast<std::size_t>(s.scenarioNames.size()))
        throw ConfigError{
            QStringLiteral("plan: no scenarios (not a plan written by tune --write-plan)")};
    s.space =
        parseSpace(j.value(QStringLiteral("space")).toObject(),
                   valueAt(s.scenarios.front(), QStringLiteral("controller.type")).toString());
    s.budget = j.value(QStringLiteral("budget")).toInt();
    s.variations = j.value(QStringLiteral("variations")).toInt();
    s.rescore = j.value(QStringLiteral("rescore")).toInt();
    s.quantile = j.value(QStringLiteral("quantile")).toDouble(1.0);
    s.seeds = j.value(QStringLiteral("seeds")).toInt(1);
    s.seedQuantile = j.value(QStringLiteral("seed_quantile")).toDouble(-1.0);
    s.testSeed = j.value(QStringLiteral("test_seed")).toString(QStringLiteral("1")).toULongLong();
    s.testSeeds = j.value(QStringLiteral("test_seeds")).toInt(30);
    s.box = VariationBox::parse(j.value(QStringLiteral("box")).toString(VariationBox().toString()));
    s.pick = j.value(QStringLiteral("pick")).toString();
    s.method = j.value(QStringLiteral("method")).toString();
    s.seed = j.value(QStringLiteral("seed")).toString().toULongLong();
    s.population = j.value(QStringLiteral("population")).toInt();
    s.requireSettling = j.value(QStringLiteral("require_settling")).toBool(true);
    s.bounds.accuracy = j.value(QStringLiteral("max_accuracy")).toDouble(0.0);
    s.bounds.smoothness = j.value(QStringLiteral("max_smoothness")).toDouble(0.0);
    s.validate();
    return s;
}

int TuneSettings::populationSize() const
{
    if (population > 0)
        return population;
    // About ten generations within the budget, a multiple of 4 (NSGA-II), 8 .. 64.
    const int p = std::clamp(budget / 10, 8, 64);
    return (p + 3) / 4 * 4;
}

void TuneSettings::validate() const
{
    if (budget < 1 || budget > 1000000)
        throw ConfigError{
            QStringLiteral("--budget %1 is invalid: valid is 1 .. 1000000").arg(budget)};
    if (variations < 1 || variations > 1000)
        throw ConfigError{
            QStringLiteral("--variations %1 is invalid: valid is 1 .. 1000").arg(variations)};
    if (seeds < 1 || seeds > 100)
        throw ConfigError{QStringLiteral("--seeds %1 is invalid: valid is 1 .. 100").arg(seeds)};
    if (!(seedQuantile == -1.0 || (seedQuantile >= 0.0 && seedQuantile <= 1.0)))
        throw ConfigError{QStringLiteral("--seed-stat %1 is invalid: valid is mean, median, worst "
                                         "or a quantile in [0, 1]")
                              .arg(seedQuantile)};
    if (testSeeds < 0 || testSeeds > 10000)
        throw ConfigError{
            QStringLiteral("--test-seeds %1 is invalid: valid is 0 .. 10000").arg(testSeeds)};
    if (!(quantile > 0.0 && quantile <= 1.0))
        throw ConfigError{QStringLiteral("--robust %1 is invalid: valid is worst or a quantile in "
                                         "(0, 1]")
                              .arg(quantile)};
    if (!QStringList{QStringLiteral("knee"), QStringLiteral("accuracy"), QStringLiteral("smooth")}
             .contains(pick))
        throw ConfigError{QStringLiteral("--pick ") + pick +
                          QStringLiteral(" is invalid: valid is knee, accuracy or smooth")};
    if (!tuneMethods().contains(method))
        throw ConfigError{QStringLiteral("--method ") + method +
                          QStringLiteral(" is invalid: valid is ") +
                          tuneMethods().join(QStringLiteral(", "))};
    if (population != 0 && (population < 8 || population % 4 != 0))
        throw ConfigError{QStringLiteral("--population %1 is invalid: valid is a multiple of 4, "
                                         ">= 8")
                              .arg(population)};
    if (method != QLatin1String("lhs") && budget < populationSize())
        throw ConfigError{QStringLiteral("--budget %1 is invalid for %2: at least one "
                                         "population (%3)")
                              .arg(budget)
                              .arg(method)
                              .arg(populationSize())};
    for (const auto &[name, v] : {std::pair{"--max-accuracy", bounds.accuracy},
                                  std::pair{"--max-smoothness", bounds.smoothness}})
        if (!(std::isfinite(v) && v >= 0.0))
            throw ConfigError{QLatin1String(name) + QStringLiteral(" %1 is invalid: valid is a "
                                                                   "number > 0 (relative to the "
                                                                   "paper's online settings)")
                                                        .arg(v)};
    // Every scenario must accept the space: its corners and its centre.
    const std::size_t d = space.dims.size();
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
        if (valueAt(scenarios[i], QStringLiteral("device.type")).toString(QStringLiteral("sim")) !=
            QLatin1String("sim"))
            throw ConfigError{scenarioNames[i] +
                              QStringLiteral(": device.type is not sim: the tuner evaluates "
                                             "simulated plants only")};
        const int poles = space.gammaReal + 2 * space.gammaPairs;
        const ModelOrder order = modelOrder(scenarios[i]);
        if (space.controller == QLatin1String("riasmc") && poles > gammaPoleLimit(order))
            throw ConfigError{
                scenarioNames[i] +
                QStringLiteral(": the space's Gamma has %1 poles, and na = %2, nb = %3 allow at "
                               "most %4: give \"gamma\" in SPACE.json fewer poles (or raise "
                               "the model order)")
                    .arg(poles)
                    .arg(order.na)
                    .arg(order.nb)
                    .arg(gammaPoleLimit(order))};
        for (double corner : {0.0, 0.5, 0.999999}) {
            const QJsonObject params = decodePoint(space, std::vector<double>(d, corner));
            QJsonObject p = scenarios[i];
            for (const QString &o : pointOverrides(space, params))
                applyOverride(p, o);
            try {
                buildRunConfig(p);
            } catch (const ConfigError &e) {
                throw ConfigError{scenarioNames[i] +
                                  QStringLiteral(": the space gives an invalid "
                                                 "controller: ") +
                                  e.message};
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Variations

QStringList Variation::overrides(const QJsonObject &preset) const
{
    QStringList o;
    o << QStringLiteral("plant.seed=") + QString::number(seed);
    const QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
    const bool sma = plant.value(QStringLiteral("type")).toString() == QLatin1String("sma");
    const SmaParams defaults;
    const double noise =
        plant.value(QStringLiteral("noise_std")).toDouble(sma ? defaults.noiseStd : 0.05);
    o << QStringLiteral("plant.noise_std=") + g17(noise * this->noise);
    if (sma) {
        o << QStringLiteral("plant.load_kg=") +
                 g17(plant.value(QStringLiteral("load_kg")).toDouble(defaults.loadKg) * load);
        o << QStringLiteral("plant.convection=") +
                 g17(plant.value(QStringLiteral("convection")).toDouble(defaults.convection) *
                     convection);
        o << extra; // absolute values after the scaled ones: they win
    }
    return o;
}

namespace {

/// The corners of the variation box, in the search's order: the doubled noise first, with the
/// load and h at their extremes (the SMA rig's hardest: a light load with a high h, then both
/// high).
constexpr int kCorner[8][3] = {{-1, 1, 1},  {1, 1, 1},  {1, -1, 1},  {-1, -1, 1},
                               {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, -1, -1}};

void setCorner(Variation &x, int corner, const VariationBox &b)
{
    const int *c = kCorner[corner];
    x.load = b.load.centre + b.load.half * c[0];
    x.convection = b.convection.centre + b.convection.half * c[1];
    x.noise = b.noise.centre + b.noise.half * c[2];
}

/// The conditions of a stream, one seed each (replicate 0).
std::vector<Variation> conditions(const TuneSettings &s, int stream, int count)
{
    std::vector<Variation> v;
    for (int i = 0; i < count; ++i) {
        Variation x;
        x.index = i;
        if (stream == 0 && i == 0) {
            const QJsonValue seed = valueAt(s.scenarios.front(), QStringLiteral("plant.seed"));
            x.seed = seed.isUndefined() ? 1 : static_cast<quint64>(seed.toDouble());
            v.push_back(x);
            continue;
        }
        std::mt19937_64 rng(s.seed * 1000003ULL + static_cast<quint64>(stream) * 7919ULL +
                            static_cast<quint64>(i));
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        x.seed = 100000ULL * (static_cast<quint64>(stream) + 1) + static_cast<quint64>(i);
        const VariationBox &b = s.box;
        x.load = b.load.centre + b.load.half * u(rng);
        x.convection = b.convection.centre + b.convection.half * u(rng);
        x.noise = b.noise.centre + b.noise.half * u(rng);
        if (stream == 0 && i <= 8)
            setCorner(x, i - 1, b); // where a worst case usually lies
        v.push_back(x);
    }
    return v;
}

} // namespace

std::vector<Variation> variations(const TuneSettings &s, int stream, int count)
{
    std::vector<Variation> v;
    for (const Variation &c : conditions(s, stream, count))
        for (int j = 0; j < std::max(1, s.seeds); ++j) {
            Variation x = c;
            x.replicate = j;
            x.seed = c.seed + 10000000ULL * static_cast<quint64>(j);
            v.push_back(x);
        }
    return v;
}

std::vector<Variation> testVariations(const TuneSettings &s)
{
    std::vector<Variation> v;
    std::mt19937_64 rng(s.testSeed ^ 0x7e57'5eedULL);
    std::uniform_int_distribution<quint64> draw(10000000000ULL, 99999999999ULL);
    for (int j = 0; j < s.testSeeds; ++j) {
        const quint64 seed = draw(rng);
        for (int i = 0; i <= 8; ++i) {
            Variation x;
            x.index = i;
            x.replicate = j;
            x.seed = seed;
            if (i > 0)
                setCorner(x, i - 1, s.box);
            v.push_back(x);
        }
    }
    return v;
}

std::vector<Variation> wideChangeVariations(const TuneSettings &s)
{
    // Beyond the box, where a fixed model must lose: the paper's loads, h across its range, a
    // longer wire, and the loads stepping 0.5 -> 0.7 -> 1.0 kg during the run.
    static const char *const kConditions[][2] = {
        {"plant.load_kg=0.7", nullptr},
        {"plant.load_kg=1.0", nullptr},
        {"plant.convection=30", nullptr},
        {"plant.convection=60", nullptr},
        {"plant.length_m=0.45", nullptr},
        {"plant.load_kg=0.5", "plant.load_events=[[10, 0.2], [25, 0.3]]"}};
    std::vector<Variation> v;
    const std::vector<Variation> test = testVariations(s);
    const int seeds = std::min(s.testSeeds, kWideChangeSeeds);
    for (int j = 0; j < seeds; ++j)
        for (int i = 0; i < 6; ++i) {
            Variation x;
            x.index = i;
            x.replicate = j;
            x.seed = test[static_cast<std::size_t>(9 * j)].seed;
            x.noise = 1.0;
            for (const char *o : kConditions[i])
                if (o)
                    x.extra << QLatin1String(o);
            v.push_back(x);
        }
    return v;
}

QStringList wideChangeNames()
{
    return {QStringLiteral("load 0.7 kg"),  QStringLiteral("load 1.0 kg"),
            QStringLiteral("h 30 W/(m²K)"), QStringLiteral("h 60 W/(m²K)"),
            QStringLiteral("wire 0.45 m"),  QStringLiteral("loads 0.5 → 0.7 → 1.0 kg")};
}

// ---------------------------------------------------------------------------------------
// Evaluation

TuneRunner::TuneRunner(TuneSettings settings) : m_settings(std::move(settings)) {}

QStringList TuneRunner::overrides(const QJsonObject &params) const
{
    if (m_settings.space.controller == QLatin1String("none"))
        return {}; // a preset scored as it is
    return pointOverrides(m_settings.space, params);
}

const References &TuneRunner::references()
{
    if (m_haveRefs)
        return m_refs;
    const std::size_t n = m_settings.scenarios.size();
    m_refs.rmse.assign(n, 1.0);
    m_refs.tvPerS.assign(n, 1.0);
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < n; ++i)
        threads.emplace_back([this, i] {
            try {
                const Evaluation e =
                    evaluateScenario(buildRunConfig(paperOnline(m_settings.scenarios[i])));
                if (e.ok && std::isfinite(e.metrics.rmse) && e.metrics.rmse > 0.0) {
                    m_refs.rmse[i] = e.metrics.rmse;
                    m_refs.tvPerS[i] = std::max(1e-12, e.metrics.totalVariationU / e.durationS);
                }
            } catch (const ConfigError &) {
                // refused: the reference stays 1 (the scenario's own runs say why)
            }
        });
    for (std::thread &t : threads)
        t.join();
    m_haveRefs = true;
    return m_refs;
}

namespace {

/// Runs the jobs on `jobs` threads; results by job index.
std::vector<JobResult> runJobs(const std::vector<Job> &list,
                               const std::function<JobResult(const Job &)> &run, int jobs,
                               std::atomic<bool> *stop, const std::function<void(int)> &tick)
{
    std::vector<JobResult> results(list.size());
    std::atomic<std::size_t> next{0};
    std::atomic<int> done{0};
    auto worker = [&] {
        for (;;) {
            if (stop && stop->load())
                return;
            const std::size_t i = next.fetch_add(1);
            if (i >= list.size())
                return;
            results[i] = run(list[i]);
            results[i].done = true;
            done.fetch_add(1);
        }
    };
    const int n = std::max(1, std::min<int>(jobs, static_cast<int>(list.size())));
    std::vector<std::thread> threads;
    for (int t = 1; t < n; ++t)
        threads.emplace_back(worker);
    if (tick) {
        // The calling thread reports progress while the workers run.
        std::atomic<bool> finished{false};
        std::thread reporter([&] {
            int last = -1;
            while (!finished.load()) {
                const int d = done.load();
                if (d != last) {
                    tick(d);
                    last = d;
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(200));
            }
        });
        worker();
        for (std::thread &t : threads)
            t.join();
        finished = true;
        reporter.join();
        tick(done.load());
        return results;
    }
    worker();
    for (std::thread &t : threads)
        t.join();
    return results;
}

} // namespace

std::vector<TuneRow> TuneRunner::evaluate(const std::vector<std::vector<double>> &points,
                                          const std::vector<long> &ids, int generation,
                                          const std::vector<Variation> &vars, int jobs,
                                          std::atomic<bool> *stop,
                                          const std::function<void(int done)> &progress)
{
    const References &refs = references();
    const int ns = static_cast<int>(m_settings.scenarios.size());
    const int nv = static_cast<int>(vars.size());
    std::vector<TuneRow> rows(points.size());
    std::vector<std::vector<QJsonObject>> presets(points.size());
    for (std::size_t c = 0; c < points.size(); ++c) {
        TuneRow &r = rows[c];
        r.id = ids[c];
        r.generation = generation;
        r.x = points[c];
        r.params = decodePoint(m_settings.space, r.x);
        const QStringList o = overrides(r.params);
        for (int s = 0; s < ns; ++s) {
            QJsonObject p = m_settings.scenarios[static_cast<std::size_t>(s)];
            for (const QString &a : o)
                applyOverride(p, a);
            presets[c].push_back(p);
        }
    }
    std::vector<Job> list;
    for (int c = 0; c < static_cast<int>(points.size()); ++c)
        for (int s = 0; s < ns; ++s)
            for (int v = 0; v < nv; ++v)
                list.push_back({c, s, v});
    auto run = [&](const Job &j) {
        JobResult out;
        QJsonObject p =
            presets[static_cast<std::size_t>(j.candidate)][static_cast<std::size_t>(j.scenario)];
        try {
            for (const QString &a : vars[static_cast<std::size_t>(j.variation)].overrides(p))
                applyOverride(p, a);
            const Evaluation e = evaluateScenario(buildRunConfig(p));
            const Metrics &m = e.metrics;
            if (!e.ok)
                out.note = e.message;
            else if (m.nonFinite > 0 || !std::isfinite(m.rmse) || !std::isfinite(m.totalVariationU))
                out.note = QStringLiteral("non-finite values");
            else if (m_settings.requireSettling && hasSetpoints(p) &&
                     !std::isfinite(m.settlingTime))
                out.note = QStringLiteral("a set-point not settled");
            else
                out.ok = true;
            out.rmse = m.rmse;
            out.tvPerS = m.totalVariationU / e.durationS;
            out.thetaTravel = e.thetaTravel;
            out.updateShare = e.updateShare;
        } catch (const ConfigError &e) {
            out.note = e.message;
        }
        return out;
    };
    std::function<void(int)> tick;
    if (progress)
        tick = [&](int done) { progress(done / std::max(1, ns * nv)); };
    const std::vector<JobResult> results = runJobs(list, run, jobs, stop, tick);
    for (int c = 0; c < static_cast<int>(points.size()); ++c) {
        TuneRow &r = rows[static_cast<std::size_t>(c)];
        r.feasible = true;
        r.accuracy = 0.0;
        r.smoothness = 0.0;
        bool complete = true;
        r.runs.assign(static_cast<std::size_t>(ns), {});
        for (int s = 0; s < ns; ++s) {
            // Per plant condition, the statistic over its seeds; then over the conditions.
            std::map<int, std::pair<std::vector<double>, std::vector<double>>> byCondition;
            for (int v = 0; v < nv; ++v) {
                const JobResult &jr = results[static_cast<std::size_t>((c * ns + s) * nv + v)];
                r.runs[static_cast<std::size_t>(s)].push_back(
                    {jr.done && jr.ok, jr.rmse, jr.tvPerS, jr.thetaTravel, jr.updateShare});
                if (!jr.done) {
                    complete = false;
                    continue;
                }
                if (!jr.ok && r.feasible) {
                    r.feasible = false;
                    r.note = m_settings.scenarioNames[s] + QStringLiteral(": ") + jr.note;
                }
                auto &cell = byCondition[vars[static_cast<std::size_t>(v)].index];
                cell.first.push_back(jr.rmse);
                cell.second.push_back(jr.tvPerS);
            }
            std::vector<double> rm, tv;
            for (const auto &[index, cell] : byCondition) {
                rm.push_back(overSeeds(cell.first, m_settings.seedQuantile));
                tv.push_back(overSeeds(cell.second, m_settings.seedQuantile));
            }
            ScenarioScore sc;
            sc.rmse = quantileOf(rm, m_settings.quantile);
            sc.tvPerS = quantileOf(tv, m_settings.quantile);
            sc.rmseMedian = quantileOf(rm, 0.5);
            sc.tvMedian = quantileOf(tv, 0.5);
            r.scores.push_back(sc);
            r.accuracy = std::max(r.accuracy, sc.rmse / refs.rmse[static_cast<std::size_t>(s)]);
            r.smoothness =
                std::max(r.smoothness, sc.tvPerS / refs.tvPerS[static_cast<std::size_t>(s)]);
        }
        if (!complete) {
            r.feasible = false;
            r.note = QStringLiteral("interrupted");
        }
        if (!std::isfinite(r.accuracy) || !std::isfinite(r.smoothness)) {
            r.feasible = false;
            if (r.note.isEmpty())
                r.note = QStringLiteral("non-finite values");
        }
        r.note.replace(QLatin1Char(','), QLatin1Char(';'))
            .replace(QLatin1Char('\n'), QLatin1Char(' '));
        r.note.replace(QLatin1Char('"'), QLatin1Char('\''));
    }
    return rows;
}

TuneRow TuneRunner::evaluatePreset(const std::vector<QJsonObject> &presets,
                                   const std::vector<Variation> &vars, int jobs)
{
    // The same scoring as a candidate, with the presets' own controllers.
    TuneSettings saved = m_settings;
    TuneRunner other(saved);
    other.m_settings.scenarios = presets;
    other.m_settings.space = TuneSpace{}; // no parameters: presets run as they are
    other.m_settings.space.controller = QStringLiteral("none");
    other.m_refs = references();
    other.m_haveRefs = true;
    return other.evaluate({{}}, {-1}, 0, vars, jobs, nullptr).front();
}

// ---------------------------------------------------------------------------------------
// Methods (pagmo2's, in their module: app/pagmo_search.h): replayed over the known evaluations

namespace {

struct NeedBatch
{
};
struct Interrupted
{
};

/// What the optimiser's batch evaluator asks: known results come from the cache; the first
/// unknown batch is evaluated (in process) or becomes the next plan.
struct Oracle
{
    TuneRunner *runner = nullptr;
    int jobs = 0;
    std::atomic<bool> *stop = nullptr;
    std::map<std::vector<double>, std::size_t> index; ///< x -> row
    std::vector<TuneRow> rows;
    int generation = 0;
    long proposed = 0;
    std::vector<std::vector<double>> todo;
    std::vector<long> todoIds;
    std::function<void(const std::vector<TuneRow> &)> progress;
    std::function<void(int done, int batch)> evaluated;

    std::vector<double> fitness(const TuneRow &r) const
    {
        // An infeasible point ranks behind every feasible one, but still by its objectives
        // (so that a search whose first points all fail moves on).
        if (!r.feasible && std::isfinite(r.accuracy) && std::isfinite(r.smoothness) &&
            r.note != QLatin1String("interrupted"))
            return {1e3 * (1.0 + r.accuracy), 1e3 * (1.0 + r.smoothness)};
        if (!r.feasible)
            return {kInfeasible, kInfeasible};
        // Outside the bounds: behind every point within them, the farther the worse.
        const double v = runner->settings().bounds.violation(r.accuracy, r.smoothness);
        if (v > 0.0)
            return {1e2 * (1.0 + v), 1e2 * (1.0 + v)};
        return {r.accuracy, r.smoothness};
    }

    /// Fitness of every point; evaluates or throws NeedBatch for the unknown ones.
    std::vector<std::vector<double>> batch(const std::vector<std::vector<double>> &points)
    {
        proposed += static_cast<long>(points.size());
        std::vector<std::vector<double>> missing;
        std::vector<long> ids;
        std::map<std::vector<double>, long> fresh;
        for (const std::vector<double> &x : points)
            if (!index.count(x) && !fresh.count(x)) {
                fresh[x] = static_cast<long>(rows.size() + missing.size());
                missing.push_back(x);
                ids.push_back(fresh[x]);
            }
        if (!missing.empty()) {
            if (jobs <= 0) {
                todo = missing;
                todoIds = ids;
                throw NeedBatch{};
            }
            std::vector<TuneRow> got =
                runner->evaluate(missing, ids, generation,
                                 variations(runner->settings(), 0, runner->settings().variations),
                                 jobs, stop, [this, n = missing.size()](int done) {
                                     if (evaluated)
                                         evaluated(done, static_cast<int>(n));
                                 });
            if (stop && stop->load())
                throw Interrupted{};
            for (TuneRow &r : got) {
                index[r.x] = rows.size();
                rows.push_back(std::move(r));
            }
            if (progress)
                progress(rows);
        }
        std::vector<std::vector<double>> f;
        for (const std::vector<double> &x : points)
            f.push_back(fitness(rows[index.at(x)]));
        return f;
    }
};

std::vector<std::vector<double>> latinHypercube(int n, int d, quint64 seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::vector<double>> pts(static_cast<std::size_t>(n),
                                         std::vector<double>(static_cast<std::size_t>(d)));
    for (int j = 0; j < d; ++j) {
        std::vector<int> perm(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i)
            perm[static_cast<std::size_t>(i)] = i;
        for (int i = n - 1; i > 0; --i) // Fisher-Yates with our own draw: portable
            std::swap(perm[static_cast<std::size_t>(i)],
                      perm[static_cast<std::size_t>(rng() % static_cast<quint64>(i + 1))]);
        for (int i = 0; i < n; ++i)
            pts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
                (perm[static_cast<std::size_t>(i)] + u(rng)) / n;
    }
    return pts;
}

} // namespace

DriveResult driveTune(TuneRunner &runner, const std::vector<TuneRow> &known, int jobs,
                      std::atomic<bool> *stop,
                      const std::function<void(const std::vector<TuneRow> &rows)> &progress,
                      const std::function<void(int done, int batch)> &evaluated)
{
    const TuneSettings &s = runner.settings();
    auto oracle = std::make_shared<Oracle>();
    oracle->runner = &runner;
    oracle->jobs = jobs;
    oracle->stop = stop;
    oracle->progress = progress;
    oracle->evaluated = evaluated;
    for (const TuneRow &r : known) {
        oracle->index[r.x] = oracle->rows.size();
        oracle->rows.push_back(r);
    }
    DriveResult result;
    const unsigned dim = static_cast<unsigned>(s.space.dims.size());
    try {
        if (s.method == QLatin1String("lhs")) {
            oracle->generation = 0;
            oracle->batch(latinHypercube(s.budget, static_cast<int>(dim), s.seed));
        } else {
            const int pop = s.populationSize();
            const BatchFitness fitness = [&oracle](int generation,
                                                   const std::vector<std::vector<double>> &x) {
                oracle->generation = generation;
                return oracle->batch(x);
            };
            PagmoSearch search;
            search.method = s.method == QLatin1String("cmaes")   ? PagmoMethod::Cmaes
                            : s.method == QLatin1String("moead") ? PagmoMethod::Moead
                                                                 : PagmoMethod::Nsga2;
            search.dim = dim;
            search.population = static_cast<unsigned>(pop);
            search.generations = s.budget / pop;
            search.seed = s.seed;
            search.fitness = &fitness;
            oracle->generation = 0;
            std::string why;
            if (!runPagmoSearch(search, &why))
                throw ConfigError{QString::fromStdString(why)};
        }
        result.complete = true;
    } catch (const NeedBatch &) {
        result.todo = oracle->todo;
        result.todoIds = oracle->todoIds;
    } catch (const Interrupted &) {
        result.interrupted = true;
    }
    result.generation = oracle->generation;
    result.rows = oracle->rows;
    result.proposed = oracle->proposed;
    return result;
}

// ---------------------------------------------------------------------------------------
// Picking

std::vector<int> paretoFront(const std::vector<TuneRow> &rows)
{
    std::vector<int> front;
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
        const TuneRow &a = rows[static_cast<std::size_t>(i)];
        if (!a.feasible)
            continue;
        bool dominated = false;
        for (const TuneRow &b : rows)
            if (b.feasible && b.accuracy <= a.accuracy && b.smoothness <= a.smoothness &&
                (b.accuracy < a.accuracy || b.smoothness < a.smoothness)) {
                dominated = true;
                break;
            }
        // Equal points: the first (lowest id) represents them.
        for (int j : front)
            if (rows[static_cast<std::size_t>(j)].accuracy == a.accuracy &&
                rows[static_cast<std::size_t>(j)].smoothness == a.smoothness)
                dominated = true;
        if (!dominated)
            front.push_back(i);
    }
    std::sort(front.begin(), front.end(), [&](int a, int b) {
        return rows[static_cast<std::size_t>(a)].accuracy <
               rows[static_cast<std::size_t>(b)].accuracy;
    });
    return front;
}

int pickRow(const std::vector<TuneRow> &rows, const QString &pick, const TuneBounds &bounds)
{
    if (bounds.any()) {
        // The front of the rows within the bounds, when there are any.
        std::vector<TuneRow> within;
        std::vector<int> at;
        for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
            const TuneRow &r = rows[static_cast<std::size_t>(i)];
            if (r.feasible && bounds.violation(r.accuracy, r.smoothness) == 0.0) {
                within.push_back(r);
                at.push_back(i);
            }
        }
        if (!within.empty())
            return at[static_cast<std::size_t>(pickRow(within, pick))];
    }
    const std::vector<int> front = paretoFront(rows);
    if (front.empty())
        return -1;
    auto acc = [&](int i) { return rows[static_cast<std::size_t>(i)].accuracy; };
    auto smo = [&](int i) { return rows[static_cast<std::size_t>(i)].smoothness; };
    if (pick == QLatin1String("accuracy"))
        return front.front();
    if (pick == QLatin1String("smooth")) {
        int best = front.front();
        for (int i : front)
            if (acc(i) <= 1.1 * acc(front.front()) && smo(i) < smo(best))
                best = i;
        return best;
    }
    // knee: on log scales normalised to the front's extent (TV spans decades, RMSE a factor
    // of a few), the front point farthest below the chord between the front's two ends.
    if (front.size() < 3)
        return front.front();
    const double la = std::log(acc(front.front())), ha = std::log(acc(front.back()));
    const double ls = std::log(smo(front.back())), hs = std::log(smo(front.front()));
    const double da = std::max(1e-12, ha - la), ds = std::max(1e-12, hs - ls);
    int best = front.front();
    double bestD = -1e300;
    for (int i : front) {
        const double a = (std::log(acc(i)) - la) / da, s = (std::log(smo(i)) - ls) / ds;
        const double d = 1.0 - a - s; // the chord is a + s = 1
        if (d > bestD) {
            bestD = d;
            best = i;
        }
    }
    return best;
}

// ---------------------------------------------------------------------------------------
// evaluations.csv

QString paramText(const QJsonValue &v)
{
    if (v.isDouble())
        return g17(v.toDouble());
    if (v.isArray()) {
        QStringList parts;
        for (const QJsonValue &e : v.toArray())
            parts << (e.isObject() ? g17(e.toObject().value(QStringLiteral("radius")).toDouble()) +
                                         QLatin1Char('@') +
                                         g17(e.toObject().value(QStringLiteral("angle")).toDouble())
                                   : g17(e.toDouble()));
        return parts.join(QLatin1Char(' '));
    }
    return v.toString();
}

QString paramsText(const QJsonObject &p)
{
    QStringList parts;
    for (auto it = p.begin(); it != p.end(); ++it)
        parts << QStringLiteral("`") + it.key() + QStringLiteral(" = ") + paramText(it.value()) +
                     QStringLiteral("`");
    return parts.join(QStringLiteral(", "));
}

namespace {

QStringList paramKeys(const TuneSpace &space)
{
    if (space.controller == QLatin1String("riasmc"))
        return {QStringLiteral("epsilon"),     QStringLiteral("chi_bar"),
                QStringLiteral("weights"),     QStringLiteral("gamma"),
                QStringLiteral("gamma_poles"), QStringLiteral("placement_radius")};
    if (space.controller == QLatin1String("flc"))
        return {QStringLiteral("flc.poles"), QStringLiteral("flc.observer_pole"),
                QStringLiteral("flc.reference_pole")};
    return {QStringLiteral("pid.kp"), QStringLiteral("pid.ki"), QStringLiteral("pid.kd"),
            QStringLiteral("pid.bias")};
}

} // namespace

QString evaluationsHeader(const TuneSettings &s)
{
    QStringList h{QStringLiteral("id"), QStringLiteral("generation")};
    for (std::size_t i = 0; i < s.space.dims.size(); ++i)
        h << QStringLiteral("x%1").arg(i);
    for (const QString &k : paramKeys(s.space))
        h << k;
    for (const QString &n : s.scenarioNames)
        h << n + QStringLiteral(" rmse_m") << n + QStringLiteral(" tv_u_per_s")
          << n + QStringLiteral(" rmse_median_m") << n + QStringLiteral(" tv_u_median_per_s");
    h << QStringLiteral("accuracy") << QStringLiteral("smoothness") << QStringLiteral("feasible")
      << QStringLiteral("note");
    std::vector<std::string> fields;
    for (const QString &x : h)
        fields.push_back(x.toStdString());
    return QString::fromStdString(csvLine(fields));
}

QString evaluationsLine(const TuneSettings &s, const TuneRow &r)
{
    QStringList f{QString::number(r.id), QString::number(r.generation)};
    for (double x : r.x)
        f << g17(x);
    for (const QString &k : paramKeys(s.space))
        f << paramText(r.params.value(k));
    for (const ScenarioScore &sc : r.scores)
        f << g17(sc.rmse) << g17(sc.tvPerS) << g17(sc.rmseMedian) << g17(sc.tvMedian);
    f << g17(r.accuracy) << g17(r.smoothness)
      << (r.feasible ? QStringLiteral("1") : QStringLiteral("0")) << r.note;
    std::vector<std::string> fields;
    for (const QString &x : f)
        fields.push_back(x.toStdString());
    return QString::fromStdString(csvLine(fields)); // the one CSV quoting (core/csv_format.h)
}

std::vector<TuneRow> readEvaluations(const TuneSettings &s, const QString &text,
                                     const QString &what)
{
    std::vector<TuneRow> rows;
    const QStringList lines = text.split(QLatin1Char('\n'), Qt::SkipEmptyParts);
    const QString header = evaluationsHeader(s);
    const int d = static_cast<int>(s.space.dims.size());
    const int nk = static_cast<int>(paramKeys(s.space).size());
    const int ns = static_cast<int>(s.scenarioNames.size());
    const int n = 2 + d + nk + 4 * ns + 4;
    for (int li = 0; li < lines.size(); ++li) {
        const QString &line = lines[li];
        if (li == 0) {
            if (line != header)
                throw ConfigError{what + QStringLiteral(": line 1: not the header of this plan's "
                                                        "evaluations")};
            continue;
        }
        QStringList f; // the one CSV reader's split (quotes; core/csv_reader.h)
        for (const std::string &field : splitCsvLine(line.toStdString()))
            f << QString::fromStdString(field);
        if (f.size() != n)
            throw ConfigError{what + QStringLiteral(": line %1: %2 fields, expected %3")
                                         .arg(li + 1)
                                         .arg(f.size())
                                         .arg(n)};
        bool ok = true;
        auto number = [&](int i) {
            bool k = false;
            const double v = f[i].toDouble(&k);
            ok = ok && k;
            return v;
        };
        TuneRow r;
        r.id = f[0].toLong(&ok);
        r.generation = f[1].toInt();
        for (int i = 0; i < d; ++i)
            r.x.push_back(number(2 + i));
        r.params = decodePoint(s.space, r.x);
        for (int i = 0; i < ns; ++i) {
            const int b = 2 + d + nk + 4 * i;
            ScenarioScore sc;
            sc.rmse = number(b);
            sc.tvPerS = number(b + 1);
            sc.rmseMedian = number(b + 2);
            sc.tvMedian = number(b + 3);
            r.scores.push_back(sc);
        }
        r.accuracy = number(n - 4);
        r.smoothness = number(n - 3);
        r.feasible = f[n - 2] == QLatin1String("1");
        r.note = f[n - 1];
        if (!ok)
            throw ConfigError{what +
                              QStringLiteral(": line %1: a number does not read").arg(li + 1)};
        // A feasible row is one whose objectives exist: NaN or Inf marked feasible is a
        // hand-edited or corrupted shard, and would win or break the pick.
        if (r.feasible && !(std::isfinite(r.accuracy) && std::isfinite(r.smoothness)))
            throw ConfigError{what + QStringLiteral(": line %1: evaluation %2 is marked "
                                                    "feasible with accuracy %3, smoothness %4: "
                                                    "a feasible row needs finite objectives")
                                         .arg(li + 1)
                                         .arg(r.id)
                                         .arg(f[n - 4], f[n - 3])};
        rows.push_back(r);
    }
    return rows;
}

// ---------------------------------------------------------------------------------------
// Outputs

QJsonObject bestPreset(const TuneRunner &runner, const TuneRow &row)
{
    const TuneSettings &s = runner.settings();
    QJsonObject p = s.scenarios.front();
    for (const QString &o : runner.overrides(row.params))
        applyOverride(p, o);
    p.insert(QStringLiteral("name"), QStringLiteral("tuned-") + s.scenarioNames.front());
    p.insert(QStringLiteral("description"),
             QStringLiteral("%1 tuned by riasmc-tuner tune (evaluation %2 of %3, pick %4) on %5")
                 .arg(s.space.controller)
                 .arg(row.id) // as in the report and evaluations.csv
                 .arg(s.budget)
                 .arg(s.pick, s.scenarioNames.join(QStringLiteral(" + "))));
    return p;
}

bool renderPareto(const std::vector<TuneRow> &rows, const std::vector<MarkedPoint> &marks, int pick,
                  const QString &path, QString *error, const TuneBounds &bounds, double quantile)
{
    const int w = 1000, h = 700, left = 90, right = 30, top = 50, bottom = 70;
    QImage img(w, h, QImage::Format_ARGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    // Axes: log10 of smoothness (x) and accuracy (y) over every feasible point and mark.
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    auto take = [&](double a, double s) {
        if (!(a > 0.0) || !(s > 0.0) || !std::isfinite(a) || !std::isfinite(s))
            return;
        x0 = std::min(x0, std::log10(s));
        x1 = std::max(x1, std::log10(s));
        y0 = std::min(y0, std::log10(a));
        y1 = std::max(y1, std::log10(a));
    };
    for (const TuneRow &r : rows)
        if (r.feasible)
            take(r.accuracy, r.smoothness);
    for (const MarkedPoint &m : marks)
        take(m.accuracy, m.smoothness);
    if (bounds.accuracy > 0.0 && bounds.smoothness > 0.0)
        take(bounds.accuracy, bounds.smoothness);
    if (x0 > x1) {
        x0 = -3;
        x1 = 1;
        y0 = -1;
        y1 = 1;
    }
    x0 = std::floor(x0);
    x1 = std::max(x0 + 1, std::ceil(x1));
    y0 = std::floor(y0 * 10) / 10;
    y1 = std::max(y0 + 0.1, std::ceil(y1 * 10) / 10);
    const QRectF area(left, top, w - left - right, h - top - bottom);
    auto map = [&](double a, double s) {
        return QPointF(area.left() + (std::log10(s) - x0) / (x1 - x0) * area.width(),
                       area.bottom() - (std::log10(a) - y0) / (y1 - y0) * area.height());
    };
    QFont font = p.font();
    font.setPixelSize(14);
    p.setFont(font);
    p.setPen(QColor(220, 220, 220));
    for (double e = x0; e <= x1 + 1e-9; e += 1) {
        const double x = area.left() + (e - x0) / (x1 - x0) * area.width();
        p.drawLine(QPointF(x, area.top()), QPointF(x, area.bottom()));
    }
    // y ticks at 1, 2, 5 times the powers of ten inside the range
    std::vector<double> yticks;
    for (int d = static_cast<int>(std::floor(y0)); d <= static_cast<int>(std::ceil(y1)); ++d)
        for (double m : {1.0, 2.0, 5.0}) {
            const double e = std::log10(m) + d;
            if (e >= y0 - 1e-9 && e <= y1 + 1e-9)
                yticks.push_back(e);
        }
    for (double e : yticks) {
        const double y = area.bottom() - (e - y0) / (y1 - y0) * area.height();
        p.drawLine(QPointF(area.left(), y), QPointF(area.right(), y));
    }
    p.setPen(Qt::black);
    p.drawRect(area);
    for (double e = x0; e <= x1 + 1e-9; e += 1) {
        const double x = area.left() + (e - x0) / (x1 - x0) * area.width();
        p.drawText(QRectF(x - 50, area.bottom() + 5, 100, 20), Qt::AlignCenter,
                   QString::number(std::pow(10.0, e), 'g', 3));
    }
    for (double e : yticks) {
        const double y = area.bottom() - (e - y0) / (y1 - y0) * area.height();
        p.drawText(QRectF(0, y - 10, left - 8, 20), Qt::AlignRight | Qt::AlignVCenter,
                   QString::number(std::pow(10.0, e), 'g', 3));
    }
    p.drawText(QRectF(area.left(), h - 35, area.width(), 25), Qt::AlignCenter,
               QStringLiteral("smoothness: TV(u)/s relative to the paper's online settings (log)"));
    p.save();
    p.translate(18, area.center().y());
    p.rotate(-90);
    p.drawText(QRectF(-area.height() / 2, -12, area.height(), 24), Qt::AlignCenter,
               QStringLiteral("accuracy: RMSE relative to the paper's online settings (log)"));
    p.restore();
    font.setPixelSize(17);
    p.setFont(font);
    p.drawText(
        QRectF(0, 10, w, 30), Qt::AlignCenter,
        QStringLiteral("Tuning: accuracy against smoothness (%1 over the variations)")
            .arg((quantile >= 1.0 ? QString() : QStringLiteral("the ")) + statisticName(quantile)));
    font.setPixelSize(14);
    p.setFont(font);
    p.setClipRect(area.adjusted(-6, -6, 6, 6));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(160, 160, 160));
    for (const TuneRow &r : rows)
        if (r.feasible)
            p.drawEllipse(map(r.accuracy, r.smoothness), 3, 3);
    const std::vector<int> front = paretoFront(rows);
    p.setPen(QPen(QColor(31, 119, 180), 2));
    for (std::size_t i = 1; i < front.size(); ++i)
        p.drawLine(map(rows[static_cast<std::size_t>(front[i - 1])].accuracy,
                       rows[static_cast<std::size_t>(front[i - 1])].smoothness),
                   map(rows[static_cast<std::size_t>(front[i])].accuracy,
                       rows[static_cast<std::size_t>(front[i])].smoothness));
    p.setBrush(QColor(31, 119, 180));
    for (int i : front)
        p.drawEllipse(map(rows[static_cast<std::size_t>(i)].accuracy,
                          rows[static_cast<std::size_t>(i)].smoothness),
                      4, 4);
    // The bounds: dashed lines, the region within them below and left of both.
    p.setPen(QPen(QColor(214, 39, 40), 1.5, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    if (bounds.accuracy > 0.0) {
        const double y = map(bounds.accuracy, 1.0).y();
        p.drawLine(QPointF(area.left(), y), QPointF(area.right(), y));
    }
    if (bounds.smoothness > 0.0) {
        const double x = map(1.0, bounds.smoothness).x();
        p.drawLine(QPointF(x, area.top()), QPointF(x, area.bottom()));
    }
    const QColor markColors[] = {QColor(255, 127, 14), QColor(44, 160, 44), QColor(148, 103, 189)};
    int legend = 0;
    auto legendEntry = [&](const QColor &c, const QString &text, bool square) {
        const QPointF at(area.right() - 260, area.top() + 20 + 22 * legend++);
        p.setPen(QPen(Qt::black, 1));
        p.setBrush(c);
        if (square)
            p.drawRect(QRectF(at.x() - 6, at.y() - 6, 12, 12));
        else
            p.drawEllipse(at, 6, 6);
        p.drawText(QPointF(at.x() + 14, at.y() + 5), text);
    };
    p.setClipping(false);
    for (std::size_t i = 0; i < marks.size(); ++i) {
        const MarkedPoint &m = marks[i];
        const QColor c = markColors[i % 3];
        if (m.accuracy > 0 && m.smoothness > 0 && std::isfinite(m.accuracy) &&
            std::isfinite(m.smoothness)) {
            p.setPen(QPen(Qt::black, 1));
            p.setBrush(c);
            const QPointF at = map(m.accuracy, m.smoothness);
            p.drawRect(QRectF(at.x() - 7, at.y() - 7, 14, 14));
        }
        legendEntry(c, m.name, true);
    }
    if (pick >= 0) {
        const QPointF at = map(rows[static_cast<std::size_t>(pick)].accuracy,
                               rows[static_cast<std::size_t>(pick)].smoothness);
        p.setPen(QPen(QColor(214, 39, 40), 3));
        p.setBrush(Qt::NoBrush);
        p.drawEllipse(at, 10, 10);
        legendEntry(QColor(214, 39, 40), QStringLiteral("the pick"), false);
    }
    legendEntry(QColor(31, 119, 180), QStringLiteral("Pareto front"), false);
    if (bounds.any()) {
        const QPointF at(area.right() - 260, area.top() + 20 + 22 * legend++);
        p.setPen(QPen(QColor(214, 39, 40), 1.5, Qt::DashLine));
        p.drawLine(QPointF(at.x() - 8, at.y()), QPointF(at.x() + 8, at.y()));
        p.setPen(Qt::black);
        p.drawText(QPointF(at.x() + 14, at.y() + 5), QStringLiteral("bounds of the pick"));
    }
    legendEntry(QColor(160, 160, 160), QStringLiteral("feasible evaluations"), false);
    p.end();
    return savePng(img, path, error);
}

QString durationText(double s)
{
    if (!std::isfinite(s) || s < 0)
        return QStringLiteral("?");
    if (s < 90)
        return QString::number(std::lround(s)) + QStringLiteral(" s");
    return QString::number(std::lround(s / 60)) + QStringLiteral(" min");
}

} // namespace riasmc::app
