#pragma once
// Renders the standard plots of a run to a PNG: y with y*, u with its limits, every theta
// component, sigma with |e|, zeta with e. Axis labels carry units. QPainter on a QImage,
// so it works headless (offscreen platform) and needs no widgets.
//
// Threading: any thread with a Q(Gui)Application present (fonts).

#include "core/minmax_history.h"
#include "core/sample.h"

#include <QString>
#include <vector>

namespace riasmc::app {

struct PlotInfo
{
    QString title;
    QString timeUnit = QStringLiteral("s");
    QString yUnit; ///< of y
    QString uUnit; ///< of u
    double uMin = -1e300, uMax = 1e300;
    int width = 1400;
    int height = 1800;
};

/// Writes the PNG of every sample, or of an envelope (envelopeOf()) with absError, its |e|
/// envelope (absErrorEnvelopeOf(): e holds |e|); false with a message on failure.
bool renderRunPlot(const std::vector<Sample> &samples, const PlotInfo &info, const QString &path,
                   QString *error, const std::vector<Sample> *absError = nullptr);
/// The PNG of a run's bounded plot history (RunResult::plot).
bool renderRunPlot(const SampleHistory &history, const PlotInfo &info, const QString &path,
                   QString *error);

} // namespace riasmc::app
