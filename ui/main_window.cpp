#include "ui/main_window.h"

#include "app/param_json.h"
#include "app/runner.h"
#include "devices/plugin_loader.h"
#include "ui/app_icon.h"
#include "ui/dashboard.h"
#include "ui/device_panel.h"
#include "ui/files_tab.h"
#include "ui/main_menus.h"
#include "ui/nonmodal.h"
#include "ui/operator_guard.h"
#include "ui/param_editor.h"
#include "ui/plot_setup.h"
#include "ui/run_csv.h"
#include "ui/run_list.h"
#include "ui/run_panel.h"
#include "ui/tuning_panel.h"

#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPointer>
#include <QPushButton>
#include <QResizeEvent>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTextStream>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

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
        const EventView v = describeEvent(e);
        if (!v.label.isEmpty())
            m_dashboard->addMarker(e.t, v.label, v.colour);
        m_files->addLine(v.line);
    });
}

void MainWindow::loadPresetDialog()
{
    if (const QString why = m_run->loadRefusal(); !why.isEmpty()) {
        showMessage(why, true); // refused before any dialog opens
        return;
    }
    withFile(tr("Load preset"), userPresetsFolder(), tr("Preset (*.json)"), false,
             &MainWindow::loadPresetFile);
}

void MainWindow::savePresetDialog()
{
    // In the user presets folder (where the preset list finds them), named after the preset
    // and the controller: sma-setpoint-500g-flc.json.
    QString name = QFileInfo(presetName()).completeBaseName();
    const QString presetController = m_run->preset()
                                         .value(QStringLiteral("controller"))
                                         .toObject()
                                         .value(QStringLiteral("type"))
                                         .toString();
    if (isRiasmc(m_controllerType) != isRiasmc(presetController) ||
        (!isRiasmc(m_controllerType) && m_controllerType != presetController))
        name += QLatin1Char('-') + m_controllerType;
    withFile(tr("Save preset"),
             userPresetsFolder() + QLatin1Char('/') + name + QStringLiteral(".json"),
             tr("Preset (*.json)"), true, &MainWindow::savePresetFile);
}

QString MainWindow::userPresetsFolder()
{
    const QString folder = app::userPresetFolder();
    QDir().mkpath(folder);
    return folder;
}

void MainWindow::eStop()
{
    m_run->eStop();
    // A search is not a run, but the operator who presses E-STOP wants everything to stop: it
    // ends after the evaluations under way (the evaluated ones are kept), and the message
    // says so beside the run's.
    if (m_tuningPanel->searching()) {
        m_tuningPanel->stopSearch(tr("E-STOP"));
        showMessage(m_message + QLatin1Char(' ') +
                        tr("The tuning search is stopped (E-STOP); its evaluations so far are "
                           "kept."),
                    true);
    }
}

