// What the command line guarantees (docs/guarantees.md), tried on the real binary with real
// files: output paths that are device nodes, symbolic links, FIFOs, folders or the same file
// twice; a disk that fills up during a run (a small tmpfs, mounted in a private mount
// namespace so nothing stays mounted); metrics written to a full disk or /dev/full; SIGTERM,
// SIGINT and SIGHUP; --pace at its bounds; --set KEY=null; megabyte values in messages.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <csignal>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

using namespace riasmc;

namespace {

using Result = test::ProcessResult;

const QString kTuner = QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner");

Result tuner(const QStringList &args)
{
    return test::runTuner(args, 120000);
}

QByteArray readAll(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

mode_t fileType(const QString &path)
{
    struct stat st
    {
    };
    if (::lstat(QFile::encodeName(path).constData(), &st) != 0)
        return 0;
    return st.st_mode & S_IFMT;
}

/// Runs riasmc-tuner with `mountDir` a private tmpfs of sizeKb KiB (in a mount namespace of
/// its own: nothing stays mounted), first filled with fillKb KiB (-1: until full); what the
/// run left there is copied to copyTo. code 90: the tmpfs could not be mounted here.
Result runOnTmpfs(const QString &mountDir, int sizeKb, int fillKb, const QStringList &args,
                  const QString &copyTo,
                  QProcess::ProcessChannelMode mode = QProcess::SeparateChannels,
                  const QString &stdoutFile = QString())
{
    const QString script = QStringLiteral(
        "d=$1; out=$2; size=$3; fill=$4; shift 4\n"
        "mount -t tmpfs -o size=${size}k riasmc-test \"$d\" || exit 90\n"
        "if [ \"$fill\" = -1 ]; then dd if=/dev/zero of=\"$d/filler\" bs=4k 2>/dev/null; "
        "elif [ \"$fill\" != 0 ]; then dd if=/dev/zero of=\"$d/filler\" bs=1k count=$fill "
        "2>/dev/null; fi\n"
        "\"$@\"; rc=$?\n"
        "rm -f \"$d/filler\"; cp -a \"$d/.\" \"$out/\"; exit $rc\n");
    QStringList unshareArgs;
    if (::getuid() != 0)
        unshareArgs << QStringLiteral("--map-root-user");
    unshareArgs << QStringLiteral("--mount") << QStringLiteral("--propagation")
                << QStringLiteral("private") << QStringLiteral("sh") << QStringLiteral("-c")
                << script << QStringLiteral("sh") << mountDir << copyTo << QString::number(sizeKb)
                << QString::number(fillKb) << kTuner;
    unshareArgs << args;
    QProcess p;
    p.setProcessChannelMode(mode);
    if (!stdoutFile.isEmpty())
        p.setStandardOutputFile(stdoutFile);
    p.start(QStringLiteral("unshare"), unshareArgs);
    Result r;
    if (!p.waitForFinished(120000)) {
        p.kill();
        p.waitForFinished(2000);
        r.err = QStringLiteral("timed out");
        return r;
    }
    r.code = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    r.out = QString::fromUtf8(p.readAllStandardOutput());
    r.err = QString::fromUtf8(p.readAllStandardError());
    if (r.code == 1 && r.err.contains(QLatin1String("unshare")))
        r.code = 90; // no mount namespace for this user here
    return r;
}

} // namespace

class TestCliGuarantees : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

    QString path(const QString &name) const { return m_dir.filePath(name); }

    /// A run that must be refused before it starts: exit 2, the message names the option,
    /// and no record was begun.
    void expectRefused(const QStringList &args, const QString &mustSay, const QString &csv = {})
    {
        const Result r = tuner(QStringList{QStringLiteral("run")} + args);
        QVERIFY2(r.code == 2, qPrintable(QString::number(r.code) + ": " + r.err));
        QVERIFY2(r.err.contains(mustSay), qPrintable(r.err));
        QVERIFY2(!r.out.contains(QLatin1String("samples")), qPrintable(r.out)); // nothing ran
        if (!csv.isEmpty())
            QVERIFY2(!QFile::exists(csv + ".part"), qPrintable(csv));
    }

private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    // Item 1: nothing but regular files is replaced; two outputs are never the same file.
    void deviceNodeIsNeverReplaced()
    {
        // As root the old code replaced /dev/null with a regular file. Root makes a device
        // node of its own (the null device, 1:3) so that the machine's /dev/null is never at
        // stake; others use /dev/null itself, which they could not replace anyway.
        QString node = QStringLiteral("/dev/null");
        if (::getuid() == 0) {
            node = path("null-device.csv");
            QCOMPARE(::mknod(QFile::encodeName(node).constData(), S_IFCHR | 0666, makedev(1, 3)),
                     0);
        }
        expectRefused({"--csv", node}, node + " is a device node", node);
        QCOMPARE(fileType(node), mode_t(S_IFCHR));
        expectRefused({"--metrics", node}, "device node");
        QCOMPARE(fileType(node), mode_t(S_IFCHR));
        expectRefused({"--plot", "/dev/full"}, "device node");
    }

