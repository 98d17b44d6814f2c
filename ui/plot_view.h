#pragma once
// One live plot: a Qt Charts line chart of some channels of one or more SeriesStores over a
// time window, with a left value axis (and an optional right one), horizontal limit lines,
// vertical event markers and a time cursor.
//
// refresh() is the only place the traces change: once per frame, each trace is min/max
// decimated to the pixel width of the plot area (min_max_decimation.h) and drawn as one
// polyline by a layer item over the chart's plot area (the chart draws the axes, grid and
// legend; each trace's QLineSeries holds no points and only gives the legend entry). Nothing
// is drawn per sample.
//
// Live or paused (setPaused(true): the data frozen), the user zooms (drag a rectangle; the
// wheel zooms the time axis, Shift+wheel the value axis), pans (right or middle button drag,
// arrow keys), double-clicks to fit and presses End to follow the live data again; every
// time-range change is reported with userRangeChanged() so that the dashboard keeps all plots
// on the same time range. The wheel over a plot never goes on to the widgets around it.
//
// Threading: GUI thread only.

#include "ui/series_store.h"

#include <QChartView>
#include <QColor>
#include <QList>
#include <QPen>
#include <QString>
#include <vector>

class QLineSeries;
class QValueAxis;
class QGraphicsLineItem;
class QGraphicsSimpleTextItem;

namespace riasmc::ui {

/// A vertical line at time t on every plot (an applied parameter change, an e-stop, ...).
struct PlotMarker
{
    double t = 0.0;
    QString label;
    QColor color;
    bool overlay = false; ///< an overlaid run's (dotted; stays with the overlay)
};

class PlotView : public QChartView
{
    Q_OBJECT
public:
    PlotView(const QString &title, const QString &valueLabel, QWidget *parent = nullptr);
    ~PlotView() override;

    /// Adds a trace of store's channel (value * scale). The store must outlive the trace.
    QLineSeries *addTrace(const SeriesStore *store, int channel, const QString &name,
                          const QColor &color, double scale = 1.0, bool rightAxis = false,
                          Qt::PenStyle style = Qt::SolidLine, bool overlay = false);
    /// Removes every trace added with overlay = true.
    void removeOverlayTraces();
    /// Removes every trace (live and overlay); limit lines stay.
    void clearTraces();
    /// Pen width in pixels (default 1, the fast cosmetic pen; wider costs more to draw).
    void setTraceWidth(int traceIndex, double width);
    /// Shows or hides one trace (and its legend entry).
    void setTraceVisible(int traceIndex, bool visible);
    int traceCount() const { return static_cast<int>(m_traces.size()); }
    /// All series in the chart (traces and limit lines).
    int seriesCount() const;

    void setTitle(const QString &title);
    QString title() const;
    void setValueLabel(const QString &label);
    void setRightLabel(const QString &label); ///< shows the right axis
    void setTimeLabel(const QString &label);
    /// Dashed horizontal lines at lo and hi (non-finite: none), included in the autoscale.
    void setLimits(double lo, double hi);
    double limitLow() const { return m_lo; }  ///< NaN: none
    double limitHigh() const { return m_hi; } ///< NaN: none

