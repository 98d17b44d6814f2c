#include "core/plant_table.h"

#include <cmath>

namespace riasmc {

namespace {

/// The noise seed: an integer that a JSON number holds exactly (< 2^53).
template <class P> ParamSpec &seedRow(ParamTableOf<P> &t)
{
    return t
        .row(
            "seed", "Noise seed", ParamKind::Int,
            [](const P &p, ParamValues &v) { v.append(static_cast<double>(p.seed)); },
            [](P &p, const double *x, int n) {
                if (n > 0 && x[0] >= 0.0 && x[0] <= 9e15)
                    p.seed = static_cast<std::uint64_t>(x[0]);
            })
        .range(0, 9e15)
        .helpText("seed of the noise and the disturbances: the same seed gives the same run");
}

ParamTableOf<SmaParams> *buildSmaTable()
{
    using P = SmaParams;
    auto *t = new ParamTableOf<P>("sma", P{}, smaModelCheck, "plant.");
    // What a user sets for a run (the form shows these first).
    t->number("load_kg", "Load", &P::loadKg)
        .range(0.0, 20.0, true)
        .inUnit("kg")
        .helpText("the hanging mass at the start (the scenario's load events add to it); "
                  "above 172 MPa in the wire it warns");
    t->number("convection", "Convection h", &P::convection)
        .range(0.0, 1e4, true)
        .inUnit("W/(m²K)")
        .helpText("heat transfer coefficient of the wire to the air (still air: 30 .. 65)");
    t->number("ambient_c", "Ambient", &P::ambientTemperature)
        .range(-50.0, 60.0)
        .inUnit("°C")
        .helpText("air temperature")
        .formerly("ambient_temperature");
    t->number("initial_temperature_c", "Initial temperature", &P::initialTemperature)
        .range(-50.0, 300.0)
        .inUnit("°C")
        .helpText("wire temperature at the start, on the heating branch")
        .formerly("initial_temperature");
    t->number("diameter_m", "Wire diameter", &P::diameter)
        .range(2e-5, 5e-3)
        .inUnit("m")
        .helpText("diameter of the SMA wire (drawn wire 20 µm .. rod 5 mm)")
        .formerly("diameter");
    t->number("length_m", "Wire length", &P::length)
        .range(0.01, 10.0)
        .inUnit("m")
        .helpText("length of the SMA wire, L0")
        .formerly("length");
    t->number("noise_std", "Sensor noise std", &P::noiseStd)
        .range(0.0, 0.01)
        .inUnit("m")
        .helpText("white noise of the potentiometer (0: none)");
    t->integer("quant_bits", "ADC bits", &P::quantBits)
        .range(0, 24)
        .helpText("quantisation of the sensor over its stroke (0: none)");
    t->number("sensor_filter_s", "Sensor filter", &P::sensorFilterTau)
        .range(0.0, 10.0)
        .inUnit("s")
        .helpText("first-order sensor filter time constant (0: none)")
        .formerly("sensor_filter_tau");
    seedRow(*t);
    t->number("sample_period_s", "Sample period", &P::samplePeriod)
        .range(0.0, 1.0, true)
        .inUnit("s")
        .helpText("the rig's sample period (200 Hz: 0.005 s)")
        .formerly("sample_period");
    t->integer("substeps", "Integration substeps", &P::substeps)
        .range(1, 1000)
        .helpText("RK4 substeps per sample (too few for the wire-mass mode is refused)");
    // The wire and the rig (Flexinol-type defaults).
    t->number("density", "Density", &P::density)
        .range(1000.0, 20000.0)
        .inUnit("kg/m³")
        .helpText("density of the wire (NiTi: 6450)");
    t->number("specific_heat", "Specific heat", &P::specificHeat)
        .range(100.0, 5000.0)
        .inUnit("J/(kg K)")
        .helpText("specific heat c_p of the wire");
    t->number("latent_heat", "Latent heat", &P::latentHeat)
        .range(0.0, 1e5)
        .inUnit("J/kg")
        .helpText("latent heat of the transformation (0: none)");
    t->number("resistance_per_m", "Resistance", &P::resistancePerMetre)
        .range(0.01, 1e4)
        .inUnit("Ω/m")
        .helpText("electrical resistance per metre of wire, R'")
        .formerly("resistance_per_metre");
    t->number("austenite_start_c", "A_s", &P::austeniteStart)
        .range(-100.0, 300.0)
        .inUnit("°C")
        .helpText("stress-free austenite start temperature")
        .formerly("austenite_start");
    t->number("austenite_finish_c", "A_f", &P::austeniteFinish)
        .range(-100.0, 300.0)
        .inUnit("°C")
        .helpText("stress-free austenite finish temperature (above A_s)")
        .formerly("austenite_finish");
    t->number("martensite_start_c", "M_s", &P::martensiteStart)
        .range(-100.0, 300.0)
        .inUnit("°C")
        .helpText("stress-free martensite start temperature (above M_f)")
        .formerly("martensite_start");
    t->number("martensite_finish_c", "M_f", &P::martensiteFinish)
        .range(-100.0, 300.0)
        .inUnit("°C")
        .helpText("stress-free martensite finish temperature")
        .formerly("martensite_finish");
    t->number("stress_coeff_austenite", "C_A", &P::stressCoeffAustenite)
        .range(1e5, 1e9)
        .inUnit("Pa/K")
        .helpText("stress influence on the austenite temperatures (NiTi: about 10 MPa/K)");
    t->number("stress_coeff_martensite", "C_M", &P::stressCoeffMartensite)
        .range(1e5, 1e9)
        .inUnit("Pa/K")
        .helpText("stress influence on the martensite temperatures");
    t->number("young_austenite", "E_A", &P::youngAustenite)
        .range(1e9, 1e12)
        .inUnit("Pa")
        .helpText("Young's modulus of austenite");
    t->number("young_martensite", "E_M", &P::youngMartensite)
        .range(1e9, 1e12)
        .inUnit("Pa")
        .helpText("Young's modulus of martensite");
    t->number("max_strain", "Recoverable strain", &P::maxStrain)
        .range(0.0, 0.1)
        .helpText("recoverable transformation strain eps_L (NiTi: 0.04)");
    t->number("damping_ratio", "Damping ratio", &P::dampingRatio)
        .range(0.0, 10.0)
        .helpText("damping ratio of the wire-mass mode");
    t->number("gravity", "Gravity", &P::gravity)
        .range(0.0, 100.0, true)
        .inUnit("m/s²")
        .helpText("acceleration of gravity");
    t->number("stress_filter_s", "Stress filter", &P::stressFilterTau)
        .range(0.0, 1e4)
        .inUnit("s")
        .helpText("low-pass of the stress that shifts the transformation temperatures "
                  "(0: the static load stress)")
        .formerly("stress_filter_tau");
    t->number("max_current", "Model current limit", &P::maxCurrent)
        .range(0.0, 100.0, true)
        .inUnit("A")
        .helpText("the model clamps its input current to 0 .. this");
    t->number("driver_max_current", "Driver current", &P::driverMaxCurrent)
        .range(0.0, 100.0, true)
        .inUnit("A")
        .helpText("the current driver's range 0 .. this, the controller's output range "
                  "(up to the model's limit)");
    t->number("sensor_stroke_m", "Sensor stroke", &P::sensorStroke)
        .range(0.0, 1.0, true)
        .inUnit("m")
        .helpText("range of the potentiometer")
        .formerly("sensor_stroke");
    t->number("sensor_offset_m", "Sensor range start", &P::sensorOffset)
        .range(-1.0, 1.0)
        .inUnit("m")
        .helpText("lower end of the potentiometer's range relative to x = 0")
        .formerly("sensor_offset");
    t->number("sensor_zero_m", "Sensor zero", &P::sensorZero)
        .range(-1.0, 1.0)
        .inUnit("m")
        .helpText("the sensor's reading at x = 0 (a rig's potentiometer zero; calibrate fits it)");
    return t;
}

std::optional<ParamError> section5Check(const Section5Params &)
{
    return std::nullopt;
}

ParamTableOf<Section5Params> *buildSection5Table()
{
    using P = Section5Params;
    auto *t = new ParamTableOf<P>("paper-section5", P{}, section5Check, "plant.");
    t->number("noise_std", "Noise std", &P::noiseStd)
        .range(0.0, 10.0)
        .helpText("standard deviation of the output noise w(k) (the paper: 0.05)");
    seedRow(*t);
    t->number("sample_period_s", "Sample period", &P::samplePeriod)
        .range(0.0, 3600.0, true)
        .inUnit("s")
        .helpText("the time unit of the benchmark (one sample); scales time only")
        .formerly("sample_period");
    return t;
}

std::string cell(std::string text)
{
    std::string out;
    for (char c : text)
        out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

} // namespace

const ParamTableOf<SmaParams> &smaParamTable()
{
    static const ParamTableOf<SmaParams> *table = buildSmaTable();
    return *table;
}

const ParamTableOf<Section5Params> &section5ParamTable()
{
    static const ParamTableOf<Section5Params> *table = buildSection5Table();
    return *table;
}

const ParamTable &plantParamTable(PlantConfig::Type type)
{
    if (type == PlantConfig::Type::Sma)
        return smaParamTable();
    return section5ParamTable();
}

ParamValues plantValues(const PlantConfig &config)
{
    if (config.type == PlantConfig::Type::Sma)
        return smaParamTable().values(config.sma);
    return section5ParamTable().values(config.section5);
}

PlantConfig withPlantValues(PlantConfig config, const ParamValues &values)
{
    if (config.type == PlantConfig::Type::Sma)
        smaParamTable().apply(values, config.sma);
    else
        section5ParamTable().apply(values, config.section5);
    return config;
}

std::vector<std::string> plantScheduleKeys(PlantConfig::Type type)
{
    if (type == PlantConfig::Type::Sma)
        return {"load_events", "force_pulses", "lateral"};
    return {};
}

std::string plantTableMarkdown(const ParamTable &table)
{
    const ParamValues d = table.defaults();
    std::string out = "| key | label | valid | unit | default | meaning |\n"
                      "|---|---|---|---|---|---|\n";
    for (int i = 0; i < table.size(); ++i) {
        const ParamSpec &s = table.spec(i);
        std::string meaning = s.help;
        if (!s.formerKeys.empty()) {
            meaning += " (formerly ";
            for (std::size_t k = 0; k < s.formerKeys.size(); ++k)
                meaning += (k ? ", `" : "`") + s.formerKeys[k] + "`";
            meaning += ")";
        }
        out += "| `" + table.prefix() + s.key + "` | " + cell(s.label) + " | " +
               cell(s.validRange()) + " | " + (s.unit.empty() ? "–" : cell(s.unit)) + " | " +
               table.text(d, i) + " | " + cell(meaning) + " |\n";
    }
    return out;
}

} // namespace riasmc
