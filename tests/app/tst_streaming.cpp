// The streaming runner (a run's memory does not grow with its length), against the real
// riasmc-tuner:
//  - its peak RSS does not grow with the run: 10^6 steps within a few MB of 10^4 steps;
//  - a run whose samples exceed the memory it may use (address space bounded with
//    RLIMIT_AS far below 10^6 x sizeof(Sample)) records every row to the end;
//  - a huge run (10^8 steps, 60 GB of samples) starts, streams its CSV, and a SIGKILL at
//    any moment leaves every row but those of the last fraction of a second on disk.
#include "core/sample.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <csignal>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

const char *const kTuner = RIASMC_BIN_DIR "/riasmc-tuner";

struct Measured
{
    int code = -1;     ///< exit code, -1 if killed by a signal
    int signal = 0;    ///< the signal that ended it
    long maxRssKb = 0; ///< ru_maxrss of the child
    QString err;       ///< its standard error
};

/// fork + exec of riasmc-tuner with stdout/stderr to files, optionally under RLIMIT_AS.
pid_t spawnTuner(const QStringList &args, const QString &dir, rlim_t addressSpace = 0)
{
    std::vector<QByteArray> storage;
    storage.push_back(kTuner);
    for (const QString &a : args)
        storage.push_back(a.toLocal8Bit());
    std::vector<char *> argv;
    for (QByteArray &b : storage)
        argv.push_back(b.data());
    argv.push_back(nullptr);
    const QByteArray out = (dir + QStringLiteral("/stdout")).toLocal8Bit();
    const QByteArray err = (dir + QStringLiteral("/stderr")).toLocal8Bit();
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int o = ::open(out.constData(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(err.constData(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(o, 1);
        ::dup2(e, 2);
        if (addressSpace) {
            const rlimit r{addressSpace, addressSpace};
            ::setrlimit(RLIMIT_AS, &r);
        }
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    return pid;
}

Measured waitTuner(pid_t pid, const QString &dir)
{
    Measured m;
    int status = 0;
    rusage usage{};
    if (::wait4(pid, &status, 0, &usage) != pid)
        return m;
    m.maxRssKb = usage.ru_maxrss;
    if (WIFEXITED(status))
        m.code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
        m.signal = WTERMSIG(status);
    QFile f(dir + QStringLiteral("/stderr"));
    if (f.open(QIODevice::ReadOnly))
        m.err = QString::fromUtf8(f.readAll().right(2000));
    return m;
}

Measured runTuner(const QStringList &args, const QString &dir, rlim_t addressSpace = 0)
{
    return waitTuner(spawnTuner(args, dir, addressSpace), dir);
}

/// Data rows of a CSV (lines after the header; a partial last line is not counted), and
/// whether their k run 0, 1, 2, ... without a gap. Reads in chunks: the file may be large.
struct RowScan
{
    long rows = 0;
    bool contiguous = true;
    bool partialTail = false;
};

RowScan scanRows(const QString &path)
{
    RowScan r;
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return r;
    bool header = false;
    QByteArray line;
    while (!f.atEnd()) {
        line = f.readLine();
        if (!line.endsWith('\n')) {
            r.partialTail = true;
            break;
        }
        if (line.startsWith('#'))
            continue;
        if (!header) {
            header = true;
            continue;
        }
        const int comma = line.indexOf(',');
        bool ok = false;
        const long k = line.left(comma).toLong(&ok);
        if (!ok || k != r.rows)
            r.contiguous = false;
        ++r.rows;
    }
    return r;
}

long vmKb(pid_t pid, const char *field)
{
    QFile f(QStringLiteral("/proc/%1/status").arg(pid));
    if (!f.open(QIODevice::ReadOnly))
        return -1;
    for (const QByteArray &line : f.readAll().split('\n'))
        if (line.startsWith(field))
            return line.mid(int(strlen(field))).trimmed().split(' ').first().toLong();
    return -1;
}

} // namespace

class TestStreaming : public QObject
{
    Q_OBJECT
private slots:
    void peakRssDoesNotGrowWithTheRun()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        long rss[2] = {0, 0};
        const long steps[2] = {10000, 1000000};
        for (int i = 0; i < 2; ++i) {
            const QString csv = dir.filePath(QStringLiteral("run%1.csv").arg(i));
            const Measured m = runTuner({QStringLiteral("run"), QStringLiteral("--preset"),
                                         QStringLiteral("paper-section5"), QStringLiteral("--set"),
                                         QStringLiteral("scenario.steps=%1").arg(steps[i]),
                                         QStringLiteral("--csv"), csv, QStringLiteral("--plot"),
                                         dir.filePath(QStringLiteral("run%1.png").arg(i))},
                                        dir.path());
            QVERIFY2(m.code == 0, qPrintable(m.err));
            const RowScan scan = scanRows(csv);
            QCOMPARE(scan.rows, steps[i] + 1);
            QVERIFY(scan.contiguous);
            QVERIFY(QFile::exists(dir.filePath(QStringLiteral("run%1.png").arg(i))));
            QFile::remove(csv);
            rss[i] = m.maxRssKb;
        }
        qInfo("peak RSS: %ld kB for 10^4 steps, %ld kB for 10^6 steps", rss[0], rss[1]);
        // Every sample kept would be 10^6 x %zu bytes; a few MB of slack for allocator noise.
        QVERIFY2(rss[1] - rss[0] < 8 * 1024,
                 qPrintable(QString("peak RSS grew by %1 kB (sizeof(Sample) = %2)")
                                .arg(rss[1] - rss[0])
                                .arg(sizeof(riasmc::Sample))));
    }

    void compareMemoryDoesNotGrowWithTheRuns()
    {
        // compare streams each run as `run` does (metrics online, a bounded plot history):
        // collecting the samples of two 10^6-step runs would take over a gigabyte.
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        long rss[2] = {0, 0};
        const long steps[2] = {10000, 1000000};
        for (int i = 0; i < 2; ++i) {
            const QString png = dir.filePath(QStringLiteral("compare%1.png").arg(i));
            const Measured m = runTuner(
                {QStringLiteral("compare"), QStringLiteral("--preset"),
                 QStringLiteral("paper-section5"), QStringLiteral("--set"),
                 QStringLiteral("scenario.steps=%1").arg(steps[i]), QStringLiteral("--controllers"),
                 QStringLiteral("riasmc,riasmc-fixed"), QStringLiteral("--plot"), png},
                dir.path());
            QVERIFY2(m.code == 0, qPrintable(m.err));
            QVERIFY(QFileInfo(png).size() > 0);
            QFile out(dir.filePath(QStringLiteral("stdout")));
            QVERIFY(out.open(QIODevice::ReadOnly));
            const QString table = QString::fromUtf8(out.readAll());
            QVERIFY2(table.contains(QStringLiteral("| riasmc-fixed |")), qPrintable(table));
            rss[i] = m.maxRssKb;
        }
        qInfo("compare peak RSS: %ld kB for 2 x 10^4 steps, %ld kB for 2 x 10^6 steps", rss[0],
              rss[1]);
        QVERIFY2(rss[1] - rss[0] < 8 * 1024,
                 qPrintable(QString("peak RSS grew by %1 kB").arg(rss[1] - rss[0])));
    }

    void runLargerThanItsMemoryRecordsToTheEnd()
    {
        // The address space of a 10^4-step run plus 150 MB: the 10^6 samples of the run
        // (about 600 MB) cannot be held in memory, so only a streaming runner completes.
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const QStringList base{QStringLiteral("run"), QStringLiteral("--preset"),
                               QStringLiteral("paper-section5"), QStringLiteral("--set")};
        const pid_t probe = spawnTuner(
            base + QStringList{QStringLiteral("scenario.steps=100000000"), QStringLiteral("--csv"),
                               dir.filePath(QStringLiteral("probe.csv"))},
            dir.path());
        long vmPeak = -1;
        QElapsedTimer clock;
        clock.start();
        while (clock.elapsed() < 60000 &&
               scanRows(dir.filePath(QStringLiteral("probe.csv.part"))).rows < 20000)
            QThread::msleep(50);
        vmPeak = vmKb(probe, "VmPeak:");
        ::kill(probe, SIGKILL);
        waitTuner(probe, dir.path());
        QVERIFY(vmPeak > 0);
        const rlim_t limit = rlim_t(vmPeak + 150 * 1024) * 1024;
        const long steps = 1000000;
        QVERIFY(double(steps) * sizeof(riasmc::Sample) > 3.0 * 150 * 1024 * 1024);
        const QString csv = dir.filePath(QStringLiteral("big.csv"));
        const Measured m =
            runTuner(base + QStringList{QStringLiteral("scenario.steps=%1").arg(steps),
                                        QStringLiteral("--csv"), csv},
                     dir.path(), limit);
        qInfo("address space limited to %ld MB: exit %d, peak RSS %ld kB", long(limit >> 20),
              m.code, m.maxRssKb);
        QVERIFY2(m.code == 0,
                 qPrintable(QString("exit %1 signal %2: %3").arg(m.code).arg(m.signal).arg(m.err)));
        const RowScan scan = scanRows(csv);
        QCOMPARE(scan.rows, steps + 1);
        QVERIFY(scan.contiguous);
        QVERIFY(!scan.partialTail);
    }

    void killedRunKeepsEveryRowButTheLastFew()
    {
        // The memory of a short paced run (10^4 steps), for comparison.
        long shortRss = -1, shortLocked = -1;
        {
            QTemporaryDir dir;
            QVERIFY(dir.isValid());
            const QString csv = dir.filePath(QStringLiteral("short.csv"));
            const pid_t pid =
                spawnTuner({QStringLiteral("run"), QStringLiteral("--preset"),
                            QStringLiteral("paper-section5"), QStringLiteral("--set"),
                            QStringLiteral("scenario.steps=10000"), QStringLiteral("--pace"),
                            QStringLiteral("2000"), QStringLiteral("--csv"), csv},
                           dir.path());
            QElapsedTimer clock;
            clock.start();
            while (clock.elapsed() < 60000 && scanRows(csv + QStringLiteral(".part")).rows == 0)
                QThread::msleep(10);
            QThread::msleep(1100);
            shortRss = vmKb(pid, "VmRSS:");
            shortLocked = vmKb(pid, "VmLck:");
            ::kill(pid, SIGKILL);
            waitTuner(pid, dir.path());
            QVERIFY(shortRss > 0);
        }
        // 10^8 steps paced at 2000 steps per second. The loop cannot run ahead of its pace,
        // so at the kill it has computed at least 2000 x (time since the first row reached
        // the disk) rows; all but those of the last second must be in the .part, complete
        // and in order. Killed at three moments; the memory stays small meanwhile (no
        // sample kept, nothing locked per sample up front).
        for (int ms : {300, 1100, 2300}) {
            QTemporaryDir dir;
            QVERIFY(dir.isValid());
            const QString csv = dir.filePath(QStringLiteral("killed.csv"));
            const pid_t pid =
                spawnTuner({QStringLiteral("run"), QStringLiteral("--preset"),
                            QStringLiteral("paper-section5"), QStringLiteral("--set"),
                            QStringLiteral("scenario.steps=100000000"), QStringLiteral("--pace"),
                            QStringLiteral("2000"), QStringLiteral("--csv"), csv},
                           dir.path());
            QElapsedTimer clock;
            clock.start();
            while (clock.elapsed() < 60000 && scanRows(csv + QStringLiteral(".part")).rows == 0)
                QThread::msleep(10);
            QElapsedTimer sinceFirstRow;
            sinceFirstRow.start();
            QThread::msleep(ms);
            const long rssKb = vmKb(pid, "VmRSS:"), lockedKb = vmKb(pid, "VmLck:");
            const double elapsedS = sinceFirstRow.elapsed() / 1000.0;
            ::kill(pid, SIGKILL);
            const Measured m = waitTuner(pid, dir.path());
            QCOMPARE(m.signal, SIGKILL);
            const RowScan scan = scanRows(csv + QStringLiteral(".part"));
            const long computedAtLeast = long(2000.0 * elapsedS);
            qInfo("killed %.2f s after the first row: %ld rows on disk (>= %ld computed), RSS "
                  "%ld kB, locked %ld kB",
                  elapsedS, scan.rows, computedAtLeast, rssKb, lockedKb);
            QVERIFY(scan.contiguous);
            QVERIFY2(scan.rows >= computedAtLeast - 2000,
                     qPrintable(QString("%1 rows on disk, at least %2 computed")
                                    .arg(scan.rows)
                                    .arg(computedAtLeast)));
            // Nothing per sample kept or locked up front: the memory of a 10^4-step run.
            QVERIFY2(
                rssKb > 0 && rssKb < shortRss + 8 * 1024,
                qPrintable(QString("RSS %1 kB, %2 kB for 10^4 steps").arg(rssKb).arg(shortRss)));
            QVERIFY2(
                lockedKb <= shortLocked + 8 * 1024,
                qPrintable(
                    QString("locked %1 kB, %2 kB for 10^4 steps").arg(lockedKb).arg(shortLocked)));
        }
    }
};

QTEST_GUILESS_MAIN(TestStreaming)
#include "tst_streaming.moc"
