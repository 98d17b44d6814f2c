// run --health as a user runs it (issue 27 item 4 and its target): the real binary, headless
// and unpaced; its CSV, events and metrics read back by the readers users have (CSV, JSON).
//   - a constant reference without disturbance: the starving warning comes within 10 s of
//     the regressor's variation falling to the noise (and the CSV, the events and the metrics
//     say the same);
//   - every shipped preset: no warning at all;
//   - without --health the columns are not there.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"

#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace riasmc;

namespace {

QJsonObject readJson(const QString &path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QJsonDocument::fromJson(f.readAll()).object();
}

QString readText(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

int column(const test::CsvTable &t, const char *name)
{
    return static_cast<int>(t.columns.indexOf(QString::fromLatin1(name)));
}

} // namespace

class TestHealthCli : public QObject
{
    Q_OBJECT
private slots:
    void constantReferenceIsFlaggedWithin10s()
    {
        QTemporaryDir dir;
        const QString csv = dir.filePath("const.csv"), metrics = dir.filePath("m.json");
        // The regulation preset without its load steps: 5 mm, nothing else for 30 s.
        const test::ProcessResult r = test::runTuner(
            {"run", "--preset", "sma-load-200g", "--set", "plant.load_events=[]", "--set",
             "scenario.duration_s=30", "--health", "--csv", csv, "--metrics", metrics},
            120000);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const test::CsvTable t = test::readCsvFile(csv);
        const int variation = column(t, "health_variation"), warning = column(t, "health_warning");
        const int time = column(t, "t");
        QVERIFY(variation >= 0 && warning >= 0);
        // When the loop stopped moving: the first window whose variation is under the limit
        // (5e-6) and stays there, and when the warning came.
        double quietFrom = -1.0, flagged = -1.0;
        for (const QStringList &row : t.rows) {
            const double v = row[variation].toDouble(), tt = row[time].toDouble();
            if (!std::isfinite(v))
                continue;
            if (v >= 5e-6)
                quietFrom = -1.0;
            else if (quietFrom < 0.0)
                quietFrom = tt - 2.0; // the window's 2 s were quiet already
            if (flagged < 0.0 && (int(row[warning].toDouble()) & 1))
                flagged = tt;
        }
        qInfo("variation under 5e-6 from t = %.2f s (the set-point reached), starving flagged at "
              "t = %.2f s: %.2f s later",
              quietFrom, flagged, flagged - quietFrom);
        QVERIFY2(quietFrom > 0.0 && flagged > quietFrom, qPrintable(r.out + r.err));
        QVERIFY2(flagged - quietFrom <= 10.0, qPrintable(QString::number(flagged - quietFrom)));
        // The event names the reason; the metrics count it; the summary line says it.
        const QString events = readText(csv.chopped(4) + ".events.csv");
        QVERIFY2(events.contains("health warning: starved: no excitation for 8 s"),
                 qPrintable(events));
        const QJsonObject health = readJson(metrics).value("health").toObject();
        QCOMPARE(health.value("warnings").toObject().value("starved").toInt(), 1);
        QCOMPARE(health.value("first_warning_s").toObject().value("starved").toDouble(), flagged);
        QVERIFY(health.value("first_warning_s").toObject().value("drifting").isNull());
        QVERIFY2(r.out.contains("health: ") && r.out.contains("starved 1x"), qPrintable(r.out));
    }

    void shippedPresetsRaiseNoWarning()
    {
        const QDir presets(QStringLiteral(RIASMC_SOURCE_DIR "/resources/presets"));
        const QStringList files = presets.entryList({"*.json"}, QDir::Files, QDir::Name);
        QVERIFY(files.size() >= 10);
        QTemporaryDir dir;
        for (const QString &file : files) {
            const QString metrics = dir.filePath(file + ".metrics.json");
            const test::ProcessResult r = test::runTuner(
                {"run", "--preset", presets.filePath(file), "--health", "--metrics", metrics},
                120000);
            QVERIFY2(r.code == 0, qPrintable(file + ": " + r.err));
            const QJsonObject health = readJson(metrics).value("health").toObject();
            QVERIFY2(!health.isEmpty(), qPrintable(file));
            const QJsonObject warnings = health.value("warnings").toObject();
            qInfo("%s: %s", qPrintable(file), qPrintable(r.out.section("health: ", 1).trimmed()));
            for (const char *kind : {"starved", "drifting", "placement"})
                QVERIFY2(warnings.value(kind).toInt() == 0,
                         qPrintable(file + ": " + kind + ": " + r.out));
            QVERIFY2(!r.err.contains("health warning"), qPrintable(file + ": " + r.err));
        }
    }

    void columnsOnlyWithHealth()
    {
        QTemporaryDir dir;
        const QString plain = dir.filePath("plain.csv"), watched = dir.filePath("watched.csv");
        for (const QString &csv : {plain, watched}) {
            QStringList args{
                "run",   "--preset", "sma-setpoint-500g", "--set", "scenario.duration_s=5",
                "--csv", csv};
            if (csv == watched)
                args << "--health";
            const test::ProcessResult r = test::runTuner(args, 120000);
            QVERIFY2(r.code == 0, qPrintable(r.err));
        }
        const test::CsvTable a = test::readCsvFile(plain), b = test::readCsvFile(watched);
        QVERIFY(column(a, "health_update") < 0);
        QCOMPARE(b.columns.size(), a.columns.size() + 7);
        QCOMPARE(b.columns.mid(0, a.columns.size()), a.columns); // appended, nothing moved
        QCOMPARE(b.columns.last(), QString("health_warning"));
        // The controller's columns are the same numbers with and without the monitor.
        const int y = column(a, "u");
        QCOMPARE(a.rows.size(), b.rows.size());
        for (int i = 0; i < a.rows.size(); i += 97)
            QCOMPARE(b.rows[i][y], a.rows[i][y]);
        // The units of the metadata name the new columns.
        const QJsonObject meta = readJson(test::metaPathFor(watched));
        QCOMPARE(meta.value("units").toObject().value("health_sigma").toString(), QString("m/s"));
        QCOMPARE(meta.value("units").toObject().value("health_drift").toString(), QString("1/s"));
    }
};

QTEST_GUILESS_MAIN(TestHealthCli)
#include "tst_health_cli.moc"
