#pragma once
// Renders the standard plots of a run to a PNG: y with y*, u with its limits, every theta
// component, sigma with |e|, zeta with e. Axis labels carry units. QPainter on a QImage,
// so it works headless (offscreen platform) and needs no widgets.
//
// Threading: any thread with a Q(Gui)Application present (fonts).

#include "core/sample.h"

#include <QString>
#include <vector>

namespace riasmc::app {

struct PlotInfo
{
    QString title;
    QString timeUnit = QStringLiteral("s");
    QString outputUnit; ///< of y
    QString inputUnit;  ///< of u
    double uMin = -1e300, uMax = 1e300;
    int width = 1400;
    int height = 1800;
};

/// Writes the PNG; false with a message on failure.
bool renderRunPlot(const std::vector<Sample> &samples, const PlotInfo &info, const QString &path,
                   QString *error);

} // namespace riasmc::app
