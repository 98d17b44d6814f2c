#pragma once
// The one schema type for settings a user edits in a form: a device backend's (devices/
// device.h, DeviceInfo::settings) and a simulated plant's (core/plant_schema.h). A GUI
// builds its form from a list of SettingSpec (ui/settings_form.h); the command line
// validates `--set device.KEY=VALUE` against it. Qt-free.
//
// Threading: plain values.

#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace riasmc {

/// A settings value: bool, integer, real number or text.
using SettingValue = std::variant<bool, long long, double, std::string>;
using Settings = std::map<std::string, SettingValue>;

/// One entry of a settings schema, enough for a GUI to build a form and for the command line
/// to validate a value.
struct SettingSpec
{
    enum class Type
    {
        Bool,
        Int,
        Double,
        String,
        Choice
    };
    std::string key;   ///< e.g. "port", "baud"
    std::string label; ///< human label
    Type type = Type::String;
    SettingValue defaultValue;
    double min = 0.0; ///< Int/Double: valid range (inclusive) when hasRange
    double max = 0.0;
    bool hasRange = false;
    bool minOpen = false, maxOpen = false; ///< the bound itself is refused (a plant row's)
    std::vector<std::string> choices;      ///< Choice: the allowed strings
    std::string unit;
    std::string help;
    /// Optional check of a value of the right type and range (e.g. "not empty", "an IPv4
    /// address"): returns "" when valid, else why not ("expected ..."). validateSettings() runs it,
    /// so such values are refused before anything runs, as invalid input.
    std::function<std::string(const SettingValue &)> check;
};

/// One schema entry in a single expression (a backend's DeviceInfo::settings, a plant's
/// schema): the one builder of SettingSpec.
SettingSpec makeSetting(std::string key, std::string label, SettingSpec::Type type,
                        SettingValue defaultValue, std::string unit, std::string help,
                        double min = 0.0, double max = 0.0, bool hasRange = false,
                        std::vector<std::string> choices = {});
/// The same with a check (SettingSpec::check).
SettingSpec withCheck(SettingSpec spec, std::function<std::string(const SettingValue &)> check);

} // namespace riasmc
