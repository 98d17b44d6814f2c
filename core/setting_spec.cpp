#include "core/setting_spec.h"

namespace riasmc {

SettingSpec makeSetting(std::string key, std::string label, SettingSpec::Type type,
                        SettingValue defaultValue, std::string unit, std::string help, double min,
                        double max, bool hasRange, std::vector<std::string> choices)
{
    SettingSpec s;
    s.key = std::move(key);
    s.label = std::move(label);
    s.type = type;
    s.defaultValue = std::move(defaultValue);
    s.unit = std::move(unit);
    s.help = std::move(help);
    s.min = min;
    s.max = max;
    s.hasRange = hasRange;
    s.choices = std::move(choices);
    return s;
}

SettingSpec withCheck(SettingSpec spec, std::function<std::string(const SettingValue &)> check)
{
    spec.check = std::move(check);
    return spec;
}

} // namespace riasmc
