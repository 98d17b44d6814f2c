#pragma once
// The parameter tables of the simulated plants: one per plant type, in the same declarative
// ParamTable as the controllers' (core/param_table.h), one row per parameter with its key
// under "plant.", its member of the plant's parameter struct, its range, unit and help.
// Everything that handles a plant parameter is derived from the rows:
//
//   validation      validatePlantConfig (core/plant_factory.h): each row's range, then the
//                   plant's own checks across rows (orders of the transformation
//                   temperatures, the disturbance schedules, enough integration substeps)
//   JSON in         app/plant_json.h (presets, --set plant.KEY=VALUE), with the rows'
//                   former spellings still loading, with a notice
//   the form        plantSettingSpecs (core/plant_schema.h), the GUI's plant form
//   the reference   plantTableMarkdown: docs/plant-models.md's tables, checked by
//                   tst_plant_table
//   calibration and the tuner's variations read the bounds of a parameter from its row.
//
// Adding a plant parameter is one row here (tst_plant_table does it as an exercise). The
// disturbance schedules (load_events, force_pulses, lateral) are lists of events, not rows:
// they belong to the scenario (plantScheduleKeys).
//
// Threading: the tables are built on first use and read-only afterwards.

#include "core/param_table.h"
#include "core/plant_factory.h"

#include <string>
#include <vector>

namespace riasmc {

/// plant.type = "sma": the simulated SMA rig (core/sma_plant.h).
const ParamTableOf<SmaParams> &smaParamTable();
/// plant.type = "paper-section5": the paper's Section V benchmark.
const ParamTableOf<Section5Params> &section5ParamTable();
/// The table of a plant type.
const ParamTable &plantParamTable(PlantConfig::Type type);

/// A plant configuration's values in its table's row order, and back.
ParamValues plantValues(const PlantConfig &config);
/// config with the values written in (the members no row covers stay).
PlantConfig withPlantValues(PlantConfig config, const ParamValues &values);

/// The keys of the plant section that are disturbance schedules (not rows).
std::vector<std::string> plantScheduleKeys(PlantConfig::Type type);

/// The rows as a Markdown table (key, label, valid, unit, default, meaning, former
/// spellings): the reference in docs/plant-models.md is this text.
std::string plantTableMarkdown(const ParamTable &table);

} // namespace riasmc