    /// Decimates every trace to the plot width over [t0, t1]; autoValue fits the value axes.
    /// Traces of frozenStore show its samples up to frozenEnd only (a paused view: the
    /// samples that came in since the pause stay out, whatever the time range).
    void refresh(double t0, double t1, bool autoValue, const SeriesStore *frozenStore = nullptr,
                 double frozenEnd = 0.0);
    void setMarkers(const QList<PlotMarker> *markers) { m_markers = markers; }
    /// A vertical cursor line at t (NaN: none).
    void setCursorTime(double t);
    void setPaused(bool paused);
    bool paused() const { return m_paused; }
    QValueAxis *timeAxis() const { return m_timeAxis; }
    QValueAxis *valueAxis() const { return m_valueAxis; }
    /// Points drawn by the last refresh (all traces).
    int pointsDrawn() const { return m_pointsDrawn; }
    /// The text shown in the plot area when the time range holds samples but none of them has
    /// a value on this plot (e.g. a baseline controller's run on a RIASMC estimate's plot).
    /// dataStore (optional): whose samples in the range count, also where the plot has no
    /// trace of it (a baseline controller's run: no θ̂ traces at all).
    void setEmptyNote(const QString &note, const SeriesStore *dataStore = nullptr)
    {
        m_emptyNote = note;
        m_dataStore = dataStore;
    }
    /// Whether the last refresh showed that note.
    bool emptyNoteShown() const;
    /// Scene rectangles of the marker labels shown (for tests: they must not overlap).
    QList<QRectF> markerLabelRects() const;

signals:
    /// The user zoomed or panned the time axis.
    void userRangeChanged(double t0, double t1);
    /// End: follow the live data again.
    void followRequested();
    /// The mouse is over time t.
    void cursorMoved(double t);
    /// Double-click: fit the time range to the data.
    void fitRequested();

protected:
    void wheelEvent(QWheelEvent *event) override;
    void mousePressEvent(QMouseEvent *event) override;
    void mouseMoveEvent(QMouseEvent *event) override;
    void mouseReleaseEvent(QMouseEvent *event) override;
    void mouseDoubleClickEvent(QMouseEvent *event) override;
    void keyPressEvent(QKeyEvent *event) override;

private:
    struct Trace
    {
        const SeriesStore *store;
        int channel;
        double scale;
        bool right;
        bool overlay;
        bool visible = true;
        QLineSeries *series; ///< legend entry (holds no points)
        QPen pen;
        QList<QPointF> points; ///< decimated, in data coordinates (t, value * scale)
    };
    class TraceLayer;
    TraceLayer *m_layer = nullptr;
    void onTimeRangeChanged(double t0, double t1);
    double timeAt(double xPixel) const;
    double pixelAt(double t) const;
    void placeOverlayItems();
    void fitValueAxis(QValueAxis *axis, double lo, double hi);
    /// Time ticks at round steps as dense as the plot's width allows.
    void fitTimeTicks(double span);
    void placeTitle();

    std::vector<Trace> m_traces;
    QValueAxis *m_timeAxis = nullptr;
    QValueAxis *m_valueAxis = nullptr;
    QValueAxis *m_rightAxis = nullptr;
    QLineSeries *m_limitLo = nullptr;
    QLineSeries *m_limitHi = nullptr;
    double m_lo, m_hi;
    const QList<PlotMarker> *m_markers = nullptr;
    std::vector<QGraphicsLineItem *> m_markerLines;
    std::vector<QGraphicsSimpleTextItem *> m_markerLabels;
    QGraphicsLineItem *m_cursorLine = nullptr;
    QString m_title;
    QGraphicsSimpleTextItem *m_titleItem = nullptr;
    QString m_emptyNote;
    const SeriesStore *m_dataStore = nullptr;
    QGraphicsSimpleTextItem *m_emptyText = nullptr;
    bool m_samplesInRange = false; ///< the last refresh's range held samples
    double m_cursorT;
    bool m_paused = false;
    bool m_settingRange = false;
    bool m_userInput = false; ///< within a wheel, drag or key handler: a range change is the user's
    struct UserInput
    {
        explicit UserInput(bool &flag) : m_flag(flag), m_was(flag) { m_flag = true; }
        ~UserInput() { m_flag = m_was; }
        UserInput(const UserInput &) = delete;
        UserInput &operator=(const UserInput &) = delete;
        bool &m_flag;
        bool m_was;
    };
    bool m_panning = false;
    QPointF m_panFrom;
    int m_pointsDrawn = 0;
    std::vector<std::size_t> m_edges;
};

} // namespace riasmc::ui
