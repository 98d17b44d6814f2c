#include "ui/main_window.h"

#include "app/engine/recorder.h"
#include "app/param_json.h"
#include "app/run_session.h"
#include "app/runner.h"
#include "devices/plugin_loader.h"
#include "ui/app_icon.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/operator_guard.h"
#include "ui/param_editor.h"
#include "ui/run_csv.h"
#include "ui/tuning_panel.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QSettings>
#include <QShortcut>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

namespace riasmc::ui {

namespace {

constexpr int kFrameMs = 30; // 33 frames per second

QString fmt(double v, int digits = 4)
{
    return std::isfinite(v) ? QString::number(v, 'g', digits) : QStringLiteral("–");
}

/// "controller.epsilon" -> "ε" for the plot markers.
QString shortKey(const std::string &key)
{
    static const QList<QPair<QString, QString>> names = {
        {QStringLiteral("controller.epsilon"), QStringLiteral("ε")},
        {QStringLiteral("controller.chi_bar"), QStringLiteral("χ̄")},
        {QStringLiteral("controller.gamma"), QStringLiteral("Γ")},
        {QStringLiteral("controller.theta0"), QStringLiteral("θ̂(0)")},
        {QStringLiteral("controller.sigma0"), QStringLiteral("σ̂(0)")},
        {QStringLiteral("controller.r0"), QStringLiteral("r(0)")},
        {QStringLiteral("controller.p_fixed"), QStringLiteral("P̂")},
        {QStringLiteral("controller.q_fixed"), QStringLiteral("Q̂′")},
        {QStringLiteral("controller.u_min"), QStringLiteral("u_min")},
        {QStringLiteral("controller.u_max"), QStringLiteral("u_max")},
        {QStringLiteral("controller.type"), QStringLiteral("weights")}};
    const QString k = QString::fromStdString(key);
    for (const auto &[full, symbol] : names)
        if (full == k)
            return symbol;
    return k.section(QLatin1Char('.'), -1);
}

/// While a run is on, the GUI thread leaves the last CPU to the control thread: the loop's
/// threads are started with every CPU allowed (threads inherit their creator's mask), and the
/// GUI thread then keeps to the others, so that the scheduler can wake the control thread
/// where the GUI is not painting. allCpus = true gives the GUI thread every CPU back.
void placeGuiThread(bool allCpus)
{
    const int n = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
    if (n < 2 || n > CPU_SETSIZE || qEnvironmentVariableIsSet("RIASMC_GUI_NO_PIN"))
        return;
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int i = 0; i < (allCpus ? n : n - 1); ++i)
        CPU_SET(i, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

} // namespace

MainWindow::MainWindow(QWidget *parent) : QMainWindow(parent)
{
    setWindowTitle(tr("RIASMC Tuner"));
    setWindowIcon(appIcon());
    // First, so that it sees every widget polished (wheel focus) and every key press.
    m_guard = new OperatorGuard(this);
    connect(m_guard, &OperatorGuard::eStopRequested, this, &MainWindow::eStop);
    buildUi();
    m_guard->setEStopButton(m_eStopButton);
    connectTuningPanel(*this, *m_tuningPanel);
    // Everything usable (nothing overlapping or clipped) from 1024x700 up.
    setMinimumSize(1024, 700);
    buildMenus();
    const QByteArray env = qgetenv("RIASMC_RUNS_DIR");
    m_runsFolder =
        !env.isEmpty()
            ? QString::fromLocal8Bit(env)
            : QSettings()
                  .value(QStringLiteral("runs/folder"),
                         QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) +
                             QStringLiteral("/runs"))
                  .toString();
    m_devicePanel->setBackends(app::pluginRegistry());
    restoreSettings();
    m_timer = new QTimer(this);
    m_timer->setTimerType(Qt::PreciseTimer);
    connect(m_timer, &QTimer::timeout, this, &MainWindow::frame);
    m_timer->start(kFrameMs);
    updateStatus();
}

MainWindow::~MainWindow()
{
    if (m_session) {
        m_session->requestStop();
        m_session->finish(nullptr);
    }
}

void MainWindow::buildUi()
{
    m_dashboard = new Dashboard;
    m_editor = new ParamEditor;
    m_devicePanel = new DevicePanel;

    // Run control: always visible above the tabs.
    m_stateLabel = new QLabel;
    m_stateLabel->setObjectName(QStringLiteral("runState"));
    m_stateLabel->setAlignment(Qt::AlignCenter);
    m_stateLabel->setMinimumHeight(30);
    QFont big = m_stateLabel->font();
    big.setPointSize(big.pointSize() + 2);
    big.setBold(true);
    m_stateLabel->setFont(big);
    m_eStopButton = new QPushButton(tr("E-STOP  (Esc)"));
    m_eStopButton->setObjectName(QStringLiteral("eStop"));
    m_eStopButton->setMinimumHeight(56);
    m_eStopButton->setFont(big);
    m_eStopButton->setStyleSheet(
        QStringLiteral("QPushButton { background: #c62828; color: white; border: 3px solid #7f0000;"
                       " border-radius: 6px; font-size: 18pt; font-weight: bold; }"
                       " QPushButton:pressed { background: #8e0000; }"));
    m_eStopButton->setToolTip(
        tr("Emergency stop: hold the device's safe output (recording goes "
           "on). Acts on the press. Shortcut: Esc, in every window of the application, "
           "also with a menu, pop-up or dialog open."));
    m_startButton = new QPushButton(tr("Start (F5)"));
    m_startButton->setObjectName(QStringLiteral("start"));
    m_stopButton = new QPushButton(tr("Stop (Shift+F5)"));
    m_stopButton->setObjectName(QStringLiteral("stop"));
    m_resetEStopButton = new QPushButton(tr("Reset E-STOP"));
    m_resetEStopButton->setObjectName(QStringLiteral("resetEStop"));
    m_resetEstimatorButton = new QPushButton(tr("Reset estimator"));
    m_resetEstimatorButton->setObjectName(QStringLiteral("resetEstimator"));
    m_resetEstimatorButton->setToolTip(
        tr("Puts θ̂, σ̂, r back to θ̂(0), σ̂(0), r(0) at the next cycle: the controller "
           "re-adapts from there, and u may drop (on the SMA rig to 0 for about 0.3 s). "
           "Asks first while a run is on."));
    m_controllerBox = new QComboBox;
    m_controllerBox->setObjectName(QStringLiteral("controllerType"));
    m_controllerBox->setToolTip(tr("The controller of the run; each has its own parameters in "
                                   "the Parameters tab"));
    m_presetBox = new QComboBox;
    m_presetBox->setObjectName(QStringLiteral("preset"));
    for (const auto &[name, description] : app::builtinPresets()) {
        m_presetBox->addItem(name, name);
        m_presetBox->setItemData(m_presetBox->count() - 1, description, Qt::ToolTipRole);
    }
    m_modifiedLabel = new QLabel;
    m_modifiedLabel->setObjectName(QStringLiteral("presetModified"));
    m_scenarioBox = new QComboBox;
    m_scenarioBox->setObjectName(QStringLiteral("scenario"));
    m_paceBox = new QComboBox;
    m_paceBox->setObjectName(QStringLiteral("pace"));
    m_paceBox->addItem(tr("real time"));
    m_paceBox->addItem(tr("10× real time"));
    m_paceBox->addItem(tr("as fast as possible"));
    // The live stream (PlotJuggler's UDP server, a notebook): off unless ticked.
    m_streamBox = new QCheckBox; // its row is labelled: the URL keeps the width (1024x700)
    m_streamBox->setObjectName(QStringLiteral("stream"));
    m_streamBox->setToolTip(tr("Send every sample (decimated to the rate) as JSON over UDP, "
                               "e.g. to PlotJuggler's UDP server (JSON protocol)"));
    m_streamUrl = new QLineEdit(QStringLiteral("udp://127.0.0.1:9870"));
    m_streamUrl->setObjectName(QStringLiteral("streamUrl"));
    m_streamUrl->setMinimumWidth(
        m_streamUrl->fontMetrics().horizontalAdvance(m_streamUrl->text() + QStringLiteral("  ")) +
        12); // the default URL never clipped
    m_streamRate = new QDoubleSpinBox;
    m_streamRate->setObjectName(QStringLiteral("streamRate"));
    m_streamRate->setRange(1.0, 10000.0);
    m_streamRate->setDecimals(0);
    m_streamRate->setValue(50.0);
    m_streamRate->setSuffix(tr(" Hz"));
    m_durationBox = new QDoubleSpinBox;
    m_durationBox->setObjectName(QStringLiteral("duration"));
    m_durationBox->setRange(0.0, 1e6);
    m_durationBox->setDecimals(1);
    m_durationBox->setSuffix(tr(" s"));
    m_durationBox->setSpecialValueText(tr("as in preset"));
    m_messageLabel = new QLabel;
    m_messageLabel->setObjectName(QStringLiteral("runMessage"));
    m_messageLabel->setWordWrap(false); // elided to two lines by showMessage()
    m_messageLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_metricsLabel = new QLabel;
    m_metricsLabel->setObjectName(QStringLiteral("metrics"));
    m_metricsLabel->setWordWrap(false); // two lines of its own (no height-for-width);
    // Fixed heights, and no say in the panel's width: a long message (a path) neither moves
    // the buttons below nor widens the panel. The whole text is in the tooltip.
    const int line = m_messageLabel->fontMetrics().lineSpacing();
    for (QLabel *l : {m_messageLabel, m_metricsLabel}) {
        l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        l->setAlignment(Qt::AlignLeft | Qt::AlignTop);
    }
    m_messageLabel->setFixedHeight(2 * line + 4);
    m_metricsLabel->setFixedHeight(2 * line + 4);

    auto *runBox = new QGroupBox(tr("Run"));
    auto *runLayout = new QVBoxLayout(runBox);
    runLayout->setSpacing(4);
    runLayout->setContentsMargins(6, 4, 6, 4);
    runLayout->addWidget(m_stateLabel);
    runLayout->addWidget(m_eStopButton);
    auto *buttons = new QGridLayout;
    buttons->addWidget(m_startButton, 0, 0);
    buttons->addWidget(m_stopButton, 0, 1);
    buttons->addWidget(m_resetEstimatorButton, 1, 0);
    buttons->addWidget(m_resetEStopButton, 1, 1);
    runLayout->addLayout(buttons);
    auto *choose = new QFormLayout;
    auto *presetRow = new QHBoxLayout;
    presetRow->addWidget(m_presetBox, 1);
    presetRow->addWidget(m_modifiedLabel);
    choose->addRow(tr("Preset"), presetRow);
    choose->addRow(tr("Controller"), m_controllerBox);
    choose->addRow(tr("Scenario"), m_scenarioBox);
    auto *timing = new QHBoxLayout;
    timing->addWidget(m_durationBox, 1);
    timing->addWidget(new QLabel(tr("Pacing")));
    timing->addWidget(m_paceBox, 2);
    choose->addRow(tr("Duration"), timing);
    auto *streamRow = new QHBoxLayout;
    streamRow->addWidget(m_streamBox);
    streamRow->addWidget(m_streamUrl, 1);
    streamRow->addWidget(m_streamRate);
    choose->addRow(tr("Stream"), streamRow);
    runLayout->addLayout(choose);
    runLayout->addWidget(m_metricsLabel);
    runLayout->addWidget(m_messageLabel);

    // Files and event log tab.
    m_eventList = new QListWidget;
    m_eventList->setObjectName(QStringLiteral("eventLog"));
    m_filesLabel = new QLabel;
    m_filesLabel->setWordWrap(true);
    m_filesLabel->setTextInteractionFlags(Qt::TextSelectableByMouse);
    auto *filesTab = new QWidget;
    auto *filesLayout = new QVBoxLayout(filesTab);
    auto *fileButtons = new QGridLayout;
    auto addFileButton = [&](const QString &text, const char *name, int row, int column,
                             auto slot) {
        auto *b = new QPushButton(text);
        b->setObjectName(QLatin1String(name));
        fileButtons->addWidget(b, row, column);
        connect(b, &QPushButton::clicked, this, slot);
        return b;
    };
    addFileButton(tr("Export CSV…"), "exportCsv", 0, 0, [this] {
        openFileDialog(tr("Export run CSV"), QString(), tr("CSV (*.csv)"), true,
                       [this](const QString &path) {
                           QString error;
                           if (!exportCsv(path, &error))
                               showMessage(error, true);
                       });
    });
    addFileButton(tr("Plots to PNG…"), "savePng", 0, 1, [this] {
        openFileDialog(tr("Save plots"), QString(), tr("PNG image (*.png)"), true,
                       [this](const QString &path) {
                           QString error;
                           if (!savePlotsPng(path, &error))
                               showMessage(error, true);
                       });
    });
    addFileButton(tr("Overlay a run…"), "openOverlay", 1, 0, [this] {
        openFileDialog(tr("Overlay a previous run"), m_runsFolder, tr("Run CSV (*.csv)"), false,
                       [this](const QString &path) {
                           QString error;
                           if (!openOverlay(path, &error))
                               showMessage(error, true);
                       });
    });
    addFileButton(tr("Clear overlays"), "clearOverlays", 1, 1, [this] {
        m_dashboard->clearOverlays();
        m_dashboard->replot();
    });
    filesLayout->addLayout(fileButtons);
    filesLayout->addWidget(m_filesLabel);
    filesLayout->addWidget(new QLabel(tr("Event log of the run (also in NAME.events.csv):")));
    filesLayout->addWidget(m_eventList, 1);

    auto scrolled = [](QWidget *w) {
        auto *area = new QScrollArea;
        area->setWidget(w);
        area->setWidgetResizable(true);
        area->setFrameShape(QFrame::NoFrame);
        return area;
    };
    m_tabs = new QTabWidget;
    m_tabs->setObjectName(QStringLiteral("sideTabs"));
    m_baselineEditor = new ParamEditor;
    m_baselineEditor->hide();
    auto *paramsTab = new QWidget;
    auto *paramsLayout = new QVBoxLayout(paramsTab);
    paramsLayout->setContentsMargins(0, 0, 0, 0);
    paramsLayout->addWidget(m_baselineEditor, 1);
    paramsLayout->addWidget(m_editor, 1); // scrolls its fields, keeps Apply in view
    m_tabs->addTab(paramsTab, tr("Parameters"));
    m_tabs->addTab(scrolled(m_devicePanel), tr("Device"));
    m_tabs->addTab(filesTab, tr("Files && events"));
    m_tuningPanel = new TuningPanel; // the Tuning tab: its hooks in ui/tuning_hooks.cpp
    m_tabs->addTab(m_tuningPanel, tr("Tuning"));

    auto *side = new QWidget;
    auto *sideLayout = new QVBoxLayout(side);
    sideLayout->setContentsMargins(4, 4, 4, 4);
    // The run box keeps its full height (it has no word-wrapped text to trade height for
    // width): the tabs below take what is left.
    runBox->setSizePolicy(QSizePolicy::Preferred, QSizePolicy::Fixed);
    runBox->ensurePolished(); // style sheet fonts applied: its real height
    runBox->setFixedHeight(runBox->minimumSizeHint().height());
    // The tabs take what is left (their pages scroll), never the run box's share: a
    // vertical splitter holds both to their minimum heights (a box layout gave the run box
    // less than its fixed height at 1024x700, the tabs covering its last lines).
    m_tabs->setMinimumHeight(200);
    auto *sideSplit = new QSplitter(Qt::Vertical);
    sideSplit->setObjectName(QStringLiteral("sideSplitter"));
    sideSplit->addWidget(runBox);
    sideSplit->addWidget(m_tabs);
    sideSplit->setCollapsible(0, false);
    sideSplit->setCollapsible(1, false);
    sideSplit->setStretchFactor(0, 0);
    sideSplit->setStretchFactor(1, 1);
    sideLayout->addWidget(sideSplit, 1);
    side->setMinimumWidth(340);

    m_splitter = new QSplitter(Qt::Horizontal);
    m_splitter->setObjectName(QStringLiteral("mainSplitter"));
    m_splitter->addWidget(m_dashboard);
    m_splitter->addWidget(side);
    m_splitter->setStretchFactor(0, 1);
    m_splitter->setStretchFactor(1, 0);
    m_splitter->setSizes({1000, 380});
    setCentralWidget(m_splitter);

    m_statusRun = new QLabel;
    statusBar()->addPermanentWidget(m_statusRun);

    connect(m_startButton, &QPushButton::clicked, this, [this] { startRun(); });
    connect(m_stopButton, &QPushButton::clicked, this, &MainWindow::stopRun);
    connect(m_eStopButton, &QPushButton::pressed, this, &MainWindow::eStop); // on the press
    connect(m_resetEStopButton, &QPushButton::clicked, this, &MainWindow::resetEStop);
    connect(m_resetEstimatorButton, &QPushButton::clicked, this,
            &MainWindow::requestEstimatorReset);
    for (ParamEditor *editor : {m_editor, m_baselineEditor})
        connect(editor, &ParamEditor::applyRequested, this,
                [this, editor](const ParamValues &v) { onApplyRequested(editor, v); });
    connect(m_presetBox, qOverload<int>(&QComboBox::activated), this, &MainWindow::onPresetChosen);
    connect(m_scenarioBox, qOverload<int>(&QComboBox::currentIndexChanged), this,
            &MainWindow::onScenarioChosen);
    connect(m_controllerBox, qOverload<int>(&QComboBox::activated), this,
            [this](int i) { setControllerType(m_controllerBox->itemData(i).toString()); });
    connect(m_paceBox, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int i) { m_pace = static_cast<PaceChoice>(i); });
    connect(m_durationBox, qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this](double v) { m_duration = v; });
    connect(m_devicePanel, &DevicePanel::connectRequested, this, [this] { connectDevice(); });
    connect(m_devicePanel, &DevicePanel::backendChanged, this, [this] {
        // The last backend's error and fault are not this one's.
        m_devicePanel->setError(QString());
        m_devicePanel->setStats(QString());
        if (m_state == RunState::Fault) {
            showMessage(QString(), false);
            setState(RunState::Idle);
        }
        refreshPlotSetup();
    });
    connect(m_devicePanel, &DevicePanel::disconnectRequested, this, &MainWindow::disconnectDevice);
    // Esc: the OperatorGuard (no QShortcut: a menu bar in keyboard mode would swallow it).
}

