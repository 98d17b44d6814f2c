// The command-line conventions of every program: COMMAND --help answers with
// exit 0, --version, "--opt=value" as "--opt value", numbers the same in every locale (a
// German one generated for the test), and the live UDP stream read by a real listener.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"
#include "app/version.h"

#include <QFile>
#include <QHostAddress>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QUdpSocket>
#include <QtTest>

using namespace riasmc;

namespace {

test::ProcessResult runProgram(const QString &program, const QStringList &args,
                               const QProcessEnvironment &env = QProcessEnvironment())
{
    return test::runProgram(program, args, 60000, env);
}

const QString kTuner = QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner");
const QString kSerialSim = QStringLiteral(RIASMC_BIN_DIR "/riasmc-serial-sim");
const QString kEthercatSim = QStringLiteral(RIASMC_BIN_DIR "/riasmc-ethercat-sim");

QList<QJsonObject> receiveAll(QUdpSocket &socket)
{
    QList<QJsonObject> got;
    // The datagrams wait in the socket's buffer; read until nothing came for a while.
    while (socket.hasPendingDatagrams() || socket.waitForReadyRead(500)) {
        while (socket.hasPendingDatagrams()) {
            QByteArray d(static_cast<int>(socket.pendingDatagramSize()), '\0');
            socket.readDatagram(d.data(), d.size());
            got << QJsonDocument::fromJson(d).object();
        }
    }
    return got;
}

} // namespace

