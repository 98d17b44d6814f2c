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
    const bool riasmc = config.controllerType.startsWith(QLatin1String("riasmc"));
    setup.uMin = riasmc && std::isfinite(config.riasmc.uMin) ? config.riasmc.uMin : info.uRange.min;
    setup.uMax = riasmc && std::isfinite(config.riasmc.uMax) ? config.riasmc.uMax : info.uRange.max;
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

bool sameSetup(const PlotSetup &a, const PlotSetup &b)
{
    return a.timeUnit == b.timeUnit && a.yName == b.yName && a.yUnit == b.yUnit &&
           a.uName == b.uName && a.uUnit == b.uUnit && a.uMin == b.uMin && a.uMax == b.uMax &&
           a.nb == b.nb && a.na == b.na && a.samplePeriod == b.samplePeriod;
}

} // namespace riasmc::ui
