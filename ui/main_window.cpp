#include "ui/main_window.h"

#include "app/param_json.h"
#include "app/runner.h"
#include "devices/plugin_loader.h"
#include "ui/app_icon.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/files_tab.h"
#include "ui/health_panel.h"
#include "ui/main_menus.h"
#include "ui/operator_guard.h"
#include "ui/param_editor.h"
#include "ui/plot_setup.h"
#include "ui/run_panel.h"
#include "ui/tuning_panel.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QLabel>
#include <QPushButton>
#include <QResizeEvent>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <QVBoxLayout>
#include <optional>

namespace riasmc::ui {

namespace {

constexpr int kFrameMs = 30; // 33 frames per second

bool isRiasmc(const QString &type)
{
    return type.startsWith(QLatin1String("riasmc"));
}

} // namespace

MainWindow::MainWindow(QWidget *parent) : QMainWindow(parent)
{
    // The title names the preset (applyPresetToUi); the platform adds the application's
    // display name (QGuiApplication::applicationDisplayName) after it.
    setWindowIcon(appIcon());
    // First, so that it sees every widget polished (wheel focus) and every key press.
    m_guard = new OperatorGuard(this);
    connect(m_guard, &OperatorGuard::eStopRequested, this, &MainWindow::eStop);
    // The GUI thread keeps off the last CPU while a run is on; every run is recorded.
    m_run = new app::RunController(this, app::SessionPolicy{true, true});
    buildUi();
    m_guard->setEStopButton(m_panel->eStopButton());
    connectTuningPanel(*this, *m_tuningPanel);
    // Everything usable (nothing overlapping or clipped) from 1024x700 up.
    setMinimumSize(1024, 700);
    addMainMenus(*this);
    connectController();
    m_devicePanel->setBackends(app::pluginRegistry());
    restoreSettings();
    m_timer = new QTimer(this);
    m_timer->setTimerType(Qt::PreciseTimer);
    connect(m_timer, &QTimer::timeout, this, &MainWindow::frame);
    m_timer->start(kFrameMs);
    updateStatus();
}

MainWindow::~MainWindow() = default; // the controller (a child) ends a run still on

void MainWindow::buildUi()
{
    m_dashboard = new Dashboard;
    m_editor = new ParamEditor;
    m_devicePanel = new DevicePanel;
    m_panel = new RunPanel;
    m_files = new FilesTab;
    m_baselineEditor = new ParamEditor;
    m_baselineEditor->setTable(app::paramTableFor(QStringLiteral("pid"))); // no RIASMC names
    m_baselineEditor->hide();

    auto scrolled = [](QWidget *w) {
        auto *area = new QScrollArea;
        area->setWidget(w);
        area->setWidgetResizable(true);
        area->setFrameShape(QFrame::NoFrame);
        return area;
    };
    m_tabs = new QTabWidget;
    m_tabs->setObjectName(QStringLiteral("sideTabs"));
    auto *paramsTab = new QWidget;
    auto *paramsLayout = new QVBoxLayout(paramsTab);
    paramsLayout->setContentsMargins(0, 0, 0, 0);
    paramsLayout->addWidget(m_baselineEditor, 1);
    paramsLayout->addWidget(m_editor, 1); // scrolls its fields, keeps Apply in view
    m_tabs->addTab(paramsTab, tr("Parameters"));
    m_tabs->addTab(scrolled(m_devicePanel), tr("Device"));
    m_tabs->addTab(m_files, tr("Files && events"));
    m_tuningPanel = new TuningPanel; // the Tuning tab: its hooks in ui/tuning_hooks.cpp
    m_tabs->addTab(m_tuningPanel, tr("Tuning"));
    m_health = new HealthPanel; // the adaptation's health (ui/health_panel.h)
    m_tabs->addTab(m_health, tr("Health"));

    QWidget *side = sidePanel(m_panel, m_tabs);
    m_splitter = new QSplitter(Qt::Horizontal);
    m_splitter->setObjectName(QStringLiteral("mainSplitter"));
    m_splitter->addWidget(m_dashboard);
    m_splitter->addWidget(side);
    m_splitter->setStretchFactor(0, 1);
    m_splitter->setStretchFactor(1, 0);
    m_splitter->setSizes({1000, 380});
    setCentralWidget(m_splitter);
    connect(m_tabs, &QTabWidget::currentChanged, this, [this] { fitSideToTab(); });

    m_statusRun = new QLabel;
    statusBar()->addPermanentWidget(m_statusRun);

    connect(m_panel->startButton(), &QPushButton::clicked, this, [this] { startRun(); });
    connect(m_panel->stopButton(), &QPushButton::clicked, this, &MainWindow::stopRun);
    // On the press, not the release.
    connect(m_panel->eStopButton(), &QPushButton::pressed, this, &MainWindow::eStop);
    connect(m_panel->resetEStopButton(), &QPushButton::clicked, this, &MainWindow::resetEStop);
    connect(m_panel->resetEstimatorButton(), &QPushButton::clicked, this,
            &MainWindow::requestEstimatorReset);
    for (ParamEditor *editor : {m_editor, m_baselineEditor})
        connect(editor, &ParamEditor::applyRequested, this,
                [this, editor](const ParamValues &v) { onApplyRequested(editor, v); });
    connect(m_panel->presetBox(), qOverload<int>(&QComboBox::activated), this,
            &MainWindow::onPresetChosen);
    connect(m_panel->scenarioBox(), qOverload<int>(&QComboBox::currentIndexChanged), this,
            &MainWindow::onScenarioChosen);
    connect(m_panel->controllerBox(), qOverload<int>(&QComboBox::activated), this,
            [this](int i) { setControllerType(m_panel->controllerBox()->itemData(i).toString()); });
    connect(m_panel->paceBox(), qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int i) { m_run->setPace(static_cast<PaceChoice>(i)); });
    connect(m_panel->durationBox(), qOverload<double>(&QDoubleSpinBox::valueChanged), this,
            [this](double v) { m_duration = v; });
    connect(m_devicePanel, &DevicePanel::connectRequested, this, [this] { connectDevice(); });
    connect(m_devicePanel, &DevicePanel::backendChanged, this, [this] {
        // The last backend's error and fault are not this one's.
        m_devicePanel->setError(QString());
        m_devicePanel->setStats(QString());
        if (m_run->clearFault()) // Fault -> Idle
            showMessage(QString(), false);
        refreshPlotSetup();
    });
    connect(m_devicePanel, &DevicePanel::disconnectRequested, this, &MainWindow::disconnectDevice);
    connect(m_files, &FilesTab::exportRequested, this, [this] {
        withFile(tr("Export run CSV"), QString(), tr("CSV (*.csv)"), true, &MainWindow::exportCsv);
    });
    connect(m_files, &FilesTab::savePngRequested, this, [this] {
        withFile(tr("Save plots"), QString(), tr("PNG image (*.png)"), true,
                 &MainWindow::savePlotsPng);
    });
    connect(m_files, &FilesTab::overlayRequested, this, &MainWindow::overlayDialog);
    connect(m_files, &FilesTab::clearOverlaysRequested, this, [this] {
        m_dashboard->clearOverlays();
        m_dashboard->replot();
    });
    // Esc: the OperatorGuard (no QShortcut: a menu bar in keyboard mode would swallow it).
}

