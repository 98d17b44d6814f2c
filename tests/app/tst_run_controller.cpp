// The run controller headless (no widgets): composition of a request, the pacing and
// time-unit policy, every state transition, every refusal with its reason, E-STOP from
// every state, the fault path (safe output, record kept), the runs folder and the CPU
// placement. Real runs of the simulated plant and of the fake device plugin.
#include "app/run_controller.h"
#include "app/runner.h"
#include "core/pid_controller.h"
#include "tests/common/csv_reader.h"
#include "tests/common/test_app.h"
#include "tests/common/tuner_process.h"

#include <QDir>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <sched.h>
#include <unistd.h>

using namespace riasmc;
using namespace riasmc::app;
using State = RunController::State;

class TstRunController : public QObject
{
    Q_OBJECT

    QTemporaryDir m_runs;

    static RunRequest requestFor(const QString &preset)
    {
        RunRequest r;
        r.preset = loadPreset(preset);
        return r;
    }

    /// A controller recording in the test's runs folder, with preset and pace.
    std::unique_ptr<RunController> make(const QString &preset, RunController::Pace pace,
                                        SessionPolicy policy = {true, true})
    {
        auto c = std::make_unique<RunController>(nullptr, policy);
        c->setRunsFolder(m_runs.path());
        QString error;
        if (!c->selectPreset(preset, &error))
            qFatal("preset: %s", qPrintable(error));
        c->setPace(pace);
        return c;
    }

    RunRequest request(const RunController &c) const
    {
        RunRequest r;
        r.preset = c.preset();
        return r;
    }

    /// Polls until the state is reached (the loop runs on its own thread).
    static bool pollUntil(RunController &c, State s, int ms = 20000)
    {
        QElapsedTimer t;
        t.start();
        while (c.state() != s && t.elapsed() < ms) {
            c.poll();
            QTest::qWait(5);
        }
        return c.state() == s;
    }

    static bool pollUntilSamples(RunController &c, long n, int ms = 20000)
    {
        QElapsedTimer t;
        t.start();
        while (c.stats().samples < n && t.elapsed() < ms) {
            c.poll();
            QTest::qWait(5);
        }
        return c.stats().samples >= n;
    }

    static bool fakeAvailable() { return pluginRegistry().factory(QStringLiteral("fake")); }

private slots:
    void initTestCase()
    {
        test::initTestApp("tst_run_controller", FAKE_PLUGIN_DIR);
        qunsetenv("RIASMC_GUI_NO_PIN");
        QVERIFY(m_runs.isValid());
    }

    // --- composition ---

    void typedParametersReachTheConfigurationAndTheRecord()
    {
        RunRequest r = requestFor(QStringLiteral("paper-section5"));
        RiasmcParams p = buildRunConfig(r.preset).riasmc;
        p.epsilon = 0.3;
        p.fixedWeights = true;
        r.params = riasmcParamTable().values(p);
        const RunConfig c = RunController::compose(r);
        QCOMPARE(c.riasmc.epsilon, 0.3);
        QVERIFY(c.riasmc.fixedWeights);
        QCOMPARE(c.weights, QStringLiteral("fixed"));
        QCOMPARE(c.controllerType, QStringLiteral("riasmc"));
        // The record (CSV metadata, the modified diff) holds what runs.
        QCOMPARE(valueAt(c.json, QStringLiteral("controller.epsilon")).toDouble(), 0.3);
        QCOMPARE(valueAt(c.json, QStringLiteral("controller.weights")).toString(),
                 QStringLiteral("fixed"));
        QCOMPARE(RunController::composedPreset(r), c.json);
    }

    void invalidTypedParametersAreRefusedNamingTheKey()
    {
        RunRequest r = requestFor(QStringLiteral("paper-section5"));
        RiasmcParams p;
        p.epsilon = 2.5;
        r.params = riasmcParamTable().values(p);
        try {
            RunController::compose(r);
            QFAIL("an epsilon of 2.5 was accepted");
        } catch (const ConfigError &e) {
            QVERIFY2(e.message.contains(QLatin1String("controller.epsilon")) &&
                         e.message.contains(QLatin1String("2.5")),
                     qPrintable(e.message));
        }
    }

