#pragma once
// The settings schema of the simulated plants (the "plant" section of a preset), in the
// same SettingSpec type as the device backends' settings, so that the GUI renders the plant's
// form with the device form's code (ui/settings_form.h). It lists the plant's scalar
// settings with their defaults (the plant's own), valid ranges, units and help; the
// disturbance schedules (load_events, force_pulses, lateral) are lists, not form fields:
// they belong to the chosen scenario and are named by plantScheduleKeys().
//
// The ranges lie within what the plant factory accepts (core/plant_factory.cpp) and
// are its bounds, except where the form is narrower: the SMA rig's load, wire diameter and
// length and sample period (beyond them its default integration substeps do not hold; edit
// a preset for those), and the seed; a test checks both.
//
// Threading: plain functions.

#include "core/setting_spec.h"

#include <string>
#include <vector>

namespace riasmc {

/// The plant types: "paper-section5" and "sma".
std::vector<std::string> plantSchemaTypes();
/// The settings of plant.type = type, starting with "type" itself (a choice); empty for an
/// unknown type.
std::vector<SettingSpec> plantSettingSpecs(const std::string &type);
/// The keys of the plant section that are disturbance schedules (not in the form).
std::vector<std::string> plantScheduleKeys(const std::string &type);

} // namespace riasmc
