// The EtherCAT backend as a user drives it: the riasmc-ethercat-sim program serving a virtual
// EK1100 + EL4102 + EL3102 segment (SMA plant) over UDP on 127.0.0.1, and
// `riasmc-tuner run --set device.type=ethercat ...` beside it; the CSV is read back.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>
#include <unistd.h>

using namespace riasmc::test;

namespace {

const QString kSim = QStringLiteral(RIASMC_BIN_DIR "/riasmc-ethercat-sim");

// A 2-core machine under other builds' load can wake even SCHED_FIFO threads (and the
// loopback's softirq) tens of ms late: the clean runs give a reply 50 ms and the terminals'
// SM watchdog 1 s, so that a late reply delays its cycle instead of being lost (as in
// tst_ethercat_device). The fault tests keep the defaults (2 ms) where lost frames are the point.
const QStringList kPatient = {"--set", "device.frame_timeout_us=50000", "--set",
                              "device.sm_watchdog_ms=1000"};

} // namespace

class TestEthercatCli : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;
    int m_nextPort = 41000 + static_cast<int>(::getpid() % 8000) * 2;

    /// Starts a segment on a fresh UDP port; returns the port (0 on failure).
    int startSegment(SimulatorProcess &sim, const QStringList &options)
    {
        for (int attempt = 0; attempt < 5; ++attempt) {
            const int port = m_nextPort++;
            const QString line =
                sim.start(kSim,
                          QStringList{"--plant", "sma", "--status", "0", "--priority", "40",
                                      "--udp", QStringLiteral("127.0.0.1:%1").arg(port)} +
                              options,
                          "riasmc-ethercat-sim: serving");
            if (!line.isEmpty())
                return port;
            sim.stop();
        }
        return 0;
    }

    static QStringList runArgs(int port, const QString &csv, double duration,
                               const QStringList &extra = {})
    {
        return QStringList{"run",
                           "--preset",
                           "sma-setpoint-500g",
                           "--set",
                           "device.type=ethercat",
                           "--set",
                           QStringLiteral("device.port=%1").arg(port),
                           "--set",
                           QStringLiteral("scenario.duration_s=%1").arg(duration),
                           "--set",
                           "device.io_priority=45",
                           "--pace",
                           "realtime",
                           "--csv",
                           csv} +
               extra;
    }

