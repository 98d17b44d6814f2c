#pragma once
// The comparison of controllers on one scenario (paper Section VI, Figs. 8-14): every
// controller runs the same preset with the same plant seed; their metrics go into a markdown
// table and their y (with y*) and u into one overlay PNG per scenario.
//
// Controllers are named by controller.type (riasmc, riasmc-fixed, flc, pid) or by the variant
// riasmc-fixed-paper: riasmc-fixed with the paper's weights P = [1.035, -0.5125, -0.5144],
// Q' = [0.01] instead of the preset's.
//
// Threading: CLI thread only (each run is a headless executeRun()).

#include "app/runner.h"

#include <QString>
#include <QStringList>
#include <vector>

namespace riasmc::app {

/// The controller names compare understands, in table order.
QStringList comparisonControllers();

/// The --set overrides that select a controller (e.g. controller.type=flc).
/// @throws ConfigError for an unknown name, listing the known ones.
QStringList controllerOverrides(const QString &controller);

struct ComparisonRun
{
    QString controller;
    RunResult result;
};

struct Comparison
{
    QString preset, description;
    double uMin = -1e300, uMax = 1e300; ///< input limits of the preset (for the u panel)
    std::vector<ComparisonRun> runs;
};

/// Runs each controller on the preset with the overrides `sets` applied first.
/// @throws ConfigError (exit 2) for an invalid preset, override or controller; a run that
/// ends by a fault is kept with its status (the caller reports it).
Comparison runComparison(const QString &preset, const QStringList &controllers,
                         const QStringList &sets);

/// Markdown table, one row per scenario and controller; y metrics in mm when y is in m.
QString comparisonTable(const std::vector<Comparison> &comparisons);

/// Two panels, y with y* and u with its limits, each controller a colour (width x height PNG).
bool renderComparisonPlot(const Comparison &comparison, const QString &path, QString *error,
                          int width = 1200, int height = 800);

/// Markers of the generated part of a markdown page: what lies between them is replaced by
/// writeGeneratedSection(), what lies outside (hand-written analysis) is kept.
extern const char *const kGeneratedBegin;
extern const char *const kGeneratedEnd;

/// Replaces the generated section of the page at path (a new page if it does not exist or
/// has no markers). False with a message on failure.
bool writeGeneratedSection(const QString &path, const QString &content, QString *error);

} // namespace riasmc::app
