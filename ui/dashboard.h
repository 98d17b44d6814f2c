#pragma once
// The live plots of a run: y with y*; u with its limits; every component of θ̂; σ̂ with |e|;
// ζ̂ with e; χ, λ and s as moving averages (χ's is its duty cycle: the raw values switch
// every sample on a chattering loop and would fill the plot; "raw χ, λ, s" adds them). The
// dashboard owns the data store (a bounded ring of the drained
// samples, SeriesStore) and replots once per frame when its owner calls replot(), never per
// sample. Above the plots: the time window (10 s, 60 s, all), pause / resume (recording goes
// on while paused), fit, follow (after a zoom or pan of the live view), PNG export, and the cursor
// read-out of every signal at the time under the mouse. Previous runs can be overlaid (dashed).
//
// Display units: an output in metres is shown in millimetres (σ̂, |e|, ζ̂, e and s with it).
//
// Threading: GUI thread only.

#include "ui/plot_view.h"
#include "ui/series_store.h"

#include <QList>
#include <QString>
#include <QWidget>
#include <memory>
#include <vector>

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;

namespace riasmc::ui {

/// What the plots need to know about the run: names, units and limits.
struct PlotSetup
{
    QString timeUnit = QStringLiteral("s");
    QString yName = QStringLiteral("y"); ///< e.g. "displacement"
    QString yUnit;                       ///< of y as recorded (e.g. "m")
    QString uName = QStringLiteral("u"); ///< e.g. "current"
    QString uUnit;                       ///< e.g. "A"
    double uMin = -1e300, uMax = 1e300;
    int nb = 2, na = 2;
    double samplePeriod = 0.005;
};

class Dashboard : public QWidget
{
    Q_OBJECT
public:
    enum class Window
    {
        Seconds10,
        Seconds60,
        All
    };
    explicit Dashboard(QWidget *parent = nullptr);
    ~Dashboard() override;

    /// Sets names, units and limits, and sizes the store; clears the data and markers (the
    /// overlaid runs stay).
    void configure(const PlotSetup &setup);
    const PlotSetup &setup() const { return m_setup; }
    /// The input limits in force now (a live change of u_min, u_max): the u plot's lines.
    void setInputLimits(double lo, double hi);
    /// Appends one drained sample (cheap: no drawing).
    void append(const Sample &sample) { m_store.append(sample); }
    /// Redraws every plot (decimated to the pixel width). Call once per frame.
    void replot();
    void clearData();

    void addMarker(double t, const QString &label, const QColor &color);
    /// The live run's markers.
    int markerCount() const;
    /// The overlaid runs' markers (their E-STOPs, resets, applied changes, faults).
    int overlayMarkerCount() const;

    /// Overlays a previous run (its own store, and the markers of its event log) on the
    /// plots; returns its index.
    /// group: whose it is (e.g. the Tuning tab's search), for removeOverlays().
    int addOverlay(const QString &name, std::unique_ptr<SeriesStore> store,
                   QList<PlotMarker> markers = {}, const QString &group = QString());
    /// Removes the overlaid runs of group (the others keep their traces and markers).
    void removeOverlays(const QString &group);
    void clearOverlays();
    int overlayCount() const { return static_cast<int>(m_overlays.size()); }

    void setWindow(Window window);
    Window window() const { return m_window; }
    void setPaused(bool paused);
    bool paused() const { return m_paused; }
    /// The raw χ, λ and s traces beside their moving averages (off by default).
    void setRawSwitchTraces(bool shown);
    bool rawSwitchTraces() const { return m_rawSwitch; }
    /// The time range shown (while paused: the user's).
    double rangeStart() const { return m_t0; }
    double rangeEnd() const { return m_t1; }
    /// The user's time range (a zoom or pan: live, the view stops following the run).
    void setRange(double t0, double t1);
    /// Fits the time range to all the data (switches a live view to the "all" window, which
    /// follows the run).
    void fit();
    /// The live data again in the chosen window (End, "Follow"): after a zoom or pan of a live
    /// view, or from a pause.
    void follow();
    /// Whether the view follows the live data (false: the user's zoom or pan holds it).
    bool following() const { return m_following && !m_paused; }