private slots:
    void closedLoopAt200Hz()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {});
        QVERIFY2(port, qPrintable(sim.output()));
        const QString csv = m_dir.filePath("ec200.csv");
        const ProcessResult r = runTuner(runArgs(port, csv, 3.0, kPatient));
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.out.contains("601 cycles at 200 Hz"), qPrintable(r.out));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 601);
        QCOMPARE(t.meta.value("device").toObject().value("type").toString(), QString("ethercat"));
        // Every cycle answered, with the full working counter, none lost.
        QCOMPARE(t.number(t.rows.size() - 1, "ec_lost_frames"), 0.0);
        for (int i = 0; i < t.rows.size(); ++i) {
            QCOMPARE(t.number(i, "ec_wkc"), 3.0); // LRW: EL4102 writes, EL3102 reads
            QVERIFY(!t.rows[i][t.column("flags")].contains("device_error"));
            const double u = t.number(i, "u");
            QVERIFY(u >= 0.0 && u <= 0.4);
        }
    }

    void closedLoopAt1kHz()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {});
        QVERIFY2(port, qPrintable(sim.output()));
        const QString csv = m_dir.filePath("ec1k.csv");
        const ProcessResult r = runTuner(
            runArgs(port, csv, 1.0, kPatient + QStringList{"--set", "device.cycle_period=0.001"}));
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.out.contains("1001 cycles at 1000 Hz"), qPrintable(r.out));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 1001);
        QCOMPARE(t.number(1000, "t"), 1.0);
    }

    void missingTerminalIsRefusedListingFoundAndExpected()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--remove", "EL3102"});
        QVERIFY(port);
        const ProcessResult r = runTuner(runArgs(port, m_dir.filePath("missing.csv"), 1.0));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("EL3102") && r.err.contains("missing") &&
                     r.err.contains("Found: 1: EK1100") && r.err.contains("Expected:"),
                 qPrintable(r.err));
        QVERIFY2(!r.out.contains("samples, RMSE"), qPrintable(r.out));
    }

    void wrongProductCodeIsRefused()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--product", "3=0x0C1E3053"});
        QVERIFY(port);
        const ProcessResult r = runTuner(runArgs(port, m_dir.filePath("product.csv"), 1.0));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("0x0C1E3053") && r.err.contains("0x0C1E3052"), qPrintable(r.err));
    }

    void slaveFaultMidRunIsReportedAndRecovered()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--force-error", "2@0.5"});
        QVERIFY(port);
        const QString csv = m_dir.filePath("fault.csv");
        const ProcessResult r = runTuner(runArgs(port, csv, 2.0));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("device notice") && r.err.contains("SAFEOP+ERR") &&
                     r.err.contains("recovered to OP"),
                 qPrintable(r.err));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.number(t.rows.size() - 1, "ec_slave_faults") >= 1.0);
        QCOMPARE(t.number(t.rows.size() - 1, "ec_al_status"), 8.0); // back in OP
        // While the slave was out of OP the cycles were flagged, not hidden.
        int flagged = 0;
        for (const QStringList &row : t.rows)
            flagged += row[t.column("ec_al_status")] != QLatin1String("8") ? 1 : 0;
        QVERIFY(flagged >= 1);
        // What was really output: 0 while the outputs were forced to 0 (a cycle at the edge of
        // the recovery may already be live again).
        int liveWhileOut = 0, held = 0;
        for (int i = 0; i < t.rows.size(); ++i)
            if (t.rows[i][t.column("ec_al_status")] != QLatin1String("8")) {
                liveWhileOut += t.number(i, "u") != 0.0 ? 1 : 0;
                held += t.rows[i][t.column("flags")].contains("safe_output") ? 1 : 0;
            }
        QVERIFY2(liveWhileOut <= 1, qPrintable(QString::number(liveWhileOut)));
        QVERIFY(held >= 1);
        // The fault and its recovery are in the run's event log.
        QFile events(m_dir.filePath("fault.events.csv"));
        QVERIFY(events.open(QIODevice::ReadOnly));
        const QString log = QString::fromUtf8(events.readAll());
        QVERIFY2(log.contains("slave fault during operation") && log.contains("recovered to OP"),
                 qPrintable(log));
    }

    // A CoE emergency the EL3102 raises 0.3 s into the run is an event of that run, with its
    // code, error register and data, and the run goes on.
    void emergencyMidRunIsInTheEventLog()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--emergency", "3@0.3:0x5530"});
        QVERIFY(port);
        const QString csv = m_dir.filePath("emcy.csv");
        const ProcessResult r = runTuner(runArgs(port, csv, 1.0, kPatient));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QFile events(m_dir.filePath("emcy.events.csv"));
        QVERIFY(events.open(QIODevice::ReadOnly));
        const QString log = QString::fromUtf8(events.readAll());
        QVERIFY2(log.contains("EL3102 at position 3 (station 0x1003, product 0x0C1E3052): CoE "
                              "emergency 0x5530, error register 0x01, data 11 22 33 44 55"),
                 qPrintable(log));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 201);
        QCOMPARE(t.number(t.rows.size() - 1, "ec_lost_frames"), 0.0);
    }

    void startUpSurvivesFivePercentFrameLoss()
    {
        // Seeds 1 and 2 failed start-up (an SII read lost 3 times in a row) before the
        // start-up frames were retried enough; then every seed but one failed an SDO of the
        // start-up: a mailbox write lost on its way was taken for delivered (no reply within
        // 700 ms). The test runs 5 seeds, each start-up over ~100 mailbox exchanges.
        for (int seed = 1; seed <= 5; ++seed) {
            SimulatorProcess sim;
            const int port =
                startSegment(sim, {"--drop-prob", "0.05", "--seed", QString::number(seed)});
            QVERIFY(port);
            const ProcessResult r = runTuner(
                runArgs(port, m_dir.filePath(QStringLiteral("loss%1.csv").arg(seed)), 0.3));
            QVERIFY2(r.code == 0, qPrintable(QStringLiteral("seed %1: ").arg(seed) + r.err));
        }
    }

    // ethercat scan: what is on the bus, as text and as JSON, over the run's transport settings.
    void scanShowsTheBus()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--el4102-pdo", "combined"});
        QVERIFY(port);
        const QString portSet = QStringLiteral("device.port=%1").arg(port);
        ProcessResult r = runTuner({"ethercat", "scan", "--set", portSet});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        for (const char *part : {"3 slaves", "Slave 2: EL4102", "RxPDO 0x1610",
                                 "0x6411:01 16 bit at byte 0.0", "0x6411:02 16 bit at byte 2.0",
                                 "from CoE 0x1C12/0x1C13", "Slave 3: EL3102", "DC yes"})
            QVERIFY2(r.out.contains(QLatin1String(part)),
                     qPrintable(part + QStringLiteral("\n") + r.out));
        r = runTuner({"ethercat", "scan", "--set", portSet, "--json"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QJsonParseError error{};
        const QJsonObject bus = QJsonDocument::fromJson(r.out.toUtf8(), &error).object();
        QVERIFY2(error.error == QJsonParseError::NoError, qPrintable(error.errorString() + r.out));
        const QJsonArray slaves = bus.value("slaves").toArray();
        QCOMPARE(slaves.size(), 3);
        const QJsonObject el4102 = slaves[1].toObject();
        QCOMPARE(el4102.value("name").toString(), QStringLiteral("EL4102"));
        QCOMPARE(el4102.value("product").toInteger(), qint64(0x10063052));
        QCOMPARE(el4102.value("station").toInt(), 0x1002);
        QCOMPARE(el4102.value("pdo_source").toString(), QStringLiteral("coe"));
        QCOMPARE(el4102.value("outputs").toArray()[1].toObject().value("index").toInt(), 0x6411);
        QCOMPARE(el4102.value("ports_open").toArray()[1].toBool(), true);
        QCOMPARE(slaves[2].toObject().value("ports_open").toArray()[1].toBool(), false);
        QCOMPARE(bus.value("expected_wkc").toInt(), 3);
        // Bad settings: exit 2 before anything; nothing listening: exit 3.
        r = runTuner({"ethercat", "scan", "--set", "device.transport=carrier-pigeon"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("carrier-pigeon"), qPrintable(r.err));
        r = runTuner({"ethercat", "scan", "--set", "device.port=9", "--set",
                      "device.frame_timeout_us=2000"});
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("no reply from the segment"), qPrintable(r.err));
    }

    // A start-up SDO the terminal aborts: exit 2 naming the entry, nothing recorded as run.
    void refusedStartupSdoExitsWithTwo()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {});
        QVERIFY(port);
        const ProcessResult r = runTuner(
            runArgs(port, m_dir.filePath("sdo.csv"), 0.3,
                    {"--set", "device.sdo=EL3102 0x8000:06 bool 1; EL4102 0x1018:02 u32 5"}));
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.sdo entry 2") && r.err.contains("0x06010002") &&
                     r.err.contains("read-only"),
                 qPrintable(r.err));
        QVERIFY2(!r.out.contains("samples, RMSE"), qPrintable(r.out));
    }

    void invalidHostIsRefusedBeforeAnythingRuns()
    {
        const ProcessResult r =
            runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "device.type=ethercat",
                      "--set", "device.host=not.a.host"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.host") && r.err.contains("not.a.host") &&
                     r.err.contains("IPv4"),
                 qPrintable(r.err));
    }

    // Settings that cannot work together are input errors (exit 2), found before the run
    // opens a socket, whichever command reads them (issue 24 item 10).
    void rawTransportWithoutInterfaceIsInvalidInput()
    {
        const QString csv = m_dir.filePath("raw-no-interface.csv");
        ProcessResult r =
            runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "device.type=ethercat",
                      "--set", "device.transport=raw", "--csv", csv});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.interface is empty") && r.err.contains("eth1") &&
                     r.err.contains("device.transport = raw"),
                 qPrintable(r.err));
        QVERIFY(!QFile::exists(csv));
        r = runTuner({"ethercat", "scan", "--set", "device.transport=raw"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.interface is empty"), qPrintable(r.err));
        r = runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "device.type=ethercat",
                      "--set", "device.transport=raw", "--set",
                      "device.interface=a-name-far-too-long-for-linux"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("a-name-far-too-long-for-linux") && r.err.contains("1..15"),
                 qPrintable(r.err));
        // A potentiometer gain of 0 maps every voltage to one displacement.
        r = runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "device.type=ethercat",
                      "--set", "device.pot_gain=0"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("device.pot_gain = 0") && r.err.contains("other than 0"),
                 qPrintable(r.err));
    }

    void forcedErrorOnAMissingTerminalIsRefused()
    {
        SimulatorProcess sim;
        const QString line = sim.start(kSim, {"--udp", "127.0.0.1:0", "--force-error", "9@1"},
                                       "riasmc-ethercat-sim: serving", 3000);
        QVERIFY(line.isEmpty());
        sim.stop();
        QVERIFY2(sim.output().contains("--force-error 9") && sim.output().contains("1..3"),
                 qPrintable(sim.output()));
    }

    void lostFramesTripTheWatchdogKeepTheRecordAndExit3()
    {
        SimulatorProcess sim;
        const int port = startSegment(sim, {"--drop-window", "0.5:5"});
        QVERIFY(port);
        const QString csv = m_dir.filePath("lost.csv");
        const ProcessResult r = runTuner(runArgs(port, csv, 10.0));
        QCOMPARE(r.code, 3);
        QVERIFY2(r.err.contains("10 consecutive cycles without a valid reply") &&
                     r.err.contains("device.lost_frame_limit"),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains("the record so far is kept"), qPrintable(r.err));
        const CsvTable t = readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.rows.size() > 50);
        const QString lastFlags = t.rows.back()[t.column("flags")];
        QVERIFY2(lastFlags.contains("safe_output") && lastFlags.contains("device_error"),
                 qPrintable(lastFlags));
        QCOMPARE(t.number(t.rows.size() - 1, "u"), 0.0);
    }
};

QTEST_GUILESS_MAIN(TestEthercatCli)
#include "tst_ethercat_cli.moc"