void MainWindow::buildMenus()
{
    QMenu *file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Load preset…"), QKeySequence::Open, this, [this] {
        if (const QString why = presetLoadRefusal(); !why.isEmpty()) {
            showMessage(why, true); // refused before any dialog opens
            return;
        }
        openFileDialog(tr("Load preset"), QString(), tr("Preset (*.json)"), false,
                       [this](const QString &path) {
                           QString error;
                           if (!loadPresetFile(path, &error))
                               showMessage(error, true);
                       });
    });
    file->addAction(tr("&Save preset…"), QKeySequence::Save, this, [this] {
        openFileDialog(tr("Save preset"), QString(), tr("Preset (*.json)"), true,
                       [this](const QString &path) {
                           QString error;
                           if (!savePresetFile(path, &error))
                               showMessage(error, true);
                       });
    });
    file->addSeparator();
    file->addAction(tr("&Quit"), QKeySequence::Quit, this, &QWidget::close);
    QMenu *run = menuBar()->addMenu(tr("&Run"));
    run->addAction(tr("&Start"), QKeySequence(Qt::Key_F5), this, [this] { startRun(); });
    run->addAction(tr("S&top"), QKeySequence(Qt::SHIFT | Qt::Key_F5), this, &MainWindow::stopRun);
    run->addAction(tr("&Reset estimator…"), this, &MainWindow::requestEstimatorReset);
    run->addAction(tr("Reset &E-STOP"), this, &MainWindow::resetEStop);
    run->addAction(tr("&Connect device"), this, [this] { connectDevice(); });
    run->addAction(tr("&Disconnect device"), this, &MainWindow::disconnectDevice);
    QMenu *view = menuBar()->addMenu(tr("&View"));
    view->addAction(tr("&Pause / resume plots"), QKeySequence(Qt::Key_F6), this,
                    [this] { m_dashboard->setPaused(!m_dashboard->paused()); });
    view->addAction(tr("Window 10 s"), QKeySequence(Qt::CTRL | Qt::Key_1), this,
                    [this] { m_dashboard->setWindow(Dashboard::Window::Seconds10); });
    view->addAction(tr("Window 60 s"), QKeySequence(Qt::CTRL | Qt::Key_2), this,
                    [this] { m_dashboard->setWindow(Dashboard::Window::Seconds60); });
    view->addAction(tr("Window: all"), QKeySequence(Qt::CTRL | Qt::Key_3), this,
                    [this] { m_dashboard->setWindow(Dashboard::Window::All); });
    QMenu *help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Shortcuts"), this, [this] {
        showNote(tr("Shortcuts"),
                 tr("Esc\tE-STOP (safe output, latched)\nF5\tStart\nShift+F5\tStop\n"
                    "Ctrl+Return\tApply parameters\nF6\tPause / resume plots\n"
                    "Ctrl+1/2/3\tTime window 10 s / 60 s / all\n\nWhile paused: drag to zoom, "
                    "wheel zooms time (Shift+wheel: value), right-drag or arrows pan, double-click "
                    "fits."));
    });
}

