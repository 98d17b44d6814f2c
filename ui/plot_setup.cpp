#include "ui/plot_setup.h"

#include "app/runner.h"
#include "devices/plugin_loader.h"

#include <QCoreApplication>
#include <cmath>

namespace riasmc::ui {

PlotSetup plotSetupFor(const app::RunConfig &config, const dev::DeviceInfo &info,
                       double samplePeriod)
{
    PlotSetup setup;
    setup.timeUnit = app::timeUnitFor(config, samplePeriod) == QLatin1String("s")
                         ? QStringLiteral("s")
                         : QCoreApplication::translate("riasmc::ui::MainWindow", "samples");
    setup.yName = QString::fromStdString(info.yName);
    setup.yUnit = QString::fromStdString(info.yUnit);
    setup.uName = QString::fromStdString(info.uName);
    setup.uUnit = QString::fromStdString(info.uUnit);
    // The limits in force: the controller's own (each has u_min, u_max) where finite, else
    // the device's range.
    double lo = config.riasmc.uMin, hi = config.riasmc.uMax;
    if (config.controllerType == QLatin1String("pid")) {
        lo = config.pid.uMin;
        hi = config.pid.uMax;
    } else if (config.controllerType == QLatin1String("flc")) {
        lo = config.flc.currentMin;
        hi = config.flc.currentMax;
    }
    setup.uMin = std::isfinite(lo) ? lo : info.uRange.min;
    setup.uMax = std::isfinite(hi) ? hi : info.uRange.max;
    setup.nb = config.riasmc.nb;
    setup.na = config.riasmc.na;
    setup.samplePeriod = samplePeriod;
    return setup;
}

std::optional<PlotSetup> previewPlotSetup(const app::RunConfig &config)
{
    const dev::DeviceFactory *f = app::pluginRegistry().factory(config.deviceType);
    if (!f)
        return std::nullopt;
    dev::DeviceInfo info = f->describe();
    if (info.simulatesPlant) { // the plant's units and range
        std::unique_ptr<dev::Device> d = f->create();
        if (d && app::configureDevice(*d, config).ok)
            info = d->info();
    }
    const double ts = !info.samplePeriods.empty() ? info.samplePeriods.front() : 0.005;
    return plotSetupFor(config, info, ts);
}

void inputLimitsApplied(const ParamTable &table, const ParamValues &values,
                        const dev::DeviceInfo &info, double &lo, double &hi)
{
    const int rowMin = table.find("u_min"), rowMax = table.find("u_max");
    if (rowMin >= 0) {
        const double v = values.number(rowMin);
        lo = std::isfinite(v) ? v : info.uRange.min;
    }
    if (rowMax >= 0) {
        const double v = values.number(rowMax);
        hi = std::isfinite(v) ? v : info.uRange.max;
    }
}

bool sameSetup(const PlotSetup &a, const PlotSetup &b)
{
    return a.timeUnit == b.timeUnit && a.yName == b.yName && a.yUnit == b.yUnit &&
           a.uName == b.uName && a.uUnit == b.uUnit && a.uMin == b.uMin && a.uMax == b.uMax &&
           a.nb == b.nb && a.na == b.na && a.samplePeriod == b.samplePeriod;
}

} // namespace riasmc::ui