    void symbolicLinkIsNeverReplaced()
    {
        const QString target = path("target.csv"), link = path("link.csv");
        QFile t(target);
        QVERIFY(t.open(QIODevice::WriteOnly));
        t.write("precious\n");
        t.close();
        QVERIFY(QFile::link(target, link));
        expectRefused({"--csv", link}, "symbolic link", link);
        QCOMPARE(fileType(link), mode_t(S_IFLNK));
        QCOMPARE(readAll(target), QByteArray("precious\n"));
        expectRefused({"--metrics", link}, "symbolic link");
        QCOMPARE(readAll(target), QByteArray("precious\n"));
        // The record's event log beside it counts too.
        const QString events = path("ev.events.csv");
        QVERIFY(QFile::link(target, events));
        expectRefused({"--csv", path("ev.csv")}, "symbolic link", path("ev.csv"));
        QCOMPARE(readAll(target), QByteArray("precious\n"));
    }

    void fifoIsNeverReplaced()
    {
        const QString fifo = path("pipe.csv");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        expectRefused({"--csv", fifo}, "FIFO", fifo);
        QCOMPARE(fileType(fifo), mode_t(S_IFIFO));
        expectRefused({"--metrics", fifo}, "FIFO");
        QCOMPARE(fileType(fifo), mode_t(S_IFIFO));
    }

    void folderIsRefusedBeforeTheRun()
    {
        // Item 17: --csv DIR failed after the run (the rename); now before it.
        const QString dir = path("afolder");
        QVERIFY(QDir().mkpath(dir));
        expectRefused({"--csv", dir}, "is a directory", dir);
        QVERIFY(QFileInfo(dir).isDir());
        expectRefused({"--metrics", dir}, "is a directory");
        // Unwritable --metrics (its folder does not exist): refused before the run, and no
        // record is begun.
        expectRefused({"--csv", path("never.csv"), "--metrics", path("no/such/folder/m.json")},
                      "does not exist", path("never.csv"));
        QVERIFY(!QFile::exists(path("never.csv")));
    }

    void sameFileTwiceIsRefused()
    {
        const QString csv = path("same.csv");
        expectRefused({"--csv", csv, "--metrics", csv}, "are the same file", csv);
        QVERIFY(!QFile::exists(csv));
        // The event log of the record is one of its files.
        expectRefused({"--csv", csv, "--metrics", path("same.events.csv")}, "are the same file",
                      csv);
        // An existing file under two names (a hard link) is the same file.
        const QString a = path("metrics-a.json"), b = path("metrics-b.json");
        QFile f(a);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.close();
        QCOMPARE(::link(QFile::encodeName(a).constData(), QFile::encodeName(b).constData()), 0);
        expectRefused({"--csv", path("x.csv"), "--plot", a, "--metrics", b}, "are the same file");
        expectRefused({"--metrics", csv, "--plot", QDir(m_dir.path()).filePath("./same.csv")},
                      "are the same file");
    }