void MainWindow::restoreSettings()
{
    QSettings s;
    restoreGeometry(s.value(QStringLiteral("window/geometry")).toByteArray());
    restoreState(s.value(QStringLiteral("window/state")).toByteArray());
    m_splitter->restoreState(s.value(QStringLiteral("window/splitter")).toByteArray());
    m_paceBox->setCurrentIndex(s.value(QStringLiteral("run/pace"), 0).toInt());
    m_dashboard->setWindow(
        static_cast<Dashboard::Window>(s.value(QStringLiteral("plots/window"), 1).toInt()));
    const QString last =
        s.value(QStringLiteral("preset/last"), QStringLiteral("sma-setpoint-500g")).toString();
    if (!selectPreset(last))
        selectPreset(QStringLiteral("sma-setpoint-500g"));
}

void MainWindow::saveSettings()
{
    QSettings s;
    s.setValue(QStringLiteral("window/geometry"), saveGeometry());
    s.setValue(QStringLiteral("window/state"), saveState());
    s.setValue(QStringLiteral("window/splitter"), m_splitter->saveState());
    s.setValue(QStringLiteral("run/pace"), m_paceBox->currentIndex());
    s.setValue(QStringLiteral("plots/window"), static_cast<int>(m_dashboard->window()));
    s.setValue(QStringLiteral("preset/last"), m_presetName);
}

void MainWindow::closeEvent(QCloseEvent *event)
{
    saveSettings();
    if (m_session) {
        m_session->requestStop();
        closeSession();
    }
    event->accept();
}

