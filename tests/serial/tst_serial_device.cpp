// SerialDevice against the device simulator over a REAL pseudo-terminal: handshake, a paced
// 200 Hz run, a bad link, a hang-up and reconnect, and refusals at configure().
#include "core/plant_factory.h"
#include "devices/serial/host/serial_device.h"
#include "devices/serial/sim/serial_simulator.h"
#include "serial_test_support.h"

#include <QTest>

#include <cmath>
#include <map>
#include <memory>

using namespace riasmc::dev;
using namespace riasmc::serial;
using serialtest::monotonicUs;
using serialtest::sleepUntilUs;

namespace {

Settings settingsFor(const SerialSimulator &sim, long long watchdogMs = 100, long long rateHz = 200)
{
    Settings s;
    s["port"] = sim.slavePath();
    s["baud"] = 115200LL;
    s["timeout_ms"] = 500LL;
    s["watchdog_ms"] = watchdogMs;
    s["rate_hz"] = rateHz;
    return s;
}

/// Waits (polling, off any loop) until read() gives a fresh value; returns its arrival time.
std::int64_t waitFresh(Device &device, int timeoutMs)
{
    const std::int64_t end = monotonicUs() + timeoutMs * 1000LL;
    Measurement m;
    while (monotonicUs() < end) {
        if (device.read(0.0, m) == IoStatus::Ok)
            return monotonicUs();
        sleepUntilUs(monotonicUs() + 200);
    }
    return -1;
}

double outputForCycle(long k)
{
    return 0.2 + 0.5 * static_cast<double>(k % 97) / 97.0;
}

struct RunResult
{
    long cycles = 0;
    long fresh = 0;
    long stale = 0;
    long errors = 0;
    std::int64_t firstErrorUs = 0;
    std::uint64_t staleBefore = 0;
    std::map<std::uint16_t, float> sent; // host seq -> value sent (as float on the wire)
};

/// The phase of the device's stream on the host clock: the smallest (arrival - device time)
/// over `count` measurements, i.e. when a measurement arrives at the earliest. Returns the
/// host time (us) at which the newest of them arrived at the earliest, or -1. Writes `u`
/// after each measurement (keeping an armed device's watchdog fed), recorded in `sent`.
std::int64_t streamPhase(Device &device, int count, double u, std::map<std::uint16_t, float> &sent,
                         std::uint16_t &seq)
{
    std::int64_t best = INT64_MAX;
    double lastDeviceTime = 0.0;
    for (int i = 0; i < count; ++i) {
        if (waitFresh(device, 500) < 0)
            return -1;
        const std::int64_t arrival = monotonicUs();
        Measurement m;
        device.read(0.0, m); // Stale now: returns the value just taken
        if (device.write(0.0, u) == IoStatus::Ok)
            sent[seq++] = static_cast<float>(u);
        best = std::min(best, arrival - static_cast<std::int64_t>(m.deviceTime * 1e6));
        lastDeviceTime = m.deviceTime;
    }
    return static_cast<std::int64_t>(lastDeviceTime * 1e6) + best;
}

/// A paced loop like the engine's: read -> write on absolute deadlines (SCHED_FIFO when
/// allowed). The loop is phase-locked to the device's stream as an engine should be: each
/// cycle reads half a period after the earliest possible arrival of a measurement. Stops at
/// the first Error if stopOnError.
RunResult pacedRun(Device &device, double seconds, int rateHz, bool stopOnError,
                   std::uint16_t firstSeq = 1)
{
    RunResult r;
    serialtest::RealtimeScope realtime;
    const std::int64_t periodUs = 1000000 / rateHz;
    std::uint16_t seq = firstSeq;
    const std::int64_t phase = streamPhase(device, 20, outputForCycle(0), r.sent, seq);
    // `phase` is when the measurement just taken arrived at the earliest: the next one is
    // due one period later; read half a period after that. Half a period balances the two
    // ways to miss a measurement: its delivery is late by more than the phase, or this
    // thread wakes late by more than the rest of the period (and takes the next one early).
    std::int64_t deadline = (phase > 0 ? phase : monotonicUs()) + periodUs + periodUs / 2;
    while (deadline < monotonicUs())
        deadline += periodUs;
    r.staleBefore = device.stats().staleCycles;
    const long cycles = static_cast<long>(seconds * rateHz);
    for (long k = 0; k < cycles; ++k, deadline += periodUs) {
        sleepUntilUs(deadline);
        Measurement m;
        const IoStatus st = device.read(k / double(rateHz), m);
        ++r.cycles;
        if (st == IoStatus::Ok)
            ++r.fresh;
        else if (st == IoStatus::Stale)
            ++r.stale;
        else if (st == IoStatus::Error) {
            ++r.errors;
            if (!r.firstErrorUs)
                r.firstErrorUs = monotonicUs();
            if (stopOnError)
                break;
            continue;
        }
        const double u = outputForCycle(k);
        if (device.write(k / double(rateHz), u) == IoStatus::Ok)
            r.sent[seq++] = static_cast<float>(u);
    }
    return r;
}

/// The outputs the device applied from the host must be exactly values the host sent for
/// those sequence numbers, in strictly increasing order.
void verifyAppliedOutputs(const std::vector<AppliedOutput> &applied,
                          const std::map<std::uint16_t, float> &sent, std::size_t *hostCount)
{
    std::size_t n = 0;
    bool havePrevious = false;
    std::uint16_t previous = 0;
    for (const AppliedOutput &a : applied) {
        if (a.safe)
            continue;
        ++n;
        const auto it = sent.find(a.seq);
        QVERIFY2(it != sent.end(),
                 qPrintable(QString("device applied seq %1 the host never sent").arg(a.seq)));
        QCOMPARE(a.value, it->second);
        if (havePrevious)
            QVERIFY2(seqNewer(a.seq, previous),
                     qPrintable(QString("seq %1 applied after %2").arg(a.seq).arg(previous)));
        previous = a.seq;
        havePrevious = true;
    }
    *hostCount = n;
}

} // namespace

