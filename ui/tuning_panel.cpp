#include "ui/tuning_panel.h"

#include "app/output_paths.h"
#include "app/run_config.h"
#include "app/runner.h"
#include "app/tune_space.h"
#include "core/plant_factory.h"
#include "ui/apply_history.h"
#include "ui/named_widget.h"
#include "ui/series_store.h"

#include <QChart>
#include <QChartView>
#include <QComboBox>
#include <QCoreApplication>
#include <QDesktopServices>
#include <QDir>
#include <QFileInfo>
#include <QFormLayout>
#include <QGraphicsLayout>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLabel>
#include <QListWidget>
#include <QLogValueAxis>
#include <QProgressBar>
#include <QPushButton>
#include <QRegularExpression>
#include <QResizeEvent>
#include <QScatterSeries>
#include <QScrollArea>
#include <QScrollBar>
#include <QSpinBox>
#include <QSplitter>
#include <QTabBar>
#include <QTableWidget>
#include <QTimer>
#include <QToolButton>
#include <QUrl>
#include <QVBoxLayout>
#include <QValueAxis>
#include <algorithm>
#include <cmath>
#include <utility>

namespace riasmc::ui {

namespace {

QString noPointText()
{
    return TuningPanel::tr("Click a point for its parameters; its run is overlaid on the plots.");
}

QString num(double v)
{
    return QString::number(v, 'g', 4);
}

/// Where a dimension of the space sits in SPACE.json ("gamma.pair[0].radius" ->
/// gamma.pairs[0].radius, "flc.poles[1]" -> "flc.poles"[1], others at the top).
void setInSpace(QJsonObject &json, const QString &key, const QJsonValue &value)
{
    static const QRegularExpression real(QStringLiteral("^gamma\\.real\\[(\\d+)\\]$"));
    static const QRegularExpression pair(
        QStringLiteral("^gamma\\.pair\\[(\\d+)\\]\\.(radius|angle)$"));
    static const QRegularExpression pole(QStringLiteral("^flc\\.poles\\[(\\d+)\\]$"));
    if (const auto m = real.match(key); m.hasMatch()) {
        QJsonObject g = json.value(QStringLiteral("gamma")).toObject();
        QJsonArray a = g.value(QStringLiteral("real")).toArray();
        a.replace(m.captured(1).toInt(), value);
        g.insert(QStringLiteral("real"), a);
        json.insert(QStringLiteral("gamma"), g);
    } else if (const auto m2 = pair.match(key); m2.hasMatch()) {
        QJsonObject g = json.value(QStringLiteral("gamma")).toObject();
        QJsonArray a = g.value(QStringLiteral("pairs")).toArray();
        const int i = m2.captured(1).toInt();
        QJsonObject p = a.at(i).toObject();
        p.insert(m2.captured(2), value);
        a.replace(i, p);
        g.insert(QStringLiteral("pairs"), a);
        json.insert(QStringLiteral("gamma"), g);
    } else if (const auto m3 = pole.match(key); m3.hasMatch()) {
        QJsonArray a = json.value(QStringLiteral("flc.poles")).toArray();
        a.replace(m3.captured(1).toInt(), value);
        json.insert(QStringLiteral("flc.poles"), a);
    } else {
        json.insert(key, value);
    }
}

/// The built-in presets that can be tuning scenarios: simulated ones (a tuner evaluation
/// runs the simulated plant), the SMA rig's first.
/// How the dashboard shows a scenario's signals: the output's scale and unit (metres in mm),
/// and the input's unit, each with a leading space (empty for a dimensionless plant).
struct DisplayedUnits
{
    double outputScale = 1.0;
    QString output, input;
};

DisplayedUnits displayedUnits(const QString &scenario)
{
    DisplayedUnits d;
    try {
        const std::unique_ptr<Plant> plant =
            makePlant(app::buildRunConfig(app::loadPreset(scenario)).plant);
        auto suffix = [](const char *unit) {
            const QString u = QString::fromUtf8(unit);
            return u.isEmpty() ? QString() : QLatin1Char(' ') + u;
        };
        d.output = suffix(plant->outputUnit());
        d.input = suffix(plant->inputUnit());
        if (d.output == QLatin1String(" m")) {
            d.outputScale = 1000.0;
            d.output = QStringLiteral(" mm");
        }
    } catch (const std::exception &) {
    }
    return d;
}

QStringList scenarioPresets()
{
    QStringList sma, other;
    for (const auto &[name, description] : app::builtinPresets()) {
        Q_UNUSED(description);
        try {
            const QJsonObject p = app::loadPreset(name);
            const QString device = p.value(QStringLiteral("device"))
                                       .toObject()
                                       .value(QStringLiteral("type"))
                                       .toString(QStringLiteral("sim"));
            if (device != QLatin1String("sim"))
                continue;
            const QString plant = p.value(QStringLiteral("plant"))
                                      .toObject()
                                      .value(QStringLiteral("type"))
                                      .toString();
            (plant == QLatin1String("sma") ? sma : other) << name;
        } catch (const app::ConfigError &) {
        }
    }
    return sma + other;
}

QLabel *wrapped(const QString &text)
{
    auto *l = new QLabel(text);
    l->setWordWrap(true);
    return l;
}

} // namespace

TuningPanel::TuningPanel(QWidget *parent) : QWidget(parent)
{
    // Two panes side by side: the settings (scrolled) on the left; on the right what a search
    // shows while it runs, never scrolled out: Start/Stop, the progress, the Pareto scatter and
    // the selected point.
    auto *content = new QWidget;
    auto *layout = new QVBoxLayout(content);
    layout->setContentsMargins(4, 4, 4, 4);
    layout->setSpacing(4);
    auto *results = m_results = new QWidget;
    results->setObjectName(QStringLiteral("tuneResults"));
    auto *right = m_resultsLayout = new QVBoxLayout(results);
    right->setContentsMargins(2, 4, 2, 2);
    right->setSpacing(3);

    auto guideButton = [this](const char *name, const QString &anchor, const QString &tip) {
        auto *b = new QToolButton;
        b->setObjectName(QLatin1String(name));
        b->setText(QStringLiteral("?"));
        b->setToolTip(tip + tr(" (docs/tuning-guide.md)"));
        connect(b, &QToolButton::clicked, this, [this, anchor] { openGuide(anchor); });
        return b;
    };
    // A section's heading: its text, and its "?" to the guide's section anchor.
    auto sectionHead = [&](const QString &text, const char *name, const QString &anchor,
                           const QString &tip) {
        auto *row = new QHBoxLayout;
        row->addWidget(wrapped(text), 1);
        row->addWidget(guideButton(name, anchor, tip));
        layout->addLayout(row);
    };
    auto *head = new QHBoxLayout;
    auto *guide = new QPushButton(tr("Tuning guide"));
    guide->setObjectName(QStringLiteral("tuningGuide"));
    guide->setToolTip(tr("Open docs/tuning-guide.md: what to tune, reading the Pareto plot, "
                         "applying a set on the rig step by step"));
    connect(guide, &QPushButton::clicked, this, [this] { openGuide(QString()); });
    auto *title = new QLabel(tr("<b>Search controller settings</b>"));
    title->setWordWrap(true);
    head->addWidget(title, 1);
    head->addWidget(guide);
    layout->addLayout(head);

    // What to tune on.
    sectionHead(tr("Scenarios (the score is the worst of them)"), "guideScenarios",
                QStringLiteral("2-choose-what-to-tune"),
                tr("Choosing the scenarios and what to tune"));
    m_scenarioList = new QListWidget;
    m_scenarioList->setObjectName(QStringLiteral("tuneScenarios"));
    for (const QString &name : scenarioPresets()) {
        auto *item = new QListWidgetItem(name, m_scenarioList);
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        item->setCheckState(Qt::Unchecked);
    }
    // Every scenario in view (the settings pane scrolls, not the list): a checked one is
    // never hidden below the fourth row.
    m_scenarioList->setVerticalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_scenarioList->setFixedHeight(m_scenarioList->count() *
                                       std::max(m_scenarioList->sizeHintForRow(0),
                                                m_scenarioList->fontMetrics().lineSpacing() + 4) +
                                   2 * m_scenarioList->frameWidth() + 2);
    layout->addWidget(m_scenarioList);
    setScenarios({QStringLiteral("sma-load-200g"), QStringLiteral("sma-stochastic"),
                  QStringLiteral("sma-setpoint-500g")});

    auto *grid = new QGridLayout;
    grid->setHorizontalSpacing(6);
    m_familyBox = new QComboBox;
    m_familyBox->setObjectName(QStringLiteral("tuneController"));
    m_familyBox->addItem(tr("RIASMC"), QStringLiteral("riasmc"));
    m_familyBox->addItem(tr("FLC"), QStringLiteral("flc"));
    m_familyBox->addItem(tr("PID"), QStringLiteral("pid"));
    m_methodBox = new QComboBox;
    m_methodBox->setObjectName(QStringLiteral("tuneMethod"));
    for (const QString &m : app::tuneMethods())
        m_methodBox->addItem(m);
    m_methodBox->setToolTip(tr("nsga2: NSGA-II (pagmo2), generation by generation; cmaes: "
                               "CMA-ES (pagmo2) on log accuracy + 0.25 log smoothness; moead: "
                               "MOEA/D (pagmo2), one candidate at a time; lhs: a Latin "
                               "hypercube of the budget"));
    m_budget = namedSpinBox("tuneBudget", 8, 100000, 96,
                            tr("Candidates evaluated (each on every scenario times every plant "
                               "variation)"));
    m_variations = namedSpinBox("tuneVariations", 1, 100, 2,
                                tr("Plant variations per scenario (seed, load ±10 %, convection "
                                   "±20 %, sensor noise ×1..2); the worst counts"));
    m_seed = namedSpinBox("tuneSeed", 0, 1000000, 1);
    m_pickBox = new QComboBox;
    m_pickBox->setObjectName(QStringLiteral("tunePick"));
    m_pickBox->addItems(
        {QStringLiteral("knee"), QStringLiteral("accuracy"), QStringLiteral("smooth")});
    // Two labelled fields a row.
    const std::pair<QString, QWidget *> fields[] = {
        {tr("Controller"), m_familyBox},  {tr("Method"), m_methodBox}, {tr("Budget"), m_budget},
        {tr("Variations"), m_variations}, {tr("Seed"), m_seed},        {tr("Pick"), m_pickBox}};
    for (int i = 0; i < 6; ++i) {
        grid->addWidget(new QLabel(fields[i].first), i / 2, 2 * (i % 2));
        grid->addWidget(fields[i].second, i / 2, 2 * (i % 2) + 1);
    }
    grid->setColumnStretch(1, 1);
    grid->setColumnStretch(3, 1);
    // Narrow enough for the side panel at 1024x700 (no horizontal scrolling).
    for (QComboBox *c : {m_familyBox, m_methodBox, m_pickBox}) {
        c->setSizeAdjustPolicy(QComboBox::AdjustToMinimumContentsLengthWithIcon);
        c->setMinimumContentsLength(6);
    }
    layout->addLayout(grid);

    sectionHead(tr("Ranges searched (Γ by its poles: every candidate is stable)"), "guideRanges",
                QStringLiteral("2-choose-what-to-tune"),
                tr("What each parameter does and its range"));
    m_ranges = new QTableWidget(0, 4);
    m_ranges->setObjectName(QStringLiteral("tuneRanges"));
    m_ranges->setHorizontalHeaderLabels({tr("parameter"), tr("low"), tr("high"), tr("scale")});
    m_ranges->verticalHeader()->hide();
    m_ranges->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    m_ranges->setMinimumHeight(8 * m_ranges->fontMetrics().lineSpacing());
    layout->addWidget(m_ranges);

    m_start = new QPushButton(tr("Start")); // short: beside the progress in a narrow pane
    m_start->setToolTip(tr("Start the search with the settings on the left"));
    m_start->setObjectName(QStringLiteral("tuneStart"));
    m_stopButton = new QPushButton(tr("Stop"));
    m_stopButton->setToolTip(tr("Stop the search: what was evaluated is kept"));
    m_stopButton->setObjectName(QStringLiteral("tuneStop"));
    m_stopButton->setEnabled(false);
    // One row: Start, Stop, the progress (what the status line below says in full).
    m_progress = new QProgressBar;
    m_progress->setObjectName(QStringLiteral("tuneProgress"));
    m_progress->setRange(0, 1);
    m_progress->setValue(0);
    m_progress->setMinimumWidth(50);
    m_progress->setFormat(tr("no search yet"));
    // One dark text colour over a light bar: the style's white-on-blue text changes colour
    // at the bar's edge, and "26 / 48" read "26 / 43" there.
    m_progress->setStyleSheet(
        QStringLiteral("QProgressBar { border: 1px solid #9e9e9e; border-radius: 3px; "
                       "background: #fafafa; color: #202020; text-align: center; }"
                       " QProgressBar::chunk { background: #a9cdf0; }"));
    m_progress->installEventFilter(this); // its text fits its width (fitProgressText)
    // Start and Stop as narrow as their text: beside the page tabs in a narrow panel.
    for (QPushButton *b : {m_start, m_stopButton}) {
        b->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
        b->setMinimumWidth(b->fontMetrics().horizontalAdvance(b->text()) + 24);
    }
    m_runRow = new QWidget;
    m_runRow->setObjectName(QStringLiteral("tuneRunRow"));
    auto *run = new QHBoxLayout(m_runRow);
    run->setContentsMargins(0, 0, 0, 0);
    run->addWidget(m_start);
    run->addWidget(m_stopButton);
    run->addWidget(m_progress, 1);
    run->addWidget(guideButton("guidePareto", QStringLiteral("5-read-the-pareto-plot"),
                               tr("Reading the Pareto plot")));
    right->addWidget(m_runRow);
    m_status = new QLabel(tr("No search yet."));
    m_status->setObjectName(QStringLiteral("tuneStatus"));
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);

