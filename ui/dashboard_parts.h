#pragma once
// The dashboard's own helpers, shared by its files (dashboard.cpp: the plots, their window and
// alignment; dashboard_overlays.cpp: overlaid runs; dashboard_readout.cpp: the read-out and the
// PNG): the trace colours and the number format of the read-out. Not for use outside them.
#include "ui/plot_view.h"

#include <QChart>
#include <QColor>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QString>
#include <cmath>
#include <cstddef>

namespace riasmc::ui::dashboard_parts {

// Tableau palette: blue, orange, green, red, purple, brown, pink, grey, olive, cyan.
inline const QColor kPalette[] = {
    QColor(31, 119, 180),  QColor(255, 127, 14), QColor(44, 160, 44),   QColor(214, 39, 40),
    QColor(148, 103, 189), QColor(140, 86, 75),  QColor(227, 119, 194), QColor(127, 127, 127),
    QColor(188, 189, 34),  QColor(23, 190, 207)};

inline QColor paletteColor(int i)
{
    return kPalette[static_cast<std::size_t>(i) % (sizeof kPalette / sizeof kPalette[0])];
}

inline QColor faded(QColor c)
{
    c.setAlpha(150);
    return c.lighter(115);
}

inline void hideFromLegend(PlotView *plot, QLineSeries *series)
{
    for (QLegendMarker *m : plot->chart()->legend()->markers(series))
        m->setVisible(false);
}

inline QString number(double v)
{
    if (!std::isfinite(v))
        return QStringLiteral("–");
    return QString::number(v, 'g', 4);
}

} // namespace riasmc::ui::dashboard_parts
