// The riasmc-ethercat-sim program as people run it: it serves the virtual segment over UDP
// on 127.0.0.1 (port 0: the kernel picks one, printed on the first line), and its fault
// options reach the device as faults: a removed terminal, a replaced product code, a
// terminal forced to SAFEOP+ERR. Bad options are refused with the value and the valid range.

#include "devices/ethercat/ethercat_device.h"
#include "paced_loop.h"

#include <QProcess>
#include <QRegularExpression>
#include <QtTest>

using namespace riasmc;
using namespace riasmc::ec;

namespace {

const QString kProgram = QStringLiteral(RIASMC_BIN_DIR "/riasmc-ethercat-sim");

/// Starts the program; returns its UDP port or 0.
int startSim(QProcess &p, const QStringList &extra)
{
    p.setProcessChannelMode(QProcess::SeparateChannels);
    p.start(kProgram,
            QStringList{"--udp", "127.0.0.1:0", "--status", "0", "--priority", "60"} + extra);
    if (!p.waitForStarted(5000))
        return 0;
    QByteArray line;
    while (!line.contains('\n') && p.waitForReadyRead(5000))
        line += p.readAllStandardOutput();
    const QRegularExpressionMatch m =
        QRegularExpression("serving (\\d+) terminal\\(s\\) on udp 127\\.0\\.0\\.1:(\\d+)")
            .match(QString::fromUtf8(line));
    return m.hasMatch() ? m.captured(2).toInt() : 0;
}

void stopSim(QProcess &p)
{
    p.terminate();
    if (!p.waitForFinished(5000))
        p.kill();
}

dev::Settings settingsFor(int port)
{
    dev::Settings s;
    s["port"] = static_cast<long long>(port);
    s["io_priority"] = 50LL;
    s["frame_timeout_us"] = 100000LL; // see tst_ethercat_device: this VM wakes threads late
    s["sm_watchdog_ms"] = 1000LL;
    return s;
}

} // namespace

class TestEthercatSimProgram : public QObject
{
    Q_OBJECT

private slots:
    void servesSegmentToOp();
    void removedTerminalIsRefused();
    void replacedProductCodeIsRefused();
    void forcedErrorIsRecovered();
    void badOptionsAreRefused_data();
    void badOptionsAreRefused();
};

void TestEthercatSimProgram::servesSegmentToOp()
{
    QProcess p;
    const int port = startSim(p, {});
    QVERIFY2(port > 0, qPrintable(p.readAllStandardError()));
    EthercatDevice d;
    auto r = d.configure(settingsFor(port));
    QVERIFY2(r.ok, r.message.c_str());
    QVERIFY(d.activate());
    test::LoopConfig c;
    c.duration = 0.5;
    const test::LoopStats ls = test::runPacedLoop(d, c);
    // Fresh every cycle, unless the host delayed a reply by more than 50 ms (see
    // tst_ethercat_device).
    QVERIFY2(ls.ok == ls.cycles || d.ethercatStats().maxRoundTripUs > 50000.0,
             qPrintable(QString("ok %1 of %2").arg(ls.ok).arg(ls.cycles)));
    QVERIFY(ls.lastY > 0.0); // the plant moved
    QVERIFY(d.deactivate());
    d.cleanup();
    stopSim(p);
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 0);
}

void TestEthercatSimProgram::removedTerminalIsRefused()
{
    QProcess p;
    const int port = startSim(p, {"--remove", "EL3102"});
    QVERIFY(port > 0);
    EthercatDevice d;
    const auto r = d.configure(settingsFor(port));
    stopSim(p);
    QVERIFY(!r.ok);
    QVERIFY2(
        QString::fromStdString(r.message).contains("position 3: EL3102 (0x0C1E3052) is missing"),
        r.message.c_str());
}

void TestEthercatSimProgram::replacedProductCodeIsRefused()
{
    QProcess p;
    const int port = startSim(p, {"--product", "2=0x10063053"});
    QVERIFY(port > 0);
    EthercatDevice d;
    const auto r = d.configure(settingsFor(port));
    stopSim(p);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains(
                 "position 2: found unknown terminal (0x10063053), expected EL4102 "
                 "(0x10063052)"),
             r.message.c_str());
}

void TestEthercatSimProgram::forcedErrorIsRecovered()
{
    QProcess p;
    const int port = startSim(p, {"--force-error", "2@0.3:0x001B"});
    QVERIFY(port > 0);
    EthercatDevice d;
    QVERIFY(d.configure(settingsFor(port)));
    QVERIFY(d.activate());
    test::LoopConfig c;
    c.duration = 1.0;
    const test::LoopStats ls = test::runPacedLoop(d, c);
    const EthercatStats es = d.ethercatStats();
    const std::string fault = d.lastFault();
    d.cleanup();
    stopSim(p);
    QCOMPARE(ls.error, 0);
    QCOMPARE(es.slaveFaults, std::uint64_t(1));
    QCOMPARE(es.recoveries, std::uint64_t(1));
    QVERIFY2(QString::fromStdString(fault).contains("EL4102 at position 2") &&
                 QString::fromStdString(fault).contains("0x001B"),
             fault.c_str());
}

void TestEthercatSimProgram::badOptionsAreRefused_data()
{
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("needle");
    QTest::newRow("drop probability")
        << QStringList{"--drop-prob", "2"} << "--drop-prob 2 is invalid: expected a number in [0";
    QTest::newRow("channel") << QStringList{"--output-channel", "3"}
                             << "--output-channel 3 is invalid: expected an integer in 1..2";
    QTest::newRow("terminal") << QStringList{"--remove", "EL9999"}
                              << "--remove EL9999 is invalid: expected EK1100, EL4102 or EL3102";
    QTest::newRow("plant") << QStringList{"--plant", "steam"}
                           << "--plant steam is invalid: expected first-order or sma";
    QTest::newRow("unknown") << QStringList{"--frobnicate", "1"} << "unknown option '--frobnicate'";
    QTest::newRow("pdo layout") << QStringList{"--el3102-pdo", "vendor"}
                                << "--el3102-pdo vendor is invalid: expected legacy, standard, "
                                   "compact or unknown";
    QTest::newRow("el4102 pdo layout")
        << QStringList{"--el4102-pdo", "7000"}
        << "--el4102-pdo 7000 is invalid: expected default, standard, combined or el41x4";
    QTest::newRow("product syntax")
        << QStringList{"--product", "3"} << "--product 3 is invalid: expected POS=CODE";
    QTest::newRow("missing value") << QStringList{"--seed"} << "--seed needs a value";
    QTest::newRow("force-error position")
        << QStringList{"--force-error", "9@1"} << "the segment has 3 terminals";
    QTest::newRow("emergency position")
        << QStringList{"--emergency", "4@1"} << "--emergency 4@...: the segment has 3 terminals";
    QTest::newRow("emergency syntax")
        << QStringList{"--emergency", "3@1:0x10000"}
        << "--emergency 3@1:0x10000 is invalid: expected POS@T[:CODE]";
}

void TestEthercatSimProgram::badOptionsAreRefused()
{
    QFETCH(QStringList, args);
    QFETCH(QString, needle);
    QProcess p;
    p.start(kProgram, args);
    QVERIFY(p.waitForFinished(5000));
    QCOMPARE(p.exitCode(), 2);
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QVERIFY2(err.contains(needle), qPrintable(err));
}

QTEST_GUILESS_MAIN(TestEthercatSimProgram)
#include "tst_ethercat_sim_program.moc"