    // The Pareto scatter (click a point).
    auto *chart = new QChart;
    chart->legend()->hide(); // the key is a line of text below: a legend is cut in the side panel
    chart->setMargins(QMargins(2, 2, 2, 2));
    chart->layout()->setContentsMargins(0, 0, 0, 0); // the plot area gets the pixels
    chart->setBackgroundRoundness(0);
    m_points = new QScatterSeries;
    m_points->setName(tr("evaluated"));
    m_points->setMarkerSize(7);
    m_points->setColor(QColor(160, 160, 160));
    m_points->setBorderColor(QColor(120, 120, 120));
    m_front = new QScatterSeries;
    m_front->setName(tr("Pareto front"));
    m_front->setMarkerSize(9);
    m_front->setColor(QColor(31, 119, 180));
    m_pick = new QScatterSeries;
    m_pick->setName(tr("pick"));
    m_pick->setMarkerSize(13);
    m_pick->setMarkerShape(QScatterSeries::MarkerShapeRectangle);
    m_pick->setColor(QColor(44, 160, 44));
    m_paper = new QScatterSeries;
    m_paper->setName(tr("paper (online)"));
    m_paper->setMarkerSize(11);
    m_paper->setColor(QColor(0, 0, 0));
    m_paper->append(1.0, 1.0);
    m_chosen = new QScatterSeries;
    m_chosen->setName(tr("selected"));
    // A ring around the selected point: the marker under it (the pick's square, a front
    // point) stays visible and keeps its colour.
    m_chosen->setMarkerSize(19);
    m_chosen->setBrush(Qt::NoBrush);
    m_chosen->setPen(QPen(QColor(214, 39, 40), 2.5));
    // Accuracy spans a factor of a few (linear); smoothness decades (log).
    auto *ax = new QValueAxis;
    ax->setTitleText(tr("RMSE / paper's"));
    ax->setLabelFormat(QStringLiteral("%.2f"));
    ax->setTickCount(5);
    auto *ay = new QLogValueAxis;
    ay->setTitleText(tr("TV(u) / paper's"));
    ay->setLabelFormat(QStringLiteral("%.2g"));
    ay->setMinorTickCount(8);
    chart->addAxis(ax, Qt::AlignBottom);
    chart->addAxis(ay, Qt::AlignLeft);
    for (QScatterSeries *s : {m_points, m_front, m_pick, m_paper, m_chosen}) {
        chart->addSeries(s);
        s->attachAxis(ax);
        s->attachAxis(ay);
    }
    ax->setRange(0.5, 2.0);
    ay->setRange(0.01, 2.0);
    m_chartView = new QChartView(chart);
    m_chartView->setObjectName(QStringLiteral("tunePareto"));
    m_chartView->setRenderHint(QPainter::Antialiasing);
    m_chartView->setMinimumSize(190, 130);
    m_chartView->setToolTip(tr("Pareto plot: click a point for its parameters and its run"));
    right->addWidget(m_chartView, 3);
    auto *key = wrapped(tr("<span style='color:#a0a0a0'>●</span> evaluated "
                           "<span style='color:#1f77b4'>●</span> Pareto front "
                           "<span style='color:#2ca02c'>■</span> pick "
                           "<span style='color:#000'>●</span> paper's online settings (1, 1) "
                           "<span style='color:#d62728'>◯</span> selected; lower left is "
                           "better on both"));
    key->setTextFormat(Qt::RichText);
    for (QScatterSeries *s : {m_points, m_front, m_pick}) {
        connect(s, &QScatterSeries::clicked, this, [this](const QPointF &p) {
            // The row nearest the clicked point (log axes: by ratios).
            int best = -1;
            double bestD = 1e300;
            for (int i = 0; i < static_cast<int>(m_rows.size()); ++i) {
                const app::TuneRow &r = m_rows[static_cast<std::size_t>(i)];
                if (!r.feasible || !(r.accuracy > 0) || !(r.smoothness > 0))
                    continue;
                const double d =
                    std::hypot(std::log(r.accuracy / p.x()), std::log(r.smoothness / p.y()));
                if (d < bestD) {
                    bestD = d;
                    best = i;
                }
            }
            if (best < 0)
                return;
            selectRow(best);
            if (m_stacked) {
                // Two lines under the scatter: the point clicked first (the search's status
                // is above it), once its text is laid out.
                QTimer::singleShot(0, this, [this] {
                    m_detailsArea->widget()->layout()->activate();
                    m_detailsArea->verticalScrollBar()->setValue(m_details->y());
                });
            }
        });
    }