void MainWindow::connectController()
{
    connect(m_run, &app::RunController::message, this, &MainWindow::showMessage);
    connect(m_run, &app::RunController::stateChanged, this, [this] {
        // Each form says where its Apply goes: the running loop when it drives that loop.
        const ParamTable *running =
            m_run->hasRun() && session() ? session()->engine().paramTable() : nullptr;
        for (ParamEditor *editor : {m_editor, m_baselineEditor})
            editor->setLive(running && running == &editor->table());
        updateStatus();
    });
    connect(m_run, &app::RunController::logLine, m_files, &FilesTab::addLine);
    connect(m_run, &app::RunController::deviceError, m_devicePanel, &DevicePanel::setError);
    connect(m_run, &app::RunController::sessionOpened, this, &MainWindow::onSessionOpened);
    connect(m_run, &app::RunController::sessionClosed, this, &MainWindow::onSessionClosed);
    m_run->setSampleSink([this](const Sample &s) {
        m_dashboard->append(s);
        m_health->append(s);
        m_fresh = true;
    });
    m_run->setEventSink([this](const EngineEvent &e) {
        // A live change of u_min, u_max: the u plot draws the limits in force.
        if (e.kind == EngineEvent::Kind::ParamsApplied && e.table && session()) {
            double lo = m_dashboard->setup().uMin, hi = m_dashboard->setup().uMax;
            inputLimitsApplied(*e.table, e.after, session()->deviceInfo(), lo, hi);
            m_dashboard->setInputLimits(lo, hi);
        }
        if (e.k < 0)
            return; // before the run: shown in the log when it was pressed
        if (e.kind == EngineEvent::Kind::Info)
            m_health->addEvent(e.t, QString::fromUtf8(e.text)); // a warning's reason
        const EventView v = describeEvent(e);
        if (!v.label.isEmpty())
            m_dashboard->addMarker(e.t, v.label, v.colour);
        m_files->addLine(v.line);
    });
}

