#pragma once
// The main window of riasmc-tuner: the live dashboard (left), and on the right the run
// control (state, E-STOP, start / stop / reset estimator, preset, scenario, pacing, live
// metrics) over three tabs: the parameter editor, the device panel and the run's files and
// event log.
//
// A run is an app::RunSession, the same class the headless `run` command uses. The GUI
// thread never waits for the control loop: a 30 ms timer (33 frames per second) drains the
// telemetry ring and the GUI's event channel without blocking, feeds the plots and the live
// metrics, and replots once. A stop is a request; the session is closed on the first frame
// after the loop has ended. Every run is recorded to CSV (with its NAME.events.csv event
// log) in the runs folder.
//
// While a run is on, the GUI thread keeps off the last CPU (the loop's threads are started
// with every CPU allowed), so that its painting does not sit where the control thread wakes.
//
// Run states: Idle → (Connect) Connected → (Start) Running → (Stop) Stopping → Stopped, or
// Fault when the device or the loop ended the run (safe output driven, record kept, the
// message shown). E-STOP latches the device's safe output while the run goes on recording.
//
// Threading: GUI thread only.

#include "app/run_config.h"
#include "core/metrics.h"
#include "core/params.h"
#include "core/timing_stats.h"
#include "devices/device.h"
#include "ui/dashboard.h"

#include <QJsonObject>
#include <QMainWindow>
#include <QString>
#include <functional>
#include <memory>

class QCheckBox;
class QComboBox;
class QLineEdit;
class QLabel;
class QListWidget;
class QPushButton;
class QSplitter;
class QTabWidget;
class QTimer;
class QDoubleSpinBox;

namespace riasmc::app {
class RunSession;
}

namespace riasmc::ui {

class Dashboard;
class DevicePanel;
class OperatorGuard;
class ParamEditor;
class TuningPanel;

class MainWindow : public QMainWindow
{
    Q_OBJECT
public:
    enum class RunState
    {
        Idle,
        Connected,
        Running,
        Stopping,
        Stopped,
        Fault
    };
    enum class PaceChoice
    {
        RealTime,
        TenTimes,
        Fast
    };

    explicit MainWindow(QWidget *parent = nullptr);
    /// The controller type the next run uses (riasmc, riasmc-fixed, pid, flc).
    QString controllerType() const { return m_controllerType; }
    ~MainWindow() override;

    /// Selects a built-in preset by name, or loads a preset file (.json). False with why.
    bool selectPreset(const QString &nameOrPath, QString *error = nullptr);
    QString presetName() const { return m_presetName; }
    void setPace(PaceChoice pace);
    /// Overrides the run length (scenario.duration_s); <= 0: as in the preset.
    void setDuration(double seconds);
    /// Folder where every run is recorded (default: QSettings "runs/folder", or
    /// $RIASMC_RUNS_DIR, or the application data folder + "/runs").
    void setRunsFolder(const QString &folder);
    QString runsFolder() const { return m_runsFolder; }

    bool connectDevice();
    void disconnectDevice();
    bool startRun();
    void stopRun();
    void eStop();
    void resetEStop();
    void resetEstimator();

    RunState state() const { return m_state; }
    QString stateText() const;
    /// The last error or fault message shown (empty: none).
    QString lastMessage() const { return m_message; }
    /// The current (or last) run's CSV and its event log.
    QString runCsvPath() const { return m_csvPath; }
    QString runEventsPath() const;
    QString runMetadataPath() const; ///< its sidecar NAME.meta.json
    Metrics metrics() const { return m_metrics.result(); }
    /// Differences of the effective preset from the selected one ("key: preset → now").
    QStringList modifications() const { return m_modifiedDiff; }
    /// Wake-up latency of the control loop of the last finished run.
    LatencySummary lastLatency() const { return m_lastLatency; }
    long samplesSeen() const { return m_samplesSeen; }
    double lastOutput() const { return m_lastU; }

    /// Copies the last finished run's CSV (and event log beside it) to path.
    bool exportCsv(const QString &path, QString *error);
    bool openOverlay(const QString &path, QString *error);
    bool savePlotsPng(const QString &path, QString *error);
    bool loadPresetFile(const QString &path, QString *error);
    bool savePresetFile(const QString &path, QString *error);

    /// The effective preset: the selected one with the editor's parameters, the scenario,
    /// duration and the device panel's backend and settings.
    QJsonObject effectivePreset() const;