    m_details = new QLabel(noPointText());
    m_details->setObjectName(QStringLiteral("tuneDetails"));
    m_details->setWordWrap(true);
    m_details->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_details->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    // Under the scatter, scrolling on their own: the search's status (first), the selected
    // point and the scatter's key.
    auto *texts = new QWidget;
    auto *textsLayout = new QVBoxLayout(texts);
    textsLayout->setContentsMargins(0, 0, 0, 0);
    textsLayout->setSpacing(4);
    textsLayout->addWidget(m_status);
    textsLayout->addWidget(m_details);
    textsLayout->addWidget(key);
    textsLayout->addStretch(1);
    m_detailsArea = new QScrollArea;
    m_detailsArea->setObjectName(QStringLiteral("tuneDetailsArea"));
    m_detailsArea->setWidget(texts);
    m_detailsArea->setWidgetResizable(true);
    m_detailsArea->setFrameShape(QFrame::NoFrame);
    m_detailsArea->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_detailsArea->setMinimumHeight(2 * m_details->fontMetrics().lineSpacing() + 4);
    // Beside the texts, outside their scrolling: the page's action stays in sight at any
    // height (in a two-line scroll area it was hidden under the status) and takes none of
    // the scatter's height.
    m_below = new QHBoxLayout;
    m_below->setSpacing(4);
    m_below->addWidget(m_detailsArea, 1);
    auto *loadRow = new QHBoxLayout; // Load into editor and its guide link
    loadRow->setSpacing(2);
    m_below->addLayout(loadRow);
    m_below->setAlignment(loadRow, Qt::AlignTop);
    right->addLayout(m_below, 2);
    m_load = new QPushButton(tr("Load into editor"));
    m_load->setObjectName(QStringLiteral("tuneLoad"));
    m_load->setToolTip(tr("Put the selected set into the Parameters tab as an edit: it reaches "
                          "the run only when you press Apply there"));
    m_load->setEnabled(false);
    loadRow->addWidget(m_load);
    loadRow->addWidget(guideButton("guideApply",
                                   QStringLiteral("7-apply-it-on-the-rig-step-by-step"),
                                   tr("Applying a tuned set on the rig, step by step")));

