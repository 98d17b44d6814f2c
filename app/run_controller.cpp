#include "app/run_controller.h"

#include "app/engine/recorder.h"
#include "app/param_json.h"
#include "app/runner.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QMap>
#include <QSettings>
#include <QStandardPaths>
#include <cmath>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

namespace riasmc::app {

namespace {

bool isRiasmc(const QString &type)
{
    return type.startsWith(QLatin1String("riasmc"));
}

QJsonObject deviceJson(const QString &type, const dev::Settings &settings)
{
    QJsonObject device;
    device[QStringLiteral("type")] = type;
    for (const auto &[key, value] : settings) {
        const QString k = QString::fromStdString(key);
        if (const bool *b = std::get_if<bool>(&value))
            device[k] = *b;
        else if (const long long *i = std::get_if<long long>(&value))
            device[k] = static_cast<double>(*i);
        else if (const double *d = std::get_if<double>(&value))
            device[k] = *d;
        else
            device[k] = QString::fromStdString(std::get<std::string>(value));
    }
    return device;
}

/// The request's preset for validation (the preset's own controller section for RIASMC:
/// the typed parameters are not parsed again) and the one recorded.
struct Composition
{
    QJsonObject validated, recorded;
};

Composition composeJson(const RunRequest &r, QStringList *notes)
{
    QJsonObject p = r.preset;
    for (const QString &o : r.overrides)
        applyOverride(p, o, notes);
    if (r.plant)
        p[QStringLiteral("plant")] = *r.plant;
    if (r.deviceType)
        p[QStringLiteral("device")] = deviceJson(*r.deviceType, r.deviceSettings);
    // The chosen experiment: its scenario and the plant's disturbances (over the plant's).
    if (r.experiment)
        p = withExperiment(p, *r.experiment);
    if (r.durationS > 0) {
        QJsonObject scenario = p.value(QStringLiteral("scenario")).toObject();
        scenario[QStringLiteral("duration_s")] = r.durationS;
        scenario.remove(QStringLiteral("steps"));
        p[QStringLiteral("scenario")] = scenario;
    }
    Composition c{p, p};
    QJsonObject ctrl = p.value(QStringLiteral("controller")).toObject();
    const QString presetType =
        ctrl.value(QStringLiteral("type")).toString(QStringLiteral("riasmc"));
    const QString type = r.controllerType.isEmpty() ? presetType : r.controllerType;
    if (!isRiasmc(type) || !isRiasmc(presetType)) { // another controller than the preset's:
        // validated with the preset's values of its keys (the typed ones come over them)
        ctrl[QStringLiteral("type")] = isRiasmc(type) ? QStringLiteral("riasmc") : type;
        c.validated[QStringLiteral("controller")] = ctrl;
        c.recorded = c.validated;
    }
    if (r.params) {           // recorded as they run: the typed values of the controller's table
        if (isRiasmc(type)) { // placed weights arrive as their P, Q'
            ctrl[QStringLiteral("type")] = QStringLiteral("riasmc");
            ctrl.remove(QStringLiteral("placement_gamma"));
            ctrl.remove(QStringLiteral("placement_radius"));
        }
        writeParams(paramTableFor(type), *r.params, ctrl);
        c.recorded[QStringLiteral("controller")] = ctrl;
    }
    return c;
}

/// "key" -> its value's text, for every key of a preset (flattenedParameters).
QMap<QString, QString> valuesByKey(const QJsonObject &preset)
{
    QMap<QString, QString> m;
    for (const QString &line : flattenedParameters(preset))
        m.insert(line.section(QStringLiteral(" = "), 0, 0), line.section(QStringLiteral(" = "), 1));
    return m;
}

/// What turns before into after as --set assignments (KEY=VALUE; KEY=null: removed).
QStringList assignments(const QJsonObject &before, const QJsonObject &after)
{
    const QMap<QString, QString> from = valuesByKey(before), to = valuesByKey(after);
    QStringList keys = from.keys() + to.keys();
    keys.removeDuplicates();
    keys.sort();
    QStringList out;
    for (const QString &k : keys)
        if (from.value(k) != to.value(k))
            out << k + QLatin1Char('=') + (to.contains(k) ? to.value(k) : QStringLiteral("null"));
    return out;
}

} // namespace

RunController::RunController(QObject *parent, SessionPolicy policy)
    : QObject(parent), m_policy(policy)
{
    if (m_policy.recordInRunsFolder)
        m_runsFolder = defaultRunsFolder();
}

RunController::~RunController()
{
    if (m_session) {
        m_session->requestStop();
        m_session->finish(nullptr);
    }
}

// --- composition and policy ---

QJsonObject RunController::composedPreset(const RunRequest &request)
{
    try {
        return composeJson(request, nullptr).recorded;
    } catch (const ConfigError &) {
        return request.preset;
    }
}

RunConfig RunController::compose(const RunRequest &request, QStringList *notes)
{
    const Composition json = composeJson(request, notes);
    RunConfig config = buildRunConfig(json.validated);
    if (request.params) {
        // Typed: validated by the controller's own table, not parsed from JSON again.
        auto typed = [&](const auto &table, auto &params) {
            if (const std::optional<ParamError> e = table.validate(*request.params, params))
                throw ConfigError{QString::fromStdString(e->message("controller."))};
            params = table.toParams(*request.params, params);
        };
        if (isRiasmc(config.controllerType)) {
            typed(riasmcParamTable(), config.riasmc);
            config.controllerType = QStringLiteral("riasmc");
            config.weights =
                config.riasmc.fixedWeights ? QStringLiteral("fixed") : QStringLiteral("online");
        } else if (config.controllerType == QLatin1String("pid")) {
            typed(pidParamTable(), config.pid);
        } else if (config.controllerType == QLatin1String("flc")) {
            typed(flcParamTable(), config.flc);
        }
        config.controllerJson = json.recorded.value(QStringLiteral("controller")).toObject();
    }
    if (request.deviceType) {
        config.deviceType = *request.deviceType;
        config.deviceSettings = request.deviceSettings;
    }
    config.json = json.recorded;
    config.overrides = request.overrides;
    if (!request.baseline.isEmpty()) // the GUI's changes, as the --set that would make them
        config.overrides += assignments(request.baseline, json.recorded);
    return config;
}

QList<RunController::Scenario> RunController::scenariosFor(const QJsonObject &preset,
                                                           const QString &presetName,
                                                           QStringList *problems)
{
    const QJsonValue plant =
        preset.value(QStringLiteral("plant")).toObject().value(QStringLiteral("type"));
    QList<Scenario> list{{tr("as in the preset"), QString(), experimentOf(preset)}};
    for (const auto &[name, description] : builtinPresets()) {
        if (name == presetName)
            continue;
        QJsonObject other;
        try {
            other = loadPreset(name);
        } catch (const ConfigError &e) {
            if (problems)
                *problems << e.message;
            continue;
        }
        if (other.value(QStringLiteral("plant")).toObject().value(QStringLiteral("type")) != plant)
            continue;
        const QJsonObject experiment = experimentOf(other);
        if (experiment != list.front().experiment)
            list.append({tr("scenario of %1").arg(name), description, experiment});
    }
    return list;
}

bool RunController::savePreset(const QString &path, QJsonObject preset, QString *error)
{
    preset[QStringLiteral("name")] = QFileInfo(path).completeBaseName();
    QFile f(path);
    const QByteArray json = QJsonDocument(preset).toJson(QJsonDocument::Indented);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate) || f.write(json) != json.size()) {
        if (error)
            *error = tr("Save preset %1: %2").arg(path, f.errorString());
        return false;
    }
    return true;
}