class TestSerialDevice : public QObject
{
    Q_OBJECT
private slots:
    void handshakeReportsTheDevicesDescription()
    {
        SimulatorOptions o;
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        const Result r = device.configure(settingsFor(sim));
        QVERIFY2(r.ok, r.message.c_str());
        QCOMPARE(device.state(), DeviceState::Inactive);
        const DeviceInfo info = device.info();
        QCOMPARE(info.yRange.min, double(o.info.inputMin));
        QCOMPARE(info.yRange.max, double(o.info.inputMax));
        QCOMPARE(info.uRange.max, double(o.info.outputMax));
        QCOMPARE(info.safeOutput, double(o.info.safeOutput));
        QCOMPARE(info.samplePeriods.size(), std::size_t(o.info.rateCount));
        QVERIFY(info.displayName.find(o.info.name) != std::string::npos);
        QCOMPARE(int(sim.rateHz()), 200);
        // Inactive: measurements stream, outputs are refused and never reach the device.
        QVERIFY(waitFresh(device, 500) > 0);
        QCOMPARE(device.write(0.0, 0.5), IoStatus::Refused);
        QTest::qWait(30);
        for (const AppliedOutput &a : sim.appliedOutputs())
            QVERIFY(a.safe);
    }

    // The simulator's INFO takes the output range from the plant it drives, not
    // a number written into the simulator: an SMA rig from the plant factory whose current
    // driver stops at 0.25 A is announced as 0..0.25 A, in the plant's units.
    void handshakeReportsThePlantsRange()
    {
        riasmc::PlantConfig plant;
        plant.type = riasmc::PlantConfig::Type::Sma;
        plant.sma.driverMaxCurrent = 0.25;
        SerialSimulator sim(SimulatorOptions{}, riasmc::makePlant(plant));
        QVERIFY(sim.start());
        SerialDevice device;
        const Result r = device.configure(settingsFor(sim));
        QVERIFY2(r.ok, r.message.c_str());
        const DeviceInfo info = device.info();
        QCOMPARE(info.uRange.min, 0.0);
        QCOMPARE(info.uRange.max, 0.25);
        QCOMPARE(info.uUnit, std::string("A"));
        QCOMPARE(info.yUnit, std::string("m"));
        QVERIFY(waitFresh(device, 500) > 0);
        QTest::qWait(30);
    }