bool MainWindow::selectPreset(const QString &nameOrPath, QString *error)
{
    QJsonObject preset;
    try {
        preset = app::loadPreset(nameOrPath);
        app::buildRunConfig(preset); // validates
    } catch (const app::ConfigError &e) {
        if (error)
            *error = e.message;
        return false;
    }
    m_preset = preset;
    m_presetName = nameOrPath;
    int i = m_presetBox->findData(nameOrPath);
    if (i < 0) {
        m_presetBox->addItem(QFileInfo(nameOrPath).fileName(), nameOrPath);
        i = m_presetBox->count() - 1;
    }
    m_presetBox->setCurrentIndex(i);
    applyPresetToUi();
    return true;
}

void MainWindow::onPresetChosen(int index)
{
    QString error;
    const QString name = m_presetBox->itemData(index).toString();
    if (!selectPreset(name, &error))
        showMessage(error, true);
    else
        showMessage(tr("Loaded preset %1").arg(name), false);
}

void MainWindow::applyPresetToUi()
{
    const app::RunConfig config = app::buildRunConfig(m_preset);
    m_editor->setParams(config.riasmc);
    {
        const QSignalBlocker blockController(m_controllerBox);
        m_controllerBox->clear();
        m_controllerBox->addItem(tr("RIASMC"), QStringLiteral("riasmc"));
        if (config.plantType == QLatin1String("sma")) { // the baselines model the SMA rig
            m_controllerBox->addItem(tr("PID (baseline)"), QStringLiteral("pid"));
            m_controllerBox->addItem(tr("FLC (baseline)"), QStringLiteral("flc"));
        }
    }
    setControllerType(config.controllerType);
    // Scenarios (experiments: the scenario section with the plant's disturbances): the
    // preset's own, and those of the built-ins for the same plant.
    const QSignalBlocker block(m_scenarioBox);
    m_scenarioBox->clear();
    m_scenario = app::experimentOf(m_preset);
    m_scenarioBox->addItem(tr("as in the preset"), m_scenario);
    const QString plant =
        m_preset.value(QStringLiteral("plant")).toObject().value(QStringLiteral("type")).toString();
    for (const auto &[name, description] : app::builtinPresets()) {
        if (name == m_presetName)
            continue;
        try {
            const QJsonObject other = app::loadPreset(name);
            if (other.value(QStringLiteral("plant")).toObject().value(QStringLiteral("type")) !=
                plant)
                continue;
            const QJsonObject scenario = app::experimentOf(other);
            if (scenario == m_scenario)
                continue;
            m_scenarioBox->addItem(tr("scenario of %1").arg(name), scenario);
            m_scenarioBox->setItemData(m_scenarioBox->count() - 1, description, Qt::ToolTipRole);
        } catch (const app::ConfigError &) {
        }
    }
    m_devicePanel->selectBackend(config.deviceType, app::deviceSettings(config));
    setWindowTitle(tr("RIASMC Tuner — %1").arg(QFileInfo(m_presetName).fileName()));
    m_baseline = app::flattenedParameters(effectivePreset());
    refreshPlotSetup();
    // A plant sampled once a second (paper-section5: k counts samples) is not watched in
    // real time: 10x, with the whole run in view.
    if (m_dashboard->setup().timeUnit != QLatin1String("s")) {
        setPace(PaceChoice::TenTimes);
        m_dashboard->setWindow(Dashboard::Window::All);
    }
    updateModified();
}

void MainWindow::setControllerType(const QString &type)
{
    const bool riasmc = type.startsWith(QLatin1String("riasmc"));
    m_controllerType = type;
    const int i = m_controllerBox->findData(riasmc ? QStringLiteral("riasmc") : type);
    if (i >= 0)
        m_controllerBox->setCurrentIndex(i);
    m_editor->setEditable(riasmc, tr("Controller %1: the RIASMC parameters do not apply; its "
                                     "own are above.")
                                      .arg(type));
    m_baselineEditor->setVisible(!riasmc);
    if (!riasmc)
        m_baselineEditor->setController(type,
                                        m_preset.value(QStringLiteral("controller")).toObject());
}

PlotSetup MainWindow::plotSetupFor(const app::RunConfig &config, const dev::DeviceInfo &info,
                                   double samplePeriod) const
{
    PlotSetup setup;
    setup.timeUnit = app::timeUnitFor(config, samplePeriod) == QLatin1String("s")
                         ? QStringLiteral("s")
                         : tr("samples");
    setup.outputName = QString::fromStdString(info.inputName);
    setup.outputUnit = QString::fromStdString(info.inputUnit);
    setup.inputName = QString::fromStdString(info.outputName);
    setup.inputUnit = QString::fromStdString(info.outputUnit);
    const bool riasmc = config.controllerType.startsWith(QLatin1String("riasmc"));
    setup.uMin =
        riasmc && std::isfinite(config.riasmc.uMin) ? config.riasmc.uMin : info.outputRange.min;
    setup.uMax =
        riasmc && std::isfinite(config.riasmc.uMax) ? config.riasmc.uMax : info.outputRange.max;
    setup.nb = config.riasmc.nb;
    setup.na = config.riasmc.na;
    setup.samplePeriod = samplePeriod;
    return setup;
}

void MainWindow::refreshPlotSetup()
{
    // Names and units before the first run: the backend's description, and for the
    // simulated plant the plant itself (configured here, nothing started).
    if (m_session)
        return;
    app::RunConfig config;
    try {
        config = app::buildRunConfig(effectivePreset());
    } catch (const app::ConfigError &) {
        return;
    }
    const dev::DeviceFactory *f = app::pluginRegistry().factory(m_devicePanel->backend());
    if (!f)
        return;
    dev::DeviceInfo info = f->describe();
    if (m_devicePanel->backend() == QLatin1String("sim")) {
        std::unique_ptr<dev::Device> d = f->create();
        if (d && d->configure(m_devicePanel->settings()).ok)
            info = d->info();
    }
    const double ts = !info.samplePeriods.empty() ? info.samplePeriods.front() : 0.005;
    const PlotSetup setup = plotSetupFor(config, info, ts);
    const PlotSetup &now = m_dashboard->setup();
    if (setup.timeUnit != now.timeUnit || setup.outputName != now.outputName ||
        setup.outputUnit != now.outputUnit || setup.inputName != now.inputName ||
        setup.inputUnit != now.inputUnit || setup.uMin != now.uMin || setup.uMax != now.uMax ||
        setup.nb != now.nb || setup.na != now.na || setup.samplePeriod != now.samplePeriod)
        m_dashboard->configure(setup);
}

void MainWindow::updateModified()
{
    const QStringList now = app::flattenedParameters(effectivePreset());
    QMap<QString, QString> before, after;
    for (const QString &line : m_baseline)
        before.insert(line.section(QStringLiteral(" = "), 0, 0),
                      line.section(QStringLiteral(" = "), 1));
    for (const QString &line : now)
        after.insert(line.section(QStringLiteral(" = "), 0, 0),
                     line.section(QStringLiteral(" = "), 1));
    QStringList diff;
    QStringList keys = before.keys() + after.keys();
    keys.removeDuplicates();
    keys.sort();
    for (const QString &k : keys)
        if (before.value(k, tr("(none)")) != after.value(k, tr("(none)")))
            diff << QStringLiteral("%1: %2 → %3")
                        .arg(k, before.value(k, tr("(none)")), after.value(k, tr("(none)")));
    m_modifiedDiff = diff;
    if (diff.isEmpty()) {
        m_modifiedLabel->setText(QString());
        m_modifiedLabel->setToolTip(QString());
    } else {
        m_modifiedLabel->setText(tr("<b>modified</b> (%1)").arg(diff.size()));
        m_modifiedLabel->setStyleSheet(QStringLiteral("color: #b35c00;"));
        m_modifiedLabel->setToolTip(
            tr("Differs from preset %1:\n%2")
                .arg(QFileInfo(m_presetName).fileName(), diff.join(QLatin1Char('\n'))));
    }
}