    /// Cursor at time t: a line on every plot and the read-out of every signal there.
    void setCursorTime(double t);
    QString cursorText() const;

    /// The plots as a PNG under header (its first line the title; e.g. the run, its preset,
    /// controller and start), the header also in the PNG's Title and Description texts.
    bool savePng(const QString &path, const QStringList &header, QString *error) const;
    /// The overlaid runs' names, in order.
    QStringList overlayNames() const;

    const SeriesStore &store() const { return m_store; }
    /// Display scale of the output (1000 for m -> mm) and its unit.
    double displayScale() const { return m_scale; }
    QString displayUnit() const { return m_displayUnit; }
    QList<PlotView *> plots() const { return m_plots; }
    /// Series in all plots (traces and limit lines).
    int seriesCount() const;
    /// Points handed to the charts by the last replot (all plots).
    int pointsDrawn() const;

signals:
    void pausedChanged(bool paused);

protected:
    void resizeEvent(QResizeEvent *event) override;

private:
    void buildPlots();
    void clearLiveMarkers();
    void addLiveTraces();
    /// Every plot's traces again: the live run's, then the overlaid runs'.
    void rebuildTraces();
    void addSwitchTraces(const SeriesStore *store, const QString &tag, const QColor *overlay);
    void addOverlayTraces(const SeriesStore *store, const QString &name, int index);
    /// An overlaid run's tag in the legends: its name, or its number where there are several.
    QString overlayTag(int index, const QString &name) const;
    void updateOverlayKey();
    void updateReadout();
    /// The read-out of sample i of store, or with the widest values where store is null.
    QString readoutText(const SeriesStore *store, std::size_t i, const QString &from) const;
    /// Fits the read-out's height to the widest text it can show from this source.
    void fitReadout(const QString &from);
    double windowSeconds() const; ///< 0: all
    /// The plot areas of each column at the same x (the value axes' widths differ).
    void alignPlotAreas();
    void liveRange(double &t0, double &t1) const;
    void setFollowing(bool following);

    PlotSetup m_setup;
    double m_scale = 1.0;  ///< output display scale (1000 for m -> mm)
    QString m_displayUnit; ///< output display unit
    SeriesStore m_store;
    struct Overlay
    {
        QString name;
        std::unique_ptr<SeriesStore> store;
        QList<PlotMarker> markers; ///< its events, as recorded
        QString group;             ///< addOverlay()'s (empty: none)
    };
    /// m_markers: every overlaid run's (numbered as the key numbers them), then the live run's.
    void rebuildOverlayMarkers();
    std::vector<Overlay> m_overlays;
    QList<PlotMarker> m_markers;
    QList<PlotView *> m_plots;
    PlotView *m_yPlot = nullptr, *m_uPlot = nullptr, *m_thetaPlot = nullptr, *m_sigmaPlot = nullptr,
             *m_zetaPlot = nullptr, *m_switchPlot = nullptr;
    QWidget *m_grid = nullptr;
    QComboBox *m_windowBox = nullptr;
    QPushButton *m_pauseButton = nullptr;
    QPushButton *m_fitButton = nullptr;
    QPushButton *m_followButton = nullptr;
    QCheckBox *m_rawSwitchBox = nullptr;
    bool m_rawSwitch = false;
    QLabel *m_overlayKey = nullptr; ///< the overlaid runs: colour, number, name
    QLabel *m_readout = nullptr;
    int m_readoutFitWidth = -1; ///< what fitReadout() measured last: the width
    QString m_readoutFitText;   ///< and the widest text
    QString m_readoutFrom;      ///< the read-out's source prefix ("overlay …: " or none)
    Window m_window = Window::Seconds60;
    bool m_paused = false;
    bool m_following = true;      ///< live: the range follows the data (not the user's)
    bool m_userValueZoom = false; ///< zoomed by the user: keep the value axes
    double m_t0 = 0.0, m_t1 = 10.0;
    double m_pausedAt = 0.0; ///< paused: the live store's last time when the pause began
    double m_cursorT;
};

} // namespace riasmc::ui