QStringList RunController::differences(const QJsonObject &before, const QJsonObject &after)
{
    const QMap<QString, QString> from = valuesByKey(before), to = valuesByKey(after);
    QStringList keys = from.keys() + to.keys();
    keys.removeDuplicates();
    keys.sort();
    QStringList diff;
    const QString none = tr("(none)");
    for (const QString &k : keys)
        if (from.value(k, none) != to.value(k, none))
            diff << QStringLiteral("%1: %2 → %3").arg(k, from.value(k, none), to.value(k, none));
    return diff;
}

bool RunController::isHardware(const QString &deviceType)
{
    return deviceType != QLatin1String("sim");
}

Pacing RunController::pacingFor(const QString &deviceType, const std::optional<Pacing> &asked,
                                QString *note)
{
    Pacing realTime;
    realTime.mode = Pacing::Mode::RealTime;
    if (!isHardware(deviceType))
        return asked ? *asked : Pacing{};
    // A device samples on its own clock: only a simulated plant can run faster or slower.
    if (note && asked && asked->mode != Pacing::Mode::RealTime)
        *note =
            tr("pacing: device %1 runs in real time (the device sets the rate)").arg(deviceType);
    return realTime;
}

Pacing RunController::pacingOf(Pace pace)
{
    Pacing p;
    switch (pace) {
    case Pace::RealTime:
        p.mode = Pacing::Mode::RealTime;
        break;
    case Pace::TenTimes:
        p.mode = Pacing::Mode::Scaled;
        p.factor = 10.0;
        break;
    case Pace::Fast:
        p.mode = Pacing::Mode::Fast;
        break;
    }
    return p;
}