QString MainWindow::startRefusal() const
{
    if (!m_controllerType.startsWith(QLatin1String("riasmc"))) {
        if (!m_baselineEditor->reason().isEmpty())
            return tr("Start refused: %1. Correct the field or Revert.")
                .arg(m_baselineEditor->reason());
        if (m_baselineEditor->canApply())
            return tr("Start refused: the parameter editor has edits not applied. Apply or "
                      "Revert them first (the run would not use them).");
        try {
            app::buildRunConfig(effectivePreset());
        } catch (const app::ConfigError &e) {
            return tr("Start refused: %1").arg(e.message);
        }
        return QString();
    }
    if (!m_editor->reason().isEmpty())
        return tr("Start refused: %1. Correct the field or Revert.").arg(m_editor->reason());
    if (m_editor->canApply())
        return tr("Start refused: the parameter editor has edits not applied. Apply or Revert "
                  "them first (the run would not use them).");
    return QString();
}

void MainWindow::requestEstimatorReset()
{
    if (!(m_session && m_started && m_state == RunState::Running))
        return;
    confirm(tr("Reset estimator"),
            tr("Reset the estimator of the running controller?\n\nθ̂, σ̂ and r go back to θ̂(0), "
               "σ̂(0) and r(0) at the next cycle and the controller re-adapts from there: u may "
               "drop (on the SMA rig to 0 for about 0.3 s) and y sag meanwhile."),
            tr("Reset estimator"), [this] { resetEstimator(); });
}

void MainWindow::onScenarioChosen(int index)
{
    if (index < 0)
        return;
    m_scenario = m_scenarioBox->itemData(index).toJsonObject();
    // The simulated plant's form shows the disturbances that will run.
    if (m_devicePanel->backend() == QLatin1String("sim")) {
        try {
            const app::RunConfig config = app::buildRunConfig(effectivePreset());
            m_devicePanel->selectBackend(config.deviceType, app::deviceSettings(config));
        } catch (const app::ConfigError &e) {
            showMessage(e.message, true);
        }
    }
    updateModified();
}

void MainWindow::setPace(PaceChoice pace)
{
    m_paceBox->setCurrentIndex(static_cast<int>(pace));
    m_pace = pace;
}

void MainWindow::setDuration(double seconds)
{
    m_durationBox->setValue(seconds > 0 ? seconds : 0.0);
    m_duration = seconds;
}

void MainWindow::setRunsFolder(const QString &folder)
{
    m_runsFolder = folder;
}

QJsonObject MainWindow::effectivePreset() const
{
    QJsonObject p = m_preset;
    QJsonObject c = p.value(QStringLiteral("controller")).toObject();
    if (m_controllerType.startsWith(QLatin1String("riasmc"))) {
        // The editor's weights are what runs: placed weights arrive as their P, Q'.
        c[QStringLiteral("type")] = QStringLiteral("riasmc");
        c.remove(QStringLiteral("placement_gamma"));
        c.remove(QStringLiteral("placement_radius"));
        app::writeParams(m_editor->table(), m_editor->appliedValues(), c);
        p[QStringLiteral("controller")] = c;
    } else {
        c[QStringLiteral("type")] = m_controllerType;
        app::writeParams(m_baselineEditor->table(), m_baselineEditor->appliedValues(), c);
        p[QStringLiteral("controller")] = c;
    }
    QJsonObject device;
    device[QStringLiteral("type")] = m_devicePanel->backend();
    for (const auto &[key, value] : m_devicePanel->settings()) {
        const QString k = QString::fromStdString(key);
        if (m_devicePanel->backend() == QLatin1String("sim") && k == QLatin1String("plant_json")) {
            const QJsonDocument d =
                QJsonDocument::fromJson(QByteArray::fromStdString(std::get<std::string>(value)));
            if (d.isObject())
                p[QStringLiteral("plant")] = d.object();
            continue;
        }
        if (const bool *b = std::get_if<bool>(&value))
            device[k] = *b;
        else if (const long long *i = std::get_if<long long>(&value))
            device[k] = static_cast<double>(*i);
        else if (const double *d = std::get_if<double>(&value))
            device[k] = *d;
        else
            device[k] = QString::fromStdString(std::get<std::string>(value));
    }
    if (!m_devicePanel->backend().isEmpty())
        p[QStringLiteral("device")] = device;
    // The chosen experiment: its scenario and the plant's disturbances (over plant_json's).
    p = app::withExperiment(p, m_scenario);
    if (m_duration > 0) {
        QJsonObject scenario = p.value(QStringLiteral("scenario")).toObject();
        scenario[QStringLiteral("duration_s")] = m_duration;
        scenario.remove(QStringLiteral("steps"));
        p[QStringLiteral("scenario")] = scenario;
    }
    return p;
}

QString MainWindow::newRunPath() const
{
    const QString base = QFileInfo(m_presetName).completeBaseName();
    return QDir(m_runsFolder)
        .filePath(QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss-zzz")) +
                  QLatin1Char('_') + base + QStringLiteral(".csv"));
}

QString MainWindow::runEventsPath() const
{
    return QString::fromStdString(Recorder::sidecarPath(m_csvPath.toStdString(), ".events.csv"));
}

QString MainWindow::runMetadataPath() const
{
    return QString::fromStdString(Recorder::sidecarPath(m_csvPath.toStdString(), ".meta.json"));
}