    m_history = new ApplyHistory;
    m_history->setObjectName(QStringLiteral("applyHistory"));
    layout->addWidget(m_history);
    layout->addStretch(1);

    auto *area = m_area = new QScrollArea;
    area->setObjectName(QStringLiteral("tuneSettingsArea"));
    area->setWidget(content);
    area->setWidgetResizable(true);
    area->setFrameShape(QFrame::NoFrame);
    area->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff); // the content fits the width
    // As wide as the settings need (nothing cut at the right), the rest to the scatter.
    area->setMinimumWidth(content->minimumSizeHint().width() +
                          area->verticalScrollBar()->sizeHint().width());
    m_split = new QSplitter(Qt::Horizontal);
    m_split->setObjectName(QStringLiteral("tuneSplitter"));
    m_split->setChildrenCollapsible(false);
    m_split->addWidget(area);
    m_split->addWidget(results);
    m_split->setStretchFactor(0, 2); // the scatter gets the larger share
    m_split->setStretchFactor(1, 3);
    m_split->setSizes({2000, 3000}); // by their weights: 2 : 3 of the width
    // Narrow, the panes are pages: their tabs, then Start, Stop and the progress, one row.
    m_pages = new QTabBar;
    m_pages->setObjectName(QStringLiteral("tunePages"));
    m_pages->addTab(tr("Search"));
    m_pages->addTab(tr("Results"));
    m_pages->setTabToolTip(0, tr("The search's settings and the applied parameter sets"));
    m_pages->setTabToolTip(1, tr("The progress, the Pareto plot and the selected point"));
    m_pages->setDocumentMode(true);
    m_pages->setExpanding(false);
    m_pages->setElideMode(Qt::ElideNone);
    m_pages->setUsesScrollButtons(false);
    m_pages->setDrawBase(false);
    m_pages->setSizePolicy(QSizePolicy::Fixed, QSizePolicy::Fixed);
    m_pages->hide();
    connect(m_pages, &QTabBar::currentChanged, this, [this](int i) {
        m_page = i == 1 ? Page::Results : Page::Search;
        applyPage();
    });
    auto *outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    outer->setSpacing(2);
    m_top = new QHBoxLayout;
    m_top->setContentsMargins(2, 2, 2, 0);
    m_top->setSpacing(4);
    m_top->addWidget(m_pages);
    outer->addLayout(m_top);
    outer->addWidget(m_split, 1);

    m_timer = new QTimer(this);
    m_timer->setInterval(200);
    connect(m_timer, &QTimer::timeout, this, &TuningPanel::poll);
    connect(m_start, &QPushButton::clicked, this, [this] { startSearch(); });
    connect(m_stopButton, &QPushButton::clicked, this, qOverload<>(&TuningPanel::stopSearch));
    connect(m_load, &QPushButton::clicked, this, &TuningPanel::loadSelected);
    connect(m_familyBox, qOverload<int>(&QComboBox::activated), this,
            [this](int i) { setFamily(m_familyBox->itemData(i).toString()); });
    connect(m_history, &ApplyHistory::loadRequested, this,
            [this](const ParamValues &p, const QString &what) {
                if (!m_hooks.loadValues)
                    return;
                const QString note = m_hooks.loadValues(p);
                showMessage(
                    tr("%1 is in the parameter editor: press Apply there to apply it%2.")
                        .arg(what, note.isEmpty() ? QString() : QStringLiteral(" (") + note + ')'),
                    !note.isEmpty());
            });
    buildRanges();
}

TuningPanel::~TuningPanel()
{
    m_stop = true;
    m_overlayStop = true;
    if (m_worker.joinable())
        m_worker.join();
    if (m_overlayWorker.joinable())
        m_overlayWorker.join();
}

int TuningPanel::sideBySideWidth() const
{
    // The settings at their narrowest, and a results pane wide enough for the scatter's
    // ticks, axis titles and a line of its key.
    constexpr int kResultsWidth = 400;
    return m_area->minimumWidth() + m_split->handleWidth() + kResultsWidth;
}

void TuningPanel::resizeEvent(QResizeEvent *event)
{
    QWidget::resizeEvent(event);
    setStacked(event->size().width() < sideBySideWidth());
}

bool TuningPanel::eventFilter(QObject *watched, QEvent *event)
{
    if (watched == m_progress && event->type() == QEvent::Resize)
        fitProgressText();
    return QWidget::eventFilter(watched, event);
}

void TuningPanel::fitProgressText()
{
    if (!m_started) { // not "0 / 1"
        const QString text = tr("no search yet");
        m_progress->setFormat(m_progress->width() >=
                                      m_progress->fontMetrics().horizontalAdvance(text) + 12
                                  ? text
                                  : tr("idle"));
        return;
    }
    const QString full = QStringLiteral("%1 / %1").arg(m_progress->maximum());
    const int needed = m_progress->fontMetrics().horizontalAdvance(full) + 12;
    m_progress->setFormat(m_progress->width() >= needed ? QStringLiteral("%v / %m")
                                                        : QStringLiteral("%p %"));
}

void TuningPanel::setStacked(bool stacked)
{
    if (stacked == m_stacked)
        return;
    m_stacked = stacked;
    // The run row moves without a warning: out of its layout first.
    if (stacked) {
        if (m_area->isVisible() && m_results->isVisible())
            m_wideSizes = m_split->sizes();
        m_resultsLayout->removeWidget(m_runRow);
        m_top->addWidget(m_runRow, 1);
    } else {
        m_top->removeWidget(m_runRow);
        m_resultsLayout->insertWidget(0, m_runRow);
    }
    m_runRow->show();
    m_pages->setVisible(stacked);
    // Beside the page tabs Start and Stop as narrow as their text, the rest to the progress.
    for (QPushButton *b : {m_start, m_stopButton})
        b->setMaximumWidth(stacked ? b->minimumWidth() : QWIDGETSIZE_MAX);
    // A page of its own: the scatter takes the height, the texts below keep two lines
    // (they scroll).
    m_resultsLayout->setStretchFactor(m_chartView, stacked ? 6 : 3);
    m_resultsLayout->setStretchFactor(m_below, stacked ? 1 : 2);
    applyPage();
    if (!stacked && m_wideSizes.size() == 2)
        m_split->setSizes(m_wideSizes); // the user's share of the width, back
}

void TuningPanel::showPage(Page page)
{
    m_page = page;
    m_pages->setCurrentIndex(page == Page::Results ? 1 : 0); // applyPage() when it changes
    applyPage();
}

void TuningPanel::applyPage()
{
    m_area->setVisible(!m_stacked || m_page == Page::Search);
    m_results->setVisible(!m_stacked || m_page == Page::Results);
}

void TuningPanel::setHooks(Hooks hooks)
{
    m_hooks = std::move(hooks);
}

