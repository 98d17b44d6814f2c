// calibrate and run --twin as a user drives them: the real binary, the calibration experiment
// recorded by run, bad recordings refused with exit 2 naming what is wrong, the calibrated
// preset taken by run, and the twin's columns and warning.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc::test;

class TestCalibrateCli : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

    QString write(const QString &name, const QByteArray &text)
    {
        const QString path = m_dir.filePath(name);
        QFile f(path);
        if (f.open(QIODevice::WriteOnly))
            f.write(text);
        return path;
    }
    QString record(const QString &name, int seed)
    {
        const QString csv = m_dir.filePath(name);
        const ProcessResult r =
            runTuner({"run", "--preset", "sma-calibration", "--csv", csv, "--set",
                      QStringLiteral("plant.seed=%1").arg(seed), "--set",
                      QStringLiteral("controller.excitation.seed=%1").arg(seed), "--set",
                      "plant.convection=50", "--set", "plant.load_kg=0.55"});
        return r.code == 0 ? csv : QString();
    }

private slots:
    void badRecordingsExit2NamingWhy()
    {
        const QString noY = write("noy.csv", "t,u,x\n0,0,0\n0.005,0.1,0\n");
        ProcessResult r = runTuner({"calibrate", noY});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("no y column"), qPrintable(r.err));
        QByteArray text = "t,u,y\n";
        for (int k = 0; k < 4000; ++k)
            text += QByteArray::number(k * 0.005) + ",0.3," + (k == 77 ? "nan" : "0.001") + "\n";
        r = runTuner({"calibrate", write("nan.csv", text)});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("line 79") && r.err.contains("finite"), qPrintable(r.err));
        r = runTuner({"calibrate", write("const.csv", text.replace("nan", "0.001"))});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("u is constant"), qPrintable(r.err));
        QByteArray shortText = "t,u,y\n";
        for (int k = 0; k < 400; ++k)
            shortText += QByteArray::number(k * 0.005) + (k < 200 ? ",0," : ",0.4,") + "0\n";
        r = runTuner({"calibrate", write("short.csv", shortText)});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("slowest time constant"), qPrintable(r.err));
        r = runTuner({"calibrate", noY, "--fit", "colour"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--fit colour") && r.err.contains("convection"), qPrintable(r.err));
    }

    void experimentCalibrateRunAndTwin()
    {
        const QString a = record("a.csv", 2), b = record("b.csv", 3), c = record("c.csv", 4);
        QVERIFY(!a.isEmpty() && !b.isEmpty() && !c.isEmpty());
        const CsvTable t = readCsvFile(a);
        QCOMPARE(t.rows.size(), 12001);
        QCOMPARE(t.number(100, "u"), 0.0); // the rest
        QCOMPARE(t.number(1000, "u"), 0.4);
        const QString plant = m_dir.filePath("plant.json");
        const QString report = m_dir.filePath("report");
        const ProcessResult r = runTuner({"calibrate", a, b, "--validate", c, "--out", plant,
                                          "--report", report, "--starts", "1", "--jobs", "2"},
                                         300000);
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        QVERIFY2(r.out.contains("plant.convection = 50") ||
                     r.out.contains("plant.convection = 49.9"),
                 qPrintable(r.out));
        QVERIFY2(r.out.contains("validation"), qPrintable(r.out));
        for (const char *f : {"report.md", "estimates.csv", "fit-1.png", "fit-3.png"})
            QVERIFY2(QFile::exists(report + "/" + f), f);
        // run takes the preset, the twin flags the load step of sma-load-200g within 1 s.
        const QString csv = m_dir.filePath("twin.csv");
        const ProcessResult run =
            runTuner({"run", "--preset", "sma-load-200g", "--set", "plant.convection=50", "--set",
                      "plant.load_kg=0.55", "--twin", plant, "--csv", csv});
        QVERIFY2(run.code == 0, qPrintable(run.err + run.out));
        QVERIFY2(run.err.contains("twin: the rig left its model"), qPrintable(run.err));
        const CsvTable tw = readCsvFile(csv);
        for (const char *col : {"y_twin", "residual", "twin_alarm"})
            QVERIFY2(tw.column(col) >= 0, col);
        int first = -1;
        for (int i = 0; i < tw.rows.size() && first < 0; ++i)
            if (tw.number(i, "twin_alarm") > 0.5)
                first = i;
        QVERIFY(first >= 0);
        const double at = tw.number(first, "t");
        qInfo("+200 g at 10 s: the twin's alarm at %.3f s", at);
        QVERIFY(at >= 10.0 && at <= 11.0);
        // Ten nominal minutes: no alarm.
        const ProcessResult nominal =
            runTuner({"run", "--preset", "sma-load-200g", "--set", "plant.convection=50", "--set",
                      "plant.load_kg=0.55", "--set", "plant.load_events=null", "--set",
                      "scenario.duration_s=600", "--twin", plant});
        QVERIFY2(nominal.code == 0, qPrintable(nominal.err));
        QVERIFY2(nominal.err.contains("twin: the residual stayed inside"), qPrintable(nominal.err));
    }
};

QTEST_GUILESS_MAIN(TestCalibrateCli)
#include "tst_calibrate_cli.moc"
