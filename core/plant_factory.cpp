#include "core/plant_factory.h"

#include "core/section5_plant.h"

#include <cmath>
#include <sstream>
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
    const Section5Params &p = config.section5;
    auto bad = [](const char *key, double v, const char *valid) {
        std::ostringstream s;
        s.precision(6);
        s << "plant." << key << " = " << v << " is invalid: valid is " << valid;
        return s.str();
    };
    if (!(std::isfinite(p.noiseStd) && p.noiseStd >= 0.0 && p.noiseStd <= 1e6))
        return bad("noise_std", p.noiseStd, "a number >= 0 and <= 1e+06");
    if (!(std::isfinite(p.samplePeriod) && p.samplePeriod > 0.0 && p.samplePeriod <= 3600.0))
        return bad("sample_period_s", p.samplePeriod, "a number > 0 and <= 3600");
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
