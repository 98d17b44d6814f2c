#pragma once
// The main window of riasmc-tuner: the live dashboard (left), and on the right the run
// panel (state, E-STOP, start / stop / reset estimator, preset, scenario, pacing, live
// metrics) over three tabs: the parameter editor, the device panel and the run's files and
// event log.
//
// The window holds no run policy: an app::RunController (the class the headless `run`
// command uses too) decides what runs, when, at which pace and where it is recorded; the
// window hands it the forms' typed values (RunRequest), forwards the operator's actions and
// shows its state. A 30 ms timer (33 frames per second) polls the controller without
// blocking, feeds the plots and the live metrics, and replots once.
//
// The class is defined in three files: main_window.cpp (the window, its forms and the run's
// wiring), main_window_quit.cpp (E-STOP, the operator's questions, Quit) and
// main_window_files.cpp (presets, exports, overlays, PNG).
//
// Threading: GUI thread only.

#include "app/run_controller.h"
#include "core/metrics.h"
#include "core/params.h"
#include "core/timing_stats.h"
#include "devices/device.h"
#include "ui/dashboard.h"

#include <QJsonObject>
#include <QMainWindow>
#include <QPointer>
#include <QString>

class QLabel;
class QMessageBox;
class QSplitter;
class QTabWidget;
class QTimer;

namespace riasmc::ui {

class Dashboard;
class DevicePanel;
class FilesTab;
class OperatorGuard;
class ParamEditor;
class RunPanel;
class TuningPanel;
class HealthPanel;

class MainWindow : public QMainWindow
{
    Q_OBJECT
public:
    using RunState = app::RunController::State;
    using PaceChoice = app::RunController::Pace;

    explicit MainWindow(QWidget *parent = nullptr);
    ~MainWindow() override;
    /// The controller type the next run uses (riasmc, pid, flc).
    QString controllerType() const { return m_controllerType; }

    /// Selects a built-in preset by name, or loads a preset file (.json). False with why.
    bool selectPreset(const QString &nameOrPath, QString *error = nullptr);
    QString presetName() const { return m_run->presetName(); }
    void setPace(PaceChoice pace);
    /// Overrides the run length (scenario.duration_s); <= 0: as in the preset.
    void setDuration(double seconds);
    /// Folder where every run is recorded (app::RunController::defaultRunsFolder()).
    void setRunsFolder(const QString &folder) { m_run->setRunsFolder(folder); }
    QString runsFolder() const { return m_run->runsFolder(); }

    bool connectDevice();
    void disconnectDevice() { m_run->disconnectDevice(); }
    bool startRun();
    void stopRun() { m_run->stop("stopped by the operator (Stop)"); }
    /// E-STOP: the run's safe output (RunController::eStop), and a tuning search stopped.
    void eStop();
    /// Releases the E-STOP latch; starts nothing (a run on stays held until Resume).
    void resetEStop() { m_run->resetEStop(); }
    /// The held run's controller drives the output again (Start says Resume then).
    void resume() { m_run->resume(); }
    void resetEstimator() { m_run->resetEstimator(); }

    RunState state() const { return m_run->state(); }
    QString stateText() const { return m_run->stateText(); }
    /// The last error or fault message shown (empty: none).
    QString lastMessage() const { return m_message; }
    /// The current (or last) run's CSV and its event log.
    QString runCsvPath() const { return m_run->csvPath(); }
    QString runEventsPath() const { return m_run->eventsPath(); }
    QString runMetadataPath() const { return m_run->metadataPath(); } ///< NAME.meta.json
    Metrics metrics() const { return m_run->stats().metrics; }
    /// Differences of the effective preset from the selected one ("key: preset → now").
    QStringList modifications() const { return m_modifiedDiff; }
    /// Wake-up latency of the control loop of the last finished run (the engine's).
    LatencySummary lastLatency() const { return m_run->lastEnd().latency; }
    long samplesSeen() const { return m_run->stats().samples; }
    double lastOutput() const { return m_run->stats().lastU; }

    /// Copies the last finished run's CSV (and event log beside it) to path.
    bool exportCsv(const QString &path, QString *error);
    bool openOverlay(const QString &path, QString *error);
    bool savePlotsPng(const QString &path, QString *error);
    bool loadPresetFile(const QString &path, QString *error);
    bool savePresetFile(const QString &path, QString *error);

