// The riasmc-serial-sim program: prints its pty first, serves a device, reports a summary,
// injects a hang-up on request, and refuses bad options with the value and the valid range.
#include "devices/serial/host/serial_device.h"

#include <QProcess>
#include <QRegularExpression>
#include <QTest>

using namespace riasmc::dev;

namespace {
const QString kProgram = QStringLiteral(RIASMC_BIN_DIR "/riasmc-serial-sim");

QString readPty(QProcess &p)
{
    if (!p.waitForReadyRead(3000))
        return {};
    const QString line = QString::fromUtf8(p.readLine()).trimmed();
    const auto match = QRegularExpression(QStringLiteral("^PTY (/dev/pts/\\d+)$")).match(line);
    return match.hasMatch() ? match.captured(1) : QString();
}
} // namespace

class TestSerialSim : public QObject
{
    Q_OBJECT
private slots:
    void servesADeviceAndSummarises()
    {
        QProcess p;
        p.start(kProgram, {"--duration", "20"});
        QVERIFY(p.waitForStarted());
        const QString pty = readPty(p);
        QVERIFY2(!pty.isEmpty(), "first line must be 'PTY /dev/pts/N'");
        SerialDevice device;
        const Result r = device.configure({{"port", pty.toStdString()}, {"rate_hz", 100LL}});
        QVERIFY2(r.ok, r.message.c_str());
        QVERIFY(device.activate().ok);
        int writes = 0;
        for (int i = 0; i < 20; ++i) {
            QTest::qWait(10);
            Measurement m;
            device.read(0, m);
            writes += device.write(0, 0.1 * (i % 5)) == IoStatus::Ok;
        }
        QVERIFY(device.deactivate().ok);
        device.cleanup();
        p.terminate(); // SIGTERM: a clean stop with a summary
        QVERIFY(p.waitForFinished(3000));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 0);
        const QString out = QString::fromUtf8(p.readAllStandardOutput());
        const auto m = QRegularExpression(QStringLiteral("outputs_applied=(\\d+)")).match(out);
        QVERIFY2(m.hasMatch(), qPrintable(out));
        QVERIFY(m.captured(1).toInt() > 0 && m.captured(1).toInt() <= writes);
        QVERIFY(out.contains("hung_up=no"));
    }
    void hangupOptionFaultsTheHost()
    {
        QProcess p;
        p.start(kProgram, {"--hangup", "1.0", "--duration", "5"});
        QVERIFY(p.waitForStarted());
        const QString pty = readPty(p);
        QVERIFY(!pty.isEmpty());
        SerialDevice device;
        const Result r = device.configure({{"port", pty.toStdString()}, {"watchdog_ms", 300LL}});
        QVERIFY2(r.ok, r.message.c_str());
        Measurement m;
        QTRY_VERIFY_WITH_TIMEOUT(device.read(0, m) == IoStatus::Error, 3000);
        QVERIFY2(device.lastError().find("hung up") != std::string::npos,
                 device.lastError().c_str());
        p.terminate();
        QVERIFY(p.waitForFinished(3000));
        QVERIFY(QString::fromUtf8(p.readAllStandardOutput()).contains("hung_up=yes"));
    }
    void smaPlantSpeaksMetresAndAmps()
    {
        QProcess p;
        p.start(kProgram, {"--plant", "sma", "--duration", "20"});
        QVERIFY(p.waitForStarted());
        const QString pty = readPty(p);
        QVERIFY2(!pty.isEmpty(), p.readAllStandardError().constData());
        SerialDevice device;
        const Result r = device.configure({{"port", pty.toStdString()}});
        QVERIFY2(r.ok, r.message.c_str());
        const DeviceInfo info = device.info();
        QCOMPARE(info.yUnit, std::string("m"));
        QCOMPARE(info.uUnit, std::string("A"));
        QCOMPARE(info.uRange.max, double(0.4f));
        QCOMPARE(info.safeOutput, 0.0);
        QVERIFY(info.yRange.min < 0.0 && info.yRange.max > 0.0);
        Measurement m;
        IoStatus st = IoStatus::Stale;
        for (int i = 0; i < 100 && st != IoStatus::Ok; ++i) {
            QTest::qWait(10);
            st = device.read(0, m);
        }
        QVERIFY2(st == IoStatus::Ok, device.lastError().c_str());
        QVERIFY(m.y >= info.yRange.min && m.y <= info.yRange.max);
        device.cleanup();
        p.terminate();
        QVERIFY(p.waitForFinished(3000));
    }
    void badOptionsAreRefused_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("expected");
        QTest::newRow("drop") << QStringList{"--drop", "1.5"}
                              << "--drop 1.5 is invalid: expected a number in [0, 1]";
        QTest::newRow("rate") << QStringList{"--rate", "300"}
                              << "--rate 300 is invalid: expected one of 50, 100, 200, 500, 1000";
        QTest::newRow("plant") << QStringList{"--plant", "steam"} << "--plant steam is invalid";
        QTest::newRow("unknown") << QStringList{"--frobnicate"} << "unknown option '--frobnicate'";
        QTest::newRow("tau") << QStringList{"--tau=0"}
                             << "--tau 0 is invalid: expected a number in [0.0001, 10000]";
        QTest::newRow("silent") << QStringList{"--silent", "1"}
                                << "--silent 1 is invalid: expected START,DURATION";
        QTest::newRow("protocol") << QStringList{"--protocol", "1.x"}
                                  << "--protocol 1.x is invalid: expected MAJOR.MINOR";
        QTest::newRow("decimal comma")
            << QStringList{"--drop", "0,5"} << "--drop 0,5 is invalid: expected a number in [0, 1]";
    }
    void badOptionsAreRefused()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, expected);
        QProcess p;
        p.start(kProgram, args);
        QVERIFY(p.waitForFinished(3000));
        QCOMPARE(p.exitCode(), 2);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(err.contains(expected), qPrintable(err));
        QVERIFY(p.readAllStandardOutput().isEmpty()); // no PTY line: nothing was started
    }
};

QTEST_GUILESS_MAIN(TestSerialSim)
#include "tst_serial_sim.moc"