void TuningPanel::setScenarios(const QStringList &names)
{
    for (int i = 0; i < m_scenarioList->count(); ++i) {
        QListWidgetItem *item = m_scenarioList->item(i);
        item->setCheckState(names.contains(item->text()) ? Qt::Checked : Qt::Unchecked);
    }
}

QStringList TuningPanel::scenarios() const
{
    QStringList out;
    for (int i = 0; i < m_scenarioList->count(); ++i)
        if (m_scenarioList->item(i)->checkState() == Qt::Checked)
            out << m_scenarioList->item(i)->text();
    return out;
}

void TuningPanel::setFamily(const QString &family)
{
    m_family = family;
    const int i = m_familyBox->findData(family);
    if (i >= 0 && m_familyBox->currentIndex() != i)
        m_familyBox->setCurrentIndex(i);
    buildRanges();
}

void TuningPanel::setBudget(int budget)
{
    m_budget->setValue(budget);
}

void TuningPanel::setVariations(int k)
{
    m_variations->setValue(k);
}

void TuningPanel::setMethod(const QString &method)
{
    m_methodBox->setCurrentText(method);
}

void TuningPanel::buildRanges()
{
    m_ranges->setRowCount(0);
    const app::TuneSpace space = app::defaultSpace(m_family);
    for (const app::SpaceDim &d : space.dims) {
        const int row = m_ranges->rowCount();
        m_ranges->insertRow(row);
        auto *key = new QTableWidgetItem(d.key);
        key->setFlags(key->flags() & ~Qt::ItemIsEditable);
        key->setToolTip(d.key);
        m_ranges->setItem(row, 0, key);
        if (!d.choices.isEmpty()) {
            m_ranges->setItem(row, 1, new QTableWidgetItem(d.choices.join(QStringLiteral(", "))));
            auto *none = new QTableWidgetItem(tr("(choices)"));
            none->setFlags(none->flags() & ~Qt::ItemIsEditable);
            m_ranges->setItem(row, 2, none);
            auto *scale = new QTableWidgetItem(QString());
            scale->setFlags(scale->flags() & ~Qt::ItemIsEditable);
            m_ranges->setItem(row, 3, scale);
            continue;
        }
        m_ranges->setItem(row, 1, new QTableWidgetItem(QString::number(d.lo, 'g', 6)));
        m_ranges->setItem(row, 2, new QTableWidgetItem(QString::number(d.hi, 'g', 6)));
        auto *scale = new QTableWidgetItem(tr("log"));
        scale->setToolTip(tr("ticked: a log scale (low > 0)"));
        scale->setFlags((scale->flags() | Qt::ItemIsUserCheckable) & ~Qt::ItemIsEditable);
        scale->setCheckState(d.log ? Qt::Checked : Qt::Unchecked);
        m_ranges->setItem(row, 3, scale);
    }
    m_ranges->resizeColumnsToContents();
    m_ranges->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
    m_ranges->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
    m_ranges->horizontalHeader()->setSectionResizeMode(2, QHeaderView::ResizeToContents);
    m_ranges->horizontalHeader()->setSectionResizeMode(3, QHeaderView::ResizeToContents);
}

QJsonObject TuningPanel::spaceJson() const
{
    QJsonObject json = app::defaultSpace(m_family).toJson();
    for (int row = 0; row < m_ranges->rowCount(); ++row) {
        const QString key = m_ranges->item(row, 0)->text();
        const QString low = m_ranges->item(row, 1)->text().trimmed();
        if (m_ranges->item(row, 2)->flags() & Qt::ItemIsEditable) {
            bool ok1 = false, ok2 = false;
            const double lo = low.toDouble(&ok1);
            const double hi = m_ranges->item(row, 2)->text().trimmed().toDouble(&ok2);
            if (!ok1 || !ok2)
                throw app::ConfigError{tr("range of %1: '%2' .. '%3' is not two numbers")
                                           .arg(key, low, m_ranges->item(row, 2)->text())};
            const bool log = m_ranges->item(row, 3)->checkState() == Qt::Checked;
            // lo == hi fixes the parameter (SPACE.json: a number).
            const QJsonValue v =
                lo == hi ? QJsonValue(lo)
                : log    ? QJsonValue(QJsonObject{{QStringLiteral("range"), QJsonArray{lo, hi}},
                                               {QStringLiteral("log"), true}})
                         : QJsonValue(QJsonArray{lo, hi});
            setInSpace(json, key, v);
        } else {
            QJsonArray choices;
            for (const QString &c : low.split(QLatin1Char(','), Qt::SkipEmptyParts))
                choices.append(c.trimmed());
            setInSpace(json, key, choices.size() == 1 ? choices.at(0) : QJsonValue(choices));
        }
    }
    return json;
}

const app::TuneSettings *TuningPanel::searchSettings() const
{
    return m_runner ? &m_runner->settings() : nullptr;
}

bool TuningPanel::startSearch(QString *why)
{
    showPage(Page::Results); // where its progress, its points (or why it is refused) show
    auto refuse = [&](const QString &text) {
        showMessage(text, true);
        if (why)
            *why = text;
        return false;
    };
    if (searching())
        return refuse(tr("A search is running: stop it first."));
    if (m_hooks.refusal)
        if (const QString r = m_hooks.refusal(); !r.isEmpty())
            return refuse(tr("Search refused: %1").arg(r));
    app::TuneSettings settings;
    try {
        const QStringList names = scenarios();
        if (names.isEmpty())
            throw app::ConfigError{tr("choose at least one scenario")};
        for (const QString &name : names) {
            const QJsonObject preset = app::loadPreset(name);
            app::buildRunConfig(preset);
            settings.scenarios.push_back(preset);
            settings.scenarioNames << name;
        }
        settings.space = app::parseSpace(spaceJson(), m_family);
        settings.budget = m_budget->value();
        settings.variations = m_variations->value();
        settings.seed = static_cast<quint64>(m_seed->value());
        settings.method = m_methodBox->currentText();
        settings.pick = m_pickBox->currentText();
        // Baselines with a set-point scenario: an unsettled point still counts (as `compare
        // --tuned` does), else FLC and PID searches find nothing feasible.
        settings.requireSettling = m_family == QLatin1String("riasmc");
        settings.validate();
    } catch (const app::ConfigError &e) {
        return refuse(tr("Search refused: %1").arg(e.message));
    }
    m_runner = std::make_unique<app::TuneRunner>(settings);
    m_rows.clear();
    m_selected = -1;
    // Nothing of the last search stays: its point's details, Load into editor, its overlay.
    ++m_searchCount;
    m_details->setText(noPointText());
    m_load->setEnabled(false);
    if (m_hooks.overlay)
        m_hooks.overlay(QString(), nullptr);
    m_shared.clear();
    m_sharedNew = false;
    m_result = app::DriveResult{};
    m_stop = false;
    m_done = false;
    m_batchDone = 0;
    m_batchSize = 0;
    m_interrupted = false;
    m_stopReason.clear();
    updateScatter();
    m_started = true;
    m_progress->setRange(0, settings.budget);
    m_progress->setValue(0);
    fitProgressText();
    m_clock.start();
    // Leave a core to the GUI (and to a simulated run).
    const int jobs = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
    app::TuneRunner *runner = m_runner.get();
    m_worker = std::thread([this, runner, jobs] {
        app::DriveResult result = app::driveTune(
            *runner, {}, jobs, &m_stop,
            [this](const std::vector<app::TuneRow> &rows) {
                const std::lock_guard<std::mutex> lock(m_mutex);
                m_shared = rows;
                m_sharedNew = true;
                m_batchDone = 0;
            },
            [this](int done, int batch) {
                m_batchSize = batch;
                m_batchDone = done;
            });
        {
            const std::lock_guard<std::mutex> lock(m_mutex);
            m_result = std::move(result);
        }
        m_done = true;
    });
    m_start->setEnabled(false);
    m_stopButton->setEnabled(true);
    m_scenarioList->setEnabled(false);
    m_ranges->setEnabled(false);
    m_familyBox->setEnabled(false);
    showMessage(
        tr("Searching: %1 evaluations of %2 on %3 × %4 plant variations…")
            .arg(settings.budget)
            .arg(settings.space.controller, settings.scenarioNames.join(QStringLiteral(", ")))
            .arg(settings.variations),
        false);
    m_timer->start();
    return true;
}

