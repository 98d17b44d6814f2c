#include "app/compare_test_set.h"

#include "app/compare.h"
#include "app/run_config.h"
#include "app/tune.h"
#include "app/tune_text.h"
#include "core/paired_stats.h"

#include <algorithm>
#include <cmath>

namespace riasmc::app {

namespace {

std::vector<double> values(const TuneRow &row, bool tv)
{
    std::vector<double> v;
    for (const RunScore &r : row.runs.front())
        v.push_back(!r.ok ? std::nan("") : tv ? r.tvPerS : r.rmse);
    return v;
}

QString summaryCells(const PairedSummary &p)
{
    return QStringLiteral("%1 [%2, %3] | %4 | %5 | %6 % | %7")
        .arg(g6(p.median), g6(p.medianCi.lo), g6(p.medianCi.hi), g6(p.p90), g6(p.worst),
             g6(100.0 * p.winRate), p.pValue < 1e-4 ? QStringLiteral("< 0.0001") : g6(p.pValue));
}

struct ScenarioRows
{
    QString name;
    TuneRow paper;
    std::vector<TuneRow> controllers;
};

ScenarioRows runScenario(const QString &preset, const QStringList &controllers,
                         const QStringList &sets, const TestSetOptions &o)
{
    QJsonObject base = loadPreset(preset);
    for (const QString &s : sets)
        applyOverride(base, s);
    TuneSettings s;
    s.scenarios = {base};
    s.scenarioNames = {preset};
    s.testSeed = o.testSeed;
    s.testSeeds = o.testSeeds;
    s.requireSettling = false; // a baseline that does not settle is measured, not refused
    const std::vector<Variation> test = testVariations(s);
    TuneRunner runner(s);
    ScenarioRows out;
    out.name = preset;
    out.paper = runner.evaluatePreset({paperOnline(base)}, test, o.jobs);
    for (const QString &c : controllers)
        out.controllers.push_back(runner.evaluatePreset({controllerPreset(base, c)}, test, o.jobs));
    return out;
}

} // namespace

QString testSetComparison(const QStringList &presets, const QStringList &controllers,
                          const QStringList &sets, const TestSetOptions &o)
{
    for (const QString &preset : presets) { // everything is checked before anything runs
        QJsonObject base = loadPreset(preset);
        for (const QString &s : sets)
            applyOverride(base, s);
        for (const QString &c : controllers)
            buildRunConfig(controllerPreset(base, c));
    }
    QString a = QStringLiteral(
                    "Test set: %1 plant seeds drawn from test seed %2, each on the nominal plant "
                    "and the variation box's 8 corners (load ± 10 %, h ± 20 %, sensor noise × "
                    "1 or 2): %3 runs per scenario and controller, paired with the paper's online "
                    "settings on the same seed and plant. Ratio = RMSE / RMSE(paper online); "
                    "interval: bootstrap 95 % of the median; p: two-sided Wilcoxon signed-rank "
                    "test of log ratio = 0.\n\n"
                    "| scenario | controller | median ratio [95 % CI] | p90 | worst | win rate | p "
                    "| TV(u) / paper: median, worst | failed runs |\n"
                    "|---|---|---:|---:|---:|---:|---:|---:|---:|\n")
                    .arg(o.testSeeds)
                    .arg(o.testSeed)
                    .arg(9 * o.testSeeds);
    QString b = QStringLiteral("\n%1 against each other controller on the same pairs (ratio = "
                               "RMSE(%1) / RMSE(other); below 1: %1 the more accurate):\n\n"
                               "| scenario | %1 / … | median ratio [95 % CI] | p90 | worst | "
                               "win rate | p |\n|---|---|---:|---:|---:|---:|---:|\n")
                    .arg(controllers.front());
    for (const QString &preset : presets) {
        const ScenarioRows r = runScenario(preset, controllers, sets, o);
        const std::vector<double> paperRmse = values(r.paper, false);
        const std::vector<double> paperTv = values(r.paper, true);
        for (int i = 0; i < controllers.size(); ++i) {
            const TuneRow &row = r.controllers[static_cast<std::size_t>(i)];
            const std::vector<double> rmse = values(row, false), tv = values(row, true);
            std::vector<double> tvRatio;
            int failed = 0;
            for (std::size_t k = 0; k < rmse.size(); ++k) {
                if (std::isfinite(tv[k] / paperTv[k]))
                    tvRatio.push_back(tv[k] / paperTv[k]);
                failed += std::isfinite(rmse[k]) ? 0 : 1;
            }
            a += QStringLiteral("| %1 | %2 | %3 | %4, %5 | %6 |\n")
                     .arg(preset, controllers[i], summaryCells(pairedSummary(rmse, paperRmse)),
                          g6(quantileOf(tvRatio, 0.5)), g6(quantileOf(tvRatio, 1.0)))
                     .arg(failed);
            if (i > 0)
                b += QStringLiteral("| %1 | %2 | %3 |\n")
                         .arg(preset, controllers[i],
                              summaryCells(
                                  pairedSummary(values(r.controllers.front(), false), rmse)));
        }
    }
    return controllers.size() > 1 ? a + b : a;
}

} // namespace riasmc::app
