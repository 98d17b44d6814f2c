#pragma once
// Simulated plants from the "plant" section of a preset (JSON), with every key checked:
// an unknown key or a value out of range is refused with a message naming plant.KEY, the
// value and what is valid.
//
//   type            "paper-section5" | "sma"
//   noise_std       noise standard deviation (Section V: w(k); SMA: potentiometer, m)
//   seed            noise seed
//   sample_period_s the sample period (Section V: its time unit; SMA default 0.005)
//   SMA only: load_kg, convection, ambient_c, diameter_m, length_m, substeps, quant_bits,
//             initial_temperature_c, load_events [[t, dkg], ..], force_pulses
//             [[t, duration, force_N, sign], ..], lateral {start, end, std_m, ...}
//
// Threading: GUI / CLI thread (allocates).

#include "core/plant.h"

#include <QJsonObject>
#include <QString>
#include <memory>

namespace riasmc::sim {

/// Checks the section; returns an empty string when valid, else the message. A warning
/// (e.g. a load above the recommended stress) goes to *warning.
QString validatePlantJson(const QJsonObject &plant, QString *warning = nullptr);
/// The plant; nullptr with *error set when the section is invalid.
std::unique_ptr<Plant> makePlant(const QJsonObject &plant, QString *error);
/// Plant types this build provides.
QStringList plantTypes();

} // namespace riasmc::sim
