// The dashboard's overlaid runs: their traces (dash-dotted, in their own colours), the key
// above the plots, their event markers, removed by group or all at once.
#include "ui/dashboard.h"
#include "ui/dashboard_parts.h"

#include <QChart>
#include <QCheckBox>
#include <QLabel>
#include <QLegend>
#include <QLineSeries>
#include <algorithm>

namespace riasmc::ui {

using namespace dashboard_parts;

void Dashboard::addOverlayTraces(const SeriesStore *store, const QString &name, int n)
{
    using C = SeriesStore::Channel;
    // y, y* and u of the old run in full colour (dash-dotted, y* dotted), the rest faded.
    const QColor strong = paletteColor(6 + n);
    const QColor c = faded(strong);
    const QString tag = QStringLiteral(" (") + overlayTag(n, name) + QLatin1Char(')');
    // Legend entries the plots have room for at 1024x700: the old run's y* (dotted, in its
    // y's colour) and θ̂ (dotted, in the live θ̂'s colours) draw without an entry of their own.
    hideFromLegend(m_yPlot, m_yPlot->addTrace(store, C::YRef, tr("y*") + tag, strong, m_scale,
                                              false, Qt::DotLine, true));
    m_yPlot->addTrace(store, C::Y, tr("y") + tag, strong, m_scale, false, Qt::DashDotLine, true);
    m_uPlot->addTrace(store, C::U, tr("u") + tag, strong, 1.0, false, Qt::DashDotLine, true);
    for (int i = 0; i < store->nb() + store->na(); ++i) {
        const bool b = i < store->nb();
        QLineSeries *theta =
            m_thetaPlot->addTrace(store, C::Theta + i,
                                  (b ? QStringLiteral("b̂%1") : QStringLiteral("â%1"))
                                          .arg(b ? i + 1 : i - store->nb() + 1) +
                                      tag,
                                  faded(paletteColor(i)), b ? m_scale : 1.0, b, Qt::DotLine, true);
        hideFromLegend(m_thetaPlot, theta);
    }
    m_sigmaPlot->addTrace(store, C::SigmaHat, tr("σ̂") + tag, c, m_scale, false, Qt::DashDotLine,
                          true);
    m_zetaPlot->addTrace(store, C::ZetaHat, tr("ζ̂") + tag, c, m_scale, false, Qt::DashDotLine,
                         true);
    addSwitchTraces(store, tag, &c);
}

QString Dashboard::overlayTag(int index, const QString &name) const
{
    // One overlaid run by its name; more by number (the key above the plots names them):
    // names side by side do not fit a plot's legend at 1024x700 and Qt Charts elides them
    // to "y (tuned …" alike.
    return m_overlays.size() < 2 ? name : QString::number(index + 1);
}

void Dashboard::updateOverlayKey()
{
    const int n = static_cast<int>(m_overlays.size());
    m_overlayKey->setVisible(n > 0);
    if (n == 0) {
        m_overlayKey->clear();
        return;
    }
    // Each entry: a dash-dot swatch in the run's colour, its tag and (when tagged by number)
    // its name, cut in the middle to share the row's free width; the tooltip names them all.
    const QFontMetrics fm(m_overlayKey->font());
    const int free = width() - m_rawSwitchBox->geometry().right() - 16;
    const QString swatch = QStringLiteral("\u2501\u00b7 ");
    QStringList entries;
    QStringList full;
    int fixed = 0;
    for (int i = 0; i < n; ++i)
        fixed += fm.horizontalAdvance(swatch + overlayTag(i, m_overlays[i].name) + "    ");
    const int perName = std::max(3 * fm.averageCharWidth(), (free - fixed) / n);
    for (int i = 0; i < n; ++i) {
        const QString &name = m_overlays[static_cast<std::size_t>(i)].name;
        const QString tag = overlayTag(i, name);
        const bool numbered = n >= 2; // else the tag is the name itself
        QString entry = QStringLiteral("<span style=\"color:%1\">%2</span>%3")
                            .arg(paletteColor(6 + i).name(), swatch, tag.toHtmlEscaped());
        if (numbered)
            entry +=
                QLatin1Char(' ') + fm.elidedText(name, Qt::ElideMiddle, perName).toHtmlEscaped();
        entries << entry;
        full << (numbered ? tag + QStringLiteral(" = ") + name : name);
    }
    m_overlayKey->setText(entries.join(QStringLiteral("&nbsp;&nbsp; ")));
    m_overlayKey->setToolTip(
        tr("Overlaid runs (dash-dotted): %1").arg(full.join(QStringLiteral("; "))));
}

int Dashboard::addOverlay(const QString &name, std::unique_ptr<SeriesStore> store,
                          QList<PlotMarker> markers, const QString &group)
{
    m_overlays.push_back(Overlay{name, std::move(store), std::move(markers), group});
    const int n = static_cast<int>(m_overlays.size()) - 1;
    rebuildOverlayMarkers();
    if (n == 1)
        rebuildTraces(); // the first overlay's legend entries from its name to its number
    else
        addOverlayTraces(m_overlays.back().store.get(), name, n);
    updateOverlayKey();
    replot();
    return n;
}

void Dashboard::rebuildOverlayMarkers()
{
    // Each overlaid run's events in its colour, dotted, named by its number: first in the
    // list, so that the live run's newest markers are the ones kept when there are many.
    QList<PlotMarker> all;
    for (std::size_t i = 0; i < m_overlays.size(); ++i)
        for (PlotMarker m : m_overlays[i].markers) {
            m.overlay = true;
            m.color = paletteColor(6 + static_cast<int>(i));
            m.label = tr("%1 (overlay %2)").arg(m.label).arg(i + 1);
            all.append(m);
        }
    for (const PlotMarker &m : m_markers)
        if (!m.overlay)
            all.append(m);
    m_markers = all;
}

void Dashboard::removeOverlays(const QString &group)
{
    const auto gone = std::remove_if(m_overlays.begin(), m_overlays.end(),
                                     [&](const Overlay &o) { return o.group == group; });
    if (gone == m_overlays.end())
        return;
    m_overlays.erase(gone, m_overlays.end());
    rebuildTraces(); // the traces hold the stores: drawn again without the ones removed
    rebuildOverlayMarkers();
    updateOverlayKey();
    replot();
}

void Dashboard::clearOverlays()
{
    for (PlotView *p : m_plots)
        p->removeOverlayTraces();
    m_overlays.clear();
    m_markers.removeIf([](const PlotMarker &m) { return m.overlay; });
    updateOverlayKey();
}

int Dashboard::overlayMarkerCount() const
{
    return static_cast<int>(m_markers.size()) - markerCount();
}

QStringList Dashboard::overlayNames() const
{
    QStringList names;
    for (const Overlay &o : m_overlays)
        names << o.name;
    return names;
}

} // namespace riasmc::ui
