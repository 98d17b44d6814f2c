// Crash safety of the recorder, the leftover rule and the event sidecar.
#include "../common/csv_reader.h"
#include "core/engine.h"
#include "core/recorder.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"
#include "engine_test_util.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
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
        QElapsedTimer clock;
        clock.start();
        auto lines = [&] {
            QFile f(csv + ".part");
            return f.open(QIODevice::ReadOnly) ? f.readAll().count('\n') : 0;
        };
        while (lines() < 1100 && clock.elapsed() < 30000)
            QThread::msleep(50);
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
        RiasmcParams p = engine.currentParams();
        p.epsilon = 0.7;
        QVERIFY(!engine.submitParams(p).has_value());
        p.chiBar = 0.5;
        QVERIFY(engine.submitParams(p).has_value()); // refused, logged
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
};

QTEST_GUILESS_MAIN(TestRecorder)
#include "tst_recorder.moc"
