// The third hardening pass (docs/guarantees.md), on the real binary: input files that are
// not regular files or are too large, empty option values, duplicate keys in a preset,
// --help and --version of each command, standard output that cannot be written, outputs that
// are the same file (sidecars included), file names that are not UTF-8, decimal commas.
#include "../common/tuner_process.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <csignal>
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
    env.insert(QStringLiteral("RIASMC_SOURCE"), QStringLiteral(RIASMC_SOURCE_DIR));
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

    // Item 3: every file a command writes, sidecars included, enters the same-file check.
    void sidecarsAreOutputsToo()
    {
        const QString csv = path("r.csv");
        expectRefused({"run", "--csv", csv, "--metrics", path("r.meta.json")}, "are the same file");
        expectRefused({"run", "--csv", csv, "--plot", path("r.meta.json")}, "are the same file");
        QVERIFY(!QFile::exists(path("r.meta.json")) && !QFile::exists(csv));
        const QString report = path("report");
        const Result r =
            tuner({"tune", "--preset", "sma-setpoint-500g", "--budget", "8", "--method", "lhs",
                   "--report", report, "--out", report + "/evaluations.csv"});
        QVERIFY2(r.code == 2 && r.err.contains("are the same file"), qPrintable(r.err));
        QVERIFY2(!r.err.contains("evaluations,"), qPrintable(r.err)); // nothing was evaluated
    }

    // Item 7: tune checks every output before the first evaluation.
    void tuneChecksOutputsFirst()
    {
        for (const QStringList &bad :
             {QStringList{"--out", "/nonexistent-folder/BEST.json"},
              QStringList{"--report", "/dev/null"}, QStringList{"--out", "/dev/null"}}) {
            const Result r = tuner(QStringList{"tune", "--preset", "sma-setpoint-500g", "--budget",
                                               "8", "--method", "lhs"} +
                                   bad);
            QVERIFY2(r.code == 2, qPrintable(bad.join(' ') + ": " + r.err));
            QVERIFY2(!r.err.contains("evaluations,"), qPrintable(r.err));
        }
    }

    // Item 8: no feasible candidate is not success, and an older --out is not its result.
    void tuneWithoutAFeasibleCandidateFails()
    {
        const QString best = path("BEST-old.json");
        writeFile(best, "{\"old\": true}\n");
        // 3 s of a set-point scenario: no candidate settles in the 2 % band.
        const Result r =
            tuner({"tune", "--preset", "sma-setpoint-500g", "--set", "scenario.duration_s=3",
                   "--budget", "8", "--method", "lhs", "--jobs", "2", "--out", best});
        QVERIFY2(r.code == 3, qPrintable(QString::number(r.code) + r.err));
        QVERIFY2(r.err.contains("no feasible candidate among 8 evaluations: nothing was written "
                                "to --out"),
                 qPrintable(r.err));
        QFile f(best);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), QByteArray("{\"old\": true}\n"));
    }

    // Item 9: a merge refuses NaN objectives marked feasible; a plan needs unique ids, a todo.
    void hostilePlansAndShardsAreRefused()
    {
        const QString plan = path("plan.json");
        Result r = tuner({"tune", "--preset", "sma-setpoint-500g", "--set", "scenario.duration_s=3",
                          "--budget", "8", "--method", "lhs", "--write-plan", plan});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QFile f(plan);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonObject original = QJsonDocument::fromJson(f.readAll()).object();
        f.close();
        // Duplicate ids.
        QJsonObject dup = original;
        QJsonArray todo = dup.value("todo").toArray();
        QJsonObject second = todo[1].toObject();
        second["id"] = todo[0].toObject().value("id");
        todo[1] = second;
        dup["todo"] = todo;
        writeFile(path("dup-plan.json"), QJsonDocument(dup).toJson());
        r = tuner(
            {"tune", "--plan", path("dup-plan.json"), "--shard", "0/2", "--out", path("s.csv")});
        QVERIFY2(r.code == 2 && r.err.contains("evaluation id 0 is given twice"),
                 qPrintable(r.err));
        // No todo.
        QJsonObject none = original;
        none.remove("todo");
        writeFile(path("none-plan.json"), QJsonDocument(none).toJson());
        r = tuner(
            {"tune", "--plan", path("none-plan.json"), "--shard", "0/2", "--out", path("s.csv")});
        QVERIFY2(r.code == 2 && r.err.contains("no \"todo\""), qPrintable(r.err));
        QVERIFY(!QFile::exists(path("s.csv")));
        // A shard row with a NaN objective marked feasible.
        const QString shard = path("shard.csv");
        r = tuner({"tune", "--plan", plan, "--shard", "0/1", "--out", shard});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QFile in(shard);
        QVERIFY(in.open(QIODevice::ReadOnly));
        QList<QByteArray> lines = in.readAll().split('\n');
        in.close();
        QList<QByteArray> fields = lines[1].split(',');
        const int n = int(fields.size());
        fields[n - 4] = "nan";
        fields[n - 2] = "1";
        lines[1] = fields.join(',');
        writeFile(shard, lines.join('\n'));
        r = tuner({"tune", "--plan", plan, "--merge", shard, "--out", path("merged.json")});
        QVERIFY2(r.code == 2 && r.err.contains("marked feasible with accuracy nan"),
                 qPrintable(r.err));
    }

    // Item 12: a PNG never goes to standard output.
    void comparePlotToStandardOutputIsRefused()
    {
        expectRefused({"compare", "--preset", "sma-setpoint-500g", "--plot", "-"},
                      "standard output is not available");
    }

    // Item 13: a decimal comma is refused, in arrays too, under a decimal-comma locale.
    void decimalCommasAreRefused()
    {
        QProcessEnvironment de = QProcessEnvironment::systemEnvironment();
        de.insert("LC_ALL", "de_DE.UTF-8");
        const auto run = [&](const QString &set, const QProcessEnvironment &env) {
            return test::runProgram(kTuner, {"run", "--set", "scenario.steps=20", "--set", set},
                                    30000, env);
        };
        const Result probe = test::runProgram("locale", {"-a"});
        const bool haveDe = probe.out.contains(QRegularExpression("(?i)de_DE\\.utf-?8"));
        if (haveDe) {
            for (const char *set : {"controller.q_fixed=[0,5]", "controller.p_fixed=[1,0,-0,5]"}) {
                const Result r = run(set, de);
                QVERIFY2(r.code == 2 && r.err.contains("a decimal comma is not accepted"),
                         qPrintable(QString(set) + ": " + QString::number(r.code) + r.err));
            }
            // With '.' decimals, or a space after each comma, an array reads as written.
            const Result ok = run("controller.theta0=[-1.5,0.56,0.03,0.01]", de);
            QVERIFY2(!ok.err.contains("decimal comma"), qPrintable(ok.err));
        }
        // A bare "0,5" in every locale.
        const Result r = run("controller.epsilon=0,5", QProcessEnvironment::systemEnvironment());
        QVERIFY2(r.code == 2 && r.err.contains("a decimal comma is not accepted"),
                 qPrintable(r.err));
        if (!haveDe)
            QSKIP("de_DE.UTF-8 is not generated here (./quickstart generates it)");
    }

    // Item 4: names that are not UTF-8 go to the file system byte for byte.
    void namesAreBytes()
    {
        const QString dir = path("bytes");
        QVERIFY(QDir().mkpath(dir));
        // The name a U+FFFD rewrite would give: it must stay as it is.
        writeFile(dir + QString::fromUtf8("/r\xef\xbf\xbd.csv"), "keep\n");
        const Result r =
            shell(QStringLiteral("cp \"$RIASMC_SOURCE/resources/presets/paper-section5.json\" "
                                 "$'p\\xff.json' && "
                                 "$T run --preset $'p\\xff.json' --set scenario.steps=20 --csv "
                                 "$'r\\xff.csv' --metrics $'m\\xfe.json' && "
                                 "test -s $'r\\xff.csv' && test -s $'r\\xff.meta.json' && "
                                 "test -s $'m\\xfe.json' && ls"),
                  dir);
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QCOMPARE(QFile(dir + QString::fromUtf8("/r\xef\xbf\xbd.csv")).size(), 5);
        QVERIFY2(r.out.contains("r\\xff.csv"), qPrintable(r.out)); // said with its byte
    }

    // Item 16: a signal from the first instant of a run ends it as a run (exit 4).
    void anEarlySignalEndsTheRunAsARun()
    {
        // A preset that takes a while to read (a 12 MB description) keeps the run in its
        // set-up; main()'s first act that shows from outside is making $TMPDIR/runtime-UID
        // (no XDG_RUNTIME_DIR). SIGTERM as soon as that folder exists: before, the handlers
        // came only with the run, and the signal killed by its default action.
        QFile src(QStringLiteral(RIASMC_SOURCE_DIR "/resources/presets/sma-setpoint-500g.json"));
        QVERIFY(src.open(QIODevice::ReadOnly));
        QJsonObject preset = QJsonDocument::fromJson(src.readAll()).object();
        preset["description"] = QString(12 * 1000 * 1000, QLatin1Char('x'));
        const QString slow = path("slow.json");
        writeFile(slow, QJsonDocument(preset).toJson(QJsonDocument::Compact));
        const QString tmp = path("early-tmp");
        QVERIFY(QDir().mkpath(tmp));
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.remove("XDG_RUNTIME_DIR");
        env.insert("TMPDIR", tmp);
        const QString marker = tmp + QStringLiteral("/runtime-%1").arg(::getuid());
        QProcess p;
        p.setProcessEnvironment(env);
        p.start(kTuner, {"run", "--preset", slow, "--set", "scenario.duration_s=600", "--pace",
                         "realtime"});
        QVERIFY(p.waitForStarted());
        QElapsedTimer clock;
        clock.start();
        while (!QFileInfo::exists(marker) && clock.elapsed() < 10000)
            QThread::usleep(100);
        QVERIFY(QFileInfo::exists(marker));
        ::kill(static_cast<pid_t>(p.processId()), SIGTERM);
        QVERIFY(p.waitForFinished(20000));
        QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 4,
                 qPrintable(QString::number(p.exitStatus()) + " " + QString::number(p.exitCode()) +
                            ": " + p.readAllStandardError().left(500)));
    }
};

QTEST_GUILESS_MAIN(TestCliHardening)
#include "tst_cli_hardening.moc"