    void overridesExperimentDurationAndDevice()
    {
        RunRequest r = requestFor(QStringLiteral("paper-section5"));
        r.overrides = {QStringLiteral("controller.epsilon=0.7"),
                       QStringLiteral("plant.noise_std=0")};
        r.durationS = 12.0;
        const RunConfig c = RunController::compose(r);
        QCOMPARE(c.riasmc.epsilon, 0.7);
        QCOMPARE(c.plant.section5.noiseStd, 0.0);
        QCOMPARE(c.durationS, 12.0);
        QVERIFY(
            !c.json.value(QStringLiteral("scenario")).toObject().contains(QStringLiteral("steps")));
        QCOMPARE(c.overrides, r.overrides);
        // A bad override: the key named.
        r.overrides = {QStringLiteral("controller.nonsense=1")};
        try {
            RunController::compose(r);
            QFAIL("an unknown key was accepted");
        } catch (const ConfigError &e) {
            QVERIFY2(e.message.contains(QLatin1String("controller.nonsense")),
                     qPrintable(e.message));
        }
        // Typed device settings are kept as typed (a real stays a real).
        if (!fakeAvailable())
            QSKIP("the fake device plugin is not part of this build");
        RunRequest d = requestFor(QStringLiteral("paper-section5"));
        d.deviceType = QStringLiteral("fake");
        d.deviceSettings = {{"fail_at", dev::SettingValue(7LL)}};
        const RunConfig dc = RunController::compose(d);
        QCOMPARE(dc.deviceType, QStringLiteral("fake"));
        QCOMPARE(std::get<long long>(dc.deviceSettings.at("fail_at")), 7LL);
        QCOMPARE(valueAt(dc.json, QStringLiteral("device.fail_at")).toDouble(), 7.0);
    }

    // --- pacing and time unit: one rule ---

    void pacingAndTimeUnitPolicy()
    {
        Pacing fast;
        fast.mode = Pacing::Mode::Fast;
        QString note;
        QCOMPARE(RunController::pacingFor(QStringLiteral("sim"), fast, &note).mode,
                 Pacing::Mode::Fast);
        QVERIFY(note.isEmpty());
        QCOMPARE(RunController::pacingFor(QStringLiteral("sim"), std::nullopt).mode,
                 Pacing::Mode::Fast); // the simulated plant's default
        // Hardware runs in real time, asked or not; asked otherwise, it says so.
        QCOMPARE(RunController::pacingFor(QStringLiteral("serial"), std::nullopt, &note).mode,
                 Pacing::Mode::RealTime);
        QVERIFY(note.isEmpty());
        QCOMPARE(RunController::pacingFor(QStringLiteral("serial"), fast, &note).mode,
                 Pacing::Mode::RealTime);
        QVERIFY2(note.contains(QLatin1String("device serial runs in real time")), qPrintable(note));
        QCOMPARE(RunController::pacingOf(RunController::Pace::TenTimes).factor, 10.0);
        // paper-section5 counts samples in simulation only, and is watched at 10x.
        RunConfig paper = buildRunConfig(loadPreset(QStringLiteral("paper-section5")));
        QCOMPARE(timeUnitFor(paper, 1.0), QStringLiteral("samples"));
        QVERIFY(RunController::presetPace(paper, 1.0) == RunController::Pace::TenTimes);
        paper.deviceType = QStringLiteral("serial");
        QCOMPARE(timeUnitFor(paper, 1.0), QStringLiteral("s"));
        QVERIFY(!RunController::presetPace(paper, 1.0));
    }

