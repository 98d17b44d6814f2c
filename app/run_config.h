#pragma once
// A run's configuration: a preset (JSON) with --set overrides, validated key by key.
//
// Preset files are JSON objects with the sections "controller", "plant", "scenario",
// "device", "safety" (and "name", "description"). The controller's parameters are the rows
// of its table (core/param_table.h, read and written by app/param_json.h). Every key is known to a
// schema; an unknown key, a value of the wrong type or out of its range is refused with a message
// naming the key, the value and what is valid (docs/presets.md lists the keys).
//
// Threading: GUI / CLI thread only.

#include "app/config_error.h"
#include "core/flc_controller.h"
#include "core/params.h"
#include "core/pid_controller.h"
#include "core/plant_factory.h"
#include "core/reference.h"
#include "core/sma_calibration.h"
#include "devices/device.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <optional>

namespace riasmc::app {

struct RunConfig
{
    QString presetName;
    QString presetDescription;
    QJsonObject json;      ///< the effective preset (after overrides)
    QStringList overrides; ///< the --set KEY=VALUE assignments, in order (set by the caller)

    QString controllerType = QStringLiteral("riasmc"); ///< riasmc(-fixed(-placed|-model)), flc, pid
    QString weights = QStringLiteral("online");        ///< RIASMC weight mode (app/weights.h)
    RiasmcParams riasmc;
    QJsonObject controllerJson; ///< the controller section (baselines read their keys)
    FlcParams flc;              ///< controller.flc.* (nominal model: the plant's, at 500 g)
    PidParams pid;              ///< controller.pid.* with controller.u_min/u_max
    SmaExperiment excitation;   ///< controller.excitation (controller.type "excitation")

    QString plantType = QStringLiteral("paper-section5");
    quint64 seed = 1;
    QJsonObject plantJson; ///< the plant section as given (the GUI's plant form shows it)
    /// The plant section, typed (core/plant_factory.h): what the sim backend builds, and the
    /// SMA baselines' nominal model. Defaults when a hardware run's section is not readable
    /// (said in warnings).
    PlantConfig plant;

    long steps = 200;          ///< transitions: samples k = 0..steps
    double durationS = 0.0;    ///< alternative to steps (0: use steps)
    double metricsFromS = 0.0; ///< metrics ignore samples before this time
    QJsonObject referenceJson;
    QJsonObject scenarioJson;

    QStringList warnings; ///< valid but worth saying (e.g. a load above 172 MPa)

    double slewRate = 0.0;   ///< safety.slew_rate: max |du/dt|, output units per s (0: off)
    int watchdogCycles = 50; ///< safety.watchdog_cycles: stale reads that end the run (0: off)

    QString deviceType = QStringLiteral("sim");
    dev::Settings deviceSettings; ///< device.* other than type
};

/// Built-in preset names with their descriptions (from the Qt resources).
QList<QPair<QString, QString>> builtinPresets();
/// The user's own presets: $XDG_DATA_HOME/riasmc-tuner/presets (default
/// ~/.local/share/riasmc-tuner/presets); loadPreset() finds them by name.
QString userPresetFolder();
/// The built-in presets, then the user's (description marked "[user preset]").
QList<QPair<QString, QString>> availablePresets();

/// Loads a built-in preset by name, or a file if nameOrPath ends in .json or exists.
/// @throws ConfigError naming the file and the JSON error position, or the unknown name.
QJsonObject loadPreset(const QString &nameOrPath);

/// Applies "KEY=VALUE" (VALUE is JSON, or a bare string) to the preset. KEY=null removes
/// the key so that its default applies, said in *notes ("removed KEY (it was V)"); refused
/// for the keys a run must not lose (the model: na, nb, gamma, theta0; the limits u_min,
/// u_max; plant.type, device.type).
/// @throws ConfigError for a malformed assignment, an unknown key or a refused removal.
void applyOverride(QJsonObject &preset, const QString &assignment, QStringList *notes = nullptr);

/// Validates every key and value and builds the configuration.
/// @throws ConfigError naming the key.
RunConfig buildRunConfig(const QJsonObject &preset);

/// Reads the dotted key (e.g. "controller.epsilon"); an undefined QJsonValue if absent.
QJsonValue valueAt(const QJsonObject &root, const QString &dottedKey);
void setValueAt(QJsonObject &root, const QString &dottedKey, const QJsonValue &value);
void removeValueAt(QJsonObject &root, const QString &dottedKey);

/// The reference described by scenario.reference.
Reference buildReference(const QJsonObject &referenceJson, const QString &keyPrefix);

/// Text of a JSON value for messages ("2.5", "[1, -0.8]", "\"abc\"").
QString jsonText(const QJsonValue &value);

/// An experiment is everything that defines a run's scenario: the "scenario" section and
/// the plant's disturbances (plant.load_events, plant.force_pulses, plant.lateral), as
/// {"scenario": {..}, "plant": {only those keys}}.
QStringList experimentPlantKeys();
QJsonObject experimentOf(const QJsonObject &preset);
/// preset with the experiment given: its scenario section replaced, and its plant's
/// disturbance keys replaced by the experiment's (those the experiment lacks removed).
QJsonObject withExperiment(QJsonObject preset, const QJsonObject &experiment);

/// Every "KEY = VALUE" line of the effective configuration (for CSV headers), sorted.
QStringList flattenedParameters(const QJsonObject &preset);

} // namespace riasmc::app