void MainWindow::restoreSettings()
{
    QSettings s;
    restoreGeometry(s.value(QStringLiteral("window/geometry")).toByteArray());
    restoreState(s.value(QStringLiteral("window/state")).toByteArray());
    m_splitter->restoreState(s.value(QStringLiteral("window/splitter")).toByteArray());
    setPace(static_cast<PaceChoice>(s.value(QStringLiteral("run/pace"), 0).toInt()));
    m_dashboard->setWindow(
        static_cast<Dashboard::Window>(s.value(QStringLiteral("plots/window"), 1).toInt()));
    const QString fallback = QStringLiteral("sma-setpoint-500g");
    const QString last = s.value(QStringLiteral("preset/last"), fallback).toString();
    QString error;
    if (!selectPreset(last, &error)) { // said, not silently replaced
        selectPreset(fallback);
        showMessage(tr("%1; %2 is loaded instead").arg(error, fallback), true);
    }
}

void MainWindow::fitSideToTab()
{
    fitSplitterToTuningTab(*m_splitter, *m_tabs, *m_tuningPanel, m_sizesBeforeTuning);
}

void MainWindow::resizeEvent(QResizeEvent *event)
{
    QMainWindow::resizeEvent(event);
    if (m_tabs && m_tabs->currentWidget() == m_tuningPanel)
        fitSideToTab();
}

void MainWindow::saveSettings()
{
    QSettings s;
    if (!m_sizesBeforeTuning.isEmpty()) // the width the side panel has without the Tuning tab
        m_splitter->setSizes(m_sizesBeforeTuning);
    s.setValue(QStringLiteral("window/geometry"), saveGeometry());
    s.setValue(QStringLiteral("window/state"), saveState());
    s.setValue(QStringLiteral("window/splitter"), m_splitter->saveState());
    s.setValue(QStringLiteral("run/pace"), static_cast<int>(m_panel->pace()));
    s.setValue(QStringLiteral("plots/window"), static_cast<int>(m_dashboard->window()));
    s.setValue(QStringLiteral("preset/last"), presetName());
}

bool MainWindow::selectPreset(const QString &nameOrPath, QString *error)
{
    if (!m_run->selectPreset(nameOrPath, error))
        return false;
    QComboBox *box = m_panel->presetBox();
    int i = box->findData(nameOrPath);
    if (i < 0) {
        box->addItem(QFileInfo(nameOrPath).fileName(), nameOrPath);
        i = box->count() - 1;
    }
    box->setCurrentIndex(i);
    applyPresetToUi();
    return true;
}

void MainWindow::onPresetChosen(int index)
{
    QString error;
    const QString name = m_panel->presetBox()->itemData(index).toString();
    if (selectPreset(name, &error)) {
        showMessage(tr("Loaded preset %1").arg(name), false);
        return;
    }
    // The box shows the preset that is loaded, not the one refused.
    m_panel->presetBox()->setCurrentIndex(m_panel->presetBox()->findData(presetName()));
    showMessage(error, true);
}