    void theCommandLineRunsHardwareInRealTimeAndSaysSo()
    {
        // One rule for the CLI and the GUI: --pace fast with a device is real time (before,
        // the CLI ran a device as fast as its reads returned), with a note.
        if (!fakeAvailable())
            QSKIP("the fake device plugin is not part of this build");
        const test::ProcessResult r = test::runTuner(
            {"run", "--preset", "paper-section5", "--set", "device.type=fake", "--set",
             "scenario.duration_s=0.2", "--set", "scenario.steps=null", "--pace", "fast"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains(QLatin1String("note: pacing: device fake runs in real time")),
                 qPrintable(r.err));
        // Paced: the timing line is there, at the device's rate.
        QVERIFY2(r.out.contains(QLatin1String("timing: ")) &&
                     r.out.contains(QLatin1String("(realtime)")),
                 qPrintable(r.out));
    }

    // --- the selected preset ---

    void aBadPresetIsRefusedWithItsReasonAndNothingChanges()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::Fast);
        QTemporaryDir dir;
        const QString bad = dir.filePath(QStringLiteral("bad.json"));
        QFile f(bad);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(R"({"controller": {"epsilon": 7}})");
        f.close();
        QString error;
        QVERIFY(!c->selectPreset(bad, &error));
        QVERIFY2(error.contains(QLatin1String("controller.epsilon")) &&
                     error.contains(QLatin1String("bad.json")),
                 qPrintable(error));
        QCOMPARE(c->presetName(), QStringLiteral("paper-section5"));
        QVERIFY(!c->selectPreset(QStringLiteral("no-such-preset"), &error));
        QVERIFY2(error.contains(QLatin1String("no-such-preset")), qPrintable(error));
        QCOMPARE(c->presetName(), QStringLiteral("paper-section5"));
    }

    // --- transitions ---

    void connectDisconnectLeavesNoFiles()
    {
        QTemporaryDir runs;
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::Fast);
        c->setRunsFolder(runs.filePath(QStringLiteral("sub/folder"))); // created on connect
        QSignalSpy states(c.get(), &RunController::stateChanged);
        QVERIFY2(c->connectDevice(request(*c)), qPrintable(c->lastMessage()));
        QCOMPARE(c->state(), State::Connected);
        QCOMPARE(states.last().at(0).value<State>(), State::Connected);
        QVERIFY(c->session());
        QVERIFY(c->csvPath().endsWith(QLatin1String("_paper-section5.csv")));
        QVERIFY(c->connectDevice(request(*c))); // already connected: nothing changes
        QVERIFY(c->disconnectDevice());
        QCOMPARE(c->state(), State::Idle);
        QVERIFY(!c->session());
        QVERIFY2(QDir(runs.filePath(QStringLiteral("sub/folder"))).entryList(QDir::Files).isEmpty(),
                 "a connection that never ran left files behind");
    }

    void startStopRecordsTheRun()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::TenTimes);
        QSignalSpy lines(c.get(), &RunController::logLine);
        QVERIFY(c->connectDevice(request(*c)));
        QVERIFY2(c->start(request(*c)), qPrintable(c->lastMessage()));
        QCOMPARE(c->state(), State::Running);
        QVERIFY(c->hasRun());
        QVERIFY(pollUntilSamples(*c, 3));
        QVERIFY(c->stop());
        QCOMPARE(c->state(), State::Stopping);
        QVERIFY(pollUntil(*c, State::Stopped));
        QVERIFY2(c->lastMessage().startsWith(QLatin1String("Run stopped after")),
                 qPrintable(c->lastMessage()));
        QVERIFY(!c->session());
        QCOMPARE(c->lastEnd().outcome.end, LoopOutcome::End::Stopped);
        // The statistics are the engine's: one latency sample per paced cycle.
        QVERIFY(c->stats().latency.count >= 3);
        QCOMPARE(static_cast<long>(c->lastEnd().recordedRows), c->stats().samples);
        const test::CsvTable t = test::readCsvFile(c->csvPath());
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(static_cast<long>(t.rows.size()), c->stats().samples);
        QVERIFY(QFile::exists(c->eventsPath()));
        QVERIFY(QFile::exists(c->metadataPath()));
    }

    void startFromIdleConnectsAndACompletedRunEndsStopped()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::Fast);
        QVERIFY2(c->start(request(*c)), qPrintable(c->lastMessage()));
        QVERIFY(pollUntil(*c, State::Stopped));
        QCOMPARE(c->lastEnd().outcome.end, LoopOutcome::End::Completed);
        QCOMPARE(c->stats().samples, 201L);
        QVERIFY2(c->lastMessage().startsWith(QLatin1String("Run completed after 201 samples")),
                 qPrintable(c->lastMessage()));
        // Stopped -> Running again, to a new record.
        const QString first = c->csvPath();
        QTest::qWait(2); // the file names count milliseconds
        QVERIFY(c->start(request(*c)));
        QVERIFY(pollUntil(*c, State::Stopped));
        QVERIFY(c->csvPath() != first);
        QVERIFY(QFile::exists(first));
    }

    void startReconfiguresWhenTheRequestDiffers()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::TenTimes);
        QVERIFY(c->connectDevice(request(*c)));
        const QString connectedFile = c->csvPath();
        RunRequest changed = request(*c);
        RiasmcParams p = buildRunConfig(changed.preset).riasmc;
        p.epsilon = 0.4;
        changed.params = riasmcParamTable().values(p);
        QTest::qWait(2);
        QVERIFY2(c->start(changed), qPrintable(c->lastMessage()));
        QCOMPARE(c->state(), State::Running);
        QCOMPARE(riasmcParamTable().toParams(c->session()->engine().currentParams()).epsilon, 0.4);
        QVERIFY(c->csvPath() != connectedFile);
        QVERIFY(!QFile::exists(connectedFile)); // the unused connection left nothing
        c->shutdown();
        QCOMPARE(c->state(), State::Stopped);
    }

    // --- refusals, each with its reason ---

    void everyRefusalSaysWhy()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::RealTime);
        auto refused = [&](bool ok, const char *needle) {
            if (ok)
                return false;
            if (!c->lastMessage().contains(QLatin1String(needle))) {
                qWarning("message: %s", qPrintable(c->lastMessage()));
                return false;
            }
            return true;
        };
        // Idle.
        QVERIFY(refused(c->stop(), "no run is on"));
        QVERIFY(refused(c->resetEStop(), "no E-STOP is latched"));
        QVERIFY(refused(c->resetEstimator(), "no RIASMC run is on"));
        QVERIFY(refused(c->start(), "no device is connected"));
        RunRequest r = request(*c);
        r.invalidField = QStringLiteral("epsilon = \"0.30.5\" is not a number");
        QVERIFY(refused(c->start(r), "0.30.5"));
        QVERIFY(c->lastMessage().startsWith(QLatin1String("Start refused")));
        r = request(*c);
        r.unappliedEdits = true;
        QVERIFY(refused(c->start(r), "not applied"));
        r = request(*c);
        r.overrides = {QStringLiteral("scenario.steps=-3")};
        QVERIFY(refused(c->start(r), "scenario.steps"));
        QCOMPARE(c->state(), State::Idle);
        QVERIFY(c->loadRefusal().isEmpty());
        // Connected: no preset change.
        QVERIFY(c->connectDevice(request(*c)));
        QVERIFY(c->loadRefusal().contains(QLatin1String("disconnect the device first")));
        QString error;
        QVERIFY(!c->selectPreset(QStringLiteral("paper-section5"), &error));
        QVERIFY(error.contains(QLatin1String("disconnect the device first")));
        // Running.
        QVERIFY(c->start(request(*c)));
        QVERIFY(c->loadRefusal().contains(QLatin1String("stop the run first")));
        QVERIFY(refused(c->start(request(*c)), "a run is on"));
        QVERIFY(refused(c->connectDevice(request(*c)), "stop the run first"));
        QVERIFY(refused(c->disconnectDevice(), "stop the run first"));
        QVERIFY(refused(c->resetEStop(), "no E-STOP is latched"));
        RiasmcParams bad = riasmcParamTable().toParams(c->session()->engine().currentParams());
        bad.epsilon = 3.0;
        const std::optional<QString> why =
            c->submitParams(riasmcParamTable(), riasmcParamTable().values(bad));
        QVERIFY(why && why->contains(QLatin1String("epsilon")));
        QVERIFY(c->canResetEstimator());
        QVERIFY(c->resetEstimator());
        QVERIFY(c->stop());
        QVERIFY(refused(c->stop(), "no run is on")); // Stopping
        QVERIFY(refused(c->start(request(*c)), "a run is on"));
        QVERIFY(pollUntil(*c, State::Stopped));
        // The screen's parameters are the next run's when no run is on.
        // validated by the editor and at Start
        QVERIFY(!c->submitParams(riasmcParamTable(), riasmcParamTable().values(bad)));
    }

    void aBaselineRunsItsTypedParametersAndRefusesRiasmcOnes()
    {
        auto c = make(QStringLiteral("sma-setpoint-500g"), RunController::Pace::TenTimes);
        RunRequest r = request(*c);
        r.controllerType = QStringLiteral("pid");
        PidParams pid = buildRunConfig(r.preset).pid;
        pid.kp *= 0.5; // typed, and recorded as it runs
        r.params = pidParamTable().values(pid);
        QVERIFY2(c->start(r), qPrintable(c->lastMessage()));
        QCOMPARE(c->config().controllerType, QStringLiteral("pid"));
        QCOMPARE(c->config().pid.kp, pid.kp);
        QCOMPARE(valueAt(c->config().json, QStringLiteral("controller.pid.kp")).toDouble(), pid.kp);
        QVERIFY(!c->canResetEstimator());
        QVERIFY(!c->resetEstimator());
        const std::optional<QString> why =
            c->submitParams(riasmcParamTable(), riasmcParamTable().defaults());
        QVERIFY2(why && why->contains(QLatin1String("the running controller is")),
                 qPrintable(why.value_or(QString())));
        // Its own table reaches the loop (the baselines are tunable live).
        QVERIFY(!c->submitParams(pidParamTable(), pidParamTable().values(pid)));
        c->shutdown();
        QCOMPARE(c->state(), State::Stopped);
    }

    // --- E-STOP from every state ---

    void eStopFromEveryState()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::TenTimes);
        // No loop running: latched all the same (Start refused until the reset).
        auto notActive = [&] {
            c->eStop();
            const bool latched = c->lastMessage().contains(QLatin1String("no run is on")) &&
                                 c->eStopLatched() &&
                                 c->startRefusal(request(*c)).contains(QLatin1String("latched"));
            return latched && c->resetEStop() && !c->eStopLatched();
        };
        QCOMPARE(c->state(), State::Idle);
        QVERIFY(notActive());
        QVERIFY(c->connectDevice(request(*c)));
        QVERIFY(notActive());
        QCOMPARE(c->state(), State::Connected);
        QVERIFY(c->start(request(*c)));
        QVERIFY(pollUntilSamples(*c, 3));
        c->eStop();
        QCOMPARE(c->state(), State::Running); // the run goes on recording
        QVERIFY(c->eStopLatched());
        QVERIFY(c->stateText().startsWith(QLatin1String("E-STOP")));
        const double safe = c->session()->deviceInfo().safeOutput;
        const long at = c->stats().samples;
        QVERIFY(pollUntilSamples(*c, at + 3));
        QCOMPARE(c->stats().lastU, safe);
        c->eStop(); // idempotent
        QVERIFY(c->eStopLatched());
        // The reset starts nothing: held at the safe output until resume().
        QVERIFY(c->resetEStop());
        QVERIFY(!c->eStopLatched() && c->held());
        QVERIFY(c->stateText().startsWith(QLatin1String("HELD")));
        const long reset = c->stats().samples;
        QVERIFY(pollUntilSamples(*c, reset + 3));
        QCOMPARE(c->stats().lastU, safe);
        QVERIFY(c->resume());
        QVERIFY(!c->held());
        // Stopping: latched all the same.
        QVERIFY(c->stop());
        c->eStop();
        QCOMPARE(c->state(), State::Stopping);
        QVERIFY(c->eStopLatched());
        QVERIFY(pollUntil(*c, State::Stopped));
        QVERIFY(c->eStopLatched()); // past the run's end
        QVERIFY(c->resetEStop());
        QVERIFY(notActive());
        QCOMPARE(c->state(), State::Stopped);
        // The event log holds the E-STOP.
        QFile events(c->eventsPath());
        QVERIFY(events.open(QIODevice::ReadOnly));
        QVERIFY(events.readAll().contains("estop"));
    }

    // --- faults ---

    void aDeviceFaultDrivesTheSafeOutputAndKeepsTheRecord()
    {
        if (!fakeAvailable())
            QSKIP("the fake device plugin is not part of this build");
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::Fast);
        QSignalSpy deviceErrors(c.get(), &RunController::deviceError);
        QSignalSpy lines(c.get(), &RunController::logLine);
        RunRequest r = request(*c);
        r.deviceType = QStringLiteral("fake");
        r.deviceSettings = {{"fail_at", dev::SettingValue(150LL)},
                            {"stall_at", dev::SettingValue(-1LL)}};
        r.durationS = 60.0;
        QVERIFY2(c->start(r), qPrintable(c->lastMessage()));
        // The pace asked (fast) is not a device's: real time, said in the event log.
        bool said = false;
        for (const QList<QVariant> &l : lines)
            said |= l.at(0).toString().startsWith(
                QLatin1String("pacing: device fake runs in real time"));
        QVERIFY(said);
        QCOMPARE(c->session()->engine().config().pacing.mode, Pacing::Mode::RealTime);
        QVERIFY(c->eStopLatched() == false);
        QVERIFY(pollUntil(*c, State::Fault));
        QVERIFY2(c->lastMessage().contains(QLatin1String("link lost")) &&
                     c->lastMessage().contains(QLatin1String("record so far is kept")),
                 qPrintable(c->lastMessage()));
        QVERIFY(!deviceErrors.isEmpty());
        QVERIFY(deviceErrors.last().at(0).toString().contains(QLatin1String("link lost")));
        QCOMPARE(c->lastEnd().outcome.end, LoopOutcome::End::Fault);
        const test::CsvTable t = test::readCsvFile(c->csvPath());
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.size() >= 140);
        const QString lastFlags = t.rows.last()[t.column(QStringLiteral("flags"))];
        QVERIFY2(lastFlags.contains(QLatin1String("safe_output")) ||
                     lastFlags.contains(QLatin1String("device_error")),
                 qPrintable(lastFlags));
        // E-STOP in Fault: outputs already safe; latched until reset.
        c->eStop();
        QVERIFY(c->lastMessage().contains(QLatin1String("no run is on")));
        QCOMPARE(c->state(), State::Fault);
        QVERIFY(!c->start(r));
        QVERIFY(c->resetEStop());
        // Fault -> Running: a new start after the fault.
        r.deviceSettings["fail_at"] = dev::SettingValue(-1LL);
        r.durationS = 0.05;
        QVERIFY2(c->start(r), qPrintable(c->lastMessage()));
        QVERIFY(pollUntil(*c, State::Stopped));
    }

    void aBackendThatCannotBeCreatedIsRefused()
    {
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::Fast);
        RunRequest r = request(*c);
        r.deviceType = QStringLiteral("no-such-backend");
        QSignalSpy deviceErrors(c.get(), &RunController::deviceError);
        QVERIFY(!c->start(r));
        QVERIFY2(c->lastMessage().contains(QLatin1String("no-such-backend")),
                 qPrintable(c->lastMessage()));
        QCOMPARE(c->state(), State::Idle); // invalid input: nothing ran, no fault
        QVERIFY(!deviceErrors.isEmpty());
    }

    void theHeadlessRunEndsAFaultWithTheRecordKept()
    {
        // The headless run (executeRun) on the controller: a device fault ends as a fault
        // with the record kept (the CLI's exit status 3).
        if (!fakeAvailable())
            QSKIP("the fake device plugin is not part of this build");
        RunRequest r = requestFor(QStringLiteral("paper-section5"));
        r.deviceType = QStringLiteral("fake");
        r.deviceSettings = {{"fail_at", dev::SettingValue(40LL)},
                            {"stall_at", dev::SettingValue(-1LL)}};
        r.durationS = 30.0;
        const RunConfig config = RunController::compose(r);
        RunOptions o;
        o.pacing = RunController::pacingFor(config.deviceType, std::nullopt);
        o.csvPath = m_runs.filePath(QStringLiteral("headless-fault.csv"));
        o.collect = true;
        const RunResult result = executeRun(config, o);
        QCOMPARE(result.status, RunResult::Status::Fault);
        QVERIFY2(result.message.contains(QLatin1String("link lost")), qPrintable(result.message));
        QVERIFY(result.recordedRows >= 30);
        QCOMPARE(static_cast<long>(result.samples.size()), result.cycles);
        QVERIFY(QFile::exists(o.csvPath));
    }

    void theHeadlessRunRefusesInvalidInputAsAConfigError()
    {
        // Invalid input found when the session is built (here a sample period the device does
        // not support) is refused with the one refusal type, ConfigError, which the command
        // line turns into exit status 2; nothing runs and nothing is written.
        RunRequest r = requestFor(QStringLiteral("paper-section5"));
        r.overrides = {QStringLiteral("scenario.sample_period_s=0.3")};
        const RunConfig config = RunController::compose(r);
        RunOptions o;
        o.csvPath = m_runs.filePath(QStringLiteral("refused.csv"));
        try {
            executeRun(config, o);
            QFAIL("an unsupported sample period was run");
        } catch (const ConfigError &e) {
            QVERIFY2(e.message.contains(QLatin1String(
                         "scenario.sample_period_s = 0.3 is not supported by device sim: valid "
                         "is one of 1 s")),
                     qPrintable(e.message));
        }
        QVERIFY(!QFile::exists(o.csvPath));
        QVERIFY(!QFile::exists(o.csvPath + QStringLiteral(".part")));
    }

    // --- CPU placement ---

    void theOwnerThreadKeepsOffTheLastCpuWhileARunIsOn()
    {
        const long n = sysconf(_SC_NPROCESSORS_ONLN);
        cpu_set_t before;
        QCOMPARE(sched_getaffinity(0, sizeof before, &before), 0);
        if (n < 2 || CPU_COUNT(&before) < n)
            QSKIP("fewer than two CPUs, or this thread is pinned already");
        auto c = make(QStringLiteral("paper-section5"), RunController::Pace::RealTime);
        QVERIFY(c->start(request(*c)));
        cpu_set_t during;
        sched_getaffinity(0, sizeof during, &during);
        QVERIFY(!CPU_ISSET(n - 1, &during));
        QCOMPARE(CPU_COUNT(&during), static_cast<int>(n - 1));
        c->shutdown();
        cpu_set_t after;
        sched_getaffinity(0, sizeof after, &after);
        QCOMPARE(CPU_COUNT(&after), static_cast<int>(n));
        // The command line's policy: no placement.
        auto cli = make(QStringLiteral("paper-section5"), RunController::Pace::RealTime,
                        SessionPolicy{false, true});
        QVERIFY(cli->start(request(*cli)));
        sched_getaffinity(0, sizeof during, &during);
        QCOMPARE(CPU_COUNT(&during), static_cast<int>(n));
        cli->shutdown();
    }
};

QTEST_GUILESS_MAIN(TstRunController)
#include "tst_run_controller.moc"
