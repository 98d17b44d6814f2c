// The tuner's outputs (app/tune.h, writeTuneOutputs): the pick made on the validation set,
// the headline measured on the test set with paired statistics, the report, evaluations.csv,
// pareto.png and BEST.json.
#include "app/output_paths.h"
#include "app/run_config.h"
#include "app/tune.h"
#include "app/tune_text.h"
#include "core/paired_stats.h"

#include <QDir>
#include <QJsonDocument>
#include <algorithm>
#include <atomic>
#include <cmath>

namespace riasmc::app {

namespace {

/// At most this many points of the search's front are scored on the validation set.
constexpr int kValidationPoints = 12;

/// The test set's figures of one scenario: the pick against the paper's online settings, and
/// the pick's own adaptation, paired per (seed, plant condition).
struct ScenarioTest
{
    PairedSummary rmse;                      ///< RMSE(pick) / RMSE(paper online)
    double tvMedian = 0, tvWorst = 0;        ///< TV(u)(pick) / TV(u)(paper online)
    double thetaTravel = 0, updateShare = 0; ///< the pick's, medians over the runs
    int failed = 0;                          ///< runs that failed (either controller)
    QStringList worstRun; ///< the overrides that reproduce the run of the worst ratio
};

struct Figures
{
    int pick = -1;           ///< index into rows (the validation pick)
    int searchPick = -1;     ///< the search's own pick (the training set's)
    std::vector<int> front;  ///< the search's front
    std::vector<int> scored; ///< the front points scored on the validation set
    TuneRow validation;      ///< the pick on the validation set
    TuneRow paperValidation;
    TuneRow paperOn, paperFixed; ///< on the training set
    QString presetsLabel;
    std::vector<ScenarioTest> test; ///< empty: no test set
    int testRuns = 0;
    /// The wide-change test set (RIASMC only): the pick against its frozen-θ̂ twin, and the
    /// twin's θ̂ travel (0: frozen indeed), per scenario; the pick against the paper there.
    std::vector<PairedSummary> adaptGain, widePaper;
    std::vector<double> twinTravel;
    int wideRuns = 0;
};

QString edgeNote(const TuneSpace &space, const std::vector<double> &x)
{
    const QStringList dims = edgeDims(space, x);
    return dims.isEmpty() ? QString()
                          : QStringLiteral("at the edge (") + dims.join(QStringLiteral("; ")) +
                                QStringLiteral("): widen the space");
}

/// Evenly spaced points of the front (both ends kept), at most n.
std::vector<int> spread(const std::vector<int> &front, int n)
{
    if (static_cast<int>(front.size()) <= n)
        return front;
    std::vector<int> out;
    for (int i = 0; i < n; ++i)
        out.push_back(
            front[static_cast<std::size_t>(std::lround(i * (front.size() - 1.0) / (n - 1.0)))]);
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

QString presetsLabelOf(const TuneSettings &s)
{
    try {
        const RunConfig c = buildRunConfig(s.scenarios.front());
        if (controllerFamily(c.controllerType) == QLatin1String("riasmc"))
            return QStringLiteral("paper, %1 weights").arg(c.weights);
        return QStringLiteral("untuned %1").arg(c.controllerType);
    } catch (const ConfigError &) {
        return QStringLiteral("the presets' controller"); // refused: its runs say why
    }
}

/// The front of the rows within the bounds (when there are any), else the whole front.
std::vector<int> boundedFront(const std::vector<TuneRow> &rows, const TuneBounds &bounds)
{
    std::vector<TuneRow> within;
    std::vector<int> at;
    for (int i = 0; i < static_cast<int>(rows.size()); ++i) {
        const TuneRow &r = rows[static_cast<std::size_t>(i)];
        if (bounds.any() && r.feasible && bounds.violation(r.accuracy, r.smoothness) == 0.0) {
            within.push_back(r);
            at.push_back(i);
        }
    }
    if (within.empty())
        return paretoFront(rows);
    std::vector<int> front;
    for (int i : paretoFront(within))
        front.push_back(at[static_cast<std::size_t>(i)]);
    return front;
}

/// The pick: the search's front scored on the validation set, the pick rule applied there.
void pickOnValidation(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs,
                      const std::vector<Variation> &validation, Figures &f,
                      std::atomic<bool> *stop = nullptr)
{
    const TuneSettings &s = runner.settings();
    f.searchPick = pickRow(rows, s.pick, s.bounds);
    f.front = paretoFront(rows);
    f.scored = spread(boundedFront(rows, s.bounds), kValidationPoints);
    if (f.searchPick >= 0 &&
        std::find(f.scored.begin(), f.scored.end(), f.searchPick) == f.scored.end())
        f.scored.push_back(f.searchPick);
    if (f.scored.empty())
        return;
    std::vector<std::vector<double>> points;
    std::vector<long> ids;
    for (int i : f.scored) {
        points.push_back(rows[static_cast<std::size_t>(i)].x);
        ids.push_back(rows[static_cast<std::size_t>(i)].id);
    }
    const std::vector<TuneRow> scored =
        runner.evaluate(points, ids, rows[static_cast<std::size_t>(f.scored[0])].generation,
                        validation, jobs, stop);
    if (stop && stop->load())
        return; // the training set's pick stands
    const int at = pickRow(scored, s.pick, s.bounds);
    const int chosen =
        at >= 0 ? at
                : static_cast<int>(std::find(f.scored.begin(), f.scored.end(), f.searchPick) -
                                   f.scored.begin());
    f.pick = f.scored[static_cast<std::size_t>(chosen)];
    f.validation = scored[static_cast<std::size_t>(chosen)];
}

/// The runner's settings with settling not required: what the test sets measure.
TuneRunner measuringRunner(const TuneRunner &runner)
{
    TuneSettings s = runner.settings();
    s.requireSettling = false;
    return TuneRunner(s);
}

double median(std::vector<double> v)
{
    return quantileOf(std::move(v), 0.5);
}

/// The pick and the paper's online settings on the test set, paired per run.
void scoreTestSet(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs, Figures &f,
                  std::atomic<bool> *stop = nullptr)
{
    const TuneSettings &s = runner.settings();
    const std::vector<Variation> test = testVariations(s);
    if (test.empty() || f.pick < 0)
        return;
    std::vector<QJsonObject> online;
    for (const QJsonObject &p : s.scenarios)
        online.push_back(paperOnline(p));
    const TuneRow &p = rows[static_cast<std::size_t>(f.pick)];
    // The test set measures RMSE whether a set-point settles or not (the paper's online
    // settings do not always): only a run that fails counts as failed.
    TuneRunner measure = measuringRunner(runner);
    const TuneRow tuned = measure.evaluate({p.x}, {p.id}, p.generation, test, jobs, stop).front();
    if (stop && stop->load())
        return;
    const TuneRow paper = measure.evaluatePreset(online, test, jobs);
    f.testRuns = static_cast<int>(test.size());
    for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
        ScenarioTest t;
        std::vector<double> a, b, tv, travel, share;
        for (std::size_t v = 0; v < test.size(); ++v) {
            const RunScore &x = tuned.runs[i][v], &y = paper.runs[i][v];
            if (!x.ok || !y.ok)
                ++t.failed;
            a.push_back(x.ok ? x.rmse : std::nan(""));
            b.push_back(y.ok ? y.rmse : std::nan(""));
            tv.push_back(x.tvPerS / y.tvPerS);
            travel.push_back(x.thetaTravel);
            share.push_back(x.updateShare);
        }
        t.rmse = pairedSummary(a, b);
        std::size_t worst = 0;
        for (std::size_t v = 0; v < test.size(); ++v)
            if (!(a[v] / b[v] <= a[worst] / b[worst]))
                worst = v;
        t.worstRun = test[worst].overrides(s.scenarios[i]);
        t.tvMedian = median(tv);
        t.tvWorst = *std::max_element(tv.begin(), tv.end());
        t.thetaTravel = median(travel);
        t.updateShare = median(share);
        f.test.push_back(t);
    }
}

/// A run's presets with candidate params (scenario by scenario) and extra overrides.
std::vector<QJsonObject> candidatePresets(const TuneRunner &runner, const TuneRow &row,
                                          const QStringList &extra)
{
    std::vector<QJsonObject> out;
    for (QJsonObject p : runner.settings().scenarios) {
        for (const QString &o : runner.overrides(row.params) + extra)
            applyOverride(p, o);
        out.push_back(p);
    }
    return out;
}

std::vector<double> rmseOf(const std::vector<RunScore> &runs)
{
    std::vector<double> v;
    for (const RunScore &r : runs)
        v.push_back(r.ok ? r.rmse : std::nan(""));
    return v;
}

/// The frozen-θ̂ twin: the pick with ε = 1e-12 (the dead-zone update scaled to nothing, so θ̂
/// stays at θ̂(0) to 12 digits), on the wide-change set, paired with the pick itself.
void scoreWideChange(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs, Figures &f)
{
    const TuneSettings &s = runner.settings();
    if (f.pick < 0 || s.testSeeds == 0 || s.space.controller != QLatin1String("riasmc"))
        return;
    const std::vector<Variation> wide = wideChangeVariations(s);
    const TuneRow &p = rows[static_cast<std::size_t>(f.pick)];
    TuneRunner measure = measuringRunner(runner);
    const TuneRow pick = measure.evaluatePreset(candidatePresets(runner, p, {}), wide, jobs);
    const TuneRow twin = measure.evaluatePreset(
        candidatePresets(runner, p, {QStringLiteral("controller.epsilon=1e-12")}), wide, jobs);
    std::vector<QJsonObject> online;
    for (const QJsonObject &q : s.scenarios)
        online.push_back(paperOnline(q));
    const TuneRow paper = measure.evaluatePreset(online, wide, jobs);
    f.wideRuns = static_cast<int>(wide.size());
    for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
        f.adaptGain.push_back(pairedSummary(rmseOf(pick.runs[i]), rmseOf(twin.runs[i])));
        f.widePaper.push_back(pairedSummary(rmseOf(pick.runs[i]), rmseOf(paper.runs[i])));
        std::vector<double> travel;
        for (const RunScore &r : twin.runs[i])
            travel.push_back(r.thetaTravel);
        f.twinTravel.push_back(quantileOf(travel, 0.5));
    }
}

QString headerText(const TuneSettings &s, const std::vector<TuneRow> &rows, const Figures &f,
                   const TuneOutputs &out, int validationCount)
{
    QString r = QStringLiteral("# Tuning report\n\n");
    if (out.interrupted)
        r += QStringLiteral("**Interrupted**: the report covers the %1 evaluations done.\n\n")
                 .arg(rows.size());
    r += QStringLiteral("- Scenarios: %1\n").arg(s.scenarioNames.join(QStringLiteral(", ")));
    r += QStringLiteral("- Controller: %1; method %2, budget %3, seed %4\n")
             .arg(s.space.controller, s.method)
             .arg(s.budget)
             .arg(s.seed);
    const QString overSeeds =
        s.seeds == 1
            ? QStringLiteral("1 seed each")
            : QStringLiteral("%1 seeds each, the same for every candidate; the "
                             "%2 over them counts")
                  .arg(s.seeds)
                  .arg(s.seedQuantile < 0 ? QStringLiteral("mean") : statisticName(s.seedQuantile));
    r += QStringLiteral("- Three disjoint sets: **training** (the search's scores) %1 plant "
                        "variations per scenario, %2, the %3 over the variations; "
                        "**validation** (where the pick is made among %4 points of the front) "
                        "%5 other variations, %6; **test** (the headline, used for neither) "
                        "%7\n")
             .arg(s.variations)
             .arg(overSeeds, statisticName(s.quantile))
             .arg(f.scored.size())
             .arg(validationCount)
             .arg(overSeeds, s.testSeeds > 0
                                 ? QStringLiteral("%1 seeds drawn from test seed %2, each on the "
                                                  "nominal plant and the box's 8 corners")
                                       .arg(s.testSeeds)
                                       .arg(s.testSeed)
                                 : QStringLiteral("none (--test-seeds 0)"));
    auto range = [](const VariationBox::Range &x) {
        return g6(x.centre - x.half) + QStringLiteral("–") + g6(x.centre + x.half);
    };
    r += QStringLiteral("- Variation box (factors on the presets' values; --box): load × %1, h × "
                        "%2, sensor noise × %3\n")
             .arg(range(s.box.load), range(s.box.convection), range(s.box.noise));
    r += QStringLiteral("- Evaluations: %1 (%2 feasible), Pareto front: %3 %4%5\n")
             .arg(rows.size())
             .arg(std::count_if(rows.begin(), rows.end(),
                                [](const TuneRow &x) { return x.feasible; }))
             .arg(f.front.size())
             .arg(f.front.size() == 1 ? QStringLiteral("point") : QStringLiteral("points"))
             .arg(out.proposed > static_cast<long>(rows.size())
                      ? QStringLiteral("; the search proposed %1 candidates, and a repeat "
                                       "runs once")
                            .arg(out.proposed)
                      : QString());
    r += QStringLiteral("- Objectives relative to the paper's online settings on the nominal "
                        "plant: accuracy = max over scenarios of RMSE / RMSE(paper), smoothness "
                        "= max of TV(u)/s / TV(u)/s(paper)\n");
    return r;
}

QString boundsText(const TuneSettings &s, const std::vector<TuneRow> &rows)
{
    if (!s.bounds.any())
        return {};
    const long within = std::count_if(rows.begin(), rows.end(), [&](const TuneRow &x) {
        return x.feasible && s.bounds.violation(x.accuracy, x.smoothness) == 0.0;
    });
    return QStringLiteral("- Bounds: accuracy ≤ %1, smoothness ≤ %2 (%3)\n")
        .arg(s.bounds.accuracy > 0 ? g6(s.bounds.accuracy) : QStringLiteral("—"),
             s.bounds.smoothness > 0 ? g6(s.bounds.smoothness) : QStringLiteral("—"),
             within > 0
                 ? QStringLiteral("%1 evaluations within; the pick is made among them").arg(within)
                 : QStringLiteral("no evaluation within; the pick is made among all"));
}

QString referenceText(const TuneSettings &s, const References &refs, const Figures &f)
{
    QString r = QStringLiteral("\n## Reference: paper's online settings, nominal plant\n\n| "
                               "scenario | RMSE [mm] | TV(u) [A/s] |\n|---|---:|---:|\n");
    for (int i = 0; i < s.scenarioNames.size(); ++i)
        r += QStringLiteral("| %1 | %2 | %3 |\n")
                 .arg(s.scenarioNames[i], g6(refs.rmse[static_cast<std::size_t>(i)] * 1e3),
                      g6(refs.tvPerS[static_cast<std::size_t>(i)]));
    r += QStringLiteral("\nTraining set (%1): paper online accuracy %2, smoothness %3; %4 (the "
                        "presets' controller) %5, %6.\n\n")
             .arg(statisticName(s.quantile), g6(f.paperOn.accuracy), g6(f.paperOn.smoothness),
                  f.presetsLabel, g6(f.paperFixed.accuracy), g6(f.paperFixed.smoothness));
    return r;
}

/// The pick's figures on the training and the validation set.
QString pickText(const TuneSettings &s, const std::vector<TuneRow> &rows, const References &refs,
                 const Figures &f, int validationCount)
{
    if (f.pick < 0)
        return QStringLiteral("## Pick\n\nNo feasible candidate.\n");
    const TuneRow &p = rows[static_cast<std::size_t>(f.pick)];
    const TuneRow &v = f.validation;
    QString r = QStringLiteral("## Pick (%1): evaluation %2\n\nMade on the validation set. "
                               "%3\n\n")
                    .arg(s.pick)
                    .arg(p.id)
                    .arg(paramsText(p.params));
    if (const QString edge = edgeNote(s.space, p.x); !edge.isEmpty())
        r += QStringLiteral("**Pick %1.**\n\n").arg(edge);
    if (f.searchPick >= 0 && f.searchPick != f.pick)
        r += QStringLiteral("The training set alone would have picked evaluation %1.\n\n")
                 .arg(rows[static_cast<std::size_t>(f.searchPick)].id);
    r += QStringLiteral("Training: accuracy %1, smoothness %2. Validation (%3 variations): "
                        "accuracy %4, smoothness %5%6.\n\n")
             .arg(g6(p.accuracy), g6(p.smoothness))
             .arg(validationCount)
             .arg(g6(v.accuracy), g6(v.smoothness),
                  v.feasible ? QString() : QStringLiteral(" (infeasible: ") + v.note + ')');
    const QString stat = s.quantile >= 1.0 ? QStringLiteral("worst") : statisticName(s.quantile);
    r += QStringLiteral("| scenario | training RMSE [mm] | training TV(u) [A/s] | validation "
                        "RMSE [mm] %1 / median | validation TV(u) [A/s] %1 / median | RMSE / "
                        "paper | TV / paper | paper online, validation: RMSE [mm] %1 / median "
                        "|\n|---|---:|---:|---:|---:|---:|---:|---:|\n")
             .arg(stat);
    for (std::size_t i = 0; i < s.scenarios.size() && i < v.scores.size(); ++i) {
        const ScenarioScore &a = p.scores[i], &b = v.scores[i];
        const ScenarioScore &c = f.paperValidation.scores[i];
        r += QStringLiteral("| %1 | %2 | %3 | %4 / %5 | %6 / %7 | %8 | %9 | %10 / %11 |\n")
                 .arg(s.scenarioNames[static_cast<int>(i)], g6(a.rmse * 1e3), g6(a.tvPerS),
                      g6(b.rmse * 1e3), g6(b.rmseMedian * 1e3), g6(b.tvPerS), g6(b.tvMedian),
                      g6(b.rmse / refs.rmse[i]), g6(b.tvPerS / refs.tvPerS[i]))
                 .arg(g6(c.rmse * 1e3), g6(c.rmseMedian * 1e3));
    }
    r += QStringLiteral("\nRMSE / paper and TV / paper: the validation set's %1 against the "
                        "paper's online settings on the nominal plant.\n\n")
             .arg(stat);
    return r;
}

/// "0.97 [0.93, 1.01]"
QString withInterval(const PairedSummary &p)
{
    return QStringLiteral("%1 [%2, %3]").arg(g6(p.median), g6(p.medianCi.lo), g6(p.medianCi.hi));
}

QString pValueText(double p)
{
    return p < 1e-4 ? QStringLiteral("< 0.0001") : g6(p);
}

/// The headline: the test set, paired per (seed, plant condition) with the paper's online
/// settings.
QString testText(const TuneSettings &s, const Figures &f)
{
    if (f.test.empty())
        return s.testSeeds > 0 && f.pick >= 0
                   ? QString()
                   : QStringLiteral("## Test set\n\nNone (--test-seeds 0, or no pick).\n\n");
    QString r =
        QStringLiteral("## Test set (the headline): pick against the paper's online settings\n\n"
                       "%1 runs per scenario (%2 seeds from test seed %3 × the nominal plant and "
                       "the box's 8 corners), each paired with the paper's online settings on the "
                       "same seed and plant. Ratio = RMSE(pick) / RMSE(paper); interval: bootstrap "
                       "95 % of the median; p: two-sided Wilcoxon signed-rank test of log ratio = "
                       "0. θ̂ travel: Σ|θ̂(k) − θ̂(k−1)| over a run; updates: the share of samples "
                       "the dead zone let the estimate move (medians over the runs).\n\n"
                       "| scenario | median ratio [95 % CI] | p90 | worst | win rate | p | TV / "
                       "paper median / worst | θ̂ travel | updates | failed runs |\n"
                       "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
            .arg(f.testRuns)
            .arg(s.testSeeds)
            .arg(s.testSeed);
    for (std::size_t i = 0; i < f.test.size(); ++i) {
        const ScenarioTest &t = f.test[i];
        r += QStringLiteral("| %1 | %2 | %3 | %4 | %5 % | %6 | %7 / %8 | %9 | %10 % | %11 |\n")
                 .arg(s.scenarioNames[static_cast<int>(i)], withInterval(t.rmse), g6(t.rmse.p90),
                      g6(t.rmse.worst), g6(100.0 * t.rmse.winRate), pValueText(t.rmse.pValue),
                      g6(t.tvMedian), g6(t.tvWorst), g6(t.thetaTravel))
                 .arg(g6(100.0 * t.updateShare))
                 .arg(t.failed);
    }
    r += QStringLiteral("\nThe worst ratio's run, to look at (the scenario's preset with the "
                        "pick's controller, e.g. BEST.json for the first):\n\n");
    for (std::size_t i = 0; i < f.test.size(); ++i)
        r += QStringLiteral("- %1: `--set %2`\n")
                 .arg(s.scenarioNames[static_cast<int>(i)],
                      f.test[i].worstRun.join(QStringLiteral(" --set ")));
    bool met = true;
    for (const ScenarioTest &t : f.test)
        met = met && t.failed == 0 && t.rmse.median <= 1.0 && t.rmse.p90 <= 1.1 && t.tvWorst <= 0.1;
    r += QStringLiteral("\nTarget (median ratio ≤ 1, 90th percentile ≤ 1.1, TV(u) ≤ 0.1× the "
                        "paper's in every run, every scenario): %1.\n\n")
             .arg(met ? QStringLiteral("met") : QStringLiteral("not met"));
    return r;
}

QString wideText(const TuneSettings &s, const Figures &f)
{
    if (f.adaptGain.empty())
        return {};
    QString r = QStringLiteral(
                    "## Adaptation: the wide-change test set\n\n"
                    "Plant changes beyond the box, where a fixed model must lose: %1; %2 runs per "
                    "scenario (%3 test seeds × %4 conditions). The frozen twin is the pick with "
                    "ε = 1e-12 (θ̂ stays at θ̂(0)); ratio = RMSE(pick) / RMSE(twin): below 1, "
                    "adapting helps.\n\n"
                    "| scenario | pick / frozen twin: median [95 % CI] | p90 | worst | win rate | "
                    "p | twin's θ̂ travel | pick / paper online: median [95 % CI] | win rate "
                    "| p |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n")
                    .arg(wideChangeNames().join(QStringLiteral(", ")))
                    .arg(f.wideRuns)
                    .arg(f.wideRuns / 6)
                    .arg(6);
    for (std::size_t i = 0; i < f.adaptGain.size(); ++i) {
        const PairedSummary &a = f.adaptGain[i], &b = f.widePaper[i];
        r += QStringLiteral("| %1 | %2 | %3 | %4 | %5 % | %6 | %7 | %8 | %9 % | %10 |\n")
                 .arg(s.scenarioNames[static_cast<int>(i)], withInterval(a), g6(a.p90), g6(a.worst),
                      g6(100.0 * a.winRate), pValueText(a.pValue), g6(f.twinTravel[i]),
                      withInterval(b), g6(100.0 * b.winRate))
                 .arg(pValueText(b.pValue));
    }
    return r + QLatin1Char('\n');
}

QString frontText(const TuneSettings &s, const std::vector<TuneRow> &rows, const Figures &f)
{
    QString r = QStringLiteral("## Pareto front (training set)\n\n| evaluation | accuracy | "
                               "smoothness | parameters | note |\n|---:|---:|---:|---|---|\n");
    for (int i : f.front) {
        const TuneRow &x = rows[static_cast<std::size_t>(i)];
        r += QStringLiteral("| %1%2 | %3 | %4 | %5 | %6 |\n")
                 .arg(x.id)
                 .arg(i == f.pick ? QStringLiteral(" (pick)") : QString())
                 .arg(g6(x.accuracy), g6(x.smoothness), paramsText(x.params),
                      edgeNote(s.space, x.x));
    }
    return r;
}

bool writeFiles(TuneRunner &runner, const std::vector<TuneRow> &rows, const TuneOutputs &out,
                const Figures &f, const QString &report, QString *error)
{
    const TuneSettings &s = runner.settings();
    if (!out.reportDir.isEmpty()) {
        if (!QDir().mkpath(out.reportDir)) {
            if (error)
                *error = out.reportDir + QStringLiteral(": cannot create the folder");
            return false;
        }
        QString csv = evaluationsHeader(s) + QLatin1Char('\n');
        for (const TuneRow &x : rows)
            csv += evaluationsLine(s, x) + QLatin1Char('\n');
        const QDir dir(out.reportDir);
        if (!writeOutputFile(dir.filePath(QStringLiteral("evaluations.csv")), csv.toUtf8(),
                             error) ||
            !writeOutputFile(dir.filePath(QStringLiteral("report.md")), report.toUtf8(), error))
            return false;
        const std::vector<MarkedPoint> marks{
            {QStringLiteral("paper, online"), f.paperOn.accuracy, f.paperOn.smoothness},
            {f.presetsLabel, f.paperFixed.accuracy, f.paperFixed.smoothness}};
        if (!renderPareto(rows, marks, f.pick, dir.filePath(QStringLiteral("pareto.png")), error,
                          s.bounds, s.quantile))
            return false;
    }
    if (!out.bestPath.isEmpty() && f.pick >= 0) {
        const QJsonObject best = bestPreset(runner, rows[static_cast<std::size_t>(f.pick)]);
        buildRunConfig(best); // the preset is valid
        if (!writeOutputFile(out.bestPath, QJsonDocument(best).toJson(QJsonDocument::Indented),
                             error))
            return false;
    }
    return true;
}

QString summaryText(const TuneSettings &s, const std::vector<TuneRow> &rows, const Figures &f)
{
    if (f.pick < 0)
        return QStringLiteral("no feasible candidate among %1 evaluations").arg(rows.size());
    const TuneRow &p = rows[static_cast<std::size_t>(f.pick)];
    QString t = QStringLiteral("pick %1: evaluation %2, training accuracy %3, smoothness %4; "
                               "validation %5, %6")
                    .arg(s.pick)
                    .arg(p.id)
                    .arg(g6(p.accuracy), g6(p.smoothness), g6(f.validation.accuracy),
                         g6(f.validation.smoothness));
    for (std::size_t i = 0; i < f.test.size(); ++i)
        t += QStringLiteral("; test %1: median ratio %2, p90 %3")
                 .arg(s.scenarioNames[static_cast<int>(i)], withInterval(f.test[i].rmse),
                      g6(f.test[i].rmse.p90));
    return t;
}

} // namespace

bool writeTuneOutputs(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs,
                      const TuneOutputs &out, QString *summary, QString *error)
{
    const TuneSettings &s = runner.settings();
    const References refs = runner.references();
    const int validationCount = s.rescore > 0 ? s.rescore : std::max(s.variations, 4);
    const std::vector<Variation> validation = variations(s, 1, validationCount);
    std::vector<QJsonObject> online, fixedPresets;
    for (const QJsonObject &p : s.scenarios) {
        online.push_back(paperOnline(p));
        fixedPresets.push_back(p);
    }
    Figures f;
    f.presetsLabel = presetsLabelOf(s);
    const std::vector<Variation> training = variations(s, 0, s.variations);
    f.paperOn = runner.evaluatePreset(online, training, jobs);
    f.paperFixed = runner.evaluatePreset(fixedPresets, training, jobs);
    f.paperValidation = runner.evaluatePreset(online, validation, jobs);
    pickOnValidation(runner, rows, jobs, validation, f);
    scoreTestSet(runner, rows, jobs, f);
    scoreWideChange(runner, rows, jobs, f);
    const QString report = headerText(s, rows, f, out, validationCount) + boundsText(s, rows) +
                           referenceText(s, refs, f) + pickText(s, rows, refs, f, validationCount) +
                           testText(s, f) + wideText(s, f) + frontText(s, rows, f);
    if (!writeFiles(runner, rows, out, f, report, error))
        return false;
    if (summary)
        *summary = summaryText(s, rows, f);
    return true;
}

TuneHeadline tuneHeadline(TuneRunner &runner, const std::vector<TuneRow> &rows, int jobs,
                          std::atomic<bool> *stop)
{
    const TuneSettings &s = runner.settings();
    const int validationCount = s.rescore > 0 ? s.rescore : std::max(s.variations, 4);
    Figures f;
    pickOnValidation(runner, rows, jobs, variations(s, 1, validationCount), f, stop);
    TuneHeadline h;
    h.pick = f.pick >= 0 ? f.pick : f.searchPick;
    if (h.pick < 0)
        return h;
    const TuneRow &p = rows[static_cast<std::size_t>(h.pick)];
    h.edge = edgeNote(s.space, p.x);
    h.validation = f.pick >= 0 ? QStringLiteral("validation set (%1 variations): accuracy %2, "
                                                "smoothness %3")
                                     .arg(validationCount)
                                     .arg(g6(f.validation.accuracy), g6(f.validation.smoothness))
                               : QStringLiteral("validation set: not scored (stopped)");
    if (f.pick >= 0 && !(stop && stop->load()))
        scoreTestSet(runner, rows, jobs, f, stop);
    for (std::size_t i = 0; i < f.test.size(); ++i)
        h.test << QStringLiteral("%1: median ratio %2, p90 %3, worst %4, TV(u) ≤ %5×")
                      .arg(s.scenarioNames[static_cast<int>(i)], withInterval(f.test[i].rmse),
                           g6(f.test[i].rmse.p90), g6(f.test[i].rmse.worst), g6(f.test[i].tvWorst));
    if (!f.test.empty())
        h.testSet = QStringLiteral("test set (%1 seeds × 9 plants, paired with the paper's online "
                                   "settings)")
                        .arg(s.testSeeds);
    return h;
}

} // namespace riasmc::app