void MainWindow::applyPresetToUi()
{
    const QJsonObject &preset = m_run->preset();
    const app::RunConfig config = app::buildRunConfig(preset); // validated by selectPreset
    m_editor->setParams(config.riasmc);
    m_panel->setControllerChoices(config.plantType == QLatin1String("sma"));
    setControllerType(config.controllerType);
    // Scenarios (experiments: the scenario section with the plant's disturbances).
    QComboBox *scenarios = m_panel->scenarioBox();
    const QSignalBlocker block(scenarios);
    scenarios->clear();
    QStringList problems;
    for (const auto &sc : app::RunController::scenariosFor(preset, presetName(), &problems)) {
        scenarios->addItem(sc.name, sc.experiment);
        scenarios->setItemData(scenarios->count() - 1, sc.description, Qt::ToolTipRole);
    }
    m_scenario = scenarios->itemData(0).toJsonObject();
    for (const QString &p : problems) // a built-in that does not load: said
        showMessage(p, true);
    m_devicePanel->selectBackend(config.deviceType, config.deviceSettings, config.plantJson);
    setWindowTitle(QFileInfo(presetName()).fileName()); // "PRESET — RIASMC Tuner" on screen
    m_baseline = effectivePreset();
    refreshPlotSetup();
    // A plant whose time counts samples is watched faster, with the whole run in view.
    const double ts = m_dashboard->setup().samplePeriod;
    if (const auto pace = app::RunController::presetPace(config, ts > 0 ? ts : 1.0)) {
        setPace(*pace);
        m_dashboard->setWindow(Dashboard::Window::All);
    }
    updateModified();
}

void MainWindow::setControllerType(const QString &type)
{
    const bool riasmc = isRiasmc(type);
    m_controllerType = type;
    m_panel->selectController(riasmc ? QStringLiteral("riasmc") : type);
    m_editor->setEditable(riasmc, tr("Controller %1: the RIASMC parameters do not apply; its "
                                     "own are above.")
                                      .arg(type));
    // One form in the tab: the one that drives the loop (the RIASMC's, hidden, keeps what was
    // loaded into it for when the RIASMC is chosen again).
    m_editor->setVisible(riasmc);
    m_baselineEditor->setVisible(!riasmc);
    if (!riasmc)
        m_baselineEditor->setController(
            type, m_run->preset().value(QStringLiteral("controller")).toObject());
}

ParamEditor *MainWindow::activeEditor() const
{
    return isRiasmc(m_controllerType) ? m_editor : m_baselineEditor;
}

bool MainWindow::controllerDiffersFromPreset() const
{
    const QString preset = m_run->preset()
                               .value(QStringLiteral("controller"))
                               .toObject()
                               .value(QStringLiteral("type"))
                               .toString();
    return isRiasmc(m_controllerType) != isRiasmc(preset) ||
           (!isRiasmc(m_controllerType) && m_controllerType != preset);
}

app::RunRequest MainWindow::request() const
{
    app::RunRequest r;
    r.preset = m_run->preset();
    r.baseline = m_baseline; // what differs from the preset as loaded is recorded as overrides
    r.experiment = m_scenario;
    r.durationS = m_duration;
    r.controllerType = m_controllerType;
    // Typed: the values the controller's editor validated and applied.
    const ParamEditor *editor = activeEditor();
    r.params = editor->appliedValues();
    r.invalidField = editor->reason();
    r.unappliedEdits = editor->canApply();
    const QString backend = m_devicePanel->backend();
    if (backend.isEmpty())
        return r;
    r.deviceType = backend;
    r.deviceSettings = m_devicePanel->settings();
    r.plant = m_devicePanel->plant(); // the simulated plant's section, from its form
    return r;
}

QJsonObject MainWindow::effectivePreset() const
{
    return app::RunController::composedPreset(request());
}

void MainWindow::refreshPlotSetup()
{
    if (session())
        return; // the open session's setup stays
    try {
        const std::optional<PlotSetup> setup =
            previewPlotSetup(app::RunController::compose(request()));
        if (setup && !sameSetup(*setup, m_dashboard->setup()))
            m_dashboard->configure(*setup);
    } catch (const app::ConfigError &) {
        // Start says why
    }
}

void MainWindow::updateModified()
{
    m_modifiedDiff = app::RunController::differences(m_baseline, effectivePreset());
    m_panel->showModified(m_modifiedDiff, presetName());
}

