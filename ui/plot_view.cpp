#include "ui/plot_view.h"

#include "ui/axis_ticks.h"
#include "ui/min_max_decimation.h"

#include <QChart>
#include <QGraphicsLayout>
#include <QGraphicsLineItem>
#include <QGraphicsSimpleTextItem>
#include <QLegendMarker>
#include <QLineSeries>
#include <QPainter>
#include <QStyleOptionGraphicsItem>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>

namespace riasmc::ui {

namespace {

constexpr int kMaxMarkersShown = 64;

QFont smallFont(int pointSize, bool bold = false)
{
    QFont f;
    f.setPointSize(pointSize);
    f.setBold(bold);
    return f;
}

QValueAxis *makeAxis(const QString &title)
{
    auto *axis = new QValueAxis;
    axis->setTitleText(title);
    axis->setTitleFont(smallFont(9, true));
    axis->setLabelsFont(smallFont(8));
    axis->setLabelFormat(QStringLiteral("%.4g"));
    axis->setTickCount(5);
    axis->setMinorTickCount(0);
    return axis;
}

} // namespace

/// Draws the decimated traces in the plot area: one polyline per trace, mapped through the
/// current axis ranges at paint time (so a zoom or pan only needs a repaint). QLineSeries would
/// recompute a stroked hit-test outline of every point on each replace(), which costs more
/// than the drawing itself.
class PlotView::TraceLayer : public QGraphicsItem
{
public:
    TraceLayer(PlotView *view, QGraphicsItem *parent) : QGraphicsItem(parent), m_view(view)
    {
        setZValue(5);
        setAcceptedMouseButtons(Qt::NoButton);
    }
    QRectF boundingRect() const override { return m_area; }
    void setArea(const QRectF &area)
    {
        prepareGeometryChange();
        m_area = area;
    }
    void paint(QPainter *painter, const QStyleOptionGraphicsItem *, QWidget *) override
    {
        const QRectF area = m_area;
        if (area.width() <= 0 || area.height() <= 0)
            return;
        painter->save();
        painter->setClipRect(area);
        const double t0 = m_view->m_timeAxis->min(), t1 = m_view->m_timeAxis->max();
        const double sx = area.width() / std::max(1e-300, t1 - t0);
        for (const Trace &tr : m_view->m_traces) {
            if (!tr.visible || tr.points.size() < 1)
                continue;
            const QValueAxis *axis = tr.right ? m_view->m_rightAxis : m_view->m_valueAxis;
            const double lo = axis->min(), hi = axis->max();
            const double sy = area.height() / std::max(1e-300, hi - lo);
            m_pixels.resize(tr.points.size());
            double travel = 0.0; // vertical pixels the trace runs through
            for (qsizetype i = 0; i < tr.points.size(); ++i) {
                const QPointF &p = tr.points[i];
                // Clamped far outside the area: the clip cuts them, the rasteriser stays exact.
                const double x = std::clamp(area.left() + (p.x() - t0) * sx, -1e5, 1e5);
                const double y = std::clamp(area.bottom() - (p.y() - lo) * sy, -1e5, 1e5);
                if (i > 0)
                    travel += std::abs(y - m_pixels[i - 1].y());
                m_pixels[i] = QPointF(x, y);
            }
            // A wider trace (a bold y, u, theta) is the one-pixel polyline drawn twice, the
            // second time moved by the extra width down and right: a wide pen is outlined
            // and filled as a polygon, several times the cost of the cosmetic stroker's two
            // passes, for a line that looks the same.
            const double extra = std::clamp(tr.pen.widthF() - 1.0, 0.0, 2.0);
            QPen pen = tr.pen;
            if (extra > 0.0) {
                pen.setWidthF(1.0);
                pen.setCosmetic(true);
            }
            painter->setPen(pen);
            // A noisy trace (many points, each far from the last) is a band of vertical
            // strokes: antialiasing cannot be seen there, and it triples the cost of drawing.
            const bool noisy = m_pixels.size() > area.width() / 2 &&
                               travel > 3.0 * static_cast<double>(m_pixels.size());
            // The traces antialiased otherwise (the view itself is not: see the constructor).
            painter->setRenderHint(QPainter::Antialiasing, !noisy);
            for (int pass = 0; pass < (extra > 0.0 ? 2 : 1); ++pass) {
                if (pass == 1)
                    painter->translate(extra, extra);
                if (m_pixels.size() == 1)
                    painter->drawPoint(m_pixels[0]);
                else
                    painter->drawPolyline(m_pixels);
                if (pass == 1)
                    painter->translate(-extra, -extra);
            }
        }
        painter->restore();
    }

private:
    PlotView *m_view;
    QRectF m_area;
    QPolygonF m_pixels;
};

PlotView::PlotView(const QString &title, const QString &valueLabel, QWidget *parent)
    : QChartView(parent), m_lo(std::numeric_limits<double>::quiet_NaN()),
      m_hi(std::numeric_limits<double>::quiet_NaN()),
      m_cursorT(std::numeric_limits<double>::quiet_NaN())
{
    auto *c = new QChart;
    c->setAnimationOptions(QChart::NoAnimation);
    // The title is drawn over the chart's whole width (placeTitle()): the chart's own title
    // keeps its line (a no-break space) but would be elided within the margins that align a
    // column's plot areas (Dashboard).
    c->setTitle(QStringLiteral("\u00a0"));
    c->setTitleFont(smallFont(9, true));
    m_title = title;
    c->setMargins(QMargins(2, 2, 2, 2));
    c->layout()->setContentsMargins(0, 0, 0, 0);
    c->setBackgroundRoundness(0);
    // The chart is the view's size, whatever its parts would like (the dashboard widens the
    // margins of a column's charts to align their plot areas: that must not push a chart
    // wider than its view).
    c->setMinimumSize(QSizeF(1, 1));
    c->legend()->setAlignment(Qt::AlignTop);
    c->legend()->setFont(smallFont(9, true));
    c->legend()->setShowToolTips(true); // an entry cut short shows its whole name
    m_timeAxis = makeAxis(QStringLiteral("time t [s]"));
    m_valueAxis = makeAxis(valueLabel);
    c->addAxis(m_timeAxis, Qt::AlignBottom);
    c->addAxis(m_valueAxis, Qt::AlignLeft);
    // setChart() releases the default chart of QChartView's constructor without deleting it.
    QChart *defaultChart = chart();
    setChart(c);
    delete defaultChart;
    // Not antialiased: the grid, the ticks and the axis lines are horizontal and vertical, and
    // antialiased they cost as much to draw as every trace together; the trace layer turns
    // antialiasing on for the traces.
    setRenderHint(QPainter::Antialiasing, false);
    setMouseTracking(true);
    setFocusPolicy(Qt::ClickFocus);
    setRubberBand(QChartView::RectangleRubberBand); // live or paused (scope-like)
    setMinimumSize(200, 140);
    connect(m_timeAxis, &QValueAxis::rangeChanged, this, &PlotView::onTimeRangeChanged);

    m_layer = new TraceLayer(this, c);
    m_layer->setArea(c->plotArea());
    connect(c, &QChart::plotAreaChanged, this, [this](const QRectF &area) {
        m_layer->setArea(area);
        // The labels' spacing follows the width (a plot that gets no new data keeps its
        // range, and gets the ticks of its size).
        fitTimeTicks(m_timeAxis->max() - m_timeAxis->min());
        placeTitle();
        placeOverlayItems();
    });
    auto repaintTraces = [this] { m_layer->update(); };
    connect(m_valueAxis, &QValueAxis::rangeChanged, this, repaintTraces);
    connect(m_timeAxis, &QValueAxis::rangeChanged, this, repaintTraces);

    m_titleItem = new QGraphicsSimpleTextItem(c);
    m_titleItem->setFont(smallFont(9, true));
    m_titleItem->setZValue(12);
    m_cursorLine = new QGraphicsLineItem(c);
    m_cursorLine->setPen(QPen(QColor(40, 40, 40), 1, Qt::DashLine));
    m_cursorLine->setZValue(20);
    m_cursorLine->hide();
    m_emptyText = new QGraphicsSimpleTextItem(c);
    m_emptyText->setFont(smallFont(9, false));
    m_emptyText->setBrush(QColor(110, 110, 110));
    m_emptyText->setZValue(12);
    m_emptyText->hide();
}

PlotView::~PlotView() = default;

bool PlotView::emptyNoteShown() const
{
    return m_emptyText->isVisible();
}

QLineSeries *PlotView::addTrace(const SeriesStore *store, int channel, const QString &name,
                                const QColor &color, double scale, bool rightAxis,
                                Qt::PenStyle style, bool overlay)
{
    auto *series = new QLineSeries;
    series->setName(name);
    QPen pen(color, 1.0, style);
    // One device pixel, cosmetic: the raster engine's fast (cosmetic) stroker draws it; a wider
    // pen is outlined and filled, ten times slower for dense traces.
    pen.setCosmetic(true);
    series->setPen(pen); // the series carries the legend entry; the layer draws the data
    chart()->addSeries(series);
    series->attachAxis(m_timeAxis);
    if (rightAxis && !m_rightAxis)
        setRightLabel(QString());
    series->attachAxis(rightAxis ? m_rightAxis : m_valueAxis);
    m_traces.push_back(Trace{store, channel, scale, rightAxis, overlay, true, series, pen, {}});
    return series;
}

void PlotView::removeOverlayTraces()
{
    for (auto it = m_traces.begin(); it != m_traces.end();) {
        if (it->overlay) {
            chart()->removeSeries(it->series);
            delete it->series;
            it = m_traces.erase(it);
        } else {
            ++it;
        }
    }
}

void PlotView::clearTraces()
{
    for (Trace &t : m_traces) {
        chart()->removeSeries(t.series);
        delete t.series;
    }
    m_traces.clear();
}

void PlotView::setTraceWidth(int traceIndex, double width)
{
    if (traceIndex < 0 || traceIndex >= traceCount())
        return;
    Trace &t = m_traces[static_cast<std::size_t>(traceIndex)];
    t.pen.setWidthF(width);
    t.pen.setCosmetic(width <= 1.0);
    QPen legend = t.series->pen();
    legend.setWidthF(width);
    t.series->setPen(legend);
    m_layer->update();
}

void PlotView::setTraceVisible(int traceIndex, bool visible)
{
    if (traceIndex < 0 || traceIndex >= traceCount())
        return;
    Trace &t = m_traces[static_cast<std::size_t>(traceIndex)];
    t.visible = visible;
    t.series->setVisible(visible);
    m_layer->update();
    // A hidden series keeps no legend entry.
    const auto markers = chart()->legend()->markers(t.series);
    for (QLegendMarker *m : markers)
        m->setVisible(visible);
}

int PlotView::seriesCount() const
{
    return static_cast<int>(chart()->series().size());
}

void PlotView::setTitle(const QString &title)
{
    m_title = title;
    placeTitle();
}

QString PlotView::title() const
{
    return m_title;
}

void PlotView::placeTitle()
{
    const double w = chart()->size().width();
    const QFontMetrics fm(m_titleItem->font());
    const QString shown = fm.elidedText(m_title, Qt::ElideRight, std::max(0, int(w) - 8));
    m_titleItem->setText(shown);
    m_titleItem->setToolTip(shown == m_title ? QString() : m_title);
    m_titleItem->setPos(std::max(4.0, (w - fm.horizontalAdvance(shown)) / 2.0),
                        chart()->margins().top() + 1);
}

void PlotView::setValueLabel(const QString &label)
{
    m_valueAxis->setTitleText(label);
}

void PlotView::setRightLabel(const QString &label)
{
    if (!m_rightAxis) {
        m_rightAxis = makeAxis(label);
        chart()->addAxis(m_rightAxis, Qt::AlignRight);
        connect(m_rightAxis, &QValueAxis::rangeChanged, this, [this] { m_layer->update(); });
    }
    m_rightAxis->setTitleText(label);
}

void PlotView::setTimeLabel(const QString &label)
{
    m_timeAxis->setTitleText(label);
}

void PlotView::setLimits(double lo, double hi)
{
    m_lo = lo;
    m_hi = hi;
    auto ensure = [&](QLineSeries *&line, double v, const QString &name) {
        if (!std::isfinite(v)) {
            if (line) {
                chart()->removeSeries(line);
                delete line;
                line = nullptr;
            }
            return;
        }
        if (!line) {
            line = new QLineSeries;
            line->setPen(QPen(QColor(200, 30, 30), 1.0, Qt::DashLine));
            chart()->addSeries(line);
            line->attachAxis(m_timeAxis);
            line->attachAxis(m_valueAxis);
        }
        line->setName(name);
    };
    ensure(m_limitLo, lo, QStringLiteral("u_min"));
    ensure(m_limitHi, hi, QStringLiteral("u_max"));
    // One legend entry is enough for both limits.
    if (m_limitLo && m_limitHi) {
        m_limitHi->setName(QStringLiteral("limits"));
        for (QLegendMarker *m : chart()->legend()->markers(m_limitLo))
            m->setVisible(false);
    }
}

void PlotView::fitValueAxis(QValueAxis *axis, double lo, double hi)
{
    if (!axis)
        return;
    if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) {
        lo = -1.0;
        hi = 1.0;
    }
    double span = hi - lo;
    if (span <= 1e-12 * std::max(1.0, std::abs(hi))) {
        const double pad = std::max(std::abs(hi) * 0.05, 1e-9);
        lo -= pad;
        hi += pad;
        span = hi - lo;
    }
    lo -= 0.06 * span;
    hi += 0.06 * span;
    // Do not re-layout the chart for changes it cannot show: keep the axis if it still
    // holds the data with less than 25 % to spare.
    const double curLo = axis->min(), curHi = axis->max(), cur = curHi - curLo;
    if (curLo <= lo && curHi >= hi && cur <= 1.6 * (hi - lo))
        return;
    setNiceRange(axis, lo, hi, 5);
}

