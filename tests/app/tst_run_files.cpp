// Run files that open anywhere: the CSV's header on line 1 with the metadata in
// NAME.meta.json, read back by the tools users have (pandas, Octave, a "line 1 is the
// header" parse as PlotJuggler does), by the loaders in resources/tools, and by the
// project's own readers in both layouts; the metrics JSON that identifies its run.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"
#include "app/runner.h"
#include "app/version.h"
#include "core/identification.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc;

namespace {

test::ProcessResult runProgram(const QString &program, const QStringList &args)
{
    return test::runProgram(program, args, 120000);
}

QString readText(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

const QString kTools = QStringLiteral(RIASMC_SOURCE_DIR "/resources/tools");

/// Debian's Python, where python3-pandas is (a python3 earlier in PATH may lack it).
QString python()
{
    return QFile::exists(QStringLiteral("/usr/bin/python3")) ? QStringLiteral("/usr/bin/python3")
                                                             : QStringLiteral("python3");
}

} // namespace

class TestRunFiles : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;
    QString m_csv, m_commented, m_sma;

private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        m_csv = m_dir.filePath("run.csv");
        m_commented = m_dir.filePath("commented.csv");
        m_sma = m_dir.filePath("sma.csv");
        test::ProcessResult r = test::runTuner(
            {"run", "--set", "plant.seed=5", "--set", "controller.epsilon=1.2", "--csv", m_csv});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        r = test::runTuner({"run", "--set", "plant.seed=5", "--set", "controller.epsilon=1.2",
                            "--csv", m_commented, "--csv-comments"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // A run with units (m, A), the estimates and parameter changes in its event log.
        r = test::runTuner({"run", "--preset", "sma-setpoint-500g", "--set",
                            "scenario.duration_s=3", "--csv", m_sma});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }

    void headerOnLineOneAndSidecar()
    {
        const QString text = readText(m_csv);
        const QString first = text.section(QLatin1Char('\n'), 0, 0);
        QVERIFY2(first.startsWith("k,t,y_ref,y,u,e,lambda,sigma_hat,zeta_hat,chi,s,b1,b2,a1,a2,"),
                 qPrintable(first));
        QVERIFY(!text.contains(QLatin1Char('#')));
        const test::CsvTable t = test::readCsvFile(m_csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.metadata.isEmpty());
        QCOMPARE(t.metaPath, m_dir.filePath("run.meta.json"));
        const QJsonObject &m = t.meta;
        QCOMPARE(m.value("program").toString(), QString("riasmc-tuner"));
        QCOMPARE(m.value("version").toString(), QString(RIASMC_VERSION));
        QCOMPARE(m.value("preset").toString(), QString("paper-section5"));
        QCOMPARE(m.value("parameters").toObject().value("plant.seed").toDouble(), 5.0);
        QCOMPARE(m.value("parameters").toObject().value("controller.epsilon").toDouble(), 1.2);
        QCOMPARE(m.value("overrides").toArray().size(), 2);
        QCOMPARE(m.value("plant_seed").toDouble(), 5.0);
        QVERIFY(!m.value("start_time").toString().isEmpty());
        QCOMPARE(m.value("device").toObject().value("type").toString(), QString("sim"));
        // Every column has its unit (the time of the Section V plant is in samples).
        const QJsonObject units = m.value("units").toObject();
        QStringList columns;
        for (const QJsonValue &c : m.value("columns").toArray())
            columns << c.toString();
        QCOMPARE(columns, t.columns);
        for (const QString &c : t.columns)
            QVERIFY2(units.contains(c), qPrintable(c));
        QCOMPARE(units.value("t").toString(), QString("samples"));

        const test::CsvTable sma = test::readCsvFile(m_sma);
        const QJsonObject smaUnits = sma.meta.value("units").toObject();
        QCOMPARE(smaUnits.value("t").toString(), QString("s"));
        QCOMPARE(smaUnits.value("y").toString(), QString("m"));
        QCOMPARE(smaUnits.value("y_ref").toString(), QString("m"));
        QCOMPARE(smaUnits.value("u").toString(), QString("A"));
        QCOMPARE(smaUnits.value("b1").toString(), QString("m/A"));
        QCOMPARE(smaUnits.value("lambda").toString(), QString());
        QCOMPARE(smaUnits.value("T_C").toString(), QString("°C"));
        QCOMPARE(smaUnits.value("stress_MPa").toString(), QString("MPa"));
        QCOMPARE(smaUnits.value("x_true_m").toString(), QString("m"));
        QCOMPARE(smaUnits.value("xi").toString(), QString());
        QCOMPARE(sma.meta.value("device").toObject().value("output_unit").toString(), QString("A"));
    }

    void commentsLayoutKeptOnRequest()
    {
        const test::CsvTable t = test::readCsvFile(m_commented);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(t.metadata.first().startsWith("riasmc-tuner "));
        QVERIFY(t.metadata.contains("preset paper-section5"));
        QVERIFY(t.metadata.contains("param plant.seed = 5"));
        QVERIFY(t.metadata.join('\n').contains("units t [samples]"));
        // The same columns and numbers as the default layout.
        const test::CsvTable plain = test::readCsvFile(m_csv);
        QCOMPARE(t.columns, plain.columns);
        QCOMPARE(t.rows, plain.rows);
    }

    void projectReadersAcceptBothLayouts()
    {
        for (const QString &file : {m_csv, m_commented}) {
            std::vector<double> u, y;
            std::string error;
            QVERIFY2(readUyCsv(file.toStdString(), u, y, &error), error.c_str());
            QCOMPARE(static_cast<int>(u.size()), 201);
            QCOMPARE(y[10], test::readCsvFile(m_csv).number(10, "y"));
        }
    }

    void pandasReadsTheFileAsItIs()
    {
        const test::CsvTable t = test::readCsvFile(m_sma);
        const QString script = QStringLiteral(R"(
import sys, pandas as pd
df = pd.read_csv(sys.argv[1])
print(len(df), len(df.columns))
print(",".join(df.columns))
print(repr(float(df["y"].iloc[100])), repr(float(df["u"].iloc[200])), repr(float(df["t"].iloc[-1])))
)");
        const test::ProcessResult r = runProgram(python(), {"-c", script, m_sma});
        QVERIFY2(r.code == 0,
                 qPrintable(r.err + r.out + "\n(python3-pandas is installed by ./quickstart)"));
        const QStringList lines = r.out.split('\n');
        QCOMPARE(lines[0], QStringLiteral("%1 %2").arg(t.rows.size()).arg(t.columns.size()));
        QCOMPARE(lines[1], t.columns.join(','));
        const QStringList v = lines[2].split(' ');
        QCOMPARE(v[0].toDouble(), t.number(100, "y"));
        QCOMPARE(v[1].toDouble(), t.number(200, "u"));
        QCOMPARE(v[2].toDouble(), t.number(t.rows.size() - 1, "t"));
    }

    void lineOneIsTheHeader()
    {
        // PlotJuggler's CSV loader: line 1 names the columns, every later line is numbers.
        QFile f(m_sma);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QList<QByteArray> lines = f.readAll().split('\n');
        const QList<QByteArray> names = lines[0].split(',');
        const test::CsvTable t = test::readCsvFile(m_sma);
        QCOMPARE(names.size(), t.columns.size());
        for (int i = 0; i < names.size(); ++i)
            QCOMPARE(QString::fromUtf8(names[i]), t.columns[i]);
        const int y = t.column("y");
        bool ok = false;
        QCOMPARE(lines[51].split(',')[y].toDouble(&ok), t.number(50, "y"));
        QVERIFY(ok);
    }

    void octaveReadsTheFileAndTheLoader()
    {
        // One Octave start for both: csvread as it is (the header is one known row) and the
        // loader in resources/tools with data, units, metadata and events.
        const test::CsvTable t = test::readCsvFile(m_sma);
        const QString code =
            QStringLiteral(
                "addpath('%1');"
                "d = csvread('%2', 1, 0);"
                "printf('%d %d\\n', rows(d), columns(d));"
                "printf('%.17g %.17g\\n', d(101, %3), d(201, %4));"
                "r = riasmc_load_run('%2');"
                "printf('%.17g %s %s %s\\n', r.data.y(101), r.units.y, r.units.u, r.meta.preset);"
                "printf('%d %s\\n', numel(r.events.kind), r.columns{end});")
                .arg(kTools, m_sma)
                .arg(t.column("y") + 1)
                .arg(t.column("u") + 1);
        const test::ProcessResult r =
            runProgram("octave", {"--no-gui", "--no-window-system", "--quiet", "--eval", code});
        QVERIFY2(r.code == 0,
                 qPrintable(r.err + r.out + "\n(octave is installed by ./quickstart)"));
        const QStringList lines = r.out.split('\n');
        QCOMPARE(lines[0], QStringLiteral("%1 %2").arg(t.rows.size()).arg(t.columns.size()));
        const QStringList v = lines[1].split(' ');
        QCOMPARE(v[0].toDouble(), t.number(100, "y"));
        QCOMPARE(v[1].toDouble(), t.number(200, "u"));
        const QStringList l = lines[2].split(' ');
        QCOMPARE(l[0].toDouble(), t.number(100, "y"));
        QCOMPARE(l.mid(1), (QStringList{"m", "A", "sma-setpoint-500g"}));
        const test::CsvTable ev = test::readCsvFile(m_dir.filePath("sma.events.csv"));
        QCOMPARE(lines[3], QStringLiteral("%1 %2").arg(ev.rows.size()).arg(t.columns.last()));
    }

    void octaveLoaderReturnsEveryRowAndColumn()
    {
        // The loader in resources/tools against the file as the test's reader sees it: the
        // row count, and every value of every column to the last digit (flags as text).
        // A RIASMC run (flags empty on most rows: strsplit collapsed ",," and dropped them),
        // a PID run (nan in the RIASMC-only columns), and a record whose last line was cut.
        const QString pid = m_dir.filePath("pid.csv"), cut = m_dir.filePath("cut.csv");
        const test::ProcessResult run =
            test::runTuner({"run", "--preset", "sma-setpoint-500g", "--set", "controller.type=pid",
                            "--set", "scenario.duration_s=3", "--csv", pid});
        QVERIFY2(run.code == 0, qPrintable(run.err));
        QByteArray text = readText(m_sma).toUtf8();
        text.chop(40);
        QFile f(cut);
        QVERIFY(f.open(QIODevice::WriteOnly) && f.write(text) == text.size());
        f.close();
        for (const QString &csv : {m_sma, pid, cut}) {
            const QString dump = csv + ".octave.txt";
            const QString code =
                QStringLiteral(
                    "addpath('%1'); r = riasmc_load_run('%2'); f = fopen('%3', 'w');"
                    "fprintf(f, '%d\\n', numel(r.columns));"
                    "for c = 1:numel(r.columns)"
                    "  v = r.data.(r.columns{c}); fprintf(f, '%s %d\\n', r.columns{c}, numel(v));"
                    "  if iscell(v) fprintf(f, '[%s]\\n', v{:}); else fprintf(f, '%.17g\\n', v); "
                    "end;"
                    "end; fclose(f);")
                    .arg(kTools, csv, dump);
            const test::ProcessResult r =
                runProgram("octave", {"--no-gui", "--no-window-system", "--quiet", "--eval", code});
            QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
            const test::CsvTable t = test::readCsvFile(csv);
            QVERIFY(t.rows.size() > 500);
            const QStringList lines = readText(dump).split('\n');
            QCOMPARE(lines[0].toInt(), t.columns.size());
            int at = 1;
            for (int c = 0; c < t.columns.size(); ++c) {
                QCOMPARE(lines[at++], QStringLiteral("%1 %2").arg(t.columns[c]).arg(t.rows.size()));
                for (int row = 0; row < t.rows.size(); ++row, ++at) {
                    if (t.columns[c] == QLatin1String("flags")) {
                        QCOMPARE(lines[at], "[" + t.rows[row][c] + "]");
                        continue;
                    }
                    const double want = t.number(row, t.columns[c]);
                    const double got =
                        lines[at] == QLatin1String("NaN") ? NAN : lines[at].toDouble();
                    if (!(std::isnan(want) && std::isnan(got)) && want != got)
                        QFAIL(qPrintable(QStringLiteral("%1: row %2, %3: %4 in the file, %5 loaded")
                                             .arg(csv)
                                             .arg(row)
                                             .arg(t.columns[c], t.rows[row][c], lines[at])));
                }
            }
        }
    }

    void pythonLoaderReadsBothLayouts()
    {
        const test::CsvTable t = test::readCsvFile(m_sma);
        const QString script = QStringLiteral(R"(
import sys
sys.path.insert(0, sys.argv[1])
import riasmc_run
for path in sys.argv[2:]:
    run = riasmc_run.load_run(path)
    print(len(run.data), repr(float(run.data["y"].iloc[7])), run.units["t"], run.units["y"],
          run.meta.get("preset"), run.meta["parameters"]["plant.seed"], len(run.events),
          repr(run.data["flags"].iloc[0]))
)");
        const test::ProcessResult r =
            runProgram(python(), {"-c", script, kTools, m_sma, m_csv, m_commented});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        const QStringList lines = r.out.split('\n', Qt::SkipEmptyParts);
        QCOMPARE(lines.size(), 3);
        const test::CsvTable ev = test::readCsvFile(m_dir.filePath("sma.events.csv"));
        const QStringList sma = lines[0].split(' ');
        QCOMPARE(sma[0].toInt(), int(t.rows.size()));
        QCOMPARE(sma[1].toDouble(), t.number(7, "y"));
        QCOMPARE(sma.mid(2, 3), (QStringList{"s", "m", "sma-setpoint-500g"}));
        QCOMPARE(sma[6].toInt(), int(ev.rows.size()));
        const test::CsvTable plain = test::readCsvFile(m_csv);
        for (const QString &line : lines.mid(1)) { // sidecar and '#' lines: the same answers
            const QStringList f = line.split(' ');
            QCOMPARE(f[0], QString("201"));
            QCOMPARE(f[1].toDouble(), plain.number(7, "y"));
            QCOMPARE(f[2], QString("samples"));
            QCOMPARE(f[4], QString("paper-section5"));
            QCOMPARE(f[5], QString("5"));
            QCOMPARE(f[7], QString("''"));
        }
    }

    void pythonLoaderReadsEveryNumberExactly()
    {
        // Every value of every numeric column, as Python's repr (the shortest round trip),
        // against the file's own text: pandas' default parser was off by up to 8.8e-13 in
        // 22 % of the values.
        const test::CsvTable t = test::readCsvFile(m_sma);
        const QString dump = m_dir.filePath("python.txt");
        const QString script = QStringLiteral(R"(
import sys
sys.path.insert(0, sys.argv[1])
import riasmc_run
run = riasmc_run.load_run(sys.argv[2])
with open(sys.argv[3], "w") as out:
    for name in run.data.columns:
        if name != "flags":
            out.write(name + " " + " ".join(repr(float(v)) for v in run.data[name]) + "\n")
)");
        const test::ProcessResult r = runProgram(python(), {"-c", script, kTools, m_sma, dump});
        QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
        const QStringList lines = readText(dump).split('\n', Qt::SkipEmptyParts);
        QCOMPARE(lines.size(), t.columns.size() - 1);
        int compared = 0;
        for (const QString &line : lines) {
            const QStringList v = line.split(' ');
            const QString name = v[0];
            QCOMPARE(v.size() - 1, t.rows.size());
            for (int row = 0; row < t.rows.size(); ++row, ++compared) {
                const double want = t.number(row, name);
                const double got = v[row + 1] == QLatin1String("nan") ? NAN : v[row + 1].toDouble();
                if (!(std::isnan(want) && std::isnan(got)) && want != got)
                    QFAIL(qPrintable(QStringLiteral("%1, row %2: %3 in the file, %4 read")
                                         .arg(name)
                                         .arg(row)
                                         .arg(t.rows[row][t.column(name)], v[row + 1])));
            }
        }
        QVERIFY(compared > 10000);
    }

    void metricsIdentifyTheRun()
    {
        const QString path = m_dir.filePath("metrics.json");
        const test::ProcessResult r =
            test::runTuner({"run", "--preset", "paper-section5", "--set", "plant.seed=9", "--set",
                            "controller.chi_bar=1.1", "--metrics", path});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QJsonObject m = QJsonDocument::fromJson(readText(path).toUtf8()).object();
        QCOMPARE(m.value("program").toString(), QString("riasmc-tuner"));
        QCOMPARE(m.value("version").toString(), QString(RIASMC_VERSION));
        QCOMPARE(m.value("preset").toString(), QString("paper-section5"));
        QCOMPARE(m.value("controller").toString(), QString("riasmc"));
        QCOMPARE(m.value("plant_seed").toDouble(), 9.0);
        QCOMPARE(m.value("overrides").toArray(),
                 (QJsonArray{"plant.seed=9", "controller.chi_bar=1.1"}));
        QCOMPARE(m.value("override_values").toObject().value("controller.chi_bar").toDouble(), 1.1);
        const QDateTime start =
            QDateTime::fromString(m.value("start_time").toString(), Qt::ISODateWithMs);
        QVERIFY2(start.isValid() && std::abs(start.secsTo(QDateTime::currentDateTimeUtc())) < 600,
                 qPrintable(m.value("start_time").toString()));
        QVERIFY(m.value("rmse").isDouble()); // the metrics themselves are still there
    }
};

QTEST_GUILESS_MAIN(TestRunFiles)
#include "tst_run_files.moc"