void MainWindow::onScenarioChosen(int index)
{
    if (index < 0)
        return;
    m_scenario = m_panel->scenarioBox()->itemData(index).toJsonObject();
    // The simulated plant's form shows the disturbances that will run.
    if (m_devicePanel->backend() == QLatin1String("sim")) {
        try {
            const app::RunConfig config = app::RunController::compose(request());
            m_devicePanel->selectBackend(config.deviceType, config.deviceSettings,
                                         config.plantJson);
        } catch (const app::ConfigError &e) {
            showMessage(e.message, true);
        }
    }
    updateModified();
}

void MainWindow::setPace(PaceChoice pace)
{
    m_panel->setPace(pace);
    m_run->setPace(pace);
}

void MainWindow::setDuration(double seconds)
{
    m_panel->durationBox()->setValue(seconds > 0 ? seconds : 0.0);
    m_duration = seconds;
}

bool MainWindow::connectDevice()
{
    m_run->setStream(m_panel->streamUrl(), m_panel->streamRate());
    return m_run->connectDevice(request());
}

bool MainWindow::startRun()
{
    m_run->setStream(m_panel->streamUrl(), m_panel->streamRate());
    return m_run->start(request());
}

void MainWindow::onApplyRequested(ParamEditor *editor, const ParamValues &values)
{
    if (const std::optional<QString> refused = m_run->submitParams(editor->table(), values)) {
        editor->showRefusal(*refused);
        return;
    }
    if (editor == m_editor) // the history of applied RIASMC sets (Tuning tab)
        m_tuningPanel->recordApplied(m_editor->appliedValues(), values);
    editor->markApplied(values);
    updateModified();
}

void MainWindow::onSessionOpened()
{
    app::RunSession *s = session();
    PlotSetup setup = plotSetupFor(m_run->config(), s->deviceInfo(), s->samplePeriod());
    setup.nb = s->layout().nb;
    setup.na = s->layout().na;
    m_dashboard->configure(setup);
    m_health->configure(s->layout().extraNames, m_dashboard->displayScale(),
                        m_dashboard->displayUnit(), healthSettingsFor(s->samplePeriod()));
    m_files->clearLog();
    m_devicePanel->rememberConnected();
}

void MainWindow::onSessionClosed()
{
    const app::RunEnd &end = m_run->lastEnd();
    m_devicePanel->setStats(endStatsText(end, m_run->stats()));
    if (end.streamed)
        m_files->addLine(tr("live stream: %1 samples sent, %2 dropped")
                             .arg(end.streamSent)
                             .arg(end.streamDropped));
    m_fresh = true;
}

void MainWindow::frame()
{
    m_run->poll(); // samples to the plots, events to the log; closes an ended session
    if (m_fresh) {
        m_files->scrollToEnd();
        m_dashboard->replot();
        m_health->refresh();
        // A warning in force shows on the tab, whichever tab is in front.
        m_tabs->setTabText(m_tabs->indexOf(m_health),
                           m_health->warnings() ? tr("Health ⚠") : tr("Health"));
        m_fresh = false;
    }
    updateStatus();
}

void MainWindow::showMessage(const QString &text, bool error)
{
    m_message = text;
    m_panel->showMessage(text, error);
    statusBar()->showMessage(text, error ? 0 : 8000);
}

void MainWindow::updateStatus()
{
    m_panel->showState(*m_run, stateText());
    const bool running = m_run->hasRun();
    if (!running)
        updateModified(); // the forms may have changed (not while a run is drawn)
    const app::RunStats st = m_run->stats();
    m_panel->showMetrics(st, m_dashboard->displayScale(), m_dashboard->displayUnit());
    QString deviceState = tr("not connected");
    if (app::RunSession *s = session())
        deviceState = QString::fromLatin1(dev::toString(s->device().state())) +
                      QStringLiteral(" — ") + QString::fromStdString(s->deviceInfo().displayName);
    m_devicePanel->setConnection(deviceState, session() != nullptr, running);
    if (session() && running)
        m_devicePanel->setStats(liveStatsText(st)); // the engine's own statistics
    m_files->showFiles(runsFolder(), runCsvPath());
    m_statusRun->setText(stateText());
}

} // namespace riasmc::ui
