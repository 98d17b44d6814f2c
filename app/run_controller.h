#pragma once
// The run controller: the one place that decides what runs and when, for the GUI and for
// the command line's `run` (and every headless executeRun()). A class, not a window: it
// needs QtCore only and is tested headless (tests/app/tst_run_controller.cpp).
//
// It owns
// - preset composition: the selected preset, --set overrides, the chosen experiment, a
//   duration, and the typed values of the GUI's forms (RIASMC parameters, the device's
//   settings, the plant) into one validated RunConfig (compose());
// - the pacing policy: a device other than the simulated plant samples on its own clock
//   and always runs in real time (pacingFor()); a plant whose time counts samples is
//   watched at 10x by default (presetPace()); the time unit is timeUnitFor() (app/runner.h);
// - the run state machine (below), with every refusal naming its reason;
// - the runs folder: where every GUI run is recorded, named TIMESTAMP_PRESET.csv, and the
//   files of a connection that never ran removed again;
// - CPU placement: while a run is on, the owner thread keeps off the last CPU
//   (SessionPolicy::keepOffLastCpu, the GUI's choice);
// - the run's statistics: samples, last u, stale cycles, the online metrics and the
//   engine's own wake-up latency summary.
//
// States: Idle --connect--> Connected --start--> Running --stop--> Stopping --loop ends-->
// Stopped; the loop ending by itself goes to Stopped (completed) or Fault (a device or
// runtime fault: the engine drove the safe output, the record so far is kept). Start from
// Idle, Stopped or Fault connects first; Start from Connected with a different request
// reconfigures the device (disconnect, connect) so that what runs is what was asked.
// E-STOP latches in every state (ISO 13850): eStopLatched() until resetEStop(), and Start is
// refused meanwhile. While the loop runs it holds the safe output (the state stays Running,
// the run goes on recording); otherwise the outputs are safe already. Reset E-STOP starts
// nothing: a run on holds the safe output (held()) until a deliberate resume() (the GUI's
// Start button, which says Resume then) or Stop. Every E-STOP and reset is in an events
// file: a run's own when the loop runs, else the next run's, which begins with them (k = -1,
// t = nan, their wall-clock time and the state in the message).
//
// Runs are numbered (runId()): a question asked for one run (Reset estimator?) is void once
// that run has ended.
//
// Threading: owner thread only (GUI or CLI); the loop runs on the engine's thread. The
// signals are emitted synchronously from the calls (no event loop needed).

#include "app/engine/engine.h"
#include "app/run_config.h"
#include "app/run_session.h"
#include "core/metrics.h"
#include "core/param_table.h"
#include "core/params.h"
#include "core/timing_stats.h"
#include "devices/device.h"

#include <QJsonObject>
#include <QObject>
#include <QString>
#include <QStringList>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace riasmc::app {

/// What is asked to run: the selected preset and everything given over it. Empty optionals
/// keep the preset's own values.
struct RunRequest
{
    QJsonObject preset;                    ///< as loaded (loadPreset)
    QStringList overrides;                 ///< --set KEY=VALUE, applied first, in order
    std::optional<QJsonObject> experiment; ///< a scenario choice (experimentOf)
    double durationS = 0.0;                ///< > 0: scenario.duration_s (steps removed)
    QString controllerType;                ///< empty: the preset's; riasmc, pid, flc
    /// The controller's parameters, typed: the values of its table (core/param_table.h).
    std::optional<ParamValues> params;
    std::optional<QString> deviceType; ///< the backend
    dev::Settings deviceSettings;      ///< its settings, typed (with deviceType)
    std::optional<QJsonObject> plant;  ///< the simulated plant's section (its form's)
    /// The effective preset as selected (the GUI's forms as they were loaded): what differs
    /// from it is recorded with the --set overrides as KEY=VALUE (NAME.meta.json "overrides").
    /// Empty: the --set overrides alone.
    QJsonObject baseline;
    /// Refusals from the forms: a field that does not parse (named), edits not applied.
    QString invalidField;
    bool unappliedEdits = false;
};

/// What a run's statistics are at any time (live while it runs, final after).
struct RunStats
{
    long samples = 0;
    double lastU = 0.0;
    long staleCycles = 0;
    double computeMaxUs = 0.0;
    LatencySummary latency; ///< the engine's
    std::uint64_t droppedSamples = 0;
    Metrics metrics;
};

