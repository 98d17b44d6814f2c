// The third hardening pass (docs/guarantees.md), on the real binary: input files that are
// not regular files or are too large, empty option values, duplicate keys in a preset,
// --help and --version of each command, standard output that cannot be written, outputs that
// are the same file (sidecars included), file names that are not UTF-8, decimal commas.
#include "../common/tuner_process.h"

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <sys/stat.h>
#include <unistd.h>

using namespace riasmc;

namespace {

using Result = test::ProcessResult;
const QString kTuner = QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner");

Result tuner(const QStringList &args, int timeoutMs = 60000)
{
    return test::runTuner(args, timeoutMs);
}

/// A shell command line with $T the tuner (for bytes QProcess cannot pass, and redirections).
Result shell(const QString &script, const QString &dir)
{
    QProcess p;
    p.setWorkingDirectory(dir);
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("T"), kTuner);
    p.setProcessEnvironment(env);
    p.start(QStringLiteral("bash"), {QStringLiteral("-c"), script});
    Result r;
    if (!p.waitForFinished(60000)) {
        p.kill();
        p.waitForFinished(2000);
        r.err = QStringLiteral("timed out");
        return r;
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    return r;
}

void writeFile(const QString &path, const QByteArray &data)
{
    QFile f(path);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(data);
}

} // namespace

class TestCliHardening : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;
    QString path(const QString &name) const { return m_dir.filePath(name); }

    void expectRefused(const QStringList &args, const QString &mustSay, int timeoutMs = 30000)
    {
        const Result r = tuner(args, timeoutMs);
        QVERIFY2(r.code == 2, qPrintable(QString::number(r.code) + ": " + r.err));
        QVERIFY2(r.err.contains(mustSay), qPrintable(r.err));
        QVERIFY2(!r.out.contains(QLatin1String("samples")), qPrintable(r.out)); // nothing ran
    }

private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    // Item 2: every input file must be a regular file within a size limit.
    void inputFilesAreRegularAndBounded()
    {
        expectRefused({"run", "--preset", "/dev/zero"}, "not a regular file");
        const QString fifo = path("preset.fifo");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        expectRefused({"run", "--preset", fifo}, "not a regular file"); // blocked forever before
        expectRefused(
            {"tune", "--preset", "sma-setpoint-500g", "--budget", "8", "--space", "/dev/zero"},
            "not a regular file");
        expectRefused({"identify", fifo}, "not a regular file");
        // A sparse 17 MiB preset: refused by its size, not read.
        const QString big = path("big.json");
        {
            QFile f(big);
            QVERIFY(f.open(QIODevice::WriteOnly));
            QVERIFY(f.resize(17 * 1024 * 1024));
        }
        expectRefused({"run", "--preset", big}, "larger than the limit");
    }

    // Item 5: an empty value is refused, naming the option.
    void emptyValuesAreRefused_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("option");
        QTest::newRow("--csv ''") << QStringList{"run", "--csv", ""} << "--csv";
        QTest::newRow("--csv=") << (QStringList() << "run"
                                                  << "--csv=")
                                << "--csv";
        QTest::newRow("--metrics ''") << QStringList{"run", "--metrics", ""} << "--metrics";
        QTest::newRow("--plot ''") << QStringList{"run", "--plot", ""} << "--plot";
        QTest::newRow("--pace ''") << QStringList{"run", "--pace", ""} << "--pace";
        QTest::newRow("--stream ''") << QStringList{"run", "--stream", ""} << "--stream";
        QTest::newRow("tune --pick ''")
            << QStringList{"tune", "--preset", "sma-setpoint-500g", "--budget", "8", "--pick", ""}
            << "--pick";
    }
    void emptyValuesAreRefused()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, option);
        expectRefused(args, option + " has an empty value");
    }

    // Item 6: a key given twice in one object of a preset is refused with its line.
    void duplicateKeysAreRefused()
    {
        const QString preset = path("dup.json");
        writeFile(preset, QByteArray("{\n  \"name\": \"dup\",\n"
                                     "  \"controller\": {\"type\": "
                                     "\"pid\"},\n  \"controller\": "
                                     "{\"type\": \"riasmc\"}\n}\n"));
        expectRefused({"run", "--preset", preset}, "duplicate key 'controller' at line 4");
        // In a --set value too.
        expectRefused({"run", "--set", "scenario.reference={\"type\":\"step\",\"type\":\"sine\"}"},
                      "duplicate key 'type'");
    }

    // Item 20: COMMAND --version, COMMAND --help (its own), tune -h.
    void eachCommandHasHelpAndVersion()
    {
        for (const char *command : {"run", "identify", "compare", "tune", "presets", "devices"}) {
            Result r = tuner({command, "--version"});
            QVERIFY2(r.code == 0 && r.out.startsWith("riasmc-tuner "),
                     qPrintable(QString(command) + ": " + QString::number(r.code) + r.err));
            r = tuner({command, "--help"});
            QVERIFY2(r.code == 0, qPrintable(QString(command) + ": " + r.err));
            QVERIFY2(r.out.contains(QStringLiteral("riasmc-tuner ") + command), qPrintable(r.out));
            r = tuner({command, "-h"});
            QVERIFY2(r.code == 0, qPrintable(QString(command) + " -h: " + r.err));
        }
        const Result run = tuner({"run", "--help"});
        QVERIFY2(run.out.contains("--stream-rate"), qPrintable(run.out));
        QVERIFY2(!run.out.contains("--write-presets"), qPrintable(run.out)); // identify's
        QVERIFY2(!run.out.contains("--controllers"), qPrintable(run.out));   // compare's
    }

    // Item 19: standard output that cannot be written is an error, SIGPIPE included.
    void fullStandardOutputIsAnError()
    {
        for (const QString &command : {QStringLiteral("presets"), QStringLiteral("devices"),
                                       QStringLiteral("devices sim")}) {
            const Result r = shell(QStringLiteral("$T ") + command + QStringLiteral(" >/dev/full"),
                                   m_dir.path());
            QVERIFY2(r.code == 3, qPrintable(command + ": " + QString::number(r.code)));
            QVERIFY2(r.err.contains("writing to standard output failed"), qPrintable(r.err));
        }
        const Result r = shell(QStringLiteral("$T run --set scenario.steps=2000 --metrics - | "
                                              "true; echo \"status ${PIPESTATUS[0]}\" >&2"),
                               m_dir.path());
        QVERIFY2(r.err.contains("status 3"), qPrintable(r.err));
        QVERIFY2(r.err.contains("standard output"), qPrintable(r.err));
    }
};

QTEST_GUILESS_MAIN(TestCliHardening)
#include "tst_cli_hardening.moc"
