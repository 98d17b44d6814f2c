#pragma once
// The settings schema of the simulated plants (the "plant" section of a preset), in the
// same SettingSpec type as the device backends' settings, so that the GUI renders the plant's
// form with the device form's code (ui/settings_form.h). It is derived from the plant's
// parameter table (core/plant_table.h): one field per row, with the row's default, range
// (open bounds kept open), unit and help, so the form accepts exactly what the JSON reader
// and the validator accept row by row. The disturbance schedules (load_events,
// force_pulses, lateral) are lists, not form fields: they belong to the chosen scenario and
// are named by plantScheduleKeys().
//
// Threading: plain functions.

#include "core/param_table.h"
#include "core/setting_spec.h"

#include <string>
#include <vector>

namespace riasmc {

/// The plant types: "paper-section5" and "sma".
std::vector<std::string> plantSchemaTypes();
/// The settings of plant.type = type, starting with "type" itself (a choice); empty for an
/// unknown type.
std::vector<SettingSpec> plantSettingSpecs(const std::string &type);
/// One field per row of a table (no "type" field).
std::vector<SettingSpec> settingSpecsOf(const ParamTable &table);
/// The keys of the plant section that are disturbance schedules (not in the form).
std::vector<std::string> plantScheduleKeys(const std::string &type);

} // namespace riasmc