    /// The run in progress (connected or running), else null.
    app::RunSession *session() const { return m_session.get(); }
    Dashboard *dashboard() const { return m_dashboard; }
    ParamEditor *paramEditor() const { return m_editor; }
    DevicePanel *devicePanel() const { return m_devicePanel; }
    TuningPanel *tuningPanel() const { return m_tuningPanel; }
    /// One frame: drain, update, replot (the timer calls it; tests may too).
    void frame();

protected:
    void closeEvent(QCloseEvent *event) override;

private:
    void buildUi();
    void buildMenus();
    void applyPresetToUi();
    void onApplyRequested(ParamEditor *editor, const riasmc::ParamValues &values);
    void onPresetChosen(int index);
    void onScenarioChosen(int index);
    /// riasmc / riasmc-fixed (the editor's weights), pid or flc: the editors that apply.
    void setControllerType(const QString &type);
    /// Why Start is refused now (empty: allowed): an invalid or unapplied parameter field.
    QString startRefusal() const;
    /// Reset estimator from the button or menu: asks first (non-modally) while a run is on.
    void requestEstimatorReset();
    /// "modified" beside the preset, with the differences from it on hover.
    void updateModified();
    PlotSetup plotSetupFor(const app::RunConfig &config, const dev::DeviceInfo &info,
                           double samplePeriod) const;
    /// Plot names and units from the selected backend and plant (before any run).
    void refreshPlotSetup();
    void drainEvents();
    void closeSession();
    void setState(RunState state);
    void showMessage(const QString &text, bool error);
    void updateStatus();
    QString newRunPath() const;
    void restoreSettings();
    void saveSettings();
    /// Why loading a preset is refused now (empty: allowed): not while a device is live.
    QString presetLoadRefusal() const;
    /// A non-modal file dialog; done(path) when a file is chosen (a save asks before it
    /// replaces a file, non-modally).
    void openFileDialog(const QString &title, const QString &folder, const QString &filter,
                        bool save, std::function<void(const QString &)> done);
    /// A non-modal question: onYes() when the yes button is clicked.
    void confirm(const QString &title, const QString &text, const QString &yes,
                 std::function<void()> onYes);
    void showNote(const QString &title, const QString &text);

    // preset
    QJsonObject m_preset; ///< as loaded (before the editor's changes)
    QString m_presetName; ///< built-in name or file path
    QString m_controllerType;
    QJsonObject m_scenario;        ///< the chosen experiment (app::experimentOf)
    QStringList m_baseline;        ///< the preset's flattened keys, as selected
    QStringList m_modifiedDiff;    ///< "key: preset → now" lines
    QJsonObject m_connectedPreset; ///< the effective preset the session was configured from
    double m_duration = 0.0;       ///< override; <= 0: as in the preset
    PaceChoice m_pace = PaceChoice::RealTime;
    QString m_runsFolder;

    // run
    std::unique_ptr<app::RunSession> m_session;
    RunState m_state = RunState::Idle;
    bool m_started = false;
    QString m_csvPath;
    QString m_message;
    MetricsAccumulator m_metrics;
    long m_samplesSeen = 0;
    double m_lastU = 0.0;
    long m_staleCycles = 0, m_overruns = 0;
    double m_latencyMax = 0.0, m_computeMax = 0.0, m_latencySum = 0.0;
    long m_latencyCount = 0;
    LatencySummary m_lastLatency;

    // widgets
    OperatorGuard *m_guard;
    QTimer *m_timer;
    QSplitter *m_splitter;
    Dashboard *m_dashboard;
    ParamEditor *m_editor;
    DevicePanel *m_devicePanel;
    TuningPanel *m_tuningPanel;
    QTabWidget *m_tabs;
    QLabel *m_stateLabel, *m_messageLabel, *m_metricsLabel, *m_statusRun, *m_modifiedLabel;
    QPushButton *m_startButton, *m_stopButton, *m_eStopButton, *m_resetEStopButton,
        *m_resetEstimatorButton;
    QComboBox *m_presetBox, *m_scenarioBox, *m_paceBox, *m_controllerBox;
    ParamEditor *m_baselineEditor; ///< the PID's or the FLC's table
    QCheckBox *m_streamBox;
    QLineEdit *m_streamUrl;
    QDoubleSpinBox *m_streamRate;
    QDoubleSpinBox *m_durationBox;
    QListWidget *m_eventList;
    QLabel *m_filesLabel;
};

} // namespace riasmc::ui
