#include "core/plant_schema.h"

#include "core/plant_factory.h"
#include "core/sma_plant.h"

namespace riasmc {

namespace {

/// A real number in [lo, hi].
SettingSpec real(const char *key, const char *label, double def, double lo, double hi,
                 const char *unit, const char *help)
{
    return makeSetting(key, label, SettingSpec::Type::Double, def, unit, help, lo, hi, true);
}

/// An integer in lo..hi, without a unit.
SettingSpec integer(const char *key, const char *label, long long def, double lo, double hi,
                    const char *help)
{
    return makeSetting(key, label, SettingSpec::Type::Int, def, "", help, lo, hi, true);
}

// A bound the factory takes as open (> lo): the smallest value the form offers.
constexpr double kAboveZero = 1e-6;

} // namespace

std::vector<std::string> plantSchemaTypes()
{
    return plantTypeNames();
}

std::vector<SettingSpec> plantSettingSpecs(const std::string &type)
{
    const std::vector<std::string> types = plantSchemaTypes();
    bool known = false;
    for (const std::string &t : types)
        known = known || t == type;
    if (!known)
        return {};
    const SettingSpec typeSpec = makeSetting(
        "type", "Plant", SettingSpec::Type::Choice, std::string("paper-section5"), "",
        "paper-section5: the paper's Section V benchmark plant; sma: the simulated SMA wire rig "
        "(docs/plant-models.md)",
        0.0, 0.0, false, types);
    std::vector<SettingSpec> out{typeSpec};
    const SettingSpec seed =
        integer("seed", "Noise seed", 1, 0, 2e9, "seed of the noise and the disturbances");
    if (type == "paper-section5") {
        out.push_back(real("noise_std", "Noise std", 0.05, 0.0, 1e6, "",
                           "standard deviation of the output noise w(k)"));
        out.push_back(seed);
        out.push_back(real("sample_period_s", "Sample period", 1.0, kAboveZero, 3600.0, "",
                           "the time unit of the benchmark (one sample)"));
        return out;
    }
    const SmaParams d;
    // Below 50 g the wire-mass mode needs more integration substeps than the default.
    out.push_back(real("load_kg", "Load", d.loadKg, 0.05, 20.0, "kg",
                       "the hanging mass at the start (the scenario's load events add to it)"));
    out.push_back(real("convection", "Convection h", d.convection, kAboveZero, 1e4, "W/(m²K)",
                       "heat transfer coefficient of the wire to the air (the rig: 30 .. 65)"));
    out.push_back(
        real("ambient_c", "Ambient", d.ambientTemperature, -50.0, 60.0, "°C", "air temperature"));
    out.push_back(real("initial_temperature_c", "Initial temperature", d.initialTemperature, -50.0,
                       300.0, "°C", "wire temperature at the start"));
    out.push_back(real("diameter_m", "Wire diameter", d.diameter, 5e-5, 1e-3, "m",
                       "diameter of the SMA wire"));
    out.push_back(
        real("length_m", "Wire length", d.length, 0.05, 10.0, "m", "length of the SMA wire, L0"));
    out.push_back(real("noise_std", "Sensor noise std", d.noiseStd, 0.0, 0.01, "m",
                       "white noise of the potentiometer"));
    out.push_back(integer("quant_bits", "ADC bits", d.quantBits, 0, 24,
                          "quantisation of the sensor over its stroke (0: none)"));
    out.push_back(real("sensor_filter_s", "Sensor filter", d.sensorFilterTau, 0.0, 10.0, "s",
                       "first-order sensor filter time constant (0: none)"));
    out.push_back(seed);
    out.push_back(real("sample_period_s", "Sample period", d.samplePeriod, 0.0005, 0.02, "s",
                       "the rig's sample period (200 Hz: 0.005 s)"));
    out.push_back(
        integer("substeps", "Integration substeps", d.substeps, 1, 100, "RK4 substeps per sample"));
    return out;
}

std::vector<std::string> plantScheduleKeys(const std::string &type)
{
    if (type == "sma")
        return {"load_events", "force_pulses", "lateral"};
    return {};
}

} // namespace riasmc