/// How the last run ended, when its session is closed.
struct RunEnd
{
    LoopOutcome outcome;
    QStringList warnings;
    dev::DeviceStats deviceStats;
    QString deviceNotice;
    LatencySummary latency;
    std::uint64_t recordedRows = 0, unrecordedSamples = 0, droppedSamples = 0;
    bool streamed = false;
    std::uint64_t streamSent = 0, streamDropped = 0;
    QString recordPath;
    QString realtimeStatus;
    std::optional<HealthSummary> health; ///< with SessionOptions::health: the run's health
};

struct SessionPolicy
{
    bool keepOffLastCpu = false; ///< the owner thread leaves the last CPU to the loop
    /// connectDevice(request) records every run to a new file in the runs folder (default:
    /// defaultRunsFolder()); without it, no runs folder is used.
    bool recordInRunsFolder = false;
};

class RunController : public QObject
{
    Q_OBJECT
public:
    enum class State
    {
        Idle,
        Connected,
        Running,
        Stopping,
        Stopped,
        Fault
    };
    Q_ENUM(State)
    /// The GUI's pacing choices.
    enum class Pace
    {
        RealTime,
        TenTimes,
        Fast
    };

    explicit RunController(QObject *parent = nullptr, SessionPolicy policy = {});
    ~RunController() override;

    // --- composition and policy (no state) ---
    /// The request as one validated configuration; *notes gets the overrides' notes.
    /// @throws ConfigError naming the key, the value and what is valid.
    static RunConfig compose(const RunRequest &request, QStringList *notes = nullptr);
    /// The effective preset of a request (what compose() records), without validation.
    static QJsonObject composedPreset(const RunRequest &request);
    /// A scenario the preset can run: everything that defines the experiment.
    struct Scenario
    {
        QString name, description;
        QJsonObject experiment; ///< experimentOf()
    };
    /// The preset's own experiment first, then those of the built-ins for the same plant
    /// (each different one once). A built-in that does not load is refused in *problems.
    static QList<Scenario> scenariosFor(const QJsonObject &preset, const QString &presetName,
                                        QStringList *problems = nullptr);
    /// Writes a preset file (named after the file); false with why.
    static bool savePreset(const QString &path, QJsonObject preset, QString *error);
    /// "key: before → after" for every key whose value differs (sorted; "(none)": absent).
    static QStringList differences(const QJsonObject &before, const QJsonObject &after);
    static bool isHardware(const QString &deviceType);
    /// The pacing a device runs at: the one asked for with the simulated plant, real time
    /// for any other device (*note says so when something else was asked for).
    static Pacing pacingFor(const QString &deviceType, const std::optional<Pacing> &asked,
                            QString *note = nullptr);
    static Pacing pacingOf(Pace pace);
    /// 10x for a plant whose time counts samples (paper-section5), else none.
    static std::optional<Pace> presetPace(const RunConfig &config, double samplePeriod);
    /// $RIASMC_RUNS_DIR, else QSettings "runs/folder", else the application data folder + /runs.
    static QString defaultRunsFolder();

    // --- the selected preset ---
    /// A built-in preset by name or a preset file; refused while a device is live or when
    /// it does not load or validate (*error says why; the selection stays as it was).
    bool selectPreset(const QString &nameOrPath, QString *error = nullptr);
    const QJsonObject &preset() const { return m_preset; }
    QString presetName() const { return m_presetName; }
    /// Why a preset may not be loaded now (empty: allowed).
    QString loadRefusal() const;

    // --- options ---
    void setPace(Pace pace) { m_pace = pace; }
    Pace pace() const { return m_pace; }
    void setStream(const QString &url, double rateHz);
    void setRunsFolder(const QString &folder) { m_runsFolder = folder; }
    QString runsFolder() const { return m_runsFolder; }
    /// Every sample and every event of the GUI's channel, on poll() (owner thread).
    void setSampleSink(std::function<void(const Sample &)> sink) { m_sampleSink = std::move(sink); }
    void setEventSink(std::function<void(const EngineEvent &)> sink)
    {
        m_eventSink = std::move(sink);
    }

