#include "ui/dashboard.h"

#include "ui/dashboard_parts.h"

#include <QChart>
#include <QCheckBox>
#include <QComboBox>
#include <QGraphicsLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QPushButton>
#include <QResizeEvent>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <limits>

namespace riasmc::ui {

using namespace dashboard_parts;

namespace {

QString unitSuffix(const QString &unit)
{
    return unit.isEmpty() ? QStringLiteral(" [–]") : QStringLiteral(" [") + unit + QLatin1Char(']');
}

std::size_t capacityFor(double samplePeriod)
{
    // At least ten minutes of the run (the "all" window beyond that shows the newest ten).
    const double want = samplePeriod > 0 ? 600.0 / samplePeriod : 65536.0;
    return static_cast<std::size_t>(std::clamp(want, 65536.0, 1048576.0));
}

} // namespace

Dashboard::Dashboard(QWidget *parent)
    : QWidget(parent), m_store(capacityFor(m_setup.samplePeriod)),
      m_cursorT(std::numeric_limits<double>::quiet_NaN())
{
    auto *top = new QHBoxLayout;
    top->setContentsMargins(4, 2, 4, 2);
    top->addWidget(new QLabel(tr("Time window:")));
    m_windowBox = new QComboBox;
    m_windowBox->setObjectName(QStringLiteral("timeWindow"));
    m_windowBox->addItem(tr("10 s"));
    m_windowBox->addItem(tr("60 s"));
    m_windowBox->addItem(tr("all"));
    m_windowBox->setCurrentIndex(1);
    top->addWidget(m_windowBox);
    m_pauseButton = new QPushButton(tr("Pause plots"));
    m_pauseButton->setObjectName(QStringLiteral("pausePlots"));
    m_pauseButton->setCheckable(true);
    m_pauseButton->setToolTip(tr("Freeze the plots (recording goes on). Live or paused: drag "
                                 "to zoom, wheel zooms time (Shift+wheel: value), right-drag or "
                                 "arrow keys pan, double-click or Fit fits, End follows"));
    top->addWidget(m_pauseButton);
    m_fitButton = new QPushButton(tr("Fit"));
    m_fitButton->setObjectName(QStringLiteral("fitPlots"));
    m_fitButton->setToolTip(tr("The whole run in view, following it live"));
    top->addWidget(m_fitButton);
    // Shown while the user's zoom or pan holds the view of a live run (the run records on).
    m_followButton = new QPushButton(tr("Follow (End)"));
    m_followButton->setObjectName(QStringLiteral("followPlots"));
    m_followButton->setToolTip(tr("The view is yours (zoomed or panned) while the run goes on: "
                                  "follow the live data again in the chosen time window"));
    m_followButton->setVisible(false);
    top->addWidget(m_followButton);
    m_rawSwitchBox = new QCheckBox(tr("raw χ, λ, s"));
    m_rawSwitchBox->setObjectName(QStringLiteral("rawSwitchTraces"));
    m_rawSwitchBox->setToolTip(
        tr("χ, λ and s are plotted as moving averages over %1 s (χ's average is its duty "
           "cycle): on a chattering loop the raw values switch every sample and fill the plot. "
           "Check to draw the raw values too.")
            .arg(SeriesStore::kAverageSeconds));
    top->addWidget(m_rawSwitchBox);
    // The overlaid runs' key: with two or more, the legends name them by number.
    m_overlayKey = new QLabel;
    m_overlayKey->setObjectName(QStringLiteral("overlayKey"));
    m_overlayKey->setTextFormat(Qt::RichText);
    QFont keyFont = m_overlayKey->font();
    keyFont.setPointSize(9);
    m_overlayKey->setFont(keyFont);
    m_overlayKey->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    m_overlayKey->setVisible(false);
    top->addWidget(m_overlayKey, 1);
    top->addStretch(0); // the controls stay left while the key is hidden
    m_readout = new QLabel;
    m_readout->setObjectName(QStringLiteral("cursorReadout"));
    m_readout->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_readout->setTextFormat(Qt::RichText);
    m_readout->setWordWrap(true);
    QFont mono = m_readout->font();
    mono.setPointSize(9);
    m_readout->setFont(mono);
    // A line of its own, its height set by the width alone: the plots below do not move as
    // the values change, and the read-out does not push the controls aside.
    // (fitReadout() gives it as many lines as the widest values need at the window's width.)
    m_readout->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    m_readout->setFixedHeight(2 * QFontMetrics(mono).lineSpacing() + 2);
    m_readout->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    m_readout->setContentsMargins(4, 0, 4, 0);

    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(2);
    layout->addLayout(top);
    layout->addWidget(m_readout);
    m_grid = new QWidget;
    layout->addWidget(m_grid, 1);

    connect(m_windowBox, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int i) { setWindow(static_cast<Window>(i)); });
    connect(m_pauseButton, &QPushButton::toggled, this, &Dashboard::setPaused);
    connect(m_fitButton, &QPushButton::clicked, this, &Dashboard::fit);
    connect(m_followButton, &QPushButton::clicked, this, &Dashboard::follow);
    connect(m_rawSwitchBox, &QCheckBox::toggled, this, &Dashboard::setRawSwitchTraces);
    buildPlots();
    configure(m_setup);
}