class TestCliConventions : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void everyCommandAnswersHelp_data()
    {
        QTest::addColumn<QString>("command");
        for (const char *c : {"run", "identify", "compare", "presets", "devices", "ethercat"})
            QTest::newRow(c) << QString::fromLatin1(c);
    }
    void everyCommandAnswersHelp()
    {
        QFETCH(QString, command);
        for (const char *help : {"--help", "-h"}) {
            const test::ProcessResult r = test::runTuner({command, help});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY(r.out.contains("Usage:"));
            QVERIFY(r.out.contains(command));
        }
    }

    void everyProgramHasVersionAndHelp_data()
    {
        QTest::addColumn<QString>("program");
        QTest::newRow("riasmc-tuner") << kTuner;
        if (QFile::exists(kSerialSim))
            QTest::newRow("riasmc-serial-sim") << kSerialSim;
        if (QFile::exists(kEthercatSim))
            QTest::newRow("riasmc-ethercat-sim") << kEthercatSim;
    }
    void everyProgramHasVersionAndHelp()
    {
        QFETCH(QString, program);
        const QString name = program.section('/', -1);
        test::ProcessResult r = runProgram(program, {"--version"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(r.out, name + " " RIASMC_VERSION "\n");
        r = runProgram(program, {"--help"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(r.out.contains("--"));
    }

    void optionEqualsValueEverywhere()
    {
        const QString csv = m_dir.filePath("eq.csv");
        test::ProcessResult r =
            test::runTuner({"run", "--preset=paper-section5", "--set=plant.seed=3",
                            "--set=scenario.steps=20", "--csv=" + csv, "--pace=fast"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const test::CsvTable t = test::readCsvFile(csv);
        QCOMPARE(t.rows.size(), 21);
        QCOMPARE(t.meta.value("plant_seed").toDouble(), 3.0);
        // The same refusal for a bad value in either form.
        r = test::runTuner({"run", "--pace=slow"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("--pace slow"));

        if (QFile::exists(kSerialSim)) {
            r = runProgram(kSerialSim, {"--duration=0.2", "--tau=0.05", "--rate=100"});
            QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
            QVERIFY(r.out.startsWith("PTY /dev/pts/"));
            r = runProgram(kSerialSim, {"--tau=abc"});
            QCOMPARE(r.code, 2);
            QVERIFY(r.err.contains("--tau abc"));
        }
        if (QFile::exists(kEthercatSim)) {
            r = runProgram(kEthercatSim, {"--udp=127.0.0.1:0", "--duration=0.3", "--status=0"});
            QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
            r = runProgram(kEthercatSim, {"--plant-tau=abc"});
            QCOMPARE(r.code, 2);
            QVERIFY(r.err.contains("--plant-tau abc"));
        }
    }

    void numbersParseTheSameInAGermanLocale()
    {
        // A de_DE.UTF-8 locale compiled into a private folder (package "locales"): nothing
        // on the machine changes, and the test runs on a fresh Debian as it is.
        const QString locales = m_dir.filePath("locales");
        QDir().mkpath(locales);
        test::ProcessResult r =
            runProgram("localedef", {"-i", "de_DE", "-f", "UTF-8", locales + "/de_DE.UTF-8"});
        QVERIFY2(QFile::exists(locales + "/de_DE.UTF-8/LC_NUMERIC"),
                 qPrintable("localedef failed (package locales): " + r.err + r.out));
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("LOCPATH", locales);
        env.insert("LC_ALL", "de_DE.UTF-8");
        // The locale is in effect: a C program formats 2.5 as "2,5" under it.
        r = runProgram("/usr/bin/printf", {"%.1f", "2.5"}, env);
        QCOMPARE(r.out, QString("2,5"));

        const QString csv = m_dir.filePath("de.csv");
        r = runProgram(kTuner,
                       {"run", "--pace", "20.5", "--set", "scenario.steps=30", "--set",
                        "controller.epsilon=1.25", "--csv", csv, "--stream", "udp://127.0.0.1:9",
                        "--stream-rate", "0.5"},
                       env);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(r.out.contains("(20.5)"));
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 31);
        bool ok = false;
        t.number(5, "y", &ok);
        QVERIFY(ok); // '.' decimals: the CSV reads the same everywhere
        QCOMPARE(t.meta.value("parameters").toObject().value("controller.epsilon").toDouble(),
                 1.25);
        r = runProgram(kTuner, {"run", "--pace", "2,5", "--set", "scenario.steps=3"}, env);
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("--pace 2,5"));
    }

    void streamSendsDecimatedJsonSamples()
    {
        QUdpSocket listener;
        QVERIFY(listener.bind(QHostAddress::LocalHost, 0));
        const QString url = QStringLiteral("udp://127.0.0.1:%1").arg(listener.localPort());
        const QString csv = m_dir.filePath("streamed.csv");
        // Section V plant: t = k s, 201 samples; 0.5 per second: every second one.
        const test::ProcessResult r =
            test::runTuner({"run", "--stream", url, "--stream-rate", "0.5", "--csv", csv});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QList<QJsonObject> got = receiveAll(listener);
        QVERIFY2(r.out.contains("stream: 101 samples sent to " + url + ", 0 dropped"),
                 qPrintable(r.out));
        QCOMPARE(got.size(), 101);
        const test::CsvTable t = test::readCsvFile(csv);
        for (int i = 0; i < got.size(); ++i) {
            const QJsonObject &o = got[i];
            QCOMPARE(o.value("timestamp").toDouble(), 2.0 * i);
            QCOMPARE(o.value("k").toDouble(), 2.0 * i);
            for (const char *key : {"y", "u", "y_ref", "sigma_hat", "b1", "a2"})
                QCOMPARE(o.value(key).toDouble(), t.number(2 * i, key));
        }
    }

    void streamNeverHoldsUpAPacedRun()
    {
        // Nobody listens (port 9, discard, is closed on loopback): a paced run goes on, and
        // every sample is either sent or counted as dropped.
        const test::ProcessResult r =
            test::runTuner({"run", "--pace", "20", "--set", "scenario.steps=40", "--stream",
                            "udp://127.0.0.1:9", "--stream-rate", "1000"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QRegularExpression re(
            "stream: (\\d+) samples sent to udp://127.0.0.1:9, (\\d+) dropped");
        const QRegularExpressionMatch m = re.match(r.out);
        QVERIFY2(m.hasMatch(), qPrintable(r.out));
        QCOMPARE(m.captured(1).toInt() + m.captured(2).toInt(), 41);
        QVERIFY(m.captured(2).toInt() > 0); // refused by the closed port, counted
    }

    void badStreamUrlRefusedBeforeAnything()
    {
        for (const QString &bad :
             {QStringLiteral("tcp://127.0.0.1:9870"), QStringLiteral("udp://127.0.0.1"),
              QStringLiteral("udp://127.0.0.1:70000")}) {
            const QString csv = m_dir.filePath("never.csv");
            const test::ProcessResult r = test::runTuner({"run", "--stream", bad, "--csv", csv});
            QCOMPARE(r.code, 2);
            QVERIFY2(r.err.contains("--stream " + bad) && r.err.contains("udp://HOST:PORT"),
                     qPrintable(r.err));
            QVERIFY(!QFile::exists(csv));
        }
        const test::ProcessResult r = test::runTuner({"run", "--stream-rate", "0"});
        QCOMPARE(r.code, 2);
    }
};

QTEST_GUILESS_MAIN(TestCliConventions)
#include "tst_cli_conventions.moc"