    void pacedRunAt200HzIsFreshAndInOrder()
    {
        // Timing on a shared VM: a multi-millisecond scheduling stall (seen even for SCHED_FIFO
        // threads, and for the pty's kernel worker, which is not real-time) can cost a few
        // cycles. One attempt may be repeated; two failing attempts fail the test.
        for (int attempt = 1; attempt <= 2; ++attempt) {
            SerialSimulator sim;
            QVERIFY(sim.start());
            SerialDevice device;
            Result r = device.configure(settingsFor(sim));
            QVERIFY2(r.ok, r.message.c_str());
            r = device.activate();
            QVERIFY2(r.ok, r.message.c_str());
            QTRY_VERIFY_WITH_TIMEOUT(sim.armed(),
                                     1000); // the simulator mirrors its state after the ACK

            const RunResult run = pacedRun(device, 3.0, 200, false);
            const DeviceStats stats = device.stats();
            const Result off = device.deactivate();
            QTest::qWait(50);
            qInfo("attempt %d: cycles %ld fresh %ld stale %ld; lost %llu late %llu errors %llu %s",
                  attempt, run.cycles, run.fresh, run.stale, (unsigned long long)stats.lostFrames,
                  (unsigned long long)stats.lateFrames, (unsigned long long)stats.errorFrames,
                  device.lastError().c_str());
            // Not timing: these must hold on every attempt.
            QCOMPARE(stats.staleCycles - run.staleBefore, std::uint64_t(run.stale));
            QCOMPARE(stats.errorFrames, std::uint64_t(0));
            QCOMPARE(stats.lostFrames, std::uint64_t(0));
            std::size_t applied = 0;
            verifyAppliedOutputs(sim.appliedOutputs(), run.sent, &applied);
            const bool timingOk = run.cycles == 600 && run.errors == 0 &&
                                  run.fresh >= 0.95 * run.cycles &&
                                  applied >= 0.95 * run.sent.size() && off.ok;
            if (!timingOk && attempt == 1) {
                qWarning("attempt 1 missed the timing target; repeating once");
                continue;
            }
            QCOMPARE(run.cycles, 600L);
            QCOMPARE(run.errors, 0L);
            // 100 % on an idle machine; a loaded one wakes the reader late now and then
            // (588 of 600 seen at a load of 8). Nothing is lost or corrupt either way (above).
            QVERIFY2(run.fresh >= 0.95 * run.cycles,
                     qPrintable(QString("fresh %1 of %2").arg(run.fresh).arg(run.cycles)));
            QVERIFY2(
                applied >= 0.95 * run.sent.size(),
                qPrintable(QString("%1 of %2 outputs applied").arg(applied).arg(run.sent.size())));
            QVERIFY2(off.ok, off.message.c_str());
            // deactivate() went safe on the device side.
            QTRY_VERIFY_WITH_TIMEOUT(!sim.armed(), 1000);
            QCOMPARE(sim.currentOutput(), SimulatorOptions::defaultInfo().safeOutput);
            break;
        }
    }

    void garbageAndTruncatedFramesAreSurvived()
    {
        SimulatorOptions o;
        o.seed = 42;
        o.garbageBurstsPerSecond = 40;
        o.truncateProbability = 0.03;
        o.rxCorruptProbability = 0.002; // also line noise towards the device
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        // Watchdogs at 500 ms: this test is about garbage, and on a loaded machine a garbage
        // burst plus a late wake-up can exceed 100 ms of silence.
        Result r = device.configure(settingsFor(sim, 500));
        QVERIFY2(r.ok, r.message.c_str());
        QVERIFY(device.activate().ok);
        const RunResult run = pacedRun(device, 2.0, 200, false);
        const DeviceStats stats = device.stats();
        qInfo("last error: %s", device.lastError().c_str());
        qInfo("fresh %ld of %ld; host: lost %llu errors %llu; sim: garbage %u B, truncated %u, rx "
              "errors %u",
              run.fresh, run.cycles, (unsigned long long)stats.lostFrames,
              (unsigned long long)stats.errorFrames, sim.garbageBytesSent(), sim.framesTruncated(),
              sim.rxErrors());
        QCOMPARE(run.errors, 0L);
        QCOMPARE(device.state(), DeviceState::Active);
        QVERIFY(sim.garbageBytesSent() > 0 && sim.framesTruncated() > 0);
        QVERIFY(stats.errorFrames > 0);
        // Every truncated measurement is a gap; nothing else went missing on a pty.
        QVERIFY(stats.lostFrames >= sim.framesTruncated() - 1);
        QVERIFY(stats.lostFrames <= sim.framesTruncated() + 1);
        // About 97 % fresh on an idle machine (3 % truncated); a loaded one delays the
        // reader thread further. Garbage that broke the decoder would leave far fewer.
        QVERIFY2(run.fresh >= 0.75 * run.cycles,
                 qPrintable(QStringLiteral("%1 of %2").arg(run.fresh).arg(run.cycles)));
        QVERIFY(sim.rxErrors() > 0);
        std::size_t applied = 0;
        verifyAppliedOutputs(sim.appliedOutputs(), run.sent, &applied);
        QVERIFY(applied >= 0.8 * run.sent.size());
        QVERIFY(device.deactivate().ok);
    }