Dashboard::~Dashboard() = default;

void Dashboard::buildPlots()
{
    auto *grid = new QGridLayout(m_grid);
    grid->setContentsMargins(0, 0, 0, 0);
    grid->setSpacing(2);
    m_yPlot = new PlotView(tr("Output"), QString());
    m_uPlot = new PlotView(tr("Input"), QString());
    m_thetaPlot = new PlotView(tr("Parameter estimates θ̂"), QString());
    m_sigmaPlot = new PlotView(tr("Dead-zone bound σ̂ and model error |e|"), QString());
    m_zetaPlot = new PlotView(tr("Unmodelled dynamics ζ̂ and model error e"), QString());
    m_switchPlot = new PlotView(tr("Means of χ (its duty), λ and s"), QString());
    m_plots = {m_yPlot, m_uPlot, m_thetaPlot, m_sigmaPlot, m_zetaPlot, m_switchPlot};
    const char *names[] = {"plotY", "plotU", "plotTheta", "plotSigma", "plotZeta", "plotSwitch"};
    for (int i = 0; i < m_plots.size(); ++i) {
        PlotView *p = m_plots[i];
        p->setObjectName(QLatin1String(names[i]));
        p->setMarkers(&m_markers);
        grid->addWidget(p, i / 2, i % 2);
        connect(p, &PlotView::cursorMoved, this, &Dashboard::setCursorTime);
        connect(p, &PlotView::userRangeChanged, this, &Dashboard::setRange);
        connect(p, &PlotView::fitRequested, this, &Dashboard::fit);
        connect(p, &PlotView::followRequested, this, &Dashboard::follow);
    }
    for (int r = 0; r < 3; ++r)
        grid->setRowStretch(r, 1);
    // The RIASMC's own signals: a baseline controller's run (FLC, PID) has none of them.
    for (PlotView *p : {m_thetaPlot, m_sigmaPlot, m_zetaPlot, m_switchPlot})
        p->setEmptyNote(tr("none in this run: RIASMC only"), &m_store);
}

void Dashboard::configure(const PlotSetup &setup)
{
    m_setup = setup;
    if (setup.yUnit == QLatin1String("m")) {
        m_scale = 1000.0;
        m_displayUnit = QStringLiteral("mm");
    } else {
        m_scale = 1.0;
        m_displayUnit = setup.yUnit;
    }
    const std::size_t cap = capacityFor(setup.samplePeriod);
    if (cap != m_store.capacity())
        m_store = SeriesStore(cap);
    m_store.setAverageSamples(SeriesStore::averageSamplesFor(setup.samplePeriod));
    m_store.clear();
    m_store.setOrders(setup.nb, setup.na);
    clearLiveMarkers();
    setFollowing(true); // a new run is watched live

    const QString out = unitSuffix(m_displayUnit);
    const QString in = unitSuffix(setup.uUnit);
    const QString time = tr("time t") + unitSuffix(setup.timeUnit);
    for (PlotView *p : m_plots)
        p->setTimeLabel(time);
    auto named = [](const QString &name, const char *symbol) {
        return name.isEmpty() || name == QLatin1String(symbol)
                   ? QLatin1String(symbol)
                   : name + QLatin1Char(' ') + QLatin1String(symbol);
    };
    m_yPlot->setTitle(tr("Output %1 and reference y*").arg(named(setup.yName, "y")));
    m_yPlot->setValueLabel(tr("y, y*") + out);
    m_uPlot->setValueLabel(tr("u") + in);
    setInputLimits(setup.uMin, setup.uMax);
    m_thetaPlot->setValueLabel(tr("â") + unitSuffix(QString()));
    QString bUnit;
    if (!m_displayUnit.isEmpty() || !setup.uUnit.isEmpty())
        bUnit = (m_displayUnit.isEmpty() ? QStringLiteral("1") : m_displayUnit) + QLatin1Char('/') +
                (setup.uUnit.isEmpty() ? QStringLiteral("1") : setup.uUnit);
    m_thetaPlot->setRightLabel(tr("b̂") + unitSuffix(bUnit));
    m_sigmaPlot->setValueLabel(tr("σ̂, |e|") + out);
    m_zetaPlot->setValueLabel(tr("ζ̂, e") + out);
    m_switchPlot->setValueLabel(tr("χ, λ") + unitSuffix(QString()));
    m_switchPlot->setRightLabel(tr("s") + out);
    rebuildTraces();
    m_t0 = 0.0;
    m_t1 = windowSeconds() > 0 ? windowSeconds() : 10.0;
    // Drawn now: the last run's traces and markers go, the overlaid runs show (no frame
    // replots before the new run's first samples).
    replot();
}

