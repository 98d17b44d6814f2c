#include "app/plot_renderer.h"

#include "app/plot_common.h"

#include <cmath>

namespace riasmc::app {

bool renderRunPlot(const SampleHistory &history, const PlotInfo &info, const QString &path,
                   QString *error)
{
    const std::vector<Sample> absError = absErrorEnvelopeOf(history);
    return renderRunPlot(envelopeOf(history), info, path, error, &absError);
}

bool renderRunPlot(const std::vector<Sample> &samples, const PlotInfo &info, const QString &path,
                   QString *error, const std::vector<Sample> *absError)
{
    if (samples.empty()) {
        if (error)
            *error = QStringLiteral("no samples to plot");
        return false;
    }
    // An output in metres is shown in millimetres (and σ, e, ζ and b with it), as the GUI does.
    const bool metres = info.yUnit == QLatin1String("m");
    const double k = metres ? 1000.0 : 1.0;
    const QString outUnit = metres ? QStringLiteral("mm") : info.yUnit;
    const QString yu =
        outUnit.isEmpty() ? QString() : QStringLiteral(" [") + outUnit + QLatin1Char(']');
    const QString uu =
        info.uUnit.isEmpty() ? QString() : QStringLiteral(" [") + info.uUnit + QLatin1Char(']');
    QString bu;
    if (!outUnit.isEmpty() || !info.uUnit.isEmpty())
        bu = QStringLiteral(" [") + (outUnit.isEmpty() ? QStringLiteral("1") : outUnit) +
             (info.uUnit.isEmpty() ? QString() : QLatin1Char('/') + info.uUnit) + QLatin1Char(']');
    const std::vector<QColor> &palette = plotPalette();
    const QColor &blue = palette[0], &orange = palette[1], &green = palette[2], &red = palette[3],
                 &grey = palette[7];

    std::vector<PlotPanel> panels;
    panels.push_back(
        {QStringLiteral("Output y and reference y*"),
         QStringLiteral("y") + yu,
         {{QStringLiteral("y*"), grey, [k](const Sample &s) { return k * s.yRef; }, true},
          {QStringLiteral("y"), blue, [k](const Sample &s) { return k * s.y; }}},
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
        // b and a differ by orders of magnitude on a real plant: one panel each.
        PlotPanel b{QStringLiteral("Estimated parameters b1..bnb (numerator B)"),
                    QStringLiteral("b estimate") + bu,
                    {},
                    {}};
        for (int i = 0; i < first.nb; ++i)
            b.series.push_back({QStringLiteral("b%1").arg(i + 1), palette[i % 8],
                                [i, k](const Sample &s) { return k * s.theta[i]; }});
        PlotPanel a{QStringLiteral("Estimated parameters a1..ana (denominator A)"),
                    QStringLiteral("a estimate"),
                    {},
                    {}};
        for (int i = 0; i < first.na; ++i)
            a.series.push_back({QStringLiteral("a%1").arg(i + 1), palette[(first.nb + i) % 8],
                                [i, nb = first.nb](const Sample &s) { return s.theta[nb + i]; }});
        if (first.nb > 0)
            panels.push_back(b);
        if (first.na > 0)
            panels.push_back(a);
        // |e| of an envelope comes from its own envelope: |min e| is not the smallest |e|.
        PlotSeries absE{QStringLiteral("|e|"), grey,
                        [k](const Sample &s) { return k * std::abs(s.e); }};
        if (absError) {
            absE.value = [k](const Sample &s) { return k * s.e; }; // e holds |e| there
            absE.samples = absError;
        }
        panels.push_back(
            {QStringLiteral("Estimated bound σ and model error |e|"),
             QStringLiteral("σ, |e|") + yu,
             {absE,
              {QStringLiteral("σ estimate"), red, [k](const Sample &s) { return k * s.sigmaHat; }}},
             {}});
        panels.push_back({QStringLiteral("Estimated unmodeled dynamics ζ and model error e"),
                          QStringLiteral("ζ, e") + yu,
                          {{QStringLiteral("e"), grey, [k](const Sample &s) { return k * s.e; }},
                           {QStringLiteral("ζ estimate"), green,
                            [k](const Sample &s) { return k * s.zetaHat; }, true}},
                          {}});
    }

    const double t0 = samples.front().t;
    const double t1 = samples.back().t;
    return renderPlotPanels(panels, samples, t0, t1, info.title, info.timeUnit, info.width,
                            info.height, path, error);
}

} // namespace riasmc::app