void PlotView::refresh(double t0, double t1, bool autoValue, const SeriesStore *frozenStore,
                       double frozenEnd)
{
    if (!(t1 > t0))
        t1 = t0 + 1.0;
    const int width = std::max(16, static_cast<int>(chart()->plotArea().width()));
    m_settingRange = true;
    fitTimeTicks(t1 - t0);
    if (m_timeAxis->min() != t0 || m_timeAxis->max() != t1)
        m_timeAxis->setRange(t0, t1);
    m_settingRange = false;
    const double inf = std::numeric_limits<double>::infinity();
    double lo = inf, hi = -inf, rLo = inf, rHi = -inf;
    const SeriesStore *edgesOf = nullptr;
    m_pointsDrawn = 0;
    m_samplesInRange = false;
    for (Trace &tr : m_traces) {
        if (!tr.visible)
            continue;
        if (tr.store != edgesOf) {
            bucketEdges(*tr.store, t0, t1, width, m_edges);
            if (tr.store == frozenStore) {
                // The last sample shown is the last one at or before frozenEnd.
                std::size_t cut = tr.store->lowerBound(frozenEnd);
                if (cut < tr.store->size() && tr.store->time(cut) <= frozenEnd)
                    ++cut;
                while (!m_edges.empty() && m_edges.back() > cut)
                    m_edges.pop_back();
                if (!m_edges.empty() && m_edges.back() < cut)
                    m_edges.push_back(cut);
            }
            edgesOf = tr.store;
            m_samplesInRange = m_samplesInRange || m_edges.size() >= 2;
        }
        double &a = tr.right ? rLo : lo;
        double &b = tr.right ? rHi : hi;
        decimateMinMax(*tr.store, tr.channel, m_edges, tr.scale, tr.points, a, b);
        m_pointsDrawn += static_cast<int>(tr.points.size());
    }
    if (m_dataStore && !m_samplesInRange) {
        const std::size_t first = m_dataStore->lowerBound(t0);
        m_samplesInRange = first < m_dataStore->size() && m_dataStore->time(first) <= t1;
    }
    m_layer->update();
    for (QLineSeries *line : {m_limitLo, m_limitHi}) {
        if (!line)
            continue;
        const double v = line == m_limitLo ? m_lo : m_hi;
        line->replace(QList<QPointF>{QPointF(t0, v), QPointF(t1, v)});
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (autoValue) {
        fitValueAxis(m_valueAxis, lo, hi);
        if (m_rightAxis)
            fitValueAxis(m_rightAxis, rLo, rHi);
    } else { // zoomed by the user: keep the range, keep about five ticks on it
        for (QValueAxis *axis : {m_valueAxis, m_rightAxis})
            if (axis)
                setTicks(axis, niceStep(axis->max() - axis->min(), 5));
    }
    placeOverlayItems();
}

void PlotView::fitTimeTicks(double span)
{
    // An interval of 30 pixels or more (1-2-5 steps): a 60 s window about 230 px wide (at
    // 1024x700) is labelled every 10 s, not every 20 or 30 s with two or three labels, and
    // no two labels touch (Qt Charts elides those that would).
    const int width = std::max(16, static_cast<int>(chart()->plotArea().width()));
    const double wanted = niceStep(span, std::max(3, width / 30));
    // A finer step that still has 30 px per interval is kept: the labels of one step change
    // the plot area's width by a pixel or two, and a step chosen afresh from each width
    // flipped between two steps (0.5 s and 1 s over 5.1 s at about 330 px) on every layout,
    // a layout that never settled and held the GUI thread.
    const double current =
        m_timeAxis->tickType() == QValueAxis::TicksDynamic ? m_timeAxis->tickInterval() : 0.0;
    if (current > 0.0 && current <= wanted && span > 0.0 && width * current / span >= 30.0)
        return;
    setTicks(m_timeAxis, wanted);
}

void PlotView::setCursorTime(double t)
{
    m_cursorT = t;
    placeOverlayItems();
}

void PlotView::setPaused(bool paused)
{
    m_paused = paused;
}

double PlotView::timeAt(double xPixel) const
{
    const QRectF area = chart()->plotArea();
    if (area.width() <= 0)
        return m_timeAxis->min();
    return m_timeAxis->min() +
           (xPixel - area.left()) / area.width() * (m_timeAxis->max() - m_timeAxis->min());
}

double PlotView::pixelAt(double t) const
{
    const QRectF area = chart()->plotArea();
    const double span = m_timeAxis->max() - m_timeAxis->min();
    if (span <= 0)
        return area.left();
    return area.left() + (t - m_timeAxis->min()) / span * area.width();
}

QList<QRectF> PlotView::markerLabelRects() const
{
    QList<QRectF> out;
    for (const QGraphicsSimpleTextItem *t : m_markerLabels)
        if (t->isVisible())
            out << t->sceneBoundingRect();
    return out;
}

void PlotView::placeOverlayItems()
{
    const QRectF area = chart()->plotArea();
    const double t0 = m_timeAxis->min(), t1 = m_timeAxis->max();
    std::size_t used = 0;
    // Labels in up to four rows: each goes to the first row where it does not overlap the
    // previous label; near the right edge it is drawn left of its line (not clipped).
    constexpr int kRows = 4;
    double rowEnd[kRows];
    for (double &e : rowEnd)
        e = -1e300;
    if (m_markers) {
        const int n = static_cast<int>(m_markers->size());
        for (int i = std::max(0, n - kMaxMarkersShown); i < n; ++i) {
            const PlotMarker &m = m_markers->at(i);
            if (m.t < t0 || m.t > t1)
                continue;
            if (used == m_markerLines.size()) {
                auto *line = new QGraphicsLineItem(chart());
                line->setZValue(10);
                auto *text = new QGraphicsSimpleTextItem(chart());
                text->setFont(smallFont(8, true));
                text->setZValue(11);
                m_markerLines.push_back(line);
                m_markerLabels.push_back(text);
            }
            const double x = pixelAt(m.t);
            QGraphicsLineItem *line = m_markerLines[used];
            line->setPen(QPen(m.color, 1.0, m.overlay ? Qt::DotLine : Qt::DashDotLine));
            line->setLine(x, area.top(), x, area.bottom());
            line->show();
            QGraphicsSimpleTextItem *text = m_markerLabels[used];
            text->setText(m.label);
            text->setBrush(m.color);
            const QRectF box = text->boundingRect();
            double left = x + 2;
            if (left + box.width() > area.right())
                left = x - 2 - box.width();
            int row = 0;
            while (row < kRows && left < rowEnd[row] + 3)
                ++row;
            if (row == kRows) { // all rows taken here: the line stays, the label is left out
                text->hide();
            } else {
                rowEnd[row] = left + box.width();
                text->setPos(left, area.top() + 1 + row * box.height());
                text->show();
            }
            ++used;
        }
    }
    for (std::size_t i = used; i < m_markerLines.size(); ++i) {
        m_markerLines[i]->hide();
        m_markerLabels[i]->hide();
    }
    // Samples in the range, none with a value here: say why the plot is empty.
    if (!m_emptyNote.isEmpty() && m_samplesInRange && m_pointsDrawn == 0) {
        m_emptyText->setText(m_emptyNote);
        const QRectF box = m_emptyText->boundingRect();
        m_emptyText->setPos(area.center().x() - box.width() / 2,
                            area.center().y() - box.height() / 2);
        m_emptyText->show();
    } else {
        m_emptyText->hide();
    }
    if (std::isfinite(m_cursorT) && m_cursorT >= t0 && m_cursorT <= t1) {
        const double x = pixelAt(m_cursorT);
        m_cursorLine->setLine(x, area.top(), x, area.bottom());
        m_cursorLine->show();
    } else {
        m_cursorLine->hide();
    }
}

} // namespace riasmc::ui