void Dashboard::rebuildTraces()
{
    for (PlotView *p : m_plots)
        p->clearTraces();
    addLiveTraces();
    // Overlaid runs stay for comparison with the new run.
    for (std::size_t i = 0; i < m_overlays.size(); ++i)
        addOverlayTraces(m_overlays[i].store.get(), m_overlays[i].name, static_cast<int>(i));
}

void Dashboard::setRawSwitchTraces(bool shown)
{
    if (m_rawSwitch == shown)
        return;
    m_rawSwitch = shown;
    if (m_rawSwitchBox->isChecked() != shown)
        m_rawSwitchBox->setChecked(shown);
    rebuildTraces();
    replot();
}

void Dashboard::addSwitchTraces(const SeriesStore *store, const QString &tag, const QColor *overlay)
{
    using C = SeriesStore::Channel;
    // The moving averages (χ's: its duty cycle), solid; the raw values thin and pale under
    // them when asked for. An overlaid run adds its χ duty alone: its λ would crowd the legend
    // at 1024x700, and its s (another controller's scale) would flatten the live one.
    const bool isOverlay = overlay != nullptr;
    const Qt::PenStyle style = isOverlay ? Qt::DashDotLine : Qt::SolidLine;
    auto colour = [&](int i) { return isOverlay ? *overlay : paletteColor(i); };
    if (m_rawSwitch) {
        m_switchPlot->addTrace(store, C::Chi, tr("χ raw") + tag, faded(colour(4)), 1.0, false,
                               Qt::SolidLine, isOverlay);
        if (!isOverlay)
            m_switchPlot->addTrace(store, C::Lambda, tr("λ raw"), faded(colour(5)), 1.0, false,
                                   Qt::SolidLine, false);
        if (!isOverlay)
            m_switchPlot->addTrace(store, C::SlidingS, tr("s raw"), faded(colour(9)), m_scale, true,
                                   Qt::SolidLine, false);
    }
    const int first = m_switchPlot->traceCount();
    m_switchPlot->addTrace(store, C::ChiMean, (isOverlay ? tr("χ") : tr("χ duty")) + tag, colour(4),
                           1.0, false, style, isOverlay);
    if (!isOverlay)
        m_switchPlot->addTrace(store, C::LambdaMean, tr("λ"), colour(5), 1.0, false, style, false);
    if (!isOverlay)
        m_switchPlot->addTrace(store, C::SMean, tr("s"), colour(9), m_scale, true, style, false);
    for (int i = first; i < m_switchPlot->traceCount(); ++i)
        m_switchPlot->setTraceWidth(i, 1.4);
}

void Dashboard::setInputLimits(double lo, double hi)
{
    m_setup.uMin = lo;
    m_setup.uMax = hi;
    const QString name = m_setup.uName.isEmpty() || m_setup.uName == QLatin1String("u")
                             ? QStringLiteral("u")
                             : m_setup.uName + QStringLiteral(" u");
    const bool limited = lo > -1e299 || hi < 1e299;
    m_uPlot->setTitle(limited ? tr("Input %1 with its limits").arg(name)
                              : tr("Input %1").arg(name));
    m_uPlot->setLimits(lo > -1e299 ? lo : kNaN, hi < 1e299 ? hi : kNaN);
}

