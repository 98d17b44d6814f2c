#include "core/plant_factory.h"

#include "core/plant_table.h"
#include "core/section5_plant.h"

#include <stdexcept>

namespace riasmc {

const std::vector<std::string> &plantTypeNames()
{
    static const std::vector<std::string> names{"paper-section5", "sma"};
    return names;
}

const char *plantTypeName(PlantConfig::Type type)
{
    return plantTypeNames()[static_cast<std::size_t>(type)].c_str();
}

std::optional<PlantConfig::Type> plantTypeFromName(const std::string &name)
{
    const std::vector<std::string> &names = plantTypeNames();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name)
            return static_cast<PlantConfig::Type>(i);
    return std::nullopt;
}

std::optional<std::string> validatePlantConfig(const PlantConfig &config, std::string *warning)
{
    if (config.type == PlantConfig::Type::Sma)
        return validateSmaParams(config.sma, warning);
    if (warning)
        warning->clear();
    if (auto e = section5ParamTable().validateParams(config.section5))
        return e->message(section5ParamTable().prefix());
    return std::nullopt;
}

std::unique_ptr<Plant> makePlant(const PlantConfig &config)
{
    if (auto error = validatePlantConfig(config, nullptr))
        throw std::invalid_argument(*error);
    if (config.type == PlantConfig::Type::Sma)
        return std::make_unique<SmaPlant>(config.sma);
    const Section5Params &p = config.section5;
    return std::make_unique<Section5Plant>(p.noiseStd, p.seed, p.samplePeriod);
}

} // namespace riasmc
