#pragma once
// compare --test-seeds N: the claims of docs/sma-results.md and the README measured on a test
// set of plant seeds and plant conditions (app/tune.h, testVariations: N seeds from
// --test-seed S, each on the nominal plant and the variation box's 8 corners), never on one
// seed. Every controller runs on the same (seed, plant) pairs as the paper's online settings;
// per scenario and controller the table gives the ratio RMSE / RMSE(paper online) with its
// median, bootstrap 95 % interval, 90th percentile, worst, win rate and Wilcoxon p-value
// (core/paired_stats.h), TV(u) relative to the paper's, and the first controller against
// each of the others (the same statistics, "first / other").
//
// Threading: CLI thread; the runs on jobs worker threads.

#include <QString>
#include <QStringList>
#include <QtGlobal>

namespace riasmc::app {

struct TestSetOptions
{
    quint64 testSeed = 1;
    int testSeeds = 30;
    int jobs = 2;
};

/// The markdown tables. @throws ConfigError for an invalid preset, override or controller.
QString testSetComparison(const QStringList &presets, const QStringList &controllers,
                          const QStringList &sets, const TestSetOptions &options);

} // namespace riasmc::app