std::optional<RunController::Pace> RunController::presetPace(const RunConfig &config,
                                                             double samplePeriod)
{
    // A plant sampled once a second (paper-section5: k counts samples) is not watched in
    // real time: 10x.
    if (timeUnitFor(config, samplePeriod) != QLatin1String("s"))
        return Pace::TenTimes;
    return std::nullopt;
}

QString RunController::defaultRunsFolder()
{
    const QByteArray env = qgetenv("RIASMC_RUNS_DIR");
    if (!env.isEmpty())
        return QString::fromLocal8Bit(env);
    return QSettings()
        .value(QStringLiteral("runs/folder"),
               QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) +
                   QStringLiteral("/runs"))
        .toString();
}

// --- the selected preset ---

QString RunController::loadRefusal() const
{
    if (m_state == State::Running || m_state == State::Stopping)
        return tr("Load preset: stop the run first (the running preset cannot change)");
    if (m_session)
        return tr("Load preset: disconnect the device first (it is configured from the current "
                  "preset)");
    return QString();
}

bool RunController::selectPreset(const QString &nameOrPath, QString *error)
{
    QString why = loadRefusal();
    QJsonObject preset;
    if (why.isEmpty()) {
        try {
            preset = loadPreset(nameOrPath);
            buildRunConfig(preset); // validates
        } catch (const ConfigError &e) {
            why = tr("Preset %1 not loaded: %2").arg(nameOrPath, e.message);
        }
    }
    if (!why.isEmpty()) {
        if (error)
            *error = why;
        return false;
    }
    m_preset = preset;
    m_presetName = nameOrPath;
    return true;
}

void RunController::setStream(const QString &url, double rateHz)
{
    m_streamUrl = url.trimmed();
    m_streamRateHz = rateHz;
}

// --- the state machine ---

bool RunController::loopRunning() const
{
    return m_session && m_started && m_session->running();
}

bool RunController::eStopLatched() const
{
    return m_eStopLatched;
}

QString RunController::baseStateText() const
{
    switch (m_state) {
    case State::Idle:
        return tr("IDLE");
    case State::Connected:
        return tr("CONNECTED");
    case State::Running:
        return tr("RUNNING");
    case State::Stopping:
        return tr("STOPPING");
    case State::Stopped:
        return tr("STOPPED");
    case State::Fault:
        return tr("FAULT");
    }
    return QString();
}

QString RunController::stateText() const
{
    if (m_eStopLatched)
        return loopRunning() ? tr("E-STOP — safe output held")
                             : tr("E-STOP — latched (%1)").arg(baseStateText().toLower());
    switch (m_state) {
    case State::Idle:
        return tr("IDLE — no device");
    case State::Connected:
        return tr("CONNECTED — outputs safe");
    case State::Running:
        if (held())
            return tr("HELD — output safe, Resume (F5)");
        return tr("RUNNING");
    case State::Stopping:
        return tr("STOPPING…");
    case State::Stopped:
        return tr("STOPPED — outputs safe");
    case State::Fault:
        return tr("FAULT — stopped, outputs safe");
    }
    return QString();
}