void TuningPanel::stopSearch()
{
    if (!searching())
        return;
    m_stop = true;
    m_stopButton->setEnabled(false);
    showMessage(tr("Stopping the search (it keeps what was evaluated)…"), false);
}

bool TuningPanel::saveEvaluations(const QString &path, QString *error) const
{
    if (!m_runner) {
        if (error)
            *error = tr("no search has run");
        return false;
    }
    if (!QDir().mkpath(QFileInfo(path).absolutePath())) {
        if (error)
            *error = tr("%1: cannot create the folder").arg(QFileInfo(path).absolutePath());
        return false;
    }
    const app::TuneSettings &s = m_runner->settings();
    QString csv = app::evaluationsHeader(s) + QLatin1Char('\n');
    for (const app::TuneRow &r : m_rows)
        csv += app::evaluationsLine(s, r) + QLatin1Char('\n');
    return app::writeOutputFile(path, csv.toUtf8(), error);
}

void TuningPanel::stopSearch(const QString &reason)
{
    if (!searching() || m_stop)
        return;
    m_stopReason = reason;
    stopSearch();
    showMessage(tr("Stopping the search: %1 (it keeps what was evaluated)…").arg(reason), true);
}

void TuningPanel::checkRefusal()
{
    // A run on hardware started while searching: stop, so that the tuner's threads do not
    // compete with the control loop.
    if (!searching() || m_stop || !m_hooks.refusal)
        return;
    if (const QString r = m_hooks.refusal(); !r.isEmpty()) {
        m_stopReason = r;
        stopSearch();
    }
}

void TuningPanel::poll()
{
    checkRefusal();
    bool fresh = false;
    {
        const std::lock_guard<std::mutex> lock(m_mutex);
        if (m_sharedNew) {
            m_rows = m_shared;
            m_sharedNew = false;
            fresh = true;
        }
    }
    if (fresh)
        updateScatter();
    if (m_runner && searching()) {
        const int budget = m_runner->settings().budget;
        const int done = std::min(budget, static_cast<int>(m_rows.size()) + m_batchDone.load());
        m_progress->setValue(done);
        const double elapsed = m_clock.elapsed() / 1000.0;
        const double eta = done > 0 ? elapsed / done * (budget - done) : NAN;
        QString text =
            tr("%1 / %2 evaluations, %3 elapsed, ETA %4")
                .arg(done)
                .arg(budget)
                .arg(app::durationText(elapsed), done > 0 ? app::durationText(eta) : tr("?"));
        const int best =
            app::pickRow(m_rows, m_runner->settings().pick, m_runner->settings().bounds);
        if (best >= 0)
            text += tr("; best so far (%1): accuracy %2, smoothness %3")
                        .arg(m_runner->settings().pick)
                        .arg(num(m_rows[static_cast<std::size_t>(best)].accuracy))
                        .arg(num(m_rows[static_cast<std::size_t>(best)].smoothness));
        if (m_stop)
            text = tr("Stopping… ") + text;
        m_status->setText(text);
    }
    if (m_done && m_worker.joinable())
        finishSearch();
    pollOverlay();
    if (!searching() && !m_overlayWorker.joinable())
        m_timer->stop();
}

void TuningPanel::finishSearch()
{
    m_worker.join(); // it has ended (m_done): no wait
    long proposed = 0;
    {
        const std::lock_guard<std::mutex> lock(m_mutex);
        m_rows = m_result.rows;
        m_interrupted = m_result.interrupted;
        proposed = m_result.proposed;
    }
    m_start->setEnabled(true);
    m_stopButton->setEnabled(false);
    m_scenarioList->setEnabled(true);
    m_ranges->setEnabled(true);
    m_familyBox->setEnabled(true);
    updateScatter();
    const int pick = app::pickRow(m_rows, m_runner->settings().pick, m_runner->settings().bounds);
    const double elapsed = m_clock.elapsed() / 1000.0;
    QString text =
        (m_interrupted ? tr("Stopped after %1 evaluations (%2)") : tr("Done: %1 evaluations in %2"))
            .arg(m_rows.size())
            .arg(app::durationText(elapsed));
    if (!m_interrupted && proposed > static_cast<long>(m_rows.size()))
        text += tr(" (%1 candidates proposed; a repeat runs once)").arg(proposed);
    if (!m_stopReason.isEmpty())
        text += tr(": %1").arg(m_stopReason);
    if (pick >= 0)
        text += tr("; pick (%1): evaluation %2, accuracy %3, smoothness %4")
                    .arg(m_runner->settings().pick)
                    .arg(m_rows[static_cast<std::size_t>(pick)].id)
                    .arg(num(m_rows[static_cast<std::size_t>(pick)].accuracy))
                    .arg(num(m_rows[static_cast<std::size_t>(pick)].smoothness));
    else
        text += tr("; no feasible point");
    // Repeated points are evaluated once: the bar ends at the evaluations made.
    m_progress->setRange(0, std::max(1, static_cast<int>(m_rows.size())));
    m_progress->setValue(static_cast<int>(m_rows.size()));
    fitProgressText();
    showMessage(text, false);
    if (pick >= 0)
        selectRow(pick);
    emit searchFinished();
}