bool MainWindow::connectDevice()
{
    if (m_session && !m_started)
        return true; // already connected
    if (m_state == RunState::Running || m_state == RunState::Stopping)
        return false;
    m_session.reset();
    if (m_devicePanel->backend() == QLatin1String("sim")) {
        const dev::Settings settings = m_devicePanel->settings();
        const auto it = settings.find("plant_json");
        QJsonParseError perr{};
        if (it != settings.end() &&
            !QJsonDocument::fromJson(QByteArray::fromStdString(std::get<std::string>(it->second)),
                                     &perr)
                 .isObject()) {
            const QString why = tr("device.plant_json is invalid: valid is a JSON object (the "
                                   "plant section), at offset %1: %2")
                                    .arg(perr.offset)
                                    .arg(perr.errorString());
            m_devicePanel->setError(why);
            showMessage(why, true);
            return false;
        }
    }
    app::RunConfig config;
    const QJsonObject effective = effectivePreset();
    try {
        config = app::buildRunConfig(effective);
    } catch (const app::ConfigError &e) {
        showMessage(e.message, true);
        return false;
    }
    if (!QDir().mkpath(m_runsFolder)) {
        showMessage(tr("runs folder %1 cannot be created").arg(m_runsFolder), true);
        return false;
    }
    app::SessionOptions options;
    // A device samples on its own clock: only a simulated plant can run faster than real time.
    const bool hardware = m_devicePanel->backend() != QLatin1String("sim");
    const PaceChoice pace = hardware ? PaceChoice::RealTime : m_pace;
    switch (pace) {
    case PaceChoice::RealTime:
        options.pacing.mode = Pacing::Mode::RealTime;
        break;
    case PaceChoice::TenTimes:
        options.pacing.mode = Pacing::Mode::Scaled;
        options.pacing.factor = 10.0;
        break;
    case PaceChoice::Fast:
        options.pacing.mode = Pacing::Mode::Fast;
        break;
    }
    options.csvPath = newRunPath();
    options.extraEventChannel = true;
    if (m_streamBox->isChecked()) {
        options.streamUrl = m_streamUrl->text().trimmed();
        options.streamRateHz = m_streamRate->value();
    }
    QString error;
    app::RunSession::Failure failure = app::RunSession::Failure::None;
    m_session = app::RunSession::create(config, options, &error, &failure);
    if (!m_session) {
        m_devicePanel->setError(error);
        showMessage(error, true);
        setState(failure == app::RunSession::Failure::Fault ? RunState::Fault : RunState::Idle);
        return false;
    }
    m_started = false;
    m_connectedPreset = effective;
    m_devicePanel->rememberConnected();
    m_csvPath = options.csvPath;
    const dev::DeviceInfo &info = m_session->deviceInfo();
    PlotSetup setup = plotSetupFor(config, info, m_session->samplePeriod());
    setup.nb = m_session->layout().nb;
    setup.na = m_session->layout().na;
    m_dashboard->configure(setup);
    m_metrics = MetricsAccumulator(m_session->samplePeriod(), config.metricsFromS);
    m_samplesSeen = 0;
    m_lastU = info.safeOutput;
    m_staleCycles = m_overruns = 0;
    m_latencyMax = m_computeMax = m_latencySum = 0.0;
    m_latencyCount = 0;
    m_eventList->clear();
    m_devicePanel->setError(QString());
    for (const QString &w : config.warnings)
        m_eventList->addItem(tr("warning: %1").arg(w));
    if (!options.streamUrl.isEmpty())
        m_eventList->addItem(tr("live stream: every sample at %1 Hz as JSON to %2")
                                 .arg(options.streamRateHz)
                                 .arg(options.streamUrl));
    if (hardware && m_pace != PaceChoice::RealTime)
        m_eventList->addItem(tr("pacing: device %1 runs in real time (the device sets the rate)")
                                 .arg(m_devicePanel->backend()));
    showMessage(tr("Connected: %1 (%2 Hz). Recording to %3")
                    .arg(QString::fromStdString(info.displayName))
                    .arg(1.0 / m_session->samplePeriod(), 0, 'g', 4)
                    .arg(QFileInfo(m_csvPath).fileName()),
                false);
    setState(RunState::Connected);
    return true;
}

void MainWindow::disconnectDevice()
{
    if (!m_session || m_state == RunState::Running || m_state == RunState::Stopping)
        return;
    const bool unused = !m_started;
    m_session->finish(nullptr);
    m_session.reset();
    if (unused) { // nothing was recorded: leave no empty files behind
        QFile::remove(m_csvPath);
        QFile::remove(runEventsPath());
        QFile::remove(runMetadataPath());
        m_csvPath.clear();
    }
    m_started = false;
    showMessage(tr("Disconnected."), false);
    setState(RunState::Idle);
}

bool MainWindow::startRun()
{
    if (m_state == RunState::Running || m_state == RunState::Stopping)
        return false;
    if (const QString why = startRefusal(); !why.isEmpty()) {
        showMessage(why, true);
        return false;
    }
    // Connected from another set (parameters applied since): configure the device afresh, so
    // that the run is what the screen shows.
    if (m_session && !m_started && effectivePreset() != m_connectedPreset)
        disconnectDevice();
    if (!connectDevice())
        return false;
    QString error;
    placeGuiThread(true); // the loop's threads may run anywhere
    const bool ok = m_session->start(&error);
    placeGuiThread(false);
    if (!ok) {
        m_session.reset();
        m_devicePanel->setError(error);
        showMessage(error, true);
        setState(RunState::Fault);
        return false;
    }
    m_started = true;
    m_editor->setLive(true);
    showMessage(tr("Running; recording to %1").arg(QFileInfo(m_csvPath).fileName()), false);
    setState(RunState::Running);
    return true;
}

void MainWindow::stopRun()
{
    if (m_state != RunState::Running || !m_session)
        return;
    m_session->requestStop(); // the session closes on the first frame after the loop ended
    setState(RunState::Stopping);
}

void MainWindow::eStop()
{
    if (m_session && m_started && m_state == RunState::Running) {
        m_session->engine().eStop();
        showMessage(tr("E-STOP: the safe output is held; the run goes on recording. Reset "
                       "E-STOP to resume control, or Stop."),
                    true);
    } else {
        showMessage(tr("E-STOP: no run is active; the outputs are at their safe value."), true);
    }
    updateStatus();
}

void MainWindow::resetEStop()
{
    if (m_session && m_started && m_session->engine().eStopLatched()) {
        m_session->engine().resetEStop();
        showMessage(tr("E-STOP reset: the controller drives the output again."), false);
    }
    updateStatus();
}

void MainWindow::resetEstimator()
{
    if (m_session && m_started && m_state == RunState::Running)
        if (const auto refused = m_session->engine().requestEstimatorReset())
            showMessage(QString::fromStdString(*refused), true);
}

void MainWindow::onApplyRequested(ParamEditor *editor, const ParamValues &values)
{
    if (m_session && m_started && m_state == RunState::Running) {
        if (&editor->table() != m_session->engine().paramTable()) {
            editor->showRefusal(tr("the running controller is %1")
                                    .arg(QString::fromUtf8(m_session->controller().typeName())));
            return;
        }
        if (const std::optional<ParamError> e = m_session->engine().submitParams(values)) {
            editor->showRefusal(QString::fromStdString(e->message("controller.")));
            return;
        }
    }
    if (editor == m_editor) // the history of applied RIASMC sets (Tuning tab)
        m_tuningPanel->recordApplied(m_editor->appliedValues(), values);
    editor->markApplied(values);
    updateModified();
}

void MainWindow::drainEvents()
{
    Engine::EventChannel *channel = m_session ? m_session->extraEvents() : nullptr;
    if (!channel)
        return;
    EngineEvent ev;
    while (channel->pop(ev)) {
        QString label, line;
        QColor colour(90, 90, 90);
        const QString where = QStringLiteral("t = %1 s, k = %2: ").arg(fmt(ev.t, 6)).arg(ev.k);
        switch (ev.kind) {
        case EngineEvent::Kind::ParamsApplied:
        case EngineEvent::Kind::ParamsRefused: {
            const auto changes = Recorder::diffParams(ev);
            QStringList keys, details;
            for (const auto &c : changes) {
                keys << shortKey(c[0]);
                details << QString::fromStdString(c[0] + " " + c[1] + " → " + c[2]);
            }
            const bool applied = ev.kind == EngineEvent::Kind::ParamsApplied;
            line = where + (applied ? tr("applied ") : tr("refused ")) +
                   (details.isEmpty() ? tr("(no change)") : details.join(QStringLiteral("; ")));
            if (!applied && ev.text[0])
                line += QStringLiteral(" — ") + QString::fromUtf8(ev.text);
            if (applied) {
                label = keys.size() <= 2 ? keys.join(QStringLiteral(", ")) + tr(" applied")
                                         : tr("%1 parameters applied").arg(keys.size());
                colour = QColor(27, 127, 55);
            }
            break;
        }
        case EngineEvent::Kind::EStop:
            label = tr("E-STOP");
            colour = QColor(198, 40, 40);
            line = where + tr("E-STOP latched (safe output)");
            break;
        case EngineEvent::Kind::EStopReset:
            label = tr("E-STOP reset");
            colour = QColor(230, 120, 0);
            line = where + tr("E-STOP reset");
            break;
        case EngineEvent::Kind::EstimatorReset:
            label = tr("estimator reset");
            colour = QColor(90, 60, 160);
            line = where + tr("estimator reset");
            break;
        case EngineEvent::Kind::Fault:
            label = tr("fault");
            colour = QColor(198, 40, 40);
            line = where + tr("fault: %1").arg(QString::fromUtf8(ev.text));
            break;
        case EngineEvent::Kind::Info:
            line = where + QString::fromUtf8(ev.text);
            break;
        }
        if (!label.isEmpty())
            m_dashboard->addMarker(ev.t, label, colour);
        m_eventList->addItem(line);
    }
    m_eventList->scrollToBottom();
}