void MainWindow::withFile(const QString &title, const QString &folder, const QString &filter,
                          bool save, bool (MainWindow::*action)(const QString &, QString *))
{
    openFileDialog(this, title, folder, filter, save, [this, action](const QString &path) {
        QString error;
        if (!(this->*action)(path, &error))
            showMessage(error, true);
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

bool MainWindow::unsavedParameterEdits() const
{
    const ParamEditor *editor = isRiasmc(m_controllerType) ? m_editor : m_baselineEditor;
    if (editor->canApply())
        return true;
    // Applied, not saved: the controller's values differ from the preset's (a device or a
    // scenario chosen is not an edit to keep).
    return std::any_of(m_modifiedDiff.begin(), m_modifiedDiff.end(), [](const QString &line) {
        return line.startsWith(QLatin1String("controller."));
    });
}

QStringList MainWindow::quitConsequences() const
{
    QStringList out;
    const bool running = state() == RunState::Running || state() == RunState::Stopping;
    if (app::RunSession *s = session();
        s && running && s->config().deviceType != QLatin1String("sim"))
        out << tr("The run on %1 is stopped: its output goes to the safe value; its record is "
                  "kept.")
                   .arg(s->config().deviceType);
    const ParamEditor *editor = isRiasmc(m_controllerType) ? m_editor : m_baselineEditor;
    if (unsavedParameterEdits()) {
        if (editor->canApply() && !editor->editedValues())
            out << tr("The parameter edits are kept as a user preset, except the field that "
                      "does not parse (%1).")
                       .arg(editor->reason());
        else
            out << tr("The parameter edits (not saved) are kept as a user preset in %1.")
                       .arg(QDir::toNativeSeparators(app::userPresetFolder()));
    }
    if (!m_tuningPanel->rows().empty() || m_tuningPanel->searching())
        out << tr("%1The %2 tuning evaluations are kept in %3.")
                   .arg(m_tuningPanel->searching() ? tr("The search is stopped. ") : QString())
                   .arg(m_tuningPanel->rows().size())
                   .arg(QDir::toNativeSeparators(runsFolder()));
    return out;
}

QStringList MainWindow::keepUnsaved()
{
    QStringList kept;
    const QString stamp = QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss"));
    // The edits: the effective preset with the form's values (edited where they parse).
    const ParamEditor *editor = isRiasmc(m_controllerType) ? m_editor : m_baselineEditor;
    if (unsavedParameterEdits()) {
        app::RunRequest r = request();
        if (const auto edited = editor->editedValues())
            r.params = *edited;
        QJsonObject preset = app::RunController::composedPreset(r);
        preset[QStringLiteral("description")] =
            tr("Edits of %1 (%2 controller) kept when the GUI quit on %3")
                .arg(QFileInfo(presetName()).completeBaseName(), m_controllerType,
                     QDateTime::currentDateTime().toString(QStringLiteral("yyyy-MM-dd HH:mm")));
        const QString path = userPresetsFolder() + QLatin1Char('/') +
                             QFileInfo(presetName()).completeBaseName() +
                             QStringLiteral("-unsaved-") + stamp + QStringLiteral(".json");
        QString error;
        if (app::RunController::savePreset(path, preset, &error))
            kept << path;
    }
    // The tuning results: the search stopped, its evaluations as `tune` writes them.
    if (m_tuningPanel->searching())
        m_tuningPanel->stopSearch(tr("the GUI quits"));
    if (!m_tuningPanel->rows().empty()) {
        const QString path =
            runsFolder() + QStringLiteral("/tuning-") + stamp + QStringLiteral("/evaluations.csv");
        QString error;
        if (m_tuningPanel->saveEvaluations(path, &error))
            kept << path;
    }
    return kept;
}

void MainWindow::closeEvent(QCloseEvent *event)
{
    // Quit (Ctrl+Q, the window's close button) during a run on hardware, with edits not
    // saved or with tuning results: asked first, non-modally (Esc, the E-STOP, acts while
    // the question is open; the run goes on meanwhile), and what can be kept is kept.
    if (!m_quitConfirmed) {
        const QStringList consequences = quitConsequences();
        if (!consequences.isEmpty()) {
            event->ignore();
            if (m_quitQuestion) {
                m_quitQuestion->raise();
                m_quitQuestion->activateWindow();
                return;
            }
            m_quitQuestion =
                confirm(this, tr("Quit"),
                        tr("Quit RIASMC Tuner?\n\n%1").arg(consequences.join(QStringLiteral("\n"))),
                        tr("Quit"), [this] {
                            m_quitConfirmed = true;
                            close();
                        });
            m_quitQuestion->setObjectName(QStringLiteral("quitBox"));
            return;
        }
    }
    const QStringList kept = keepUnsaved();
    for (const QString &path : kept)
        QTextStream(stderr) << "riasmc-tuner: kept " << path << "\n";
    saveSettings();
    m_run->shutdown();
    event->accept();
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

app::RunRequest MainWindow::request() const
{
    app::RunRequest r;
    r.preset = m_run->preset();
    r.baseline = m_baseline; // what differs from the preset as loaded is recorded as overrides
    r.experiment = m_scenario;
    r.durationS = m_duration;
    r.controllerType = m_controllerType;
    // Typed: the values the controller's editor validated and applied.
    const ParamEditor *editor = isRiasmc(m_controllerType) ? m_editor : m_baselineEditor;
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

void MainWindow::requestEstimatorReset()
{
    if (!m_run->canResetEstimator())
        return;
    // The question is about this run: void (and closed) once it has ended.
    const int run = m_run->runId();
    QPointer<QMessageBox> box = confirm(
        this, tr("Reset estimator"),
        tr("Reset the estimator of the running controller (run %1, %2)?\n\nθ̂, σ̂ and r go back "
           "to θ̂(0), σ̂(0) and r(0) at the next cycle and the controller re-adapts from there: u "
           "may drop (on the SMA rig to 0 for about 0.3 s) and y sag meanwhile.")
            .arg(run)
            .arg(QFileInfo(runCsvPath()).completeBaseName()),
        tr("Reset estimator"), [this, run] {
            if (m_run->runId() != run || !m_run->canResetEstimator()) {
                showMessage(tr("Reset estimator: not done; the question was asked for run %1, "
                               "which has ended")
                                .arg(run),
                            true);
                return;
            }
            resetEstimator();
        });
    connect(m_run, &app::RunController::sessionClosed, box, [box] {
        if (box)
            box->close();
    });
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

bool MainWindow::exportCsv(const QString &path, QString *error)
{
    const QString csv = runCsvPath();
    QString why;
    if (csv.isEmpty())
        why = tr("Export CSV: no run recorded yet");
    else if (m_run->hasRun())
        why = tr("Export CSV: stop the run first (it is still being recorded to %1)").arg(csv);
    else if (exportRunFiles(csv, path, &why)) {
        showMessage(tr("Exported %1").arg(path), false);
        return true;
    }
    if (error)
        *error = why;
    return false;
}

bool MainWindow::openOverlay(const QString &path, QString *error)
{
    std::unique_ptr<SeriesStore> store = loadRunCsv(path, error);
    if (!store)
        return false;
    m_dashboard->addOverlay(overlayName(path), std::move(store), loadRunMarkers(path));
    showMessage(tr("Overlaid %1").arg(path), false);
    return true;
}

void MainWindow::overlayDialog()
{
    openRunDialog(
        this, runsFolder(),
        [this](const QString &csv) {
            QString error;
            if (!openOverlay(csv, &error))
                showMessage(error, true);
        },
        [this] {
            withFile(tr("Overlay a run from a file"), runsFolder(), tr("Run CSV (*.csv)"), false,
                     &MainWindow::openOverlay);
        });
}

QStringList MainWindow::plotsHeader() const
{
    // What the image shows: the run (its name, start, preset, controller), else the choices.
    const QString csv = runCsvPath();
    const RecordedRun run = csv.isEmpty() ? RecordedRun() : recordedRun(csv);
    const QString preset = run.preset.isEmpty() ? QFileInfo(presetName()).fileName() : run.preset;
    const QString controller = run.controller.isEmpty() ? m_controllerType : run.controller;
    QStringList lines;
    lines << tr("RIASMC Tuner: %1 with %2").arg(preset, controller);
    if (csv.isEmpty())
        lines << tr("No run recorded yet · preset %1 · controller %2 · %3")
                     .arg(preset, controller,
                          QDateTime::currentDateTime().toString(
                              QStringLiteral("yyyy-MM-dd HH:mm:ss")));
    else
        lines << tr("Run %1 · started %2 · preset %3 · controller %4%5")
                     .arg(QFileInfo(csv).completeBaseName(),
                          run.start.isValid() ? run.start.toLocalTime().toString(
                                                    QStringLiteral("yyyy-MM-dd HH:mm:ss"))
                                              : tr("(time unknown)"),
                          preset, controller,
                          run.device.isEmpty() ? QString() : tr(" · device %1").arg(run.device));
    const QStringList overlays = m_dashboard->overlayNames();
    if (!overlays.isEmpty())
        lines << tr("Overlaid (dash-dotted): %1").arg(overlays.join(QStringLiteral("; ")));
    return lines;
}

bool MainWindow::savePlotsPng(const QString &path, QString *error)
{
    if (!m_dashboard->savePng(path, plotsHeader(), error))
        return false;
    showMessage(tr("Saved the plots to %1").arg(path), false);
    return true;
}

bool MainWindow::loadPresetFile(const QString &path, QString *error)
{
    if (!selectPreset(path, error))
        return false;
    showMessage(tr("Loaded preset %1").arg(path), false);
    return true;
}

bool MainWindow::savePresetFile(const QString &path, QString *error)
{
    QJsonObject preset = effectivePreset();
    // A baseline controller saved from a RIASMC preset (or the other way round) is not what
    // the preset's description says: its own, with the scenario's.
    const QString from = m_run->preset()
                             .value(QStringLiteral("controller"))
                             .toObject()
                             .value(QStringLiteral("type"))
                             .toString();
    if (isRiasmc(m_controllerType) != isRiasmc(from) ||
        (!isRiasmc(m_controllerType) && m_controllerType != from)) {
        const QString scenario = m_run->preset().value(QStringLiteral("description")).toString();
        preset[QStringLiteral("description")] =
            tr("%1 controller on the scenario of %2%3; saved %4")
                .arg(m_controllerType.toUpper(), QFileInfo(presetName()).completeBaseName(),
                     scenario.isEmpty() ? QString()
                                        : QStringLiteral(" (") + scenario + QLatin1Char(')'),
                     QDateTime::currentDateTime().toString(QStringLiteral("yyyy-MM-dd HH:mm")));
    }
    if (!app::RunController::savePreset(path, preset, error))
        return false;
    m_panel->refreshPresets(); // one saved in the user presets folder is in the list now
    showMessage(tr("Saved preset %1").arg(path), false);
    return true;
}

} // namespace riasmc::ui
