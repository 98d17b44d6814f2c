#pragma once
// The "plant" section of a preset (JSON) read into the typed plant configuration
// (core/plant_factory.h): the one reader of the section, for the run configuration
// (app/run_config.cpp) and identify; the typed value then goes to the sim backend
// (Device::configure(settings, plant)), which builds the plant with core's makePlant().
//
// The keys are the rows of the plant type's parameter table (core/plant_table.h), read by
// the rows' reader (app/param_json.h) and checked by the table, so every key has one name,
// one range and one unit wherever it is read, shown or documented (docs/plant-models.md).
// A row's former spelling still loads, with a notice naming the key to use. Besides the
// rows, the SMA rig takes its disturbance schedules:
//
//   load_events   [[t_s, delta_kg], ..]
//   force_pulses  [[t_s, duration_s, force_N, sign], ..]
//   lateral       {start, end, std_m, filter_s, impulse_rate, impulse_m, impulse_s}
//
// An unknown key or a value out of range is refused with a message naming plant.KEY, the
// value and what is valid.
//
// Threading: any thread (plain function; allocates).

#include "core/param_table.h"
#include "core/plant_factory.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <optional>

namespace riasmc::app {

/// The typed configuration; nullopt with *error set when the section is refused. What does
/// not refuse goes to *notices: a load above the recommended stress, a former spelling.
std::optional<PlantConfig> readPlantSection(const QJsonObject &plant, QString *error,
                                            QStringList *notices = nullptr);

/// The section's rows read into base's values by table (its keys, their former spellings
/// renamed with a notice); no range checks (the table's). Keys that are not rows are left to
/// the caller. @throws ConfigError for a wrong kind or a key given twice.
ParamValues readPlantRows(const ParamTable &table, const QJsonObject &plant,
                          const ParamValues &base, QStringList *notices);

} // namespace riasmc::app