QPair<double, double> paretoAccuracyRange(const std::vector<app::TuneRow> &rows, int pick,
                                          int *beyond)
{
    std::vector<double> xs;
    for (const app::TuneRow &r : rows)
        if (r.feasible && r.accuracy > 0 && std::isfinite(r.accuracy) && r.smoothness > 0 &&
            std::isfinite(r.smoothness))
            xs.push_back(r.accuracy);
    double lo = 1.0, hi = 1.0; // the paper's online settings are always in view
    double limit = 1.0;
    if (!xs.empty()) {
        std::vector<double> sorted = xs;
        std::sort(sorted.begin(), sorted.end());
        const double median = sorted[sorted.size() / 2];
        limit = std::max(1.0, 2.5 * median);
    }
    if (pick >= 0 && pick < static_cast<int>(rows.size()) &&
        std::isfinite(rows[std::size_t(pick)].accuracy))
        limit = std::max(limit, rows[static_cast<std::size_t>(pick)].accuracy);
    int off = 0;
    for (double x : xs) {
        if (x > limit) {
            ++off;
            continue;
        }
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
    if (beyond)
        *beyond = off;
    return {lo, hi};
}

void TuningPanel::updateScatter()
{
    m_points->clear();
    m_front->clear();
    m_pick->clear();
    double xMin = 1.0, xMax = 1.0, yMin = 1.0, yMax = 1.0;
    QList<QPointF> all;
    for (const app::TuneRow &r : m_rows) {
        if (!r.feasible || !(r.accuracy > 0) || !(r.smoothness > 0) || !std::isfinite(r.accuracy) ||
            !std::isfinite(r.smoothness))
            continue;
        all.append(QPointF(r.accuracy, r.smoothness));
        xMin = std::min(xMin, r.accuracy);
        xMax = std::max(xMax, r.accuracy);
        yMin = std::min(yMin, r.smoothness);
        yMax = std::max(yMax, r.smoothness);
    }
    m_points->replace(all);
    QList<QPointF> front;
    for (int i : app::paretoFront(m_rows))
        front.append(QPointF(m_rows[static_cast<std::size_t>(i)].accuracy,
                             m_rows[static_cast<std::size_t>(i)].smoothness));
    m_front->replace(front);
    if (m_runner) {
        const int pick =
            app::pickRow(m_rows, m_runner->settings().pick, m_runner->settings().bounds);
        if (pick >= 0)
            m_pick->append(m_rows[static_cast<std::size_t>(pick)].accuracy,
                           m_rows[static_cast<std::size_t>(pick)].smoothness);
    }
    const auto axes = m_chartView->chart()->axes();
    if (axes.size() == 2) {
        // Accuracy: the points near the paper's (1, 1) spread out, not crowded by an outlier
        // (a smooth, inaccurate point at 10 is on the front too): those beyond are counted in
        // the axis title.
        int off = 0;
        const int pickRowIndex =
            m_runner ? app::pickRow(m_rows, m_runner->settings().pick, m_runner->settings().bounds)
                     : -1;
        const QPair<double, double> range = paretoAccuracyRange(m_rows, pickRowIndex, &off);
        xMin = range.first;
        xMax = range.second;
        axes[0]->setTitleText(off > 0 ? tr("RMSE / paper's (%1 more →)").arg(off)
                                      : tr("RMSE / paper's"));
        const double pad = 0.08 * (xMax - xMin) + 0.02;
        axes[0]->setRange(std::max(0.0, xMin - pad), xMax + pad);
        // Ticks at round values (0, 2, 4 ..; 0.9, 1.0, 1.1 ..), with the decimals they need.
        if (auto *lin = qobject_cast<QValueAxis *>(axes[0])) {
            lin->applyNiceNumbers();
            const double step = (lin->max() - lin->min()) / std::max(1, lin->tickCount() - 1);
            const int decimals =
                step > 0 ? std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 4)
                         : 2;
            lin->setLabelFormat(QStringLiteral("%.") + QString::number(decimals) +
                                QLatin1Char('f'));
        }
        axes[1]->setRange(yMin / 1.5, yMax * 1.5);
        // Labels at the base's powers: within two decades, powers of 2 (0.25, 0.5, 1), so
        // that a narrow range still shows more than one value.
        if (auto *log = qobject_cast<QLogValueAxis *>(axes[1])) {
            const bool narrow = yMax * 1.5 < 100.0 * (yMin / 1.5);
            log->setBase(narrow ? 2.0 : 10.0);
            log->setMinorTickCount(narrow ? 0 : 8);
        }
    }
    m_chosen->clear();
    if (m_selected >= 0 && m_selected < static_cast<int>(m_rows.size()))
        m_chosen->append(m_rows[static_cast<std::size_t>(m_selected)].accuracy,
                         m_rows[static_cast<std::size_t>(m_selected)].smoothness);
}

void TuningPanel::selectRow(int i)
{
    if (i < 0 || i >= static_cast<int>(m_rows.size()) || !m_runner)
        return;
    m_selected = i;
    const app::TuneRow &r = m_rows[static_cast<std::size_t>(i)];
    m_chosen->clear();
    m_chosen->append(r.accuracy, r.smoothness);
    const app::TuneSettings &s = m_runner->settings();
    QStringList params;
    for (auto it = r.params.begin(); it != r.params.end(); ++it) {
        if (it.key() == QLatin1String("gamma_poles"))
            continue;
        QString v;
        if (it.value().isArray()) {
            QStringList parts;
            for (const QJsonValue &e : it.value().toArray())
                parts << num(e.toDouble());
            v = QLatin1Char('[') + parts.join(QStringLiteral(", ")) + QLatin1Char(']');
        } else if (it.value().isDouble()) {
            v = num(it.value().toDouble());
        } else {
            v = it.value().toString();
        }
        params << QStringLiteral("%1 = %2").arg(it.key(), v);
    }
    QStringList scores;
    for (std::size_t k = 0;
         k < r.scores.size() && k < static_cast<std::size_t>(s.scenarioNames.size()); ++k) {
        const QString name = s.scenarioNames[static_cast<int>(k)];
        const DisplayedUnits units = displayedUnits(name);
        scores << tr("%1: RMSE %2%3, TV(u) %4%5/s")
                      .arg(name)
                      .arg(num(r.scores[k].rmse * units.outputScale))
                      .arg(units.output)
                      .arg(num(r.scores[k].tvPerS))
                      .arg(units.input);
    }
    m_details->setText(tr("<b>Evaluation %1</b> (generation %2): accuracy %3, smoothness %4%5<br>"
                          "%6<br>%7")
                           .arg(r.id)
                           .arg(r.generation)
                           .arg(num(r.accuracy))
                           .arg(num(r.smoothness))
                           .arg(r.feasible ? QString() : tr(", infeasible: ") + r.note)
                           .arg(params.join(QStringLiteral("; ")).toHtmlEscaped(),
                                scores.join(QStringLiteral("\n"))
                                    .toHtmlEscaped()
                                    .replace(QLatin1Char('\n'), QStringLiteral("<br>"))));
    const bool riasmc = s.space.controller == QLatin1String("riasmc");
    m_load->setEnabled(riasmc && static_cast<bool>(m_hooks.loadJson));
    m_load->setToolTip(riasmc ? tr("Put this set into the Parameters tab as an edit: it reaches "
                                   "the run only when you press Apply there")
                              : tr("Only RIASMC sets go into the parameter editor; FLC and PID "
                                   "sets are loaded as presets (riasmc-tuner tune --out)"));
    runOverlay(i);
}

