// The serial backend as a user drives it: riasmc-serial-sim on a real pseudo-terminal, and
// `riasmc-tuner run --set device.type=serial --set device.port=/dev/pts/N` beside it. The
// recorded CSV is read back by the test's CSV parser.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"

#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc::test;

namespace {

const QString kSim = QStringLiteral(RIASMC_BIN_DIR "/riasmc-serial-sim");

/// The port the simulator printed ("PTY /dev/pts/N"), empty on failure.
QString startSim(SimulatorProcess &sim, const QStringList &options)
{
    const QString line = sim.start(kSim, QStringList{"--plant", "sma"} + options, "PTY ");
    return line.isEmpty() ? QString() : line.mid(4).trimmed();
}

QStringList runArgs(const QString &port, const QString &csv, double duration)
{
    return {"run",
            "--preset",
            "sma-setpoint-500g",
            "--set",
            "device.type=serial",
            "--set",
            "device.port=" + port,
            "--set",
            QStringLiteral("scenario.duration_s=%1").arg(duration),
            "--pace",
            "realtime",
            "--csv",
            csv};
}

int countFlag(const CsvTable &t, const QString &flag)
{
    const int c = t.column("flags");
    int n = 0;
    for (const QStringList &row : t.rows)
        n += row[c].split('|').contains(flag) ? 1 : 0;
    return n;
}

} // namespace

