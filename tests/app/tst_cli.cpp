// The command line as scripts use it: the real binary in a QProcess; its CSV read back by
// a real parser and checked column by column against an in-process run of the same preset.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"
#include "app/run_config.h"
#include "app/runner.h"

#include <QImage>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

using namespace riasmc;

namespace {

using Result = test::ProcessResult;

Result tuner(const QStringList &args)
{
    return test::runTuner(args, 60000);
}

} // namespace

class TestCli : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void helpAndVersion()
    {
        Result r = tuner({"--version"});
        QCOMPARE(r.code, 0);
        QVERIFY(r.out.startsWith("riasmc-tuner "));
        r = tuner({"--help"});
        QCOMPARE(r.code, 0);
        QVERIFY(r.out.contains("--preset"));
        r = tuner({"frobnicate"});
        QCOMPARE(r.code, 2);
        QVERIFY(r.err.contains("frobnicate"));
    }

    void presetsListed()
    {
        const Result r = tuner({"presets"});
        QCOMPARE(r.code, 0);
        bool found = false;
        for (const QString &line : r.out.split('\n', Qt::SkipEmptyParts)) {
            const QStringList parts = line.split('\t');
            QCOMPARE(parts.size(), 2);
            QVERIFY(!parts[1].isEmpty()); // every preset has a description
            found = found || parts[0] == "paper-section5";
        }
        QVERIFY(found);
    }

    void invalidValuesExit2_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QStringList>("mustContain");
        QTest::newRow("epsilon 2.5")
            << QStringList{"--set", "controller.epsilon=2.5"}
            << QStringList{"controller.epsilon", "2.5", "0 < epsilon <= 2"};
        QTest::newRow("chi_bar 0.9") << QStringList{"--set", "controller.chi_bar=0.9"}
                                     << QStringList{"controller.chi_bar", "0.9", "> 1"};
        QTest::newRow("unstable gamma") << QStringList{"--set", "controller.gamma=[1,-2.5]"}
                                        << QStringList{"controller.gamma", "[1, -2.5]", "stable"};
        QTest::newRow("theta0 length")
            << QStringList{"--set", "controller.theta0=[0.2,0.2,-1.5]"}
            << QStringList{"controller.theta0", "[0.2, 0.2, -1.5]", "4 finite values"};
        QTest::newRow("unknown key") << QStringList{"--set", "controller.epsilom=1"}
                                     << QStringList{"controller.epsilom", "unknown key"};
        QTest::newRow("wrong type") << QStringList{"--set", "controller.epsilon=fast"}
                                    << QStringList{"controller.epsilon", "\"fast\"", "a number"};
        QTest::newRow("bad pace") << QStringList{"--pace", "slow"} << QStringList{"--pace", "slow"};
        QTest::newRow("unknown preset")
            << QStringList{"--preset", "nope"} << QStringList{"nope", "paper-section5"};
        QTest::newRow("controller type") << QStringList{"--set", "controller.type=lqr"}
                                         << QStringList{"controller.type", "lqr", "riasmc"};
        QTest::newRow("negative noise") << QStringList{"--set", "plant.noise_std=-1"}
                                        << QStringList{"plant.noise_std", "-1", "0 <= noise_std"};
    }
    void invalidValuesExit2()
    {
        QFETCH(QStringList, args);
        QFETCH(QStringList, mustContain);
        const QString csv = m_dir.filePath("refused.csv");
        const Result r = tuner(QStringList{"run", "--csv", csv} + args);
        QCOMPARE(r.code, 2);
        for (const QString &part : mustContain)
            QVERIFY2(r.err.contains(part), qPrintable(r.err + " lacks " + part));
        QVERIFY(!QFile::exists(csv)); // nothing is run
    }

    void malformedPresetFileExit2()
    {
        const QString path = m_dir.filePath("broken.json");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("{\n  \"controller\": {\n    \"epsilon\": 1.5,,\n  }\n}\n");
        f.close();
        const Result r = tuner({"run", "--preset", path});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(path) && r.err.contains("line 3"), qPrintable(r.err));

        const QString unknown = m_dir.filePath("unknown.json");
        QFile g(unknown);
        QVERIFY(g.open(QIODevice::WriteOnly));
        g.write(R"({"controller": {"type": "riasmc", "gamma_poles": [0.4]}})");
        g.close();
        const Result r2 = tuner({"run", "--preset", unknown});
        QCOMPARE(r2.code, 2);
        QVERIFY2(r2.err.contains("controller.gamma_poles"), qPrintable(r2.err));
    }

    void csvColumnByColumn()
    {
        const QString csv = m_dir.filePath("run.csv");
        const QString metrics = m_dir.filePath("metrics.json");
        const Result r = tuner({"run", "--preset", "paper-section5", "--csv", csv, "--metrics",
                                metrics, "--set", "plant.seed=5"});
        QCOMPARE(r.code, 0);
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QVERIFY(!t.lastLineIncomplete);
        const QStringList expected = {
            "k",        "t",   "y_ref", "y",  "u",  "e",     "lambda",     "sigma_hat",
            "zeta_hat", "chi", "s",     "b1", "b2", "a1",    "a2",         "p0",
            "p1",       "p2",  "q0",    "q1", "R",  "flags", "plant_zeta", "plant_w"};
        QCOMPARE(t.columns, expected);
        QCOMPARE(t.rows.size(), 201);
        QCOMPARE(t.meta.value("preset").toString(), QString("paper-section5")); // the sidecar
        QCOMPARE(t.meta.value("parameters").toObject().value("plant.seed").toDouble(), 5.0);
        QCOMPARE(t.meta.value("program").toString(), QString("riasmc-tuner"));

        // The same run in-process: every number of the file must read back bit for bit.
        QJsonObject preset = app::loadPreset("paper-section5");
        app::applyOverride(preset, "plant.seed=5");
        const app::RunResult run = app::executeRun(app::buildRunConfig(preset), app::RunOptions{});
        QCOMPARE(int(run.samples.size()), 201);
        for (int k = 0; k < 201; ++k) {
            const Sample &s = run.samples[k];
            bool ok = true;
            auto num = [&](const char *name) {
                bool good = false;
                const double v = t.number(k, name, &good);
                ok = ok && good;
                return v;
            };
            QCOMPARE(num("k"), double(k));
            QCOMPARE(num("t"), double(k));
            QCOMPARE(num("y_ref"), ((k > 0 && k <= 50) || (k > 100 && k <= 150)) ? 1.0 : -1.0);
            QCOMPARE(num("y"), s.y);
            QCOMPARE(num("u"), s.u);
            QCOMPARE(num("e"), s.e);
            QCOMPARE(num("lambda"), s.lambda);
            QCOMPARE(num("sigma_hat"), s.sigmaHat);
            QCOMPARE(num("zeta_hat"), s.zetaHat);
            QCOMPARE(num("chi"), s.chi);
            QCOMPARE(num("s"), s.s);
            QCOMPARE(num("b1"), s.theta[0]);
            QCOMPARE(num("a2"), s.theta[3]);
            QCOMPARE(num("p0"), s.p[0]);
            QCOMPARE(num("q0"), s.q[0]);
            QCOMPARE(num("q1"), -num("q0")); // Q = q0 (1 - z^-1)
            QVERIFY(std::abs(num("R") - (num("p0") + num("p1") + num("p2"))) < 1e-12);
            QVERIFY(ok);
            QVERIFY(num("lambda") >= 0.0 && num("lambda") <= 1.0); // eq. 14
            QVERIFY(num("chi") == 0.0 || num("chi") == 1.0);
            QCOMPARE(t.rows[k][t.column("flags")], QString()); // nothing held or clamped here
        }

        // Metrics JSON agrees with the CSV.
        QFile mf(metrics);
        QVERIFY(mf.open(QIODevice::ReadOnly));
        const QJsonObject m = QJsonDocument::fromJson(mf.readAll()).object();
        double sumSq = 0.0;
        for (int k = 0; k < 201; ++k)
            sumSq += std::pow(t.number(k, "y") - t.number(k, "y_ref"), 2);
        QVERIFY(std::abs(m.value("rmse").toDouble() - std::sqrt(sumSq / 201)) < 1e-12);
        QCOMPARE(m.value("samples").toInt(), 201);
    }

    void flagsColumnShowsClamping()
    {
        const QString csv = m_dir.filePath("clamped.csv");
        const Result r = tuner({"run", "--csv", csv, "--set", "controller.u_min=-0.5", "--set",
                                "controller.u_max=0.5"});
        QCOMPARE(r.code, 0);
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY(t.error.isEmpty());
        int clamped = 0;
        for (int k = 0; k < t.rows.size(); ++k) {
            const double u = t.number(k, "u");
            QVERIFY(u >= -0.5 && u <= 0.5);
            if (t.rows[k][t.column("flags")].split('|').contains("clamped"))
                ++clamped;
        }
        QVERIFY(clamped > 0);
    }

    // The engine's slew-rate limit is a preset key (safety.slew_rate): |du| per
    // sample stays within rate * Ts, flagged rate_limited; a negative rate exits 2.
    void slewRateFromThePreset()
    {
        const QString csv = m_dir.filePath("slew.csv");
        const Result r = tuner({"run", "--csv", csv, "--set", "safety.slew_rate=0.05"});
        QCOMPARE(r.code, 0);
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY(t.error.isEmpty());
        int limited = 0;
        for (int k = 1; k < t.rows.size(); ++k) {
            QVERIFY2(std::abs(t.number(k, "u") - t.number(k - 1, "u")) <= 0.05 + 1e-12,
                     qPrintable(QString::number(k)));
            limited += t.rows[k][t.column("flags")].split('|').contains("rate_limited");
        }
        QVERIFY(limited > 0);
        const Result bad = tuner({"run", "--set", "safety.slew_rate=-1"});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("safety.slew_rate = -1 is invalid"), qPrintable(bad.err));
    }

    void metricsToStdoutAndPlot()
    {
        const QString png = m_dir.filePath("run.png");
        const Result r = tuner({"run", "--metrics", "-", "--plot", png});
        QCOMPARE(r.code, 0);
        const QJsonObject m = QJsonDocument::fromJson(r.out.toUtf8()).object();
        for (const char *key :
             {"rmse", "mad", "iae", "max_overshoot_pct", "settling_time", "total_variation_u"})
            QVERIFY2(m.contains(key), key);
        QImage image(png);
        QVERIFY(!image.isNull());
        QCOMPARE(image.width(), 1400);
        // Not blank: the curves put many distinct colours on the page.
        QSet<QRgb> colours;
        for (int y = 0; y < image.height(); y += 3)
            for (int x = 0; x < image.width(); x += 3)
                colours.insert(image.pixel(x, y));
        QVERIFY(colours.size() > 20);
    }

    void durationAndSteps()
    {
        const QString csv = m_dir.filePath("short.csv");
        QCOMPARE(tuner({"run", "--csv", csv, "--set", "scenario.steps=20"}).code, 0);
        QCOMPARE(test::readCsvFile(csv).rows.size(), 21);
        const Result both = tuner({"run", "--set", "scenario.duration_s=5"});
        QCOMPARE(both.code, 2); // the preset already has steps
        QVERIFY(both.err.contains("scenario.steps") && both.err.contains("scenario.duration_s"));
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "tst_cli.moc"