    /// What the forms ask to run: the selected preset with the editor's parameters, the
    /// scenario, duration and the device panel's backend and settings, typed.
    app::RunRequest request() const;
    /// The effective preset of request() (what the run records).
    QJsonObject effectivePreset() const;

    app::RunController *runController() const { return m_run; }
    /// The run in progress (connected or running), else null.
    app::RunSession *session() const { return m_run->session(); }
    Dashboard *dashboard() const { return m_dashboard; }
    ParamEditor *paramEditor() const { return m_editor; }
    DevicePanel *devicePanel() const { return m_devicePanel; }
    TuningPanel *tuningPanel() const { return m_tuningPanel; }
    /// One frame: poll, update, replot (the timer calls it; tests may too).
    void frame();
    /// Reset estimator from the button or menu: asks first (non-modally) while a run is on.
    void requestEstimatorReset();
    /// File > Load preset: refused before the (non-modal) dialog opens while a device is live.
    void loadPresetDialog();
    void savePresetDialog();
    /// Files > Overlay a run: the recorded runs by time, preset and controller (non-modal).
    void overlayDialog();
    /// The lines above the plots in a PNG: title, run name, start, preset, controller.
    QStringList plotsHeader() const;
    /// app::userPresetFolder(), made if it is not there (the preset dialogs open in it).
    static QString userPresetsFolder();

    /// Parameter edits not applied, or applied and not saved in a preset.
    bool unsavedParameterEdits() const;
    /// What quitting now ends or would drop (empty: nothing; the quit is not asked).
    QStringList quitConsequences() const;
    /// Keeps the edits (a user preset) and the tuning results (the runs folder) at quit;
    /// returns the files written.
    QStringList keepUnsaved();

protected:
    void closeEvent(QCloseEvent *event) override;
    void resizeEvent(QResizeEvent *event) override;

private:
    void buildUi();
    /// While the Tuning tab is shown the side panel widens for its settings and its scatter
    /// side by side where the plots keep a width at which nothing of them is cut; in a
    /// narrower window it keeps its width (the tab shows its panes as pages). The width it
    /// had comes back with another tab.
    void fitSideToTab();
    void connectController();
    void applyPresetToUi();
    void onApplyRequested(ParamEditor *editor, const riasmc::ParamValues &values);
    void onPresetChosen(int index);
    void onScenarioChosen(int index);
    /// riasmc (the editor's weights), pid or flc: the editors that apply.
    void setControllerType(const QString &type);
    /// "modified" beside the preset, with the differences from it on hover.
    void updateModified();
    /// Plot names and units from the selected backend and plant (before any run).
    void refreshPlotSetup();
    void onSessionOpened();
    void onSessionClosed();
    void showMessage(const QString &text, bool error);
    void updateStatus();
    void restoreSettings();
    void saveSettings();
    /// A file chosen in a non-modal dialog goes to action (its error shown).
    void withFile(const QString &title, const QString &folder, const QString &filter, bool save,
                  bool (MainWindow::*action)(const QString &, QString *));

    /// The form of the chosen controller: the RIASMC's, or the PID's or FLC's table.
    ParamEditor *activeEditor() const;
    /// The chosen controller is not the preset's (a preset saved with it gets its own name
    /// and description).
    bool controllerDiffersFromPreset() const;

    app::RunController *m_run;
    QString m_controllerType;
    QJsonObject m_scenario;     ///< the chosen experiment (app::experimentOf)
    QJsonObject m_baseline;     ///< the effective preset, as selected
    QStringList m_modifiedDiff; ///< "key: preset → now" lines
    double m_duration = 0.0;    ///< override; <= 0: as in the preset
    QString m_message;
    bool m_fresh = false; ///< samples or an end since the last replot
    bool m_quitConfirmed = false;
    QPointer<QMessageBox> m_quitQuestion; ///< the open "Quit?" question

    OperatorGuard *m_guard;
    QTimer *m_timer;
    QSplitter *m_splitter;
    QList<int> m_sizesBeforeTuning; ///< the splitter's sizes before the Tuning tab widened it
    Dashboard *m_dashboard;
    ParamEditor *m_editor;
    DevicePanel *m_devicePanel;
    TuningPanel *m_tuningPanel;
    HealthPanel *m_health = nullptr;
    ParamEditor *m_baselineEditor; ///< the PID's or the FLC's table
    RunPanel *m_panel;
    FilesTab *m_files;
    QTabWidget *m_tabs = nullptr;
    QLabel *m_statusRun;
};

} // namespace riasmc::ui