void MainWindow::closeSession()
{
    if (!m_session)
        return;
    QStringList warnings;
    const LoopOutcome outcome = m_session->finish(&warnings);
    // The loop has ended: its counters may be read now.
    m_session->poll([](const Sample &) {});
    drainEvents();
    const dev::DeviceStats st = m_session->device().stats();
    m_lastLatency = m_session->engine().latency();
    const std::uint64_t rows = m_session->recordedRows();
    m_devicePanel->setStats(
        tr("frames sent %1, received %2, lost %3, late %4, corrupt %5; stale cycles %6, "
           "overruns %7; wake-up latency mean %8 µs, p99 %10 µs, max %9 µs")
            .arg(st.framesSent)
            .arg(st.framesReceived)
            .arg(st.lostFrames)
            .arg(st.lateFrames)
            .arg(st.errorFrames)
            .arg(m_staleCycles)
            .arg(m_overruns)
            .arg(fmt(m_latencyCount ? m_latencySum / m_latencyCount : 0.0, 3))
            .arg(fmt(m_latencyMax, 3))
            .arg(fmt(m_lastLatency.p99Us, 3)));
    if (const SampleStream *stream = m_session->stream())
        m_eventList->addItem(tr("live stream: %1 samples sent, %2 dropped")
                                 .arg(stream->sent())
                                 .arg(stream->dropped()));
    m_session.reset();
    m_started = false;
    placeGuiThread(true);
    m_editor->setLive(false);
    for (const QString &w : warnings)
        m_eventList->addItem(tr("warning: %1").arg(w));
    if (outcome.end == LoopOutcome::End::Fault) {
        const QString text =
            tr("Run ended by a fault: %1. The safe output was driven; the record so far is "
               "kept: %2 (%3 samples).")
                .arg(QString::fromStdString(outcome.message), QFileInfo(m_csvPath).fileName())
                .arg(rows);
        m_devicePanel->setError(QString::fromStdString(outcome.message));
        showMessage(text, true);
        setState(RunState::Fault);
    } else {
        showMessage(
            (outcome.end == LoopOutcome::End::Completed ? tr("Run completed") : tr("Run stopped")) +
                tr(" after %1 samples; recorded to %2")
                    .arg(rows)
                    .arg(QFileInfo(m_csvPath).fileName()),
            false);
        setState(RunState::Stopped);
    }
}

void MainWindow::frame()
{
    bool fresh = false;
    if (m_session && m_started) {
        auto onSample = [this](const Sample &s) {
            m_dashboard->append(s);
            m_metrics.add(s);
            m_lastU = s.u;
            ++m_samplesSeen;
            if (s.flags & kFlagStaleInput)
                ++m_staleCycles;
            if (s.flags & kFlagOverrun)
                ++m_overruns;
            if (s.wakeLatencyUs > 0) {
                m_latencySum += s.wakeLatencyUs;
                ++m_latencyCount;
                m_latencyMax = std::max(m_latencyMax, s.wakeLatencyUs);
            }
            m_computeMax = std::max(m_computeMax, s.computeUs);
        };
        fresh = m_session->poll(onSample) > 0;
        drainEvents();
        if (!m_session->running() && m_session->engine().finished()) {
            m_session->poll(onSample);
            closeSession();
            fresh = true;
        }
    }
    if (fresh)
        m_dashboard->replot();
    updateStatus();
}

void MainWindow::setState(RunState state)
{
    m_state = state;
    updateStatus();
}

QString MainWindow::stateText() const
{
    switch (m_state) {
    case RunState::Idle:
        return tr("IDLE — no device");
    case RunState::Connected:
        return tr("CONNECTED — outputs safe");
    case RunState::Running:
        if (m_session && m_session->engine().eStopLatched())
            return tr("E-STOP — safe output held");
        return tr("RUNNING");
    case RunState::Stopping:
        return tr("STOPPING…");
    case RunState::Stopped:
        return tr("STOPPED — outputs safe");
    case RunState::Fault:
        return tr("FAULT — stopped, outputs safe");
    }
    return QString();
}

void MainWindow::showMessage(const QString &text, bool error)
{
    m_message = text;
    // Two lines at most, broken by hand (no word wrap: the run box's height is fixed), each
    // elided to the label's width; the whole text on hover and in the status bar.
    QString shown = text;
    const int width = m_messageLabel->width() - 4;
    if (width > 50) {
        const QFontMetrics fm(m_messageLabel->font());
        QStringList lines{QString()};
        for (const QString &word : text.split(QLatin1Char(' '))) {
            const QString next =
                lines.last().isEmpty() ? word : lines.last() + QLatin1Char(' ') + word;
            if (fm.horizontalAdvance(next) <= width || lines.last().isEmpty())
                lines.last() = next;
            else
                lines << word;
        }
        if (lines.size() > 2) {
            lines[1] = lines.mid(1).join(QLatin1Char(' '));
            lines = lines.mid(0, 2);
        }
        for (QString &l : lines)
            l = fm.elidedText(l, Qt::ElideRight, width); // the cause comes first
        shown = lines.join(QLatin1Char('\n'));
    }
    m_messageLabel->setText(shown);
    m_messageLabel->setToolTip(text);
    m_messageLabel->setStyleSheet(error ? QStringLiteral("color: #b00020;") : QString());
    statusBar()->showMessage(text, error ? 0 : 8000);
}

void MainWindow::updateStatus()
{
    const bool running = m_state == RunState::Running;
    const bool latched = running && m_session && m_session->engine().eStopLatched();
    m_stateLabel->setText(stateText());
    QString colour = QStringLiteral("#546e7a");
    if (running)
        colour = latched ? QStringLiteral("#c62828") : QStringLiteral("#2e7d32");
    else if (m_state == RunState::Fault)
        colour = QStringLiteral("#c62828");
    else if (m_state == RunState::Connected || m_state == RunState::Stopping)
        colour = QStringLiteral("#ef6c00");
    m_stateLabel->setStyleSheet(
        QStringLiteral("background: %1; color: white; border-radius: 4px;").arg(colour));
    m_startButton->setEnabled(!running && m_state != RunState::Stopping);
    m_stopButton->setEnabled(running);
    m_resetEStopButton->setEnabled(latched);
    m_resetEstimatorButton->setEnabled(running && m_session &&
                                       m_session->engine().paramTable() == &riasmcParamTable());
    // What the device was configured from stays as it is while a session is open.
    const bool configurable = !m_session && m_state != RunState::Stopping;
    m_presetBox->setEnabled(configurable);
    m_controllerBox->setEnabled(configurable);
    m_scenarioBox->setEnabled(configurable);
    m_paceBox->setEnabled(configurable);
    m_durationBox->setEnabled(configurable);
    for (QWidget *w : {static_cast<QWidget *>(m_streamBox), static_cast<QWidget *>(m_streamUrl),
                       static_cast<QWidget *>(m_streamRate)})
        w->setEnabled(configurable); // the screen shows what is streaming

    if (!m_started)
        updateModified(); // the forms may have changed (not while a run is drawn)
    const Metrics m = m_metrics.result();
    const double scale = m_dashboard->displayScale();
    const QString unit = m_dashboard->displayUnit();
    m_metricsLabel->setText(
        tr("<b>RMSE</b> %2 %3 · <b>MAD</b> %4 %3 · %1 samples<br><b>max overshoot</b> %5 · "
           "<b>settling</b> %6")
            .arg(m_samplesSeen)
            .arg(fmt(m.rmse * scale, 3))
            .arg(unit)
            .arg(fmt(m.mad * scale, 3))
            .arg(m.segments > 0 ? fmt(m.maxOvershootPct, 3) + QStringLiteral(" %")
                                : QStringLiteral("—"))
            .arg(m.segments == 0                 ? QStringLiteral("—")
                 : std::isfinite(m.settlingTime) ? fmt(m.settlingTime) + QStringLiteral(" s")
                                                 : tr("not settled")));

    const bool connected = m_session != nullptr;
    QString deviceState = tr("not connected");
    if (m_session)
        deviceState = QString::fromLatin1(dev::toString(m_session->device().state())) +
                      QStringLiteral(" — ") +
                      QString::fromStdString(m_session->deviceInfo().displayName);
    m_devicePanel->setConnection(deviceState, connected, m_started);
    if (m_session && m_started)
        m_devicePanel->setStats(
            tr("cycles %1, stale %2, overruns %3; wake-up latency mean %4 µs, max %5 µs; "
               "compute max %6 µs; telemetry dropped %7")
                .arg(m_samplesSeen)
                .arg(m_staleCycles)
                .arg(m_overruns)
                .arg(fmt(m_latencyCount ? m_latencySum / m_latencyCount : 0.0, 3))
                .arg(fmt(m_latencyMax, 3))
                .arg(fmt(m_computeMax, 3))
                .arg(m_session->droppedSamples()));
    m_filesLabel->setText(
        tr("Runs folder: %1\nThis run: %2")
            .arg(m_runsFolder, m_csvPath.isEmpty() ? tr("(none yet)") : m_csvPath));
    m_statusRun->setText(stateText());
}

