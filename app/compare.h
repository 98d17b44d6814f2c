#pragma once
// The comparison of controllers on one scenario (paper Section VI, Figs. 8-14): every
// controller runs the same preset with the same plant seed; their metrics go into a markdown
// table and their y (with y*) and u into one overlay PNG per scenario.
//
// Controllers are named by controller.type (riasmc, riasmc-fixed, flc, pid) or by a variant:
// riasmc-fixed-paper: riasmc-fixed with the paper's weights P = [1.035, -0.5125, -0.5144],
// Q' = [0.01] instead of the preset's; riasmc-fixed-placed: controller.weights = placed
// (eq. 18 solved once from the preset's theta0 and gamma); riasmc-fixed-model: the same with
// controller.placement_radius = 0.985 (a Gamma that keeps theta0's fast poles and puts the
// others at 0.985: smooth weights, no gain spent on moving a fast pole). See app/weights.h.
//
// Threading: CLI thread only (each run is a headless executeRun()).

#include "app/runner.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <vector>

namespace riasmc::app {

/// The controller names compare understands, in table order.
QStringList comparisonControllers();

/// The built-in tuned presets (resources/presets/tuned-*.json, written by riasmc-tuner tune):
/// compare --tuned adds them as controllers.
QStringList tunedControllers();
/// The overrides of a tuned preset ("tuned-NAME" built in, or "tuned:FILE.json"): its
/// controller section, except the scenario's own model (theta0, na, nb, sigma0, r0), input
/// limits and bias. @throws ConfigError for a preset that does not load.
QStringList tunedOverrides(const QString &controller);

/// The --set overrides that select a controller (e.g. controller.type=flc).
/// @throws ConfigError for an unknown name, listing the known ones.
QStringList controllerOverrides(const QString &controller);

/// The preset of one controller's run: base with the controller's overrides (the variants
/// are weight modes, app/weights.h).
/// @throws ConfigError for an unknown controller or an invalid override.
QJsonObject controllerPreset(const QJsonObject &base, const QString &controller);

struct ComparisonRun
{
    QString controller;
    RunResult result;
};

struct Comparison
{
    QString preset, description;
    double uMin = -1e300, uMax = 1e300; ///< input limits of the preset (for the u panel)
    double metricsFromS = 0.0;          ///< scenario.metrics_from_s: the metrics' window start
    std::vector<ComparisonRun> runs;
};

/// Runs each controller on the preset with the overrides `sets` applied first. With csvDir,
/// each run is also recorded to csvDir/PRESET-CONTROLLER.csv (the run CSV of `run --csv`).
/// @throws ConfigError (exit 2) for an invalid preset, override or controller; a run that
/// ends by a fault is kept with its status (the caller reports it).
Comparison runComparison(const QString &preset, const QStringList &controllers,
                         const QStringList &sets, const QString &csvDir = QString());

/// Markdown table, one row per scenario and controller; y metrics in mm when y is in m. The
/// metrics are over the scenario's window (from scenario.metrics_from_s); peak error is the
/// largest |y - y*| in it. Overshoot and settling time are those of the set-point steps; for a
/// regulation window (y* constant and y already within 10 % of it at the start) they are "—".
QString comparisonTable(const std::vector<Comparison> &comparisons);

/// y of every controller with y* in one panel, then one panel per controller of its u with the
/// limits; each controller a colour. A width x height PNG; height <= 0 picks one that gives
/// every panel room (comparisonPlotHeight()).
bool renderComparisonPlot(const Comparison &comparison, const QString &path, QString *error,
                          int width = 1400, int height = 0);
/// The default height of the comparison plot of `controllers` controllers, in pixels.
int comparisonPlotHeight(int controllers);

/// Markers of the generated part of a markdown page: what lies between them is replaced by
/// writeGeneratedSection(), what lies outside (hand-written analysis) is kept.
extern const char *const kGeneratedBegin;
extern const char *const kGeneratedEnd;

/// Replaces the generated section of the page at path (a new page if it does not exist; the
/// section appended if the page has no markers). False with a message on failure, or when
/// the page has only one of the markers (nothing is written then).
bool writeGeneratedSection(const QString &path, const QString &content, QString *error);
/// The same between other markers (e.g. compare --tuned's own section).
bool writeGeneratedSection(const QString &path, const QString &content, const QString &begin,
                           const QString &end, QString *error);

} // namespace riasmc::app
