#pragma once
// The "plant" section of a preset (JSON) read into the typed plant configuration
// (core/plant_factory.h), with every key checked: an unknown key or a value out of range is
// refused with a message naming plant.KEY, the value and what is valid. The one reader of
// the section: the run configuration (app/run_config.cpp) and identify go through it; the
// typed value then goes to the sim backend (Device::configure(settings, plant)), which
// builds the plant with core's makePlant().
//
//   type            "paper-section5" | "sma"
//   noise_std       noise standard deviation (Section V: w(k); SMA: potentiometer, m)
//   seed            noise seed
//   sample_period_s the sample period (Section V: its time unit; SMA default 0.005)
//   SMA only: load_kg, convection, ambient_c, diameter_m, length_m, substeps, quant_bits,
//             initial_temperature_c, sensor_filter_s, load_events [[t, dkg], ..],
//             force_pulses [[t, duration, force_N, sign], ..], lateral {start, end, std_m, ...}
//
// Threading: any thread (plain function; allocates).

#include "core/plant_factory.h"

#include <QJsonObject>
#include <QString>
#include <optional>

namespace riasmc::sim {

/// The typed configuration; nullopt with *error set when the section is refused. A warning
/// that does not refuse (e.g. a load above the recommended stress) goes to *warning.
std::optional<PlantConfig> readPlantSection(const QJsonObject &plant, QString *error,
                                            QString *warning = nullptr);

} // namespace riasmc::sim