class TestSerialCli : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void runOverPseudoTerminal()
    {
        SimulatorProcess sim;
        const QString port = startSim(sim, {});
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        const QString csv = m_dir.filePath("serial-ok.csv");
        // The device's watchdog at 1 s: this run is about the data, and on a loaded 2-core
        // machine the serial I/O thread (normal priority) can be late by more than 100 ms.
        const ProcessResult r =
            runTuner(runArgs(port, csv, 2.0) + QStringList{"--set", "device.watchdog_ms=1000"});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.out.contains("at 200 Hz"), qPrintable(r.out)); // the device's rate
        QVERIFY2(r.out.contains("device serial: frames sent"), qPrintable(r.out));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 401);
        for (const char *c : {"k", "t", "y_ref", "y", "u", "flags", "device_u", "device_status",
                              "serial_lost", "serial_late", "serial_errors"})
            QVERIFY2(t.column(c) >= 0, c);
        // The link's counters are recorded per row: running counts, never decreasing.
        for (int i = 1; i < t.rows.size(); ++i)
            for (const char *c : {"serial_lost", "serial_late", "serial_errors"})
                QVERIFY(t.number(i, c) >= t.number(i - 1, c));
        QCOMPARE(t.number(t.rows.size() - 1, "serial_errors"), 0.0); // a clean line
        QCOMPARE(t.meta.value("device").toObject().value("type").toString(), QString("serial"));
        // The wire is cold: y is the potentiometer's reading near 0 m, never NaN.
        for (int i = 0; i < t.rows.size(); ++i) {
            bool ok = false;
            const double y = t.number(i, "y", &ok);
            QVERIFY(ok && std::isfinite(y));
            QVERIFY(std::abs(y) < 1e-3);
        }
        // Stale inputs: cycles where the device's newest sample had not come in yet. On an
        // idle machine about 1 %; a loaded one delays the pty's reader (22 of 401 seen at a
        // load of 9). A broken link would be stale nearly throughout.
        const int stale = countFlag(t, "stale_input");
        QVERIFY2(stale <= 0.15 * t.rows.size(), qPrintable(QString::number(stale)));
        QCOMPARE(countFlag(t, "device_error"), 0);
    }

    void hangUpMidRunGoesSafeKeepsTheRecordAndExits3()
    {
        SimulatorProcess sim;
        const QString port = startSim(sim, {"--hangup", "3"}); // start-up may take 1 s under load
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        const QString csv = m_dir.filePath("serial-hangup.csv");
        const ProcessResult r = runTuner(runArgs(port, csv, 20.0));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("hung up") && r.err.contains(port), qPrintable(r.err));
        QVERIFY2(r.err.contains("the record so far is kept"), qPrintable(r.err));
        QVERIFY2(r.elapsedMs < 10000, qPrintable(QString::number(r.elapsedMs)));
        QVERIFY(!QFile::exists(csv + ".part"));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.size() > 100); // about 1.5 s of 200 Hz before the hang-up
        const int flags = t.column("flags");
        const QStringList last = t.rows.back()[flags].split('|');
        QVERIFY2(last.contains("device_error") && last.contains("safe_output"),
                 qPrintable(t.rows.back()[flags]));
        QCOMPARE(t.number(t.rows.size() - 1, "u"), 0.0); // the device's safe output
        // Safe within one watchdog period (device.watchdog_ms = 100 ms, 20 cycles): the
        // cycles without a fresh measurement before the error are at most that many.
        int staleRun = 0;
        for (int i = t.rows.size() - 2; i >= 0 && t.rows[i][flags].contains("stale_input"); --i)
            ++staleRun;
        QVERIFY2(staleRun <= 21, qPrintable(QString::number(staleRun)));

        // The device comes back (a new simulator on a new pty): the next run connects.
        SimulatorProcess again;
        const QString port2 = startSim(again, {});
        QVERIFY(!port2.isEmpty());
        const ProcessResult r2 = runTuner(runArgs(port2, m_dir.filePath("again.csv"), 0.5) +
                                          QStringList{"--set", "device.watchdog_ms=1000"});
        QVERIFY2(r2.code == 0, qPrintable(r2.err));
    }

    void wrongProtocolOrSilentDeviceIsRefused()
    {
        {
            SimulatorProcess sim;
            const QString port = startSim(sim, {"--protocol", "2.0"});
            QVERIFY(!port.isEmpty());
            const ProcessResult r = runTuner(runArgs(port, m_dir.filePath("v2.csv"), 1.0));
            QCOMPARE(r.code, 3);
            QVERIFY2(r.err.contains("2.0") && r.err.contains("1."), qPrintable(r.err));
            QVERIFY2(!r.out.contains("samples, RMSE"), qPrintable(r.out)); // never started
        }
        {
            SimulatorProcess sim;
            const QString port = startSim(sim, {"--mute"});
            QVERIFY(!port.isEmpty());
            const ProcessResult r = runTuner(runArgs(port, m_dir.filePath("mute.csv"), 1.0) +
                                             QStringList{"--set", "device.timeout_ms=300"});
            QCOMPARE(r.code, 3);
            QVERIFY2(r.err.contains(port), qPrintable(r.err));
        }
    }

    // A device that faults at connection (here it speaks protocol 2.0) leaves the record the
    // guarantees promise, and --metrics says why it has no samples (issue 24 item 17).
    void faultAtConnectionKeepsTheRecordAndSaysWhy()
    {
        SimulatorProcess sim;
        const QString port = startSim(sim, {"--protocol", "2.0"});
        QVERIFY(!port.isEmpty());
        const QString csv = m_dir.filePath("connect-fault.csv");
        const QString metrics = m_dir.filePath("connect-fault.metrics.json");
        const ProcessResult r =
            runTuner(runArgs(port, csv, 1.0) + QStringList{"--metrics", metrics});
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("run ended by a fault") && r.err.contains("2.0"),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains("no samples were taken"), qPrintable(r.err));
        QVERIFY(!QFile::exists(csv + ".part"));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 0);
        QVERIFY(t.column("t") >= 0 && t.column("y") >= 0 && t.column("device_u") >= 0);
        QVERIFY2(!t.metaPath.isEmpty(), "no meta.json");
        QCOMPARE(t.meta.value("device").toObject().value("type").toString(), QString("serial"));
        const CsvTable events = readCsvFile(m_dir.filePath("connect-fault.events.csv"));
        QVERIFY2(events.error.isEmpty(), qPrintable(events.error));
        const int kind = events.column("kind");
        QVERIFY2(kind >= 0, qPrintable(events.columns.join(',')));
        QStringList kinds;
        QString all;
        for (const QStringList &row : events.rows) {
            kinds << row[kind];
            all += row.join(',') + '\n';
        }
        QCOMPARE(kinds, (QStringList{"fault", "run_end"}));
        QVERIFY2(all.contains("2.0") && all.contains("run ended by a fault after 0 samples"),
                 qPrintable(all));
        QFile m(metrics);
        QVERIFY(m.open(QIODevice::ReadOnly));
        const QJsonObject o = QJsonDocument::fromJson(m.readAll()).object();
        QCOMPARE(o.value("samples").toDouble(), 0.0);
        QCOMPARE(o.value("end").toString(), QString("fault"));
        QVERIFY2(o.value("fault").toString().contains("2.0"),
                 qPrintable(o.value("fault").toString()));
        QVERIFY2(o.value("reason").toString().contains("before its first cycle"),
                 qPrintable(o.value("reason").toString()));
    }

    // An ERROR the device sends while running (riasmc-serial-sim --error-at) is an event of
    // the run's log with the device's code and text, and counted in --metrics and the
    // summary (issue 24 item 18). BAD_VALUE is not a fault: the run completes.
    void deviceErrorDuringTheRunIsLoggedAndCounted()
    {
        SimulatorProcess sim;
        const QString port = startSim(sim, {"--error-at", "2"});
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        const QString csv = m_dir.filePath("device-error.csv");
        const QString metrics = m_dir.filePath("device-error.metrics.json");
        const ProcessResult r =
            runTuner(runArgs(port, csv, 3.0) +
                     QStringList{"--metrics", metrics, "--set", "device.watchdog_ms=1000"});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.out.contains("device errors 1,"), qPrintable(r.out));
        const CsvTable events = readCsvFile(m_dir.filePath("device-error.events.csv"));
        QVERIFY2(events.error.isEmpty(), qPrintable(events.error));
        const int kind = events.column("kind");
        const int message = events.column("message");
        QVERIFY(kind >= 0 && message >= 0);
        int found = 0;
        for (const QStringList &row : events.rows)
            if (row[kind] == "info" &&
                row[message] ==
                    "device ERROR 4 (BAD_VALUE): injected by riasmc-serial-sim --error-at")
                ++found;
        QCOMPARE(found, 1);
        QFile m(metrics);
        QVERIFY(m.open(QIODevice::ReadOnly));
        const QJsonObject o = QJsonDocument::fromJson(m.readAll()).object();
        QCOMPARE(o.value("device").toObject().value("device_errors").toDouble(), 1.0);
    }

    // With a hardware device the preset's plant section (its +200 g load at 10 s, the
    // initial temperature) does not apply: the metadata, the metrics, the event log and the
    // terminal say so, and name what the run keeps (issue 24 item 26).
    void deviceRunSaysThePlantSectionIsNotUsed()
    {
        SimulatorProcess sim;
        const QString port = startSim(sim, {});
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        const QString csv = m_dir.filePath("plant-note.csv");
        const QString metrics = m_dir.filePath("plant-note.metrics.json");
        const ProcessResult r =
            runTuner(runArgs(port, csv, 0.5) +
                     QStringList{"--metrics", metrics, "--set", "device.watchdog_ms=1000"});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.err.contains("note: device.type = serial drives real hardware: the preset's "
                                "plant section"),
                 qPrintable(r.err));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.meta.value("plant_used").toBool(true), false);
        const QString note = t.meta.value("plant_note").toString();
        QVERIFY2(note.contains("load events") && note.contains("keeps the reference, the "
                                                               "controller and the safety"),
                 qPrintable(note));
        QFile m(metrics);
        QVERIFY(m.open(QIODevice::ReadOnly));
        const QJsonObject o = QJsonDocument::fromJson(m.readAll()).object();
        QCOMPARE(o.value("plant_used").toBool(true), false);
        QCOMPARE(o.value("plant_note").toString(), note);
        const CsvTable events = readCsvFile(m_dir.filePath("plant-note.events.csv"));
        QVERIFY2(events.error.isEmpty(), qPrintable(events.error));
        QVERIFY(!events.rows.isEmpty());
        QCOMPARE(events.rows.front()[events.column("kind")], QString("info"));
        QCOMPARE(events.rows.front()[events.column("message")], note);
        // The simulated plant runs the plant section: nothing said.
        const ProcessResult sim2 = runTuner({"run", "--preset", "sma-setpoint-500g", "--set",
                                             "scenario.duration_s=0.2", "--metrics", "-"});
        QCOMPARE(sim2.code, 0);
        QVERIFY2(!sim2.out.contains("plant_note") && !sim2.err.contains("plant section"),
                 qPrintable(sim2.out + sim2.err));
    }

    void delayedStreamDoesNotLookLikeADisarmAtTheStart()
    {
        // Measurements taken before ARM arrive after its ACK when the link delays them: they
        // say "not armed" and must not end the run at k = 0.
        for (const char *delay : {"5", "30"}) {
            SimulatorProcess sim;
            const QString port = startSim(sim, {"--delay", delay});
            QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
            const ProcessResult r = runTuner(
                runArgs(port, m_dir.filePath(QStringLiteral("delay%1.csv").arg(delay)), 1.0) +
                QStringList{"--set", "device.watchdog_ms=1000"});
            QVERIFY2(r.code == 0, qPrintable(QString(delay) + ": " + r.err + r.out));
        }
    }

    void boardThatBootsAfterThePortOpensConnectsWithTheDefaults()
    {
        // An Arduino resets when its port opens; its bootloader runs before the firmware.
        SimulatorProcess sim;
        const QString port = startSim(sim, {"--boot-delay", "1500"});
        QVERIFY2(!port.isEmpty(), qPrintable(sim.output()));
        // (The watchdog at 1 s: this is about the boot, and a loaded machine can be late.)
        const ProcessResult r = runTuner(runArgs(port, m_dir.filePath("boot.csv"), 0.5) +
                                         QStringList{"--set", "device.watchdog_ms=1000"});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        // Longer than boot_ms + timeout_ms: refused, saying how long it waited.
        SimulatorProcess slow;
        const QString port2 = startSim(slow, {"--boot-delay", "4000"});
        QVERIFY(!port2.isEmpty());
        const ProcessResult r2 = runTuner(runArgs(port2, m_dir.filePath("slow.csv"), 0.5) +
                                          QStringList{"--set", "device.boot_ms=1000"});
        QCOMPARE(r2.code, 3);
        QVERIFY2(r2.err.contains("device.boot_ms 1000"), qPrintable(r2.err));
    }

    void emptyPortIsInvalidInputNotAFault()
    {
        const ProcessResult r = runTuner({"run", "--preset", "sma-setpoint-500g", "--set",
                                          "device.type=serial", "--set", "device.port="});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.port") && r.err.contains("/dev/ttyACM0"),
                 qPrintable(r.err));
    }

    // A rate the baud rate cannot carry is an input error (exit 2) found before the port is
    // opened, not a fault at connection (issue 24 item 10): the port here does not exist.
    void rateAboveWhatTheBaudCarriesIsInvalidInput()
    {
        const QString csv = m_dir.filePath("rate-baud.csv");
        const ProcessResult r =
            runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "device.type=serial",
                      "--set", "device.port=/dev/riasmc-no-such-port", "--set", "device.baud=9600",
                      "--set", "device.rate_hz=200", "--csv", csv});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.rate_hz = 200") && r.err.contains("device.baud = 9600") &&
                     r.err.contains("46000") && r.err.contains("at most 41 Hz"),
                 qPrintable(r.err));
        QVERIFY2(!r.err.contains("riasmc-no-such-port"), qPrintable(r.err)); // never opened
        QVERIFY(!QFile::exists(csv));
    }

    void invalidSettingIsRefusedWithItsRange()
    {
        const ProcessResult r = runTuner({"run", "--preset", "sma-setpoint-500g", "--set",
                                          "device.type=serial", "--set", "device.baud=5"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.baud") && r.err.contains("5") && r.err.contains("1200"),
                 qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestSerialCli)
#include "tst_serial_cli.moc"