    void droppedAndDelayedFramesAreCounted()
    {
        SimulatorOptions o;
        o.seed = 5;
        o.dropProbability = 0.05;
        o.delayMs = 12;
        o.delayProbability = 0.05;
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        QVERIFY(device.configure(settingsFor(sim)).ok);
        QTest::qWait(1500);
        const DeviceStats stats = device.stats();
        sim.stop();
        qInfo("sim dropped %u delayed %u; host lost %llu late %llu", sim.framesDropped(),
              sim.framesDelayed(), (unsigned long long)stats.lostFrames,
              (unsigned long long)stats.lateFrames);
        QVERIFY(sim.framesDropped() > 0 && sim.framesDelayed() > 0);
        // Frames still in flight at the moment of the snapshot make +-2 of slack.
        QVERIFY(std::llabs((long long)stats.lostFrames - (long long)sim.framesDropped()) <= 3);
        // Every delayed frame is counted late. The host also counts a frame late when its own
        // reader woke late (a loaded machine): more late than delayed, by a few percent of
        // the 300 frames at most.
        const long long late = static_cast<long long>(stats.lateFrames);
        const long long delayed = static_cast<long long>(sim.framesDelayed());
        QVERIFY2(late >= delayed - 3 && late <= delayed + 15,
                 qPrintable(QStringLiteral("late %1, delayed %2").arg(late).arg(delayed)));
    }

    void hangUpGivesErrorWithinWatchdogThenReconnects()
    {
        const int watchdogMs = 100;
        SerialSimulator sim;
        QVERIFY(sim.start());
        SerialDevice device;
        QVERIFY(device.configure(settingsFor(sim, watchdogMs)).ok);
        QVERIFY(device.activate().ok);
        // The cable is pulled 0.5 s into a paced run.
        std::thread puller([&sim] {
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            sim.hangUp();
        });
        const RunResult run = pacedRun(device, 2.0, 200, true);
        puller.join();
        QVERIFY(sim.hungUp());
        QCOMPARE(run.errors, 1L);
        const double latencyMs = (run.firstErrorUs - sim.hangupMonotonicUs()) / 1000.0;
        qInfo("read() returned Error %.1f ms after the hang-up: %s", latencyMs,
              device.lastError().c_str());
        QVERIFY(latencyMs >= 0);
        QVERIFY2(latencyMs <= watchdogMs, qPrintable(QString::number(latencyMs)));
        QCOMPARE(device.state(), DeviceState::Error);
        QVERIFY(device.lastError().find(sim.slavePath()) != std::string::npos);
        QVERIFY(device.lastError().find("hung up") != std::string::npos);
        Measurement m;
        QCOMPARE(device.read(0, m), IoStatus::Error);
        QCOMPARE(device.write(0, 0.3), IoStatus::Error);

        // The device side hears nothing: its own watchdog applies the safe output.
        QTRY_VERIFY_WITH_TIMEOUT(sim.watchdogTripped(), 3 * watchdogMs);
        QCOMPARE(sim.currentOutput(), SimulatorOptions::defaultInfo().safeOutput);
        const auto applied = sim.appliedOutputs();
        QVERIFY(!applied.empty() && applied.back().safe);

        // The simulator comes back (a new pty): configure again, no restart.
        SerialSimulator sim2;
        QVERIFY(sim2.start());
        const Result r = device.configure(settingsFor(sim2, watchdogMs));
        QVERIFY2(r.ok, r.message.c_str());
        QVERIFY(device.activate().ok);
        const RunResult run2 = pacedRun(device, 0.5, 200, false);
        qInfo("after reconnect: fresh %ld stale %ld errors %ld of %ld; %s", run2.fresh, run2.stale,
              run2.errors, run2.cycles, device.lastError().c_str());
        QCOMPARE(run2.errors, 0L);
        QVERIFY(run2.fresh >= 0.9 * run2.cycles); // the timing is tested above; here: it works
        std::size_t n = 0;
        verifyAppliedOutputs(sim2.appliedOutputs(), run2.sent, &n);
        QVERIFY(n >= 0.95 * run2.sent.size());
        QVERIFY(device.deactivate().ok);
        device.cleanup();
        QCOMPARE(device.state(), DeviceState::Unconfigured);
    }

