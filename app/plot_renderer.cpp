#include "app/plot_renderer.h"

#include "app/plot_common.h"

#include <cmath>

namespace riasmc::app {

bool renderRunPlot(const std::vector<Sample> &samples, const PlotInfo &info, const QString &path,
                   QString *error)
{
    if (samples.empty()) {
        if (error)
            *error = QStringLiteral("no samples to plot");
        return false;
    }
    const QString yu = info.outputUnit.isEmpty()
                           ? QString()
                           : QStringLiteral(" [") + info.outputUnit + QLatin1Char(']');
    const QString uu = info.inputUnit.isEmpty()
                           ? QString()
                           : QStringLiteral(" [") + info.inputUnit + QLatin1Char(']');
    const std::vector<QColor> &palette = plotPalette();
    const QColor &blue = palette[0], &orange = palette[1], &green = palette[2], &red = palette[3],
                 &grey = palette[7];

    std::vector<PlotPanel> panels;
    panels.push_back({QStringLiteral("Output y and reference y*"),
                      QStringLiteral("y") + yu,
                      {{QStringLiteral("y*"), grey, [](const Sample &s) { return s.yRef; }, true},
                       {QStringLiteral("y"), blue, [](const Sample &s) { return s.y; }}},
                      {}});
    PlotPanel input{QStringLiteral("Applied input u"),
                    QStringLiteral("u") + uu,
                    {{QStringLiteral("u"), orange, [](const Sample &s) { return s.u; }}},
                    {}};
    if (info.uMin > -1e299)
        input.hLines.push_back({info.uMin, QStringLiteral("u_min")});
    if (info.uMax < 1e299)
        input.hLines.push_back({info.uMax, QStringLiteral("u_max")});
    panels.push_back(input);

    const Sample &first = samples.front();
    if (first.nb + first.na > 0) {
        PlotPanel theta{QStringLiteral("Estimated parameters θ = [b1..bnb, a1..ana]"),
                        QStringLiteral("θ estimate"),
                        {},
                        {}};
        for (int i = 0; i < first.nb + first.na; ++i) {
            const QString name = i < first.nb ? QStringLiteral("b%1").arg(i + 1)
                                              : QStringLiteral("a%1").arg(i - first.nb + 1);
            theta.series.push_back(
                {name, palette[i % 8], [i](const Sample &s) { return s.theta[i]; }});
        }
        panels.push_back(theta);
        panels.push_back(
            {QStringLiteral("Estimated bound σ and model error |e|"),
             QStringLiteral("σ, |e|") + yu,
             {{QStringLiteral("|e|"), grey, [](const Sample &s) { return std::abs(s.e); }},
              {QStringLiteral("σ estimate"), red, [](const Sample &s) { return s.sigmaHat; }}},
             {}});
        panels.push_back(
            {QStringLiteral("Estimated unmodeled dynamics ζ and model error e"),
             QStringLiteral("ζ, e") + yu,
             {{QStringLiteral("e"), grey, [](const Sample &s) { return s.e; }},
              {QStringLiteral("ζ estimate"), green, [](const Sample &s) { return s.zetaHat; }}},
             {}});
    }

    const double t0 = samples.front().t;
    const double t1 = samples.back().t;
    return renderPlotPanels(panels, samples, t0, t1, info.title, info.timeUnit, info.width,
                            info.height, path, error);
}

} // namespace riasmc::app
