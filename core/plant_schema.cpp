#include "core/plant_schema.h"

#include "core/plant_table.h"

namespace riasmc {

std::vector<std::string> plantSchemaTypes()
{
    return plantTypeNames();
}

std::vector<SettingSpec> settingSpecsOf(const ParamTable &table)
{
    std::vector<SettingSpec> out;
    const ParamValues d = table.defaults();
    for (int i = 0; i < table.size(); ++i) {
        const ParamSpec &row = table.spec(i);
        const bool integer = row.kind == ParamKind::Int;
        SettingSpec s = makeSetting(
            row.key, row.label, integer ? SettingSpec::Type::Int : SettingSpec::Type::Double,
            integer ? SettingValue(static_cast<long long>(d.number(i))) : SettingValue(d.number(i)),
            row.unit, row.help, row.lo, row.hi, true);
        s.minOpen = row.loOpen;
        s.maxOpen = row.hiOpen;
        out.push_back(std::move(s));
    }
    return out;
}

std::vector<SettingSpec> plantSettingSpecs(const std::string &type)
{
    const std::optional<PlantConfig::Type> t = plantTypeFromName(type);
    if (!t)
        return {};
    const SettingSpec typeSpec = makeSetting(
        "type", "Plant", SettingSpec::Type::Choice, std::string("paper-section5"), "",
        "paper-section5: the paper's Section V benchmark plant; sma: the simulated SMA wire rig "
        "(docs/plant-models.md)",
        0.0, 0.0, false, plantSchemaTypes());
    std::vector<SettingSpec> out{typeSpec};
    for (SettingSpec &s : settingSpecsOf(plantParamTable(*t)))
        out.push_back(std::move(s));
    return out;
}

std::vector<std::string> plantScheduleKeys(const std::string &type)
{
    const std::optional<PlantConfig::Type> t = plantTypeFromName(type);
    return t ? plantScheduleKeys(*t) : std::vector<std::string>{};
}

} // namespace riasmc