    void silentLinkGivesErrorWithinWatchdog()
    {
        SimulatorOptions o;
        o.silentStart = 0.8;
        o.silentDuration = 2.0;
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        QVERIFY(device.configure(settingsFor(sim, 50)).ok);
        QVERIFY(device.activate().ok);
        const RunResult run = pacedRun(device, 1.5, 200, true);
        QCOMPARE(run.errors, 1L);
        QVERIFY(device.lastError().find("no valid frame") != std::string::npos);
        QVERIFY(device.lastError().find("watchdog_ms = 50") != std::string::npos);
    }

    void wrongProtocolVersionIsRefused()
    {
        SimulatorOptions o;
        o.info.protocolVersion = 0x0203;
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        const Result r = device.configure(settingsFor(sim));
        QVERIFY(!r.ok);
        qInfo("%s", r.message.c_str());
        QVERIFY(r.message.find("2.3") != std::string::npos);         // what came
        QVERIFY(r.message.find("expects 1.x") != std::string::npos); // what was expected
        QVERIFY(r.message.find(sim.slavePath()) != std::string::npos);
        QCOMPARE(device.state(), DeviceState::Unconfigured);
        QCOMPARE(device.lastError(), r.message);
    }

    void silentDeviceIsRefused()
    {
        SimulatorOptions o;
        o.mute = true;
        SerialSimulator sim(o);
        QVERIFY(sim.start());
        SerialDevice device;
        Settings s = settingsFor(sim);
        s["timeout_ms"] = 300LL;
        s["boot_ms"] = 0LL; // a board that does not reset: only the reply timeout
        const std::int64_t start = monotonicUs();
        const Result r = device.configure(s);
        const double elapsedMs = (monotonicUs() - start) / 1000.0;
        QVERIFY(!r.ok);
        qInfo("%s (%.0f ms)", r.message.c_str(), elapsedMs);
        QVERIFY(r.message.find("expected INFO") != std::string::npos);
        QVERIFY(r.message.find("received nothing") != std::string::npos);
        QVERIFY(r.message.find("within 300 ms") != std::string::npos);
        QVERIFY(elapsedMs >= 290 && elapsedMs < 1500);
        QCOMPARE(device.state(), DeviceState::Unconfigured);
    }

    void unsupportedRateIsRefused()
    {
        SerialSimulator sim;
        QVERIFY(sim.start());
        SerialDevice device;
        const Result r = device.configure(settingsFor(sim, 100, 300));
        QVERIFY(!r.ok);
        QVERIFY(r.message.find("device.rate_hz = 300") != std::string::npos);
        QVERIFY(r.message.find("50, 100, 200, 500, 1000") != std::string::npos);
    }

    void badSettingsAreRefusedBeforeOpening()
    {
        SerialDevice device;
        Settings s;
        s["port"] = std::string("/dev/does-not-exist");
        s["baud"] = 9600LL;
        s["rate_hz"] = 200LL;
        Result r = device.configure(s);
        QVERIFY(!r.ok);
        // 200 Hz of 23-byte frames do not fit in 9600 baud: named, with what would fit.
        QVERIFY(r.message.find("device.baud = 9600") != std::string::npos);
        QVERIFY(r.message.find("41 Hz") != std::string::npos);
        s["baud"] = 5LL;
        r = device.configure(s);
        QVERIFY(!r.ok);
        QVERIFY(r.message.find("device.baud = 5") != std::string::npos);
        QVERIFY(r.message.find("1200..4000000") != std::string::npos);
        s["baud"] = 115200LL;
        r = device.configure(s);
        QVERIFY(!r.ok);
        QVERIFY(r.message.find("/dev/does-not-exist") != std::string::npos);
    }
};

QTEST_GUILESS_MAIN(TestSerialDevice)
#include "tst_serial_device.moc"