void Dashboard::addLiveTraces()
{
    using C = SeriesStore::Channel;
    m_yPlot->addTrace(&m_store, C::YRef, tr("y*"), paletteColor(1), m_scale, false, Qt::DashLine);
    m_yPlot->addTrace(&m_store, C::Y, tr("y"), paletteColor(0), m_scale);
    m_uPlot->addTrace(&m_store, C::U, tr("u"), paletteColor(0));
    // The output and the input: the traces one reads first, a little bolder.
    m_yPlot->setTraceWidth(1, 1.6);
    m_uPlot->setTraceWidth(0, 1.6);
    int colour = 0;
    for (int i = 0; i < m_setup.nb; ++i)
        m_thetaPlot->addTrace(&m_store, C::Theta + i, QStringLiteral("b̂%1").arg(i + 1),
                              paletteColor(colour++), m_scale, true, Qt::DashLine);
    for (int i = 0; i < m_setup.na; ++i)
        m_thetaPlot->addTrace(&m_store, C::Theta + m_setup.nb + i, QStringLiteral("â%1").arg(i + 1),
                              paletteColor(colour++));
    for (int i = 0; i < m_setup.nb + m_setup.na; ++i)
        m_thetaPlot->setTraceWidth(i, 1.4); // smooth: cheap to draw wide
    m_sigmaPlot->addTrace(&m_store, C::AbsE, tr("|e|"), paletteColor(7), m_scale);
    m_sigmaPlot->addTrace(&m_store, C::SigmaHat, tr("σ̂"), paletteColor(3), m_scale);
    m_sigmaPlot->setTraceWidth(1, 1.6);
    m_zetaPlot->addTrace(&m_store, C::E, tr("e"), paletteColor(7), m_scale);
    m_zetaPlot->addTrace(&m_store, C::ZetaHat, tr("ζ̂"), paletteColor(2), m_scale);
    addSwitchTraces(&m_store, QString(), nullptr);
}

void Dashboard::clearData()
{
    m_store.clear();
    clearLiveMarkers();
    replot();
}

void Dashboard::clearLiveMarkers()
{
    m_markers.removeIf([](const PlotMarker &m) { return !m.overlay; });
}

int Dashboard::markerCount() const
{
    return static_cast<int>(
        std::count_if(m_markers.begin(), m_markers.end(), [](auto &m) { return !m.overlay; }));
}

void Dashboard::addMarker(double t, const QString &label, const QColor &color)
{
    m_markers.append(PlotMarker{t, label, color});
}

double Dashboard::windowSeconds() const
{
    switch (m_window) {
    case Window::Seconds10:
        return 10.0;
    case Window::Seconds60:
        return 60.0;
    case Window::All:
        break;
    }
    return 0.0;
}