void RunController::say(const QString &text, bool error)
{
    m_message = text;
    emit message(text, error);
}

bool RunController::refuse(const QString &why)
{
    say(why, true);
    return false;
}

void RunController::setState(State state)
{
    m_state = state;
    emit stateChanged(state);
}

QString RunController::latchedRefusal()
{
    return tr("Start refused: the E-STOP is latched. Reset E-STOP first (the reset starts "
              "nothing).");
}

QString RunController::startRefusal(const RunRequest &request) const
{
    if (m_eStopLatched)
        return latchedRefusal();
    if (m_state == State::Running || m_state == State::Stopping)
        return tr("Start refused: a run is on (stop it first)");
    if (!request.invalidField.isEmpty())
        return tr("Start refused: %1. Correct the field or Revert.").arg(request.invalidField);
    if (request.unappliedEdits)
        return tr("Start refused: the parameter editor has edits not applied. Apply or Revert "
                  "them first (the run would not use them).");
    try {
        compose(request);
    } catch (const ConfigError &e) {
        return tr("Start refused: %1").arg(e.message);
    }
    return QString();
}

QString RunController::newRunPath() const
{
    const QString base = QFileInfo(m_presetName).completeBaseName();
    return QDir(m_runsFolder)
        .filePath(QDateTime::currentDateTime().toString(QStringLiteral("yyyyMMdd-HHmmss-zzz")) +
                  QLatin1Char('_') + (base.isEmpty() ? QStringLiteral("run") : base) +
                  QStringLiteral(".csv"));
}

QString RunController::eventsPath() const
{
    return QString::fromStdString(Recorder::sidecarPath(m_csvPath.toStdString(), ".events.csv"));
}

QString RunController::metadataPath() const
{
    return QString::fromStdString(Recorder::sidecarPath(m_csvPath.toStdString(), ".meta.json"));
}

bool RunController::connectDevice(const RunRequest &request)
{
    if (m_session && !m_started)
        return true; // already connected
    if (m_state == State::Running || m_state == State::Stopping)
        return refuse(tr("Connect: stop the run first"));
    RunConfig config;
    try {
        config = compose(request);
    } catch (const ConfigError &e) {
        return refuse(e.message);
    }
    SessionOptions options;
    QString note;
    options.pacing = pacingFor(config.deviceType, pacingOf(m_pace), &note);
    if (m_policy.recordInRunsFolder) {
        if (!QDir().mkpath(m_runsFolder))
            return refuse(tr("runs folder %1 cannot be created").arg(m_runsFolder));
        options.csvPath = newRunPath();
    }
    options.extraEventChannel = true;
    options.health = true; // the Health tab: the GUI's runs always watch the adaptation
    options.streamUrl = m_streamUrl;
    options.streamRateHz = m_streamRateHz;
    if (!open(config, options))
        return false;
    if (!note.isEmpty())
        emit logLine(note);
    return true;
}

