#pragma once
// The typed plant factory: a simulated plant from its type and that type's parameters, with
// no text in between. The "plant" section of a preset is read into a PlantConfig once
// (app/plant_json.h); the run configuration, identify and the sim backend all work
// on the typed value.
//
// Threading: plain value type and functions; makePlant() allocates (not on the loop).

#include "core/plant.h"
#include "core/sma_plant.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace riasmc {

/// The paper's Section V plant (core/section5_plant.h).
struct Section5Params
{
    double noiseStd = 0.05;    ///< w(k) standard deviation
    std::uint64_t seed = 1;    ///< noise seed
    double samplePeriod = 1.0; ///< s; scales time only (pacing)
};

struct PlantConfig
{
    enum class Type
    {
        Section5, ///< "paper-section5"
        Sma       ///< "sma"
    };
    Type type = Type::Section5;
    Section5Params section5; ///< when type == Section5
    SmaParams sma;           ///< when type == Sma
};

/// The preset names of the plant types, in PlantConfig::Type order.
const std::vector<std::string> &plantTypeNames();
const char *plantTypeName(PlantConfig::Type type);
/// The type of a preset name; nullopt for an unknown name.
std::optional<PlantConfig::Type> plantTypeFromName(const std::string &name);

/// The refusal (naming plant.KEY, the value and what is valid: the rows of the plant's table,
/// core/plant_table.h, then its checks across rows) or nullopt; a warning that does not refuse (an
/// SMA load above the recommended stress) goes to *warning.
std::optional<std::string> validatePlantConfig(const PlantConfig &config, std::string *warning);

/// The plant. Throws std::invalid_argument with validatePlantConfig()'s message when invalid.
std::unique_ptr<Plant> makePlant(const PlantConfig &config);

} // namespace riasmc