void Dashboard::liveRange(double &t0, double &t1) const
{
    const double w = windowSeconds();
    const double first = m_store.firstTime(), last = m_store.lastTime();
    if (w > 0) {
        // The window moves in steps of 4 pixels, not every frame: each move re-lays out every
        // time axis (a third of a frame's cost), and at 1 kHz in a 60 s window the data
        // advances half a pixel per frame.
        const double px = m_plots.isEmpty() ? 0.0 : m_plots.first()->chart()->plotArea().width();
        const double step = px > 16 ? 4.0 * w / px : 0.0;
        t1 = std::max(last, first + w);
        if (step > 0 && last > first + w)
            t1 = first + w + std::ceil((last - first - w) / step) * step;
        t0 = t1 - w;
        return;
    }
    t0 = first;
    t1 = last;
    for (const Overlay &o : m_overlays) {
        if (o.store->empty())
            continue;
        if (m_store.empty()) {
            t0 = o.store->firstTime();
            t1 = o.store->lastTime();
        }
        t0 = std::min(t0, o.store->firstTime());
        t1 = std::max(t1, o.store->lastTime());
    }
    if (!(t1 > t0)) {
        t1 = t0 + 1.0;
        return;
    }
    // The end moves in steps of at least 4 pixels too (a 1-2-5 number of time units, so that
    // the step itself changes rarely as the run grows): a new time range re-lays out every
    // chart's axis, and most frames of a long run add less than a pixel to "all".
    const double px = m_plots.isEmpty() ? 0.0 : m_plots.first()->chart()->plotArea().width();
    if (px > 16) {
        const double raw = 4.0 * (t1 - t0) / px;
        const double mag = std::pow(10.0, std::floor(std::log10(raw)));
        const double f = raw / mag;
        const double step = (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * mag;
        if (step > 0 && std::isfinite(step))
            t1 = t0 + std::ceil((t1 - t0) / step - 1e-9) * step;
    }
}

void Dashboard::alignPlotAreas()
{
    // Each column's plots (y, θ̂, ζ̂ | u, σ̂, χ λ s) have value axes of their own widths (and θ̂
    // a right one): each chart's margins take up the difference, so that the plot areas of a
    // column start and end at the same x, and a time is at the same x in all of them. The
    // insets do not depend on the margins: this converges at the next layout.
    constexpr int kBase = 2; // PlotView's own margins
    for (int column = 0; column < 2; ++column) {
        QList<PlotView *> col;
        for (int i = column; i < m_plots.size(); i += 2)
            col << m_plots[i];
        double maxLeft = 0, maxRight = 0;
        QList<QPair<double, double>> insets;
        for (PlotView *p : col) {
            QChart *c = p->chart();
            c->layout()->activate(); // the plot area of the margins in force (cheap when laid out)
            const QRectF area = c->plotArea();
            const double left = area.left() - c->margins().left();
            const double right = c->size().width() - area.right() - c->margins().right();
            insets << qMakePair(left, right);
            maxLeft = std::max(maxLeft, left);
            maxRight = std::max(maxRight, right);
        }
        for (int k = 0; k < col.size(); ++k) {
            QMargins m = col[k]->chart()->margins();
            const int l = kBase + static_cast<int>(std::lround(maxLeft - insets[k].first));
            const int r = kBase + static_cast<int>(std::lround(maxRight - insets[k].second));
            if (m.left() != l || m.right() != r) {
                m.setLeft(l);
                m.setRight(r);
                col[k]->chart()->setMargins(m);
                col[k]->chart()->layout()->activate();
            }
        }
    }
}

void Dashboard::replot()
{
    if (!m_paused && m_following)
        liveRange(m_t0, m_t1);
    for (PlotView *p : m_plots)
        p->refresh(m_t0, m_t1, !m_userValueZoom, m_paused ? &m_store : nullptr, m_pausedAt);
    alignPlotAreas();
    if (!m_paused) // also with the cursor resting on a plot: the data under it changes
        updateReadout();
}

void Dashboard::setWindow(Window window)
{
    m_window = window;
    setFollowing(true);
    if (m_windowBox->currentIndex() != static_cast<int>(window))
        m_windowBox->setCurrentIndex(static_cast<int>(window));
    if (m_paused) {
        double t0, t1;
        liveRange(t0, t1);
        m_t0 = t0;
        m_t1 = t1;
    }
    replot();
}

void Dashboard::setPaused(bool paused)
{
    if (m_paused == paused)
        return;
    m_paused = paused;
    m_pausedAt = m_store.lastTime();
    m_userValueZoom = false;
    if (!paused)
        setFollowing(true); // resumed: live again
    else
        m_followButton->setVisible(false);
    if (m_pauseButton->isChecked() != paused)
        m_pauseButton->setChecked(paused);
    m_pauseButton->setText(paused ? tr("Resume plots") : tr("Pause plots"));
    for (PlotView *p : m_plots)
        p->setPaused(paused);
    if (!paused)
        m_cursorT = kNaN;
    replot();
    emit pausedChanged(paused);
}

void Dashboard::setRange(double t0, double t1)
{
    if (!(t1 > t0))
        return;
    if (!m_paused) // live: the view is the user's until Fit or End, the run records on
        setFollowing(false);
    m_t0 = t0;
    m_t1 = t1;
    m_userValueZoom = true;
    replot();
}

void Dashboard::fit()
{
    double t0, t1;
    const Window saved = m_window;
    m_window = Window::All;
    liveRange(t0, t1);
    m_window = saved;
    m_userValueZoom = false;
    if (m_paused) {
        m_t0 = t0;
        m_t1 = t1;
    } else {
        setWindow(Window::All);
        return;
    }
    replot();
}

void Dashboard::follow()
{
    if (m_paused) {
        setPaused(false); // the live data, in the chosen window
        return;
    }
    m_userValueZoom = false;
    setFollowing(true);
    replot();
}

void Dashboard::setFollowing(bool following)
{
    m_following = following;
    m_followButton->setVisible(!following && !m_paused);
}

void Dashboard::setCursorTime(double t)
{
    m_cursorT = t;
    for (PlotView *p : m_plots)
        p->setCursorTime(t);
    updateReadout();
}

void Dashboard::resizeEvent(QResizeEvent *event)
{
    QWidget::resizeEvent(event);
    fitReadout(m_readoutFrom);
    updateOverlayKey(); // the names share the width left beside the controls
}

int Dashboard::seriesCount() const
{
    int n = 0;
    for (const PlotView *p : m_plots)
        n += p->seriesCount();
    return n;
}

int Dashboard::pointsDrawn() const
{
    int n = 0;
    for (const PlotView *p : m_plots)
        n += p->pointsDrawn();
    return n;
}

} // namespace riasmc::ui