bool RunController::open(const RunConfig &config, const SessionOptions &options)
{
    if (m_session && !m_started)
        return refuse(tr("Connect: a device is connected already (disconnect first)"));
    if (m_state == State::Running || m_state == State::Stopping)
        return refuse(tr("Connect: stop the run first"));
    m_session.reset();
    QString error;
    bool refused = false;
    SessionOptions so = options;
    if (so.samplesOnLoopThread)
        so.loopThreadSink = [this](const Sample &s) { take(s); };
    try {
        m_session = RunSession::create(config, so, &error);
    } catch (const ConfigError &e) { // invalid input: nothing ran
        error = e.message;
        refused = true;
    }
    if (!m_session) {
        m_end = RunEnd{};
        m_end.outcome.end = LoopOutcome::End::Fault;
        m_end.outcome.message = error.toStdString();
        emit deviceError(error);
        say(error, true);
        setState(refused ? State::Idle : State::Fault);
        return false;
    }
    m_started = false;
    m_config = config;
    m_connectedPreset = config.json;
    m_csvPath = options.csvPath;
    m_metrics = MetricsAccumulator(m_session->samplePeriod(), config.metricsFromS);
    m_stats = RunStats{};
    m_stats.lastU = m_session->deviceInfo().safeOutput;
    m_end = RunEnd{};
    emit deviceError(QString());
    emit sessionOpened();
    for (const QString &w : config.warnings)
        emit logLine(tr("warning: %1").arg(w));
    if (!options.streamUrl.isEmpty())
        emit logLine(tr("live stream: every sample at %1 Hz as JSON to %2")
                         .arg(options.streamRateHz)
                         .arg(options.streamUrl));
    say(tr("Connected: %1 (%2 Hz).")
                .arg(QString::fromStdString(m_session->deviceInfo().displayName))
                .arg(1.0 / m_session->samplePeriod(), 0, 'g', 4) +
            (m_csvPath.isEmpty() ? QString()
                                 : tr(" Recording to %1").arg(QFileInfo(m_csvPath).fileName())),
        false);
    setState(State::Connected);
    return true;
}

bool RunController::disconnectDevice()
{
    if (m_state == State::Running || m_state == State::Stopping)
        return refuse(tr("Disconnect: stop the run first"));
    if (!m_session)
        return false;
    const bool unused = !m_started;
    m_session->finish(nullptr);
    m_session.reset();
    if (unused && !m_csvPath.isEmpty()) { // nothing was recorded: leave no empty files behind
        QFile::remove(m_csvPath);
        QFile::remove(eventsPath());
        QFile::remove(metadataPath());
        m_csvPath.clear();
    }
    m_started = false;
    say(tr("Disconnected."), false);
    setState(State::Idle);
    return true;
}

bool RunController::start(const RunRequest &request)
{
    if (held() && !m_eStopLatched)
        return resume(); // the run is on, its output held since Reset E-STOP
    if (const QString why = startRefusal(request); !why.isEmpty())
        return refuse(why);
    // Connected from another set (parameters applied since): configure the device afresh, so
    // that the run is what the screen shows.
    if (m_session && !m_started && compose(request).json != m_connectedPreset)
        disconnectDevice();
    if (!connectDevice(request))
        return false;
    return start();
}

bool RunController::start()
{
    if (m_eStopLatched)
        return refuse(latchedRefusal());
    if (m_state == State::Running || m_state == State::Stopping)
        return refuse(tr("Start refused: a run is on (stop it first)"));
    if (!m_session || m_started)
        return refuse(tr("Start refused: no device is connected"));
    // The E-STOPs and resets since the last run begin this run's events file.
    for (const Pending &p : m_pending)
        m_session->engine().note(p.kind, p.text, -1);
    m_pending.clear();
    QString error;
    placeOwnerThread(true); // the loop's threads may run anywhere
    const bool ok = m_session->start(&error);
    placeOwnerThread(false);
    if (!ok) {
        m_session.reset();
        m_end = RunEnd{};
        m_end.outcome.end = LoopOutcome::End::Fault;
        m_end.outcome.message = error.toStdString();
        placeOwnerThread(true);
        emit deviceError(error);
        say(error, true);
        setState(State::Fault);
        return false;
    }
    m_started = true;
    m_held = false;
    ++m_runId;
    m_end.realtimeStatus = QString::fromStdString(m_session->engine().realtimeStatus());
    say(m_csvPath.isEmpty() ? tr("Running")
                            : tr("Running; recording to %1").arg(QFileInfo(m_csvPath).fileName()),
        false);
    setState(State::Running);
    return true;
}

bool RunController::stop(const std::string &reason)
{
    if (m_state != State::Running || !m_session)
        return refuse(tr("Stop: no run is on"));
    if (reason.empty())
        m_session->requestStop();
    else
        m_session->requestStop(reason);
    setState(State::Stopping);
    return true;
}

bool RunController::clearFault()
{
    if (m_state != State::Fault || m_session)
        return false;
    setState(State::Idle);
    return true;
}

