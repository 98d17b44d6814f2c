#pragma once
// The `identify` command's pieces (paper Section VI-C; docs/plant-models.md, "Initial estimate by
// identification"): the plant a preset describes as an identification rig, the JSON report of an
// identification, the CSV of a generated excitation, and the rewrite of theta0 in a preset
// file that keeps every other byte of it.
//
// The regeneration of the built-in presets' theta^(0) is one command:
//   riasmc-tuner identify --generate --write-presets resources/presets
// Each sma-*.json is identified on its own plant (its initial load, its seed) with the
// scenario's events, pulses and lateral disturbance removed: the experiment is the one a lab
// runs on the rig at rest, a PRBS current around a bias (SmaExcitation), RLS as in the paper.
//
// Threading: CLI thread only (allocates, reads and writes files).

#include "core/identification.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <vector>

namespace riasmc::app {

/// Which estimate becomes theta^(0): the paper's recursive least squares or batch LS.
enum class IdentifyMethod
{
    Rls,
    Ls
};

/// The SmaParams of a preset's plant section (type "sma"), without its load events, force
/// pulses and lateral disturbance. @throws ConfigError when the plant is not "sma" or invalid.
SmaParams identificationPlant(const QJsonObject &preset);

/// The identification report as JSON: theta0 of the chosen method, its fit, both estimators.
/// Non-finite figures (a free run of an unstable model) are written as null.
QJsonObject identificationJson(const IdentificationResult &result, IdentifyMethod method,
                               int samples);
/// The excitation's settings as JSON (for the report of a generated run).
QJsonObject excitationJson(const SmaExcitation &excitation);

/// Writes u and y (k, t, u, y columns, the column names on line 1, shortest round-trip
/// numbers) so that `identify FILE` and every CSV reader read them back bit for bit; the
/// metadata (with the units) goes to the sidecar NAME.meta.json, as a run's does. False with
/// a message when a file cannot be written.
bool writeUyCsv(const QString &path, const std::vector<double> &u, const std::vector<double> &y,
                double samplePeriod, const QJsonObject &metadata, QString *error);
/// The sidecar of writeUyCsv() (and of a run record): NAME.meta.json.
QString uyMetadataPath(const QString &csvPath);

/// Replaces the value of the (single) "theta0" key in a preset's JSON text by theta (6
/// significant digits), in the layout the old array had (one value a line, or inline), and
/// leaves the rest of the text as it was. False with a message when the text has no or several
/// theta0 keys or the result is not the same JSON with the new theta0.
bool replacePresetTheta0(QString &text, const std::vector<double> &theta, QString *error);

} // namespace riasmc::app