    // --- the state machine ---
    State state() const { return m_state; }
    bool eStopLatched() const;
    bool loopRunning() const;
    QString stateText() const;
    /// Why Start is refused now for this request (empty: allowed).
    QString startRefusal(const RunRequest &request) const;
    /// Idle, Stopped, Fault -> Connected: the request composed, the device configured.
    bool connectDevice(const RunRequest &request);
    /// The same from a configuration and session options (the headless run).
    bool open(const RunConfig &config, const SessionOptions &options);
    /// Connected -> Idle (the files of a connection that never ran removed).
    bool disconnectDevice();
    /// -> Running (connecting or reconfiguring first as needed).
    bool start(const RunRequest &request);
    /// Connected -> Running as opened.
    bool start();
    /// Running -> Stopping (the session closes on the poll() after the loop ended).
    bool stop(const std::string &reason = std::string());
    /// Fault -> Idle once the fault has been seen (e.g. another backend chosen).
    bool clearFault();
    /// Every state: latches (the safe output held while the loop runs; Start refused).
    void eStop();
    /// Releases the latch; starts nothing (a run on is held() until resume()).
    bool resetEStop();
    /// After Reset E-STOP during a run: the controller drives the output again.
    bool resume();
    /// A run is on with its output held safe after Reset E-STOP (Resume or Stop next).
    bool held() const { return m_held && loopRunning(); }
    /// The number of the current (or last) run: 0 before the first start.
    int runId() const { return m_runId; }
    bool canResetEstimator() const;
    bool resetEstimator();
    /// A parameter change: to the running loop when a run is on. A refusal's reason, or none.
    /// (table: the editor's; refused when another controller runs.)
    std::optional<QString> submitParams(const ParamTable &table, const ParamValues &values);
    /// Hands new samples and events to the sinks; closes the session once the loop has
    /// ended (-> Stopped or Fault). Returns the number of samples handed on.
    int poll();
    /// Ends a run now (the window closes): stop, wait, close.
    void shutdown();

    // --- what is running ---
    RunSession *session() const { return m_session.get(); }
    /// The configuration of the open session (or of the last one).
    const RunConfig &config() const { return m_config; }
    bool hasRun() const { return m_started; }
    QString csvPath() const { return m_csvPath; }
    QString eventsPath() const;
    QString metadataPath() const;
    RunStats stats() const;
    const RunEnd &lastEnd() const { return m_end; }
    QString lastMessage() const { return m_message; }

signals:
    void stateChanged(riasmc::app::RunController::State state);
    void message(const QString &text, bool error);
    /// A line for the run's event log (warnings, the stream, the pacing note).
    void logLine(const QString &line);
    /// The device's error (empty: cleared).
    void deviceError(const QString &text);
    /// A session was opened (connected): session() and config() describe it.
    void sessionOpened();
    /// The session was closed: lastEnd() says how it ended.
    void sessionClosed();

private:
    bool refuse(const QString &why);
    void say(const QString &text, bool error);
    void setState(State state);
    void closeSession();
    void take(const Sample &s);
    void drainEvents();
    QString newRunPath() const;
    void placeOwnerThread(bool allCpus) const;
    /// An E-STOP event while no loop runs: for the next run's events file.
    void notePending(EngineEvent::Kind kind, const QString &what);
    QString baseStateText() const;
    static QString latchedRefusal();

    SessionPolicy m_policy;
    QJsonObject m_preset;
    QString m_presetName;
    Pace m_pace = Pace::RealTime;
    QString m_streamUrl;
    double m_streamRateHz = 50.0;
    QString m_runsFolder;
    std::function<void(const Sample &)> m_sampleSink;
    std::function<void(const EngineEvent &)> m_eventSink;

    State m_state = State::Idle;
    std::unique_ptr<RunSession> m_session;
    RunConfig m_config;
    QJsonObject m_connectedPreset;
    bool m_started = false;
    QString m_csvPath;
    QString m_message;
    MetricsAccumulator m_metrics;
    RunStats m_stats;
    RunEnd m_end;
    bool m_eStopLatched = false; ///< the operator's latch (every state)
    bool m_held = false;         ///< reset during a run: safe output until resume()
    int m_runId = 0;
    struct Pending
    {
        EngineEvent::Kind kind;
        std::string text;
    };
    std::vector<Pending> m_pending; ///< E-STOP events while no loop ran
};

} // namespace riasmc::app