void RunController::notePending(EngineEvent::Kind kind, const QString &what)
{
    const QString when = QDateTime::currentDateTimeUtc().toString(Qt::ISODateWithMs);
    m_pending.push_back({kind, tr("before this run, at %1 (state %2): %3")
                                   .arg(when, baseStateText(), what)
                                   .toStdString()});
}

void RunController::eStop()
{
    const bool first = !m_eStopLatched; // the same press seen twice latches once
    const bool wasHeld = held();
    m_eStopLatched = true;
    m_held = false;
    if (loopRunning()) {
        m_session->engine().eStop(); // the loop logs it at its cycle
        if (first && wasHeld)        // the loop's latch never let go: logged here
            m_session->engine().note(EngineEvent::Kind::EStop,
                                     "e-stop latched again (the output was held safe since "
                                     "the reset)",
                                     m_session->engine().cyclesDone());
        say(tr("E-STOP: the safe output is held; the run goes on recording. Reset E-STOP, then "
               "Resume (F5) to give control back, or Stop."),
            true);
    } else {
        if (first) {
            notePending(EngineEvent::Kind::EStop,
                        tr("E-STOP latched while no run was on; Start refused until reset"));
            emit logLine(tr("E-STOP latched (%1): Start is refused until Reset E-STOP; logged "
                            "at the beginning of the next run's events file")
                             .arg(baseStateText().toLower()));
        }
        say(tr("E-STOP latched: no run is on and the outputs are at their safe value; Start is "
               "refused until Reset E-STOP."),
            true);
    }
    emit stateChanged(m_state);
}

bool RunController::resetEStop()
{
    if (!m_eStopLatched)
        return refuse(tr("Reset E-STOP: no E-STOP is latched"));
    m_eStopLatched = false;
    if (loopRunning()) {
        m_held = true; // the output stays safe until Resume or Stop
        m_session->engine().note(EngineEvent::Kind::EStopReset,
                                 "e-stop reset by the operator: the output stays safe until "
                                 "Resume or Stop",
                                 m_session->engine().cyclesDone());
        say(tr("E-STOP reset: the output stays at its safe value. Resume (F5) gives control back "
               "to the controller; Stop ends the run."),
            false);
    } else {
        notePending(EngineEvent::Kind::EStopReset, tr("E-STOP reset; nothing was started"));
        emit logLine(tr("E-STOP reset (%1): nothing was started; Start is possible again")
                         .arg(baseStateText().toLower()));
        say(tr("E-STOP reset: nothing was started; Start is possible again."), false);
    }
    emit stateChanged(m_state);
    return true;
}

bool RunController::resume()
{
    if (m_eStopLatched)
        return refuse(tr("Resume refused: the E-STOP is latched (Reset E-STOP first)"));
    if (!held())
        return refuse(tr("Resume: no run is held"));
    m_held = false;
    m_session->engine().releaseEStop(); // the loop logs the resume at its cycle
    say(tr("Resumed: the controller drives the output again."), false);
    emit stateChanged(m_state);
    return true;
}

bool RunController::canResetEstimator() const
{
    return m_state == State::Running && m_session && m_started &&
           m_session->engine().paramTable() == &riasmcParamTable();
}

bool RunController::resetEstimator()
{
    if (!canResetEstimator())
        return refuse(tr("Reset estimator: no RIASMC run is on"));
    if (const std::optional<std::string> refused = m_session->engine().requestEstimatorReset())
        return refuse(QString::fromStdString(*refused));
    return true;
}

std::optional<QString> RunController::submitParams(const ParamTable &table,
                                                   const ParamValues &values)
{
    if (!(m_session && m_started && m_state == State::Running))
        return std::nullopt; // the next run's: applied at Start
    if (&table != m_session->engine().paramTable())
        return tr("the running controller is %1")
            .arg(QString::fromUtf8(m_session->controller().typeName()));
    if (const std::optional<ParamError> e = m_session->engine().submitParams(values))
        return QString::fromStdString(e->message("controller."));
    return std::nullopt;
}