void TuningPanel::loadSelected()
{
    if (m_selected < 0 || !m_runner || !m_hooks.loadJson)
        return;
    const app::TuneRow &r = m_rows[static_cast<std::size_t>(m_selected)];
    try {
        // The tuned keys only (placed weights as the P̂, Q̂′ they resolve to): the rest
        // (orders, θ̂(0), limits) stays the rig's own.
        const RiasmcParams t = app::buildRunConfig(app::bestPreset(*m_runner, r)).riasmc;
        auto list = [](const Poly &p) {
            QJsonArray a;
            for (int i = 0; i < p.size(); ++i)
                a.append(p[i]);
            return a;
        };
        QJsonObject c{{QStringLiteral("epsilon"), t.epsilon},
                      {QStringLiteral("chi_bar"), t.chiBar},
                      {QStringLiteral("weights"),
                       t.fixedWeights ? QStringLiteral("fixed") : QStringLiteral("online")}};
        if (t.fixedWeights) {
            c.insert(QStringLiteral("p_fixed"), list(t.pFixed));
            c.insert(QStringLiteral("q_fixed"), list(t.qFixed));
        } else {
            c.insert(QStringLiteral("gamma"), list(t.gamma));
        }
        ParamValues edited;
        const QString note = m_hooks.loadJson(c, &edited);
        m_pendingLoad = tr("tuned evaluation %1").arg(r.id);
        m_pendingParams = edited;
        showMessage(tr("Evaluation %1 is in the parameter editor: check it, then press Apply "
                       "there%2.")
                        .arg(r.id)
                        .arg(note.isEmpty() ? QString() : QStringLiteral(" (") + note + ')'),
                    !note.isEmpty());
    } catch (const app::ConfigError &e) {
        showMessage(tr("Load refused: %1").arg(e.message), true);
    }
}

void TuningPanel::recordApplied(const ParamValues &before, const ParamValues &after)
{
    const bool tuned = !m_pendingLoad.isEmpty() && after == m_pendingParams;
    m_history->record(before, after, tuned ? m_pendingLoad : QString());
    m_pendingLoad.clear();
}

void TuningPanel::runOverlay(int row)
{
    if (!m_hooks.overlay || m_overlayWorker.joinable())
        return; // one at a time: a click while one runs is not queued
    QJsonObject preset;
    try {
        preset = app::bestPreset(*m_runner, m_rows[static_cast<std::size_t>(row)]);
    } catch (const app::ConfigError &e) {
        showMessage(e.message, true);
        return;
    }
    m_overlayRow = row;
    m_overlaySearch = m_searchCount;
    // Named with its scenario: the search's first, not necessarily the live run's.
    m_overlayName = tr("tuned #%1 on %2")
                        .arg(m_rows[static_cast<std::size_t>(row)].id)
                        .arg(m_runner->settings().scenarioNames.value(0));
    m_overlayDone = false;
    m_overlayStore.reset();
    m_overlayError.clear();
    m_overlayWorker = std::thread([this, preset] {
        std::unique_ptr<SeriesStore> store;
        QString error;
        try {
            const app::RunConfig config = app::buildRunConfig(preset);
            app::RunOptions options;
            options.pacing.mode = Pacing::Mode::Fast;
            options.collect = true;
            options.stop = &m_overlayStop;
            const app::RunResult run = app::executeRun(config, options);
            if (run.status != app::RunResult::Status::Ok) {
                error = run.message;
            } else if (!run.samples.empty()) {
                store = std::make_unique<SeriesStore>(run.samples.size(), 0);
                store->setAverageSamples(SeriesStore::averageSamplesFor(run.samplePeriod));
                for (const Sample &s : run.samples)
                    store->append(s);
            }
        } catch (const app::ConfigError &e) {
            error = e.message;
        }
        const std::lock_guard<std::mutex> lock(m_mutex);
        m_overlayStore = std::move(store);
        m_overlayError = error;
        m_overlayDone = true;
    });
    m_timer->start();
}

void TuningPanel::pollOverlay()
{
    if (!m_overlayDone || !m_overlayWorker.joinable())
        return;
    m_overlayWorker.join();
    std::unique_ptr<SeriesStore> store;
    QString error;
    {
        const std::lock_guard<std::mutex> lock(m_mutex);
        store = std::move(m_overlayStore);
        error = m_overlayError;
    }
    if (!store) {
        if (!error.isEmpty())
            showMessage(tr("Overlay: %1").arg(error), true);
        return;
    }
    const int row = m_overlayRow;
    if (m_overlaySearch != m_searchCount)
        return; // a point of the last search: a new one has begun since
    m_hooks.overlay(m_overlayName, std::move(store));
    ++m_overlaysLoaded;
    emit overlayLoaded(row);
    // A point clicked while this one ran: its overlay now.
    if (m_selected != row && m_selected >= 0)
        runOverlay(m_selected);
}

void TuningPanel::showMessage(const QString &text, bool error)
{
    m_status->setText(text);
    m_status->setStyleSheet(error ? QStringLiteral("color: #b00020;") : QString());
}

QString TuningPanel::statusText() const
{
    return m_status->text();
}

QString TuningPanel::detailsText() const
{
    return m_details->text();
}

QString TuningPanel::guidePath()
{
    // Installed: PREFIX/share/doc/riasmc-tuner beside PREFIX/bin; in a build tree: the
    // sources' docs/.
    const QString bin = QCoreApplication::applicationDirPath();
    const QStringList candidates = {
        QDir(bin).filePath(QStringLiteral("../share/doc/riasmc-tuner/tuning-guide.md")),
#ifdef RIASMC_DOCS_SOURCE_DIR
        QStringLiteral(RIASMC_DOCS_SOURCE_DIR "/tuning-guide.md"),
#endif
    };
    for (const QString &c : candidates)
        if (QFileInfo(c).isFile())
            return QFileInfo(c).canonicalFilePath();
    return QString();
}

void TuningPanel::openGuide(const QString &anchor)
{
    const QString path = guidePath();
    if (path.isEmpty()) {
        showMessage(tr("The tuning guide (docs/tuning-guide.md) is not installed here."), true);
        return;
    }
    if (m_hooks.openGuide) {
        m_hooks.openGuide(path, anchor);
        return;
    }
    QUrl url = QUrl::fromLocalFile(path);
    if (!anchor.isEmpty())
        url.setFragment(anchor);
    QDesktopServices::openUrl(url); // hands over to the desktop: does not wait
}

} // namespace riasmc::ui