    void dashIsStandardOutputOrRefused()
    {
        expectRefused({"--csv", "-"}, "standard output is not available");
        expectRefused({"--plot", "-"}, "standard output is not available");
        const Result r = tuner({"run", "--set", "scenario.steps=20", "--metrics", "-"});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.out.contains("\"rmse\""), qPrintable(r.out));
        QVERIFY(!QFile::exists("-"));
    }

    void regularFilesAreStillReplaced()
    {
        const QString csv = path("again.csv"), metrics = path("again.json");
        for (int i = 0; i < 2; ++i) {
            const Result r =
                tuner({"run", "--set", "scenario.steps=20", "--csv", csv, "--metrics", metrics});
            QVERIFY2(r.code == 0, qPrintable(r.err));
        }
        QCOMPARE(test::readCsvFile(csv).rows.size(), 21);
        QVERIFY(readAll(metrics).contains("\"rmse\""));
    }

    // Item 2: a disk that fills up during a run is a fault.
    void diskFullMidRunIsAFault()
    {
        const QString mount = path("tmpfs-csv"), kept = path("tmpfs-csv-kept");
        QVERIFY(QDir().mkpath(mount) && QDir().mkpath(kept));
        const QString csv = mount + "/full.csv";
        // 2 M fast samples (~200 MB of CSV) into 128 KiB.
        const Result r = runOnTmpfs(mount, 128, 0,
                                    {"run", "--set", "scenario.steps=2000000", "--csv", csv}, kept);
        if (r.code == 90)
            QSKIP("no tmpfs mount possible here (needs root or user namespaces)");
        QVERIFY2(r.code == 3, qPrintable(QString::number(r.code) + ": " + r.err));
        QVERIFY2(r.err.contains("No space left on device"), qPrintable(r.err));
        QVERIFY2(r.err.contains(csv + ".part"), qPrintable(r.err));
        QVERIFY2(r.err.contains("not recorded"), qPrintable(r.err));
        // Kept as .part, never renamed to its final name.
        QVERIFY(!QFile::exists(kept + "/full.csv"));
        const test::CsvTable t = test::readCsvFile(kept + "/full.csv.part");
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(!t.lastLineIncomplete); // complete rows only
        QVERIFY(t.rows.size() > 10);
        for (int i = 0; i < t.rows.size(); ++i)
            QCOMPARE(t.number(i, "k"), double(i));
        // The count reported is the count kept; the unrecorded ones are counted too.
        const QRegularExpression kept_(QStringLiteral("kept: \\S+ \\((\\d+) samples, (\\d+) more "
                                                      "not recorded\\)"));
        const QRegularExpressionMatch m = kept_.match(r.err);
        QVERIFY2(m.hasMatch(), qPrintable(r.err));
        QCOMPARE(m.captured(1).toLongLong(), static_cast<long long>(t.rows.size()));
        QVERIFY(m.captured(2).toLongLong() > 0);
        // The loop did not go on unrecorded to the end: the fault ended it.
        const QRegularExpression summary(QStringLiteral("run \\S+: (\\d+) samples"));
        const QRegularExpressionMatch s = summary.match(r.out);
        QVERIFY2(s.hasMatch(), qPrintable(r.out));
        QVERIFY2(s.captured(1).toLongLong() < 1000000, qPrintable(r.out));
        // The event log says why (its last page still had room for the line).
        const QByteArray events = readAll(kept + "/full.events.csv.part");
        QVERIFY2(events.contains(",fault,") && events.contains("No space left on device"),
                 events.constData());
    }

    // Item 3: --metrics write errors are reported.
    void metricsOnAFullDiskIsAnError()
    {
        const QString mount = path("tmpfs-metrics"), kept = path("tmpfs-metrics-kept");
        QVERIFY(QDir().mkpath(mount) && QDir().mkpath(kept));
        const Result r =
            runOnTmpfs(mount, 64, -1,
                       {"run", "--set", "scenario.steps=50", "--metrics", mount + "/m.json"}, kept);
        if (r.code == 90)
            QSKIP("no tmpfs mount possible here (needs root or user namespaces)");
        QVERIFY2(r.code == 3, qPrintable(QString::number(r.code) + ": " + r.err));
        QVERIFY2(r.err.contains("--metrics") && r.err.contains(mount + "/m.json"),
                 qPrintable(r.err));
        QVERIFY(!QFile::exists(kept + "/m.json")); // no empty or partial file left
    }

    void metricsToAFullStandardOutputIsAnError()
    {
        QProcess p;
        p.setStandardOutputFile("/dev/full");
        p.start(kTuner, {"run", "--set", "scenario.steps=50", "--metrics", "-"});
        QVERIFY(p.waitForFinished(60000));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(p.exitCode() == 3, qPrintable(QString::number(p.exitCode()) + ": " + err));
        QVERIFY2(err.contains("standard output"), qPrintable(err));
    }

    // Item 4: SIGTERM, SIGINT and SIGHUP end a run the same way.
    void signalsEndARunTheSameWay_data()
    {
        QTest::addColumn<int>("signal");
        QTest::addColumn<QString>("name");
        QTest::newRow("TERM") << int(SIGTERM) << "SIGTERM";
        QTest::newRow("INT") << int(SIGINT) << "SIGINT";
        QTest::newRow("HUP") << int(SIGHUP) << "SIGHUP";
    }
    void signalsEndARunTheSameWay()
    {
        QFETCH(int, signal);
        QFETCH(QString, name);
        const QString csv = path("signal-" + name + ".csv");
        QProcess p;
        p.start(kTuner, {"run", "--pace", "realtime", "--set", "plant.sample_period_s=0.001",
                         "--set", "scenario.steps=200000", "--csv", csv});
        QVERIFY(p.waitForStarted());
        // Wait until rows are on disk (a loaded machine may take its time).
        for (int i = 0; i < 300 && QFileInfo(csv + ".part").size() < 100000; ++i)
            QThread::msleep(100);
        QVERIFY(::kill(static_cast<pid_t>(p.processId()), signal) == 0);
        QVERIFY(p.waitForFinished(60000));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(p.exitCode() == 4, qPrintable(QString::number(p.exitCode()) + ": " + err));
        QVERIFY2(err.contains("interrupted by " + name), qPrintable(err));
        QVERIFY2(err.contains("the record is kept: " + csv), qPrintable(err));
        // The record is closed under its name, complete, and its event log says why.
        QVERIFY(!QFile::exists(csv + ".part"));
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(!t.lastLineIncomplete);
        QVERIFY(t.rows.size() > 100);
        const QByteArray events = readAll(path("signal-" + name + ".events.csv"));
        QVERIFY2(events.contains(",run_end,,,,run stopped after ") &&
                     events.contains("interrupted by " + name.toUtf8()),
                 events.constData());
    }

    // Item 9: --pace bounded; a stop does not wait for a long paced sleep.
    void paceIsBounded()
    {
        for (const char *bad : {"1e-13", "1e-300", "0.0009", "2e6", "inf", "nan", "0", "-1"}) {
            const Result r = tuner({"run", "--pace", bad});
            QVERIFY2(r.code == 2,
                     qPrintable(QString(bad) + ": " + QString::number(r.code) + r.err));
            QVERIFY2(r.err.contains("--pace") && r.err.contains("0.001") && r.err.contains("1e+06"),
                     qPrintable(r.err));
        }
        const Result r = tuner({"run", "--pace", "1e6", "--set", "scenario.steps=20"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }

    void stopEndsASlowMotionRunAtOnce()
    {
        // --pace 1e-3 on the paper's 1 s sample: 1000 s per cycle. SIGTERM must not wait.
        const QString csv = path("slow.csv");
        QProcess p;
        p.start(kTuner, {"run", "--pace", "1e-3", "--set", "scenario.steps=5", "--csv", csv});
        QVERIFY(p.waitForStarted());
        for (int i = 0; i < 300 && !QFile::exists(csv + ".part"); ++i)
            QThread::msleep(100);
        QThread::msleep(500);
        QVERIFY(::kill(static_cast<pid_t>(p.processId()), SIGTERM) == 0);
        // Generous for a loaded machine; the old code slept 1000 s.
        QVERIFY2(p.waitForFinished(60000), "SIGTERM did not end a --pace 1e-3 run");
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 4);
        QVERIFY(QFile::exists(csv));
    }

    // Item 7: deleting a key is explicit and reported, refused for the keys a run needs.
    void setNullIsReportedOrRefused()
    {
        for (const char *key :
             {"controller.theta0", "controller.gamma", "controller.u_max", "plant.type"}) {
            const Result r = tuner({"run", "--preset", "sma-setpoint-500g", "--set",
                                    QString(key) + "=null", "--set", "scenario.duration_s=1"});
            QVERIFY2(r.code == 2, qPrintable(QString(key) + ": " + r.err));
            QVERIFY2(r.err.contains(QString(key) + "=null is refused"), qPrintable(r.err));
        }
        Result r = tuner({"run", "--set", "controller.epsilon=null", "--set", "scenario.steps=20"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("note: --set controller.epsilon=null removed controller.epsilon "
                                "(it was "),
                 qPrintable(r.err));
        QVERIFY2(r.err.contains("its default applies"), qPrintable(r.err));
        r = tuner({"run", "--set", "controller.r0=null", "--set", "controller.r0=null", "--set",
                   "scenario.steps=20"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.err.contains("controller.r0 is not in the preset; nothing removed"),
                 qPrintable(r.err));
    }

    // Item 17: a message that echoes a huge bad value cuts it.
    void hugeValuesAreCutInMessages()
    {
        const QString big(100000, QLatin1Char('x'));
        Result r = tuner({"run", "--set", "controller.epsilon=" + big});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.size() < 2000, qPrintable(QString::number(r.err.size())));
        QVERIFY2(r.err.contains("controller.epsilon") && r.err.contains("expected a number"),
                 qPrintable(r.err));
        r = tuner({"run", "--pace", big});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.size() < 2000, qPrintable(QString::number(r.err.size())));
        r = tuner({"run", big});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.size() < 2000, qPrintable(QString::number(r.err.size())));
        // A megabyte in a preset file.
        const QString preset = path("huge.json");
        QFile f(preset);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("{\"name\": \"huge\", \"controller\": {\"epsilon\": \"" + QByteArray(1 << 20, 'y') +
                "\"}}");
        f.close();
        r = tuner({"run", "--preset", preset});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.size() < 2000, qPrintable(QString::number(r.err.size())));
        QVERIFY2(r.err.contains("controller.epsilon") && r.err.contains("characters cut"),
                 qPrintable(r.err.left(2000)));
    }
};

QTEST_GUILESS_MAIN(TestCliGuarantees)
#include "tst_cli_guarantees.moc"