void RunController::take(const Sample &s)
{
    m_metrics.add(s);
    m_stats.lastU = s.u;
    ++m_stats.samples;
    if (s.flags & kFlagStaleInput)
        ++m_stats.staleCycles;
    m_stats.computeMaxUs = std::max(m_stats.computeMaxUs, s.computeUs);
    if (m_sampleSink)
        m_sampleSink(s);
}

void RunController::drainEvents()
{
    Engine::EventChannel *channel = m_session ? m_session->extraEvents() : nullptr;
    if (!channel)
        return;
    EngineEvent ev;
    while (channel->pop(ev))
        if (m_eventSink)
            m_eventSink(ev);
}

int RunController::poll()
{
    if (!m_session || !m_started)
        return 0;
    auto onSample = [this](const Sample &s) { take(s); };
    int n = m_session->poll(onSample);
    drainEvents();
    if (!m_session->running() && m_session->engine().finished()) {
        n += m_session->poll(onSample);
        closeSession();
    }
    return n;
}

void RunController::closeSession()
{
    if (!m_session)
        return;
    RunEnd end;
    end.realtimeStatus = m_end.realtimeStatus;
    end.outcome = m_session->finish(&end.warnings);
    // The loop has ended: its counters may be read now.
    m_session->poll([this](const Sample &s) { take(s); });
    drainEvents();
    end.deviceStats = m_session->device().stats();
    end.deviceNotice = QString::fromStdString(m_session->device().lastNotice());
    end.latency = m_session->engine().latency();
    end.recordedRows = m_session->recordedRows();
    end.unrecordedSamples = m_session->unrecordedSamples();
    end.droppedSamples = m_session->droppedSamples();
    end.recordPath = m_session->recordPath();
    if (const AdaptationHealth *health = m_session->health())
        end.health = health->summary();
    if (const SampleStream *stream = m_session->stream()) {
        end.streamed = true;
        end.streamSent = stream->sent();
        end.streamDropped = stream->dropped();
    }
    m_stats.latency = end.latency;
    m_stats.droppedSamples = end.droppedSamples;
    m_stats.metrics = m_metrics.result();
    m_end = end;
    m_session.reset();
    m_started = false;
    m_held = false;
    placeOwnerThread(true);
    emit sessionClosed();
    for (const QString &w : end.warnings)
        emit logLine(tr("warning: %1").arg(w));
    const QString file = QFileInfo(m_csvPath).fileName();
    if (end.outcome.end == LoopOutcome::End::Fault) {
        emit deviceError(QString::fromStdString(end.outcome.message));
        say(tr("Run ended by a fault: %1. The safe output was driven; the record so far is "
               "kept: %2 (%3 samples).")
                .arg(QString::fromStdString(end.outcome.message), file)
                .arg(end.recordedRows),
            true);
        setState(State::Fault);
    } else {
        say((end.outcome.end == LoopOutcome::End::Completed ? tr("Run completed")
                                                            : tr("Run stopped")) +
                tr(" after %1 samples; recorded to %2").arg(end.recordedRows).arg(file),
            false);
        setState(State::Stopped);
    }
}

void RunController::shutdown()
{
    if (!m_session)
        return;
    m_session->requestStop("the application was closed while the run was on");
    if (m_started)
        closeSession();
    else
        disconnectDevice();
}

RunStats RunController::stats() const
{
    RunStats s = m_stats;
    if (m_session && m_started) {
        s.latency = m_session->engine().latency();
        s.droppedSamples = m_session->droppedSamples();
        s.metrics = m_metrics.result();
    }
    return s;
}

void RunController::placeOwnerThread(bool allCpus) const
{
    // While a run is on, the owner thread leaves the last CPU to the control thread: the
    // loop's threads are started with every CPU allowed (threads inherit their creator's
    // mask), and the owner then keeps to the others, so that the scheduler can wake the
    // control thread where the GUI is not painting.
    if (!m_policy.keepOffLastCpu)
        return;
    const int n = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
    if (n < 2 || n > CPU_SETSIZE || qEnvironmentVariableIsSet("RIASMC_GUI_NO_PIN"))
        return;
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int i = 0; i < (allCpus ? n : n - 1); ++i)
        CPU_SET(i, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

} // namespace riasmc::app
