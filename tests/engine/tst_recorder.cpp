// Crash safety of the recorder, the leftover rule and the event sidecar.
#include "../common/csv_reader.h"
#include "app/engine/engine.h"
#include "app/engine/recorder.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"
#include "engine_test_util.h"

#include <QDir>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <csignal>
#include <sys/resource.h>
#include <sys/stat.h>
#include <thread>

using namespace riasmc;

class TestRecorder : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void killedRecordingLeavesReadablePart()
    {
        // A child recording at 1 kHz, killed with SIGKILL once its record holds over 1000
        // rows (a loaded machine may take a second or more to start it).
        const QString csv = m_dir.filePath("killed.csv");
        QProcess child;
        child.start(RIASMC_BIN_DIR "/riasmc-tuner",
                    {"run", "--pace", "realtime", "--set", "plant.sample_period_s=0.001", "--set",
                     "scenario.steps=1000000", "--csv", csv});
        QVERIFY(child.waitForStarted());
        // At least 2 s, and until 1200 lines are on disk (a loaded machine starts slowly).
        QThread::msleep(2000);
        for (int i = 0; i < 300; ++i) {
            QFile part(csv + ".part");
            if (part.open(QIODevice::ReadOnly) && part.readAll().count('\n') > 1200)
                break;
            QThread::msleep(100);
        }
        child.kill(); // SIGKILL
        QVERIFY(child.waitForFinished());
        QCOMPARE(child.exitStatus(), QProcess::CrashExit);
        QVERIFY(!QFile::exists(csv));
        QVERIFY(QFile::exists(csv + ".part"));
        const test::CsvTable t = test::readCsvFile(csv + ".part");
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error)); // every kept line is complete
        // The sidecar of an unfinished run: NAME.meta.json.part, complete from the start.
        QCOMPARE(t.metaPath, m_dir.filePath("killed.meta.json.part"));
        QCOMPARE(t.meta.value("program").toString(), QString("riasmc-tuner"));
        QCOMPARE(t.meta.value("preset").toString(), QString("paper-section5"));
        QVERIFY(t.meta.value("units").toObject().contains("wake_latency_us"));
        QVERIFY(t.columns.contains("wake_latency_us"));
        qInfo("kept %lld samples (%s a partial last line)", static_cast<long long>(t.rows.size()),
              t.lastLineIncomplete ? "after dropping" : "without");
        QVERIFY2(t.rows.size() >= 1000, qPrintable(QString::number(t.rows.size())));
        for (int i = 0; i < t.rows.size(); ++i)
            QCOMPARE(t.number(i, "k"), double(i));
    }

    void leftoverPartIsKeptAndNeverOverwritten()
    {
        const QString csv = m_dir.filePath("leftover.csv");
        QFile part(csv + ".part");
        QVERIFY(part.open(QIODevice::WriteOnly));
        part.write("# left by a crash\nk,t\n0,0\n");
        part.close();
        const QByteArray before = [&] {
            QFile f(csv + ".part");
            f.open(QIODevice::ReadOnly);
            return f.readAll();
        }();
        QProcess p;
        p.start(RIASMC_BIN_DIR "/riasmc-tuner", {"run", "--csv", csv});
        QVERIFY(p.waitForFinished(30000));
        QCOMPARE(p.exitCode(), 2);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(err.contains(csv + ".part") && err.contains("kept"), qPrintable(err));
        QFile f(csv + ".part");
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), before);
        QVERIFY(!QFile::exists(csv));
        QCOMPARE(QString::fromStdString(
                     Recorder::findLeftovers(m_dir.path().toStdString()).empty() ? "" : "found"),
                 QString("found"));
    }

    void eventsSidecarAndRename()
    {
        RiasmcController c;
        Section5Plant plant(0.05, 1, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        EngineConfig ec;
        ec.samplePeriod = 0.001;
        ec.cycles = 400;
        ec.pacing.mode = Pacing::Mode::RealTime;
        ec.requestRealtime = false;
        Engine engine(c, io, ref, ec);
        RecorderConfig rc;
        rc.path = m_dir.filePath("events.csv").toStdString();
        rc.headerLines = {"riasmc-tuner test", "preset test"};
        rc.metadataJson = "{\"preset\": \"test\"}\n";
        Sample first;
        c.fillSample(first);
        rc.layout = layoutFor(first, {"plant_zeta", "plant_w"}, true);
        Recorder recorder(engine.addSampleConsumer(), &engine.addEventConsumer(), rc);
        std::string error;
        QVERIFY2(recorder.open(&error), error.c_str());
        recorder.start();
        engine.start();
        QThread::msleep(150);
        // Flushed at least every 100 ms: rows are in the file while the run goes on.
        const qint64 size = QFileInfo(QString::fromStdString(recorder.partPath())).size();
        QVERIFY(size > 200);
        RiasmcParams p = test::riasmcOf(engine.currentParams());
        p.epsilon = 0.7;
        QVERIFY(!engine.submitParams(test::valuesOf(p)).has_value());
        p.chiBar = 0.5;
        QVERIFY(engine.submitParams(test::valuesOf(p)).has_value()); // refused, logged
        engine.wait();
        QVERIFY2(recorder.finish(&error), error.c_str());
        QVERIFY(!QFile::exists(QString::fromStdString(recorder.partPath())));
        // The metadata sidecar: written whole at open() as .part, renamed with the CSV.
        QVERIFY(!QFile::exists(m_dir.filePath("events.meta.json.part")));
        QFile meta(m_dir.filePath("events.meta.json"));
        QVERIFY(meta.open(QIODevice::ReadOnly));
        QCOMPARE(meta.readAll(), QByteArray("{\"preset\": \"test\"}\n"));
        const test::CsvTable t = test::readCsvFile(QString::fromStdString(rc.path));
        QVERIFY(t.error.isEmpty());
        QCOMPARE(t.rows.size(), 400);
        const test::CsvTable ev = test::readCsvFile(m_dir.filePath("events.events.csv"));
        QVERIFY2(ev.error.isEmpty(), qPrintable(ev.error));
        QCOMPARE(ev.columns, (QStringList{"t", "k", "kind", "key", "old", "new", "message"}));
        bool applied = false, refused = false;
        for (const QStringList &row : ev.rows) {
            if (row[2] == "param_applied" && row[3] == "controller.epsilon" && row[4] == "1.5" &&
                row[5] == "0.7")
                applied = true;
            if (row[2] == "param_refused" && row[3] == "controller.chi_bar" &&
                row[6].contains("controller.chi_bar = 0.5"))
                refused = true;
        }
        QVERIFY(applied);
        QVERIFY(refused);
    }

    void nonRegularTargetsAreRefused()
    {
        // A FIFO, a folder, a symbolic link or a device at the final name (or at the event
        // log's) is never renamed over: open() refuses and creates nothing.
        const QString fifo = m_dir.filePath("fifo.csv"), folder = m_dir.filePath("folder.csv"),
                      link = m_dir.filePath("link.csv"), target = m_dir.filePath("target");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        QVERIFY(QDir().mkpath(folder));
        QVERIFY(QFile(target).open(QIODevice::WriteOnly));
        QVERIFY(QFile::link(target, link));
        QCOMPARE(::mkfifo(QFile::encodeName(m_dir.filePath("side.events.csv")).constData(), 0600),
                 0);
        const struct
        {
            QString path, says;
        } cases[] = {{fifo, "FIFO"},
                     {folder, "directory"},
                     {link, "symbolic link"},
                     {"/dev/null", "device node"},
                     {m_dir.filePath("side.csv"), "FIFO"},
                     {m_dir.filePath("no/such/folder/x.csv"), "does not exist"}};
        for (const auto &c : cases) {
            RiasmcController ctl;
            Section5Plant plant(0.0, 1);
            PlantIo io(plant);
            const Reference ref = Reference::paperSquare();
            EngineConfig ec;
            Engine engine(ctl, io, ref, ec);
            RecorderConfig rc;
            rc.path = c.path.toStdString();
            Recorder recorder(engine.addSampleConsumer(), &engine.addEventConsumer(), rc);
            std::string error;
            QVERIFY2(!recorder.open(&error), qPrintable(c.path));
            QVERIFY2(QString::fromStdString(error).contains(c.says), error.c_str());
            QVERIFY2(!QFile::exists(c.path + ".part"), qPrintable(c.path));
        }
        QVERIFY(QFileInfo(folder).isDir());
        QVERIFY(QFileInfo(link).isSymLink());
        QCOMPARE(QFileInfo(target).size(), 0);
    }

    void writeFailureKeepsCompleteRowsAndEndsTheRun()
    {
        // A real write error from the kernel: the process's file size limit (EFBIG), as a
        // full disk would give ENOSPC. The record is cut back to complete rows, kept as
        // .part, the rest counted, and the run ends as a fault.
        RiasmcController c;
        Section5Plant plant(0.05, 1);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        EngineConfig ec;
        ec.cycles = 1000000;
        Engine engine(c, io, ref, ec);
        RecorderConfig rc;
        rc.path = m_dir.filePath("limited.csv").toStdString();
        rc.headerLines = {"riasmc-tuner test"};
        Sample first;
        c.fillSample(first);
        rc.layout = layoutFor(first, {}, false);
        int calls = 0;
        rc.onWriteError = [&](const std::string &message) {
            ++calls;
            engine.requestFault(message);
        };
        Recorder recorder(engine.addSampleConsumer(), &engine.addEventConsumer(), rc);
        std::string error;
        QVERIFY2(recorder.open(&error), error.c_str());
        rlimit old{};
        QCOMPARE(::getrlimit(RLIMIT_FSIZE, &old), 0);
        rlimit small = old;
        small.rlim_cur = 100000;
        std::signal(SIGXFSZ, SIG_IGN);
        QCOMPARE(::setrlimit(RLIMIT_FSIZE, &small), 0);
        recorder.start();
        engine.start();
        const LoopOutcome out = engine.wait();
        const bool finished = recorder.finish(&error);
        ::setrlimit(RLIMIT_FSIZE, &old);
        std::signal(SIGXFSZ, SIG_DFL);
        QVERIFY(!finished);
        QCOMPARE(calls, 1);
        QCOMPARE(int(out.end), int(LoopOutcome::End::Fault));
        QVERIFY2(QString::fromStdString(out.message).contains("File too large"),
                 out.message.c_str());
        QVERIFY(out.cycles < ec.cycles); // the loop did not go on unrecorded to the end
        const QString e = QString::fromStdString(error);
        QVERIFY2(e.contains("kept as " + QString::fromStdString(recorder.partPath())),
                 qPrintable(e));
        QVERIFY2(e.contains(QString::number(recorder.unrecorded()) + " samples were not recorded"),
                 qPrintable(e));
        QVERIFY(recorder.unrecorded() > 0);
        QCOMPARE(QString::fromStdString(recorder.keptPath()),
                 QString::fromStdString(recorder.partPath()));
        QVERIFY(!QFile::exists(QString::fromStdString(rc.path)));
        const test::CsvTable t = test::readCsvFile(QString::fromStdString(recorder.partPath()));
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(!t.lastLineIncomplete);
        QCOMPARE(std::uint64_t(t.rows.size()), recorder.rows());
        QVERIFY(t.rows.size() > 100);
        QVERIFY(QFileInfo(QString::fromStdString(recorder.partPath())).size() <= 100000);
        QCOMPARE(std::int64_t(recorder.rows() + recorder.unrecorded()), std::int64_t(out.cycles));
    }
};

QTEST_GUILESS_MAIN(TestRecorder)
#include "tst_recorder.moc"