bool MainWindow::exportCsv(const QString &path, QString *error)
{
    if (m_csvPath.isEmpty() || (m_session && m_started)) {
        if (error)
            *error = m_csvPath.isEmpty() ? tr("Export CSV: no run recorded yet")
                                         : tr("Export CSV: stop the run first (it is still "
                                              "being recorded to %1)")
                                               .arg(m_csvPath);
        return false;
    }
    auto copy = [&](const QString &from, const QString &to) {
        if (QFileInfo(to).absoluteFilePath() == QFileInfo(from).absoluteFilePath())
            return true;
        QFile::remove(to);
        if (!QFile::copy(from, to)) {
            if (error)
                *error = tr("Export CSV: cannot copy %1 to %2").arg(from, to);
            return false;
        }
        return true;
    };
    if (!copy(m_csvPath, path))
        return false;
    const QString eventsTo =
        QString::fromStdString(Recorder::sidecarPath(path.toStdString(), ".events.csv"));
    if (QFile::exists(runEventsPath()) && !copy(runEventsPath(), eventsTo))
        return false;
    const QString metaTo =
        QString::fromStdString(Recorder::sidecarPath(path.toStdString(), ".meta.json"));
    if (QFile::exists(runMetadataPath()) && !copy(runMetadataPath(), metaTo))
        return false;
    showMessage(tr("Exported %1").arg(path), false);
    return true;
}

bool MainWindow::openOverlay(const QString &path, QString *error)
{
    std::unique_ptr<SeriesStore> store = loadRunCsv(path, error);
    if (!store)
        return false;
    // "20261212-053515-865_sma-setpoint-500g" (a recorded run) -> "sma-setpoint-500g 05:35:15"
    QString name = QFileInfo(path).completeBaseName();
    static const QRegularExpression recorded(
        QStringLiteral("^\\d{8}-(\\d{2})(\\d{2})(\\d{2})-\\d{3}_(.+)$"));
    if (const QRegularExpressionMatch m = recorded.match(name); m.hasMatch())
        name = QStringLiteral("%1 %2:%3:%4")
                   .arg(m.captured(4), m.captured(1), m.captured(2), m.captured(3));
    m_dashboard->addOverlay(name, std::move(store));
    showMessage(tr("Overlaid %1").arg(path), false);
    return true;
}

bool MainWindow::savePlotsPng(const QString &path, QString *error)
{
    return m_dashboard->savePng(path, error);
}

QString MainWindow::presetLoadRefusal() const
{
    if (m_state == RunState::Running || m_state == RunState::Stopping)
        return tr("Load preset: stop the run first (the running preset cannot change)");
    if (m_session)
        return tr("Load preset: disconnect the device first (it is configured from the current "
                  "preset)");
    return QString();
}

bool MainWindow::loadPresetFile(const QString &path, QString *error)
{
    if (const QString why = presetLoadRefusal(); !why.isEmpty()) {
        if (error)
            *error = why;
        return false;
    }
    if (!selectPreset(path, error))
        return false;
    showMessage(tr("Loaded preset %1").arg(path), false);
    return true;
}

void MainWindow::openFileDialog(const QString &title, const QString &folder, const QString &filter,
                                bool save, std::function<void(const QString &)> done)
{
    // Never modal: the E-STOP button and every control stay reachable while it is open.
    auto *d = new QFileDialog(this, title, folder, filter);
    d->setObjectName(QStringLiteral("fileDialog"));
    d->setOption(QFileDialog::DontUseNativeDialog); // a platform dialog may be modal
    // Its overwrite question would be a modal message box: asked here, non-modally.
    d->setOption(QFileDialog::DontConfirmOverwrite);
    d->setAcceptMode(save ? QFileDialog::AcceptSave : QFileDialog::AcceptOpen);
    d->setFileMode(save ? QFileDialog::AnyFile : QFileDialog::ExistingFile);
    d->setWindowModality(Qt::NonModal);
    d->setAttribute(Qt::WA_DeleteOnClose);
    connect(d, &QFileDialog::fileSelected, this, [this, save, done](const QString &path) {
        if (path.isEmpty())
            return;
        if (save && QFileInfo::exists(path))
            confirm(tr("Replace file"), tr("%1 exists. Replace it?").arg(path), tr("Replace"),
                    [done, path] { done(path); });
        else
            done(path);
    });
    d->show();
}

void MainWindow::confirm(const QString &title, const QString &text, const QString &yes,
                         std::function<void()> onYes)
{
    auto *box = new QMessageBox(QMessageBox::Question, title, text, QMessageBox::Cancel, this);
    box->setObjectName(QStringLiteral("confirmBox"));
    QPushButton *ok = box->addButton(yes, QMessageBox::AcceptRole);
    box->setDefaultButton(QMessageBox::Cancel);
    box->setWindowModality(Qt::NonModal);
    box->setAttribute(Qt::WA_DeleteOnClose);
    connect(box, &QMessageBox::buttonClicked, this, [box, ok, onYes](QAbstractButton *b) {
        if (b == ok)
            onYes();
    });
    box->show();
}

void MainWindow::showNote(const QString &title, const QString &text)
{
    auto *box = new QMessageBox(QMessageBox::Information, title, text, QMessageBox::Ok, this);
    box->setObjectName(QStringLiteral("noteBox"));
    box->setWindowModality(Qt::NonModal);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->show();
}

bool MainWindow::savePresetFile(const QString &path, QString *error)
{
    QJsonObject p = effectivePreset();
    p[QStringLiteral("name")] = QFileInfo(path).completeBaseName();
    QFile f(path);
    const QByteArray json = QJsonDocument(p).toJson(QJsonDocument::Indented);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate) || f.write(json) != json.size()) {
        if (error)
            *error = tr("Save preset %1: %2").arg(path, f.errorString());
        return false;
    }
    showMessage(tr("Saved preset %1").arg(path), false);
    return true;
}

} // namespace riasmc::ui
