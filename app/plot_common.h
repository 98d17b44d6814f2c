#pragma once
// Shared pieces of the PNG renderers (plot_renderer.cpp: the plots of one run; compare.cpp:
// the overlays of several runs): a panel of time series with grid, 1-2-5 ticks, axis labels
// and a legend, drawn with QPainter (headless: no widgets).
//
// Threading: any thread with a Q(Gui)Application present (fonts).

#include "core/sample.h"

#include <QColor>
#include <QImage>
#include <QRectF>
#include <QString>
#include <functional>
#include <utility>
#include <vector>

class QPainter;

namespace riasmc::app {

/// One curve: value(sample) over the samples it points to.
struct PlotSeries
{
    QString name;
    QColor color;
    std::function<double(const Sample &)> value;
    bool dashed = false;
    const std::vector<Sample> *samples = nullptr; ///< null: the panel's samples
};

struct PlotPanel
{
    QString title;
    QString yLabel;
    std::vector<PlotSeries> series;
    std::vector<std::pair<double, QString>> hLines; ///< limits, drawn dashed
    double weight = 1.0; ///< share of the page height relative to the other panels (> 0)
};

/// The tableau palette (blue, orange, green, red, purple, brown, pink, grey).
const std::vector<QColor> &plotPalette();

/// 1-2-5 tick step for a span, aiming at about `target` ticks.
double niceStep(double span, int target);
/// Tick text with as many decimals as the step needs.
QString tickText(double v, double step);

/// Draws a panel in `area` over t0..t1; series without their own samples use `samples`.
void drawPlotPanel(QPainter &p, const QRectF &area, const PlotPanel &panel,
                   const std::vector<Sample> &samples, double t0, double t1,
                   const QString &timeLabel);

/// Writes the image as a PNG through the one output writer (writeOutputFile: a temporary file
/// renamed at the end, never replacing what is not a regular file). False with the reason.
bool savePng(const QImage &image, const QString &path, QString *error);

/// Renders the panels stacked vertically under a title into a width x height PNG, each panel
/// as tall as its weight's share.
/// t1 <= t0 is widened to t0 + 1. False with a message when the file cannot be written.
bool renderPlotPanels(const std::vector<PlotPanel> &panels, const std::vector<Sample> &samples,
                      double t0, double t1, const QString &title, const QString &timeUnit,
                      int width, int height, const QString &path, QString *error);

} // namespace riasmc::app
