#pragma once
// What the dashboard's axes show for a run: names, units, the time unit (app::timeUnitFor),
// the output limits and the model orders, from a run configuration and its device.
//
// Threading: GUI thread only.

#include "app/run_config.h"
#include "core/param_table.h"
#include "devices/device.h"
#include "ui/dashboard.h"

#include <optional>

namespace riasmc::ui {

PlotSetup plotSetupFor(const app::RunConfig &config, const dev::DeviceInfo &info,
                       double samplePeriod);
/// Before any run: the backend's description, and for the simulated plant the plant itself
/// (configured here, nothing started). None when the backend is not found.
std::optional<PlotSetup> previewPlotSetup(const app::RunConfig &config);
/// The input limits once values are applied to a running controller of table: its u_min and
/// u_max where it has them (finite; else the device's range); lo, hi unchanged otherwise.
void inputLimitsApplied(const ParamTable &table, const ParamValues &values,
                        const dev::DeviceInfo &info, double &lo, double &hi);
bool sameSetup(const PlotSetup &a, const PlotSetup &b);

} // namespace riasmc::ui
