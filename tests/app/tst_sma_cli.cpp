// The SMA commands as scripts use them: `identify` and `compare` run as the real binary in a
// QProcess; their JSON, markdown tables, CSVs and PNGs read back by real parsers (QJsonDocument,
// tests/common/csv_reader.h, QImage) and checked against what they must mean.
#include "../common/csv_reader.h"
#include "../common/tuner_process.h"
#include "app/compare.h"
#include "app/identify.h"

#include <QDir>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRandomGenerator>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace riasmc;

namespace {

using Result = test::ProcessResult;

Result tuner(const QStringList &args)
{
    return test::runTuner(args, 120000);
}

QJsonObject json(const QString &text)
{
    QJsonParseError e{};
    const QJsonDocument d = QJsonDocument::fromJson(text.toUtf8(), &e);
    return e.error == QJsonParseError::NoError ? d.object() : QJsonObject();
}

std::vector<double> numbers(const QJsonValue &v)
{
    std::vector<double> out;
    for (const QJsonValue &x : v.toArray())
        out.push_back(x.toDouble(NAN));
    return out;
}

bool writeFile(const QString &path, const QByteArray &bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size();
}

/// Data of y(k) = -a1 y(k-1) - a2 y(k-2) + b1 u(k-1) + b2 u(k-2) + w(k), u a random +-1
/// sequence held for a few samples, w white Gaussian (std noiseStd), as "current,position".
QByteArray arxCsv(const std::vector<double> &theta, int n, double noiseStd, quint32 seed)
{
    QRandomGenerator rng(seed);
    std::vector<double> u(n), y(n, 0.0);
    double level = 1.0;
    for (int k = 0; k < n; ++k) {
        if (k % 3 == 0)
            level = rng.bounded(2) ? 1.0 : -1.0;
        u[k] = level;
    }
    for (int k = 2; k < n; ++k) {
        // Box-Muller: Gaussian from two uniforms.
        const double g = std::sqrt(-2.0 * std::log(1.0 - rng.generateDouble())) *
                         std::cos(2.0 * M_PI * rng.generateDouble());
        y[k] = theta[0] * u[k - 1] + theta[1] * u[k - 2] - theta[2] * y[k - 1] -
               theta[3] * y[k - 2] + noiseStd * g;
    }
    QByteArray text = "# a known ARX model\ntime,current,position\n";
    for (int k = 0; k < n; ++k)
        text += QByteArray::number(k) + ',' + QByteArray::number(u[k], 'g', 17) + ',' +
                QByteArray::number(y[k], 'g', 17) + '\n';
    return text;
}

} // namespace

class TestSmaCli : public QObject
{
    Q_OBJECT
    QTemporaryDir m_dir;

private slots:
    void identifyRecoversAKnownArxModel_data()
    {
        QTest::addColumn<double>("noiseStd");
        QTest::addColumn<double>("tolerance");
        // Noise-free: the data are the model, so both estimators are exact up to the
        // conditioning of the regression (17-digit CSV): 1e-8.
        QTest::newRow("noise-free") << 0.0 << 1e-8;
        // White equation noise, std 0.01, 5000 samples: LS is consistent for ARX, and the
        // standard error of each coefficient is about std / sqrt(N var(phi)) <= 2e-4 here;
        // 2e-3 is 10 standard errors, so a wrong estimator cannot pass by luck.
        QTest::newRow("noise 0.01") << 0.01 << 2e-3;
    }
    void identifyRecoversAKnownArxModel()
    {
        QFETCH(double, noiseStd);
        QFETCH(double, tolerance);
        // A = 1 - 1.5 z^-1 + 0.7 z^-2 (poles 0.75 +- 0.37i, |p| = sqrt(0.7)), B = 1 + 0.5 z^-1.
        const std::vector<double> truth = {1.0, 0.5, -1.5, 0.7};
        const QString csv = m_dir.filePath(QStringLiteral("arx-%1.csv").arg(noiseStd));
        QVERIFY(writeFile(csv, arxCsv(truth, 5000, noiseStd, 11)));
        for (const QString &method : {QStringLiteral("rls"), QStringLiteral("ls")}) {
            const Result r = tuner({"identify", csv, "--na", "2", "--nb", "2", "--method", method,
                                    "--u", "current", "--y", "position"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            const QJsonObject j = json(r.out);
            QCOMPARE(j.value("method").toString(), method);
            QCOMPARE(j.value("na").toInt(), 2);
            QCOMPARE(j.value("samples").toInt(), 5000);
            const std::vector<double> theta = numbers(j.value("theta0"));
            QCOMPARE(int(theta.size()), 4);
            for (int i = 0; i < 4; ++i)
                QVERIFY2(std::abs(theta[i] - truth[i]) < tolerance,
                         qPrintable(QStringLiteral("%1 theta[%2] = %3, true %4")
                                        .arg(method)
                                        .arg(i)
                                        .arg(theta[i], 0, 'g', 12)
                                        .arg(truth[i])));
            // theta0 is the chosen estimator's.
            QCOMPARE(
                numbers(j.value("estimators").toObject().value(method).toObject().value("theta")),
                theta);
            const QJsonObject fit = j.value("fit").toObject();
            // The one-step error of the right model is the noise itself.
            const double rmse = fit.value("one_step_rmse").toDouble(NAN);
            if (noiseStd == 0.0)
                QVERIFY(rmse < 1e-9);
            else
                QVERIFY2(std::abs(rmse / noiseStd - 1.0) < 0.05, qPrintable(QString::number(rmse)));
            QVERIFY(fit.value("simulation_rmse").toDouble(NAN) >= rmse * 0.99);
            const QJsonArray poles = fit.value("poles").toArray();
            QCOMPARE(poles.size(), 2);
            for (const QJsonValue &p : poles)
                QVERIFY(std::abs(p.toObject().value("abs").toDouble() - std::sqrt(0.7)) <
                        10 * tolerance);
            const QJsonArray zeros = fit.value("zeros").toArray();
            QCOMPARE(zeros.size(), 1);
            QVERIFY(std::abs(zeros[0].toObject().value("re").toDouble() + 0.5) < 10 * tolerance);
        }
    }

    void malformedCsvExits2NamingLineAndColumn_data()
    {
        QTest::addColumn<QByteArray>("text");
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QStringList>("mustContain");
        QTest::newRow("empty file")
            << QByteArray() << QStringList() << QStringList{"line 1", "column 1", "empty"};
        QTest::newRow("missing column in the header")
            << QByteArray("# recorded\nk,u,pos\n0,0.1,0.2\n") << QStringList()
            << QStringList{"line 2", "no column named 'y'", "k, u, pos"};
        QTest::newRow("missing column in a row")
            << QByteArray("k,u,y\n0,0.1,0.2\n1,0.3\n") << QStringList()
            << QStringList{"line 3", "column 3", "missing column y"};
        QTest::newRow("text in a number")
            << QByteArray("u,y\n0.1,0.2\n0.2,0.3\n0.3,abc\n") << QStringList()
            << QStringList{"line 4", "column 2", "'abc' is not a number"};
        QTest::newRow("text in a chosen column")
            << QByteArray("t,current,pos\n0,0.1,0.2\n1,0.1x,0.2\n")
            << QStringList{"--u", "current", "--y", "pos"}
            << QStringList{"line 3", "column 2", "'0.1x'"};
        QTest::newRow("no header, a name")
            << QByteArray("0.1,0.2\n0.3,0.4\n") << QStringList{"--u", "current"}
            << QStringList{"line 1", "column number"};
        // A row with an extra field is refused, naming line and column (it was read silently).
        QTest::newRow("extra field")
            << QByteArray("k,u,y\n0,0.1,0.2\n1,0.3,0.4,0.5\n") << QStringList()
            << QStringList{"line 3", "column 4", "an extra field"};
        QTest::newRow("no header")
            << QByteArray("0.1,0.2\n0.3,0.4\n0.5,0.6\n") << QStringList()
            << QStringList{"line 1", "the first line is data", "--u 1 --y 2"};
        QByteArray tiny = "u,y\n";
        for (int k = 0; k < 60; ++k)
            tiny += QByteArray::number((k * 7 % 5) * 1e-300) + ',' +
                    QByteArray::number(((k * 3 % 7) + 1) * 1e-300) + '\n';
        QTest::newRow("degenerate scale")
            << tiny << QStringList() << QStringList{"every u is below 1e-150", "other units"};
    }

    void identifyRefusesFilesThatAreNotCsv()
    {
        // A directory was "the file is empty"; /dev/zero grew to 1.35 GB: both refused at
        // once (only regular files are read; a line's memory is bounded at 1 MiB).
        Result r = tuner({"identify", m_dir.path()});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("is a directory"), qPrintable(r.err));
        r = tuner({"identify", "/dev/zero"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("/dev/zero: is not a regular file"), qPrintable(r.err));
    }
    void malformedCsvExits2NamingLineAndColumn()
    {
        QFETCH(QByteArray, text);
        QFETCH(QStringList, args);
        QFETCH(QStringList, mustContain);
        const QString path = m_dir.filePath(
            QStringLiteral("bad-%1.csv").arg(QTest::currentDataTag()).replace(' ', '-'));
        QVERIFY(writeFile(path, text));
        const Result r = tuner(QStringList{"identify", path} + args);
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.isEmpty()); // no half report
        QVERIFY2(r.err.contains(path), qPrintable(r.err));
        for (const QString &part : mustContain)
            QVERIFY2(r.err.contains(part), qPrintable(r.err + " lacks " + part));
    }

    void identifyRefusesBadOptions_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QStringList>("mustContain");
        QTest::newRow("na 7") << QStringList{"--generate", "--na", "7"}
                              << QStringList{"--na", "7", "1..6"};
        QTest::newRow("method") << QStringList{"--generate", "--method", "ml"}
                                << QStringList{"--method", "ml", "rls or ls"};
        QTest::newRow("amplitude") << QStringList{"--generate", "--amplitude", "0.5"}
                                   << QStringList{"--amplitude", "0.5", "[0, "};
        QTest::newRow("bias + default amplitude")
            << QStringList{"--generate", "--bias", "0.39"}
            << QStringList{"--bias", "0.39", "--amplitude", "0.02", "0.4 A"};
        QTest::newRow("switch period") << QStringList{"--generate", "--switch-period", "0.001"}
                                       << QStringList{"--switch-period", "0.001", "0.005"};
        QTest::newRow("bias") << QStringList{"--generate", "--bias", "-1"}
                              << QStringList{"--bias", "-1", "[0, 0.4]"};
        QTest::newRow("neither file nor generate")
            << QStringList{} << QStringList{"FILE.csv", "--generate"};
        QTest::newRow("both") << QStringList{"x.csv", "--generate"}
                              << QStringList{"FILE.csv", "--generate"};
        QTest::newRow("not an SMA plant") << QStringList{"--generate", "--preset", "paper-section5"}
                                          << QStringList{"plant.type", "sma"};
        QTest::newRow("write-presets alone")
            << QStringList{"x.csv", "--write-presets", "dir"} << QStringList{"--generate"};
    }
    void identifyRefusesBadOptions()
    {
        QFETCH(QStringList, args);
        QFETCH(QStringList, mustContain);
        const Result r = tuner(QStringList{"identify"} + args);
        QCOMPARE(r.code, 2);
        for (const QString &part : mustContain)
            QVERIFY2(r.err.contains(part), qPrintable(r.err + " lacks " + part));
    }

    void generateExcitesTheSimulatedRig()
    {
        const QString csv = m_dir.filePath("prbs.csv");
        const Result r = tuner({"identify", "--generate", "--preset", "sma-setpoint-500g",
                                "--duration", "30", "--csv", csv});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QJsonObject j = json(r.out);
        const QJsonObject source = j.value("source").toObject();
        QCOMPARE(source.value("type").toString(), QStringLiteral("generated"));
        QCOMPARE(source.value("load_kg").toDouble(), 0.5);
        QCOMPARE(j.value("samples").toInt(), 6000); // 30 s at 200 Hz
        const std::vector<double> theta = numbers(j.value("theta0"));
        QCOMPARE(int(theta.size()), 4);
        // A wire heated by a current: a lag near an integrator (one pole close to, but inside,
        // the unit circle) and a positive static gain (more current, more contraction), a few
        // cm per A (the stroke is 13.6 mm over about 0.3 A).
        const QJsonObject fit = j.value("fit").toObject();
        double slowest = 0;
        for (const QJsonValue &p : fit.value("poles").toArray())
            slowest = std::max(slowest, p.toObject().value("abs").toDouble());
        QVERIFY2(slowest > 0.99 && slowest < 1.0, qPrintable(QString::number(slowest, 'g', 10)));
        const double gain = fit.value("static_gain").toDouble();
        QVERIFY2(gain > 0.01 && gain < 0.1, qPrintable(QString::number(gain)));

        // The CSV: the column names on line 1 (pandas' default read failed on five '#' lines),
        // the metadata and units in NAME.meta.json, as a run's.
        QFile file(csv);
        QVERIFY(file.open(QIODevice::ReadOnly));
        QCOMPARE(file.readLine(), QByteArray("k,t,u,y\n"));
        file.close();
        const Result pandas = test::runProgram(
            "/usr/bin/python3",
            {"-c", "import pandas, sys; d = pandas.read_csv(sys.argv[1]); print(len(d), list(d))",
             csv});
        QVERIFY2(pandas.code == 0, qPrintable(pandas.err));
        QCOMPARE(pandas.out.trimmed(), QStringLiteral("6000 ['k', 't', 'u', 'y']"));
        QFile sidecar(m_dir.filePath("prbs.meta.json"));
        QVERIFY(sidecar.open(QIODevice::ReadOnly));
        const QJsonObject meta = QJsonDocument::fromJson(sidecar.readAll()).object();
        QCOMPARE(meta.value("units").toObject().value("u").toString(), QStringLiteral("A"));
        QCOMPARE(meta.value("preset").toString(), QStringLiteral("sma-setpoint-500g"));
        // The PRBS current around the bias, and the same theta when identified back.
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 6000);
        int low = 0, high = 0;
        for (int k = 0; k < t.rows.size(); ++k) {
            const double u = t.number(k, "u");
            low += std::abs(u - 0.32) < 1e-12;
            high += std::abs(u - 0.36) < 1e-12;
        }
        QCOMPARE(low + high, 6000); // bias 0.34 A +- 0.02 A, nothing else
        QVERIFY(low > 2000 && high > 2000);
        const Result back = tuner({"identify", csv});
        QVERIFY2(back.code == 0, qPrintable(back.err));
        QCOMPARE(numbers(json(back.out).value("theta0")), theta);
    }

    void writePresetsRewritesTheta0Only()
    {
        // Two presets in a scratch folder, theta0 spoiled: the command puts back what a
        // generated identification on each preset's own plant gives, and nothing else moves.
        QDir dir(m_dir.filePath("presets"));
        QVERIFY(dir.mkpath("."));
        QMap<QString, QString> before;
        for (const QString &name :
             {QStringLiteral("sma-setpoint-700g.json"), QStringLiteral("sma-load-200g.json")}) {
            QFile f(QStringLiteral(RIASMC_SOURCE_DIR "/resources/presets/") + name);
            QVERIFY(f.open(QIODevice::ReadOnly));
            QString text = QString::fromUtf8(f.readAll());
            QString why;
            QVERIFY2(app::replacePresetTheta0(text, {0.0, 0.0, 0.0, 0.0}, &why), qPrintable(why));
            QVERIFY(writeFile(dir.filePath(name), text.toUtf8()));
            before[name] = text;
        }
        const Result r =
            tuner({"identify", "--generate", "--duration", "20", "--write-presets", dir.path()});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(json(r.out).value("presets").toArray().size(), 2);
        for (auto it = before.begin(); it != before.end(); ++it) {
            QFile f(dir.filePath(it.key()));
            QVERIFY(f.open(QIODevice::ReadOnly));
            const QString after = QString::fromUtf8(f.readAll());
            QJsonObject a = QJsonDocument::fromJson(after.toUtf8()).object();
            QJsonObject b = QJsonDocument::fromJson(it.value().toUtf8()).object();
            const std::vector<double> theta =
                numbers(a.value("controller").toObject().value("theta0"));
            QCOMPARE(int(theta.size()), 4);
            QVERIFY(theta != std::vector<double>(4, 0.0));
            // The same identification, run alone on this preset's plant.
            const Result alone = tuner(
                {"identify", "--generate", "--duration", "20", "--preset", dir.filePath(it.key())});
            QVERIFY2(alone.code == 0, qPrintable(alone.err));
            const std::vector<double> expected = numbers(json(alone.out).value("theta0"));
            for (int i = 0; i < 4; ++i) // written with 6 significant digits
                QVERIFY(std::abs(theta[i] - expected[i]) <= 1e-5 * std::abs(expected[i]));
            // Everything but theta0 as it was, key by key and line by line.
            QJsonObject ca = a.value("controller").toObject(),
                        cb = b.value("controller").toObject();
            ca.remove("theta0");
            cb.remove("theta0");
            a.insert("controller", ca);
            b.insert("controller", cb);
            QCOMPARE(a, b);
            QStringList la = after.split('\n'), lb = it.value().split('\n');
            QCOMPARE(la.size(), lb.size()); // the array keeps its one-value-a-line layout
            int changed = 0;
            for (int i = 0; i < la.size(); ++i)
                changed += la[i] != lb[i];
            QVERIFY(changed >= 1 && changed <= 4);
        }
    }

    void builtinPresetsCarryTheRegeneratedTheta0()
    {
        // The presets in the tree are what the documented command gives today (so the table of
        // docs/sma-results.md is reproducible): identify --generate on each preset's plant.
        for (const QString &name :
             {QStringLiteral("sma-setpoint-500g"), QStringLiteral("sma-setpoint-700g")}) {
            const QString path = QStringLiteral(RIASMC_SOURCE_DIR "/resources/presets/") + name +
                                 QStringLiteral(".json");
            QFile f(path);
            QVERIFY(f.open(QIODevice::ReadOnly));
            const std::vector<double> stored = numbers(QJsonDocument::fromJson(f.readAll())
                                                           .object()
                                                           .value("controller")
                                                           .toObject()
                                                           .value("theta0"));
            const Result r = tuner({"identify", "--generate", "--preset", path});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            const std::vector<double> fresh = numbers(json(r.out).value("theta0"));
            QCOMPARE(stored.size(), fresh.size());
            for (size_t i = 0; i < fresh.size(); ++i)
                QVERIFY2(std::abs(stored[i] - fresh[i]) <= 1e-5 * std::abs(fresh[i]),
                         qPrintable(name + QStringLiteral(": run `riasmc-tuner identify "
                                                          "--generate --write-presets "
                                                          "resources/presets`")));
        }
    }

    void replaceTheta0KeepsInlineLayoutAndRefusesAmbiguity()
    {
        QString text = "{\"controller\": {\"theta0\": [1, 2], \"na\": 1, \"nb\": 1}}";
        QString why;
        QVERIFY(app::replacePresetTheta0(text, {0.25, -0.5}, &why));
        QCOMPARE(text,
                 QString("{\"controller\": {\"theta0\": [0.25, -0.5], \"na\": 1, \"nb\": 1}}"));
        QString twice = "{\"controller\": {\"theta0\": [1]}, \"x\": {\"theta0\": [2]}}";
        QVERIFY(!app::replacePresetTheta0(twice, {0.0}, &why));
        QVERIFY(why.contains("several"));
        QString none = "{\"controller\": {}}";
        QVERIFY(!app::replacePresetTheta0(none, {0.0}, &why));
    }

    void generatedSectionKeepsTheHandWrittenText()
    {
        const QString page = m_dir.filePath("page.md");
        QString error;
        QVERIFY(app::writeGeneratedSection(page, "table 1\n", &error)); // a new page
        QVERIFY(app::writeGeneratedSection(page, "table 2\n", &error)); // replaced, not added
        QFile f(page);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QString text = QString::fromUtf8(f.readAll());
        QCOMPARE(text.count(app::kGeneratedBegin), 1);
        QVERIFY(text.contains("table 2") && !text.contains("table 1"));
        f.close();
        // A lone marker: nothing written, the page as it was.
        const QByteArray broken = QByteArray("# Notes\n") + app::kGeneratedBegin + "\nmine\n";
        QVERIFY(writeFile(page, broken));
        QVERIFY(!app::writeGeneratedSection(page, "table 3\n", &error));
        QVERIFY2(error.contains(page) && error.contains("without the other"), qPrintable(error));
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), broken);
    }

    void compareTableAndPlot()
    {
        const QString png = m_dir.filePath("compare.png");
        const Result r = tuner({"compare", "--preset", "sma-force-pulses", "--controllers",
                                "riasmc-fixed,flc", "--plot", png});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // A markdown table: header, separator, one row per controller, every metric a number.
        const QStringList lines = r.out.split('\n', Qt::SkipEmptyParts);
        QCOMPARE(lines.size(), 4);
        const QStringList header = lines[0].split('|');
        QVERIFY(lines[0].contains("RMSE [mm]") && lines[0].contains("TV(u) [A]") &&
                lines[0].contains("peak error [mm]"));
        QVERIFY(lines[1].startsWith("|---"));
        const QStringList expected = {"riasmc-fixed", "flc"};
        for (int i = 0; i < 2; ++i) {
            const QStringList cells = lines[2 + i].split('|');
            QCOMPARE(cells.size(), header.size());
            QCOMPARE(cells[1].trimmed(), QStringLiteral("sma-force-pulses"));
            QCOMPARE(cells[2].trimmed(), expected[i]);
            bool ok = false;
            const double rmse = cells[3].trimmed().toDouble(&ok);
            QVERIFY(ok && rmse > 0.0 && rmse < 13.6); // mm, within the stroke
            const double mad = cells[4].trimmed().toDouble(&ok);
            QVERIFY(ok && mad > 0.0 && mad <= rmse); // mean |e| <= sqrt(mean e^2)
            const double peak = cells[6].trimmed().toDouble(&ok);
            QVERIFY(ok && peak >= rmse); // max |e| >= sqrt(mean e^2)
            // riasmc-fixed is at 5 mm by 8 s, where the metrics start: a regulation window, no
            // step, so no overshoot or settling time to report.
            if (i == 0)
                QCOMPARE(cells[7].trimmed(), QStringLiteral("—"));
            QCOMPARE(cells[11].trimmed(), QStringLiteral("0")); // no non-finite sample
        }
        QImage image(png);
        QVERIFY(!image.isNull());
        QCOMPARE(image.width(), 1400);
        QCOMPARE(image.height(), app::comparisonPlotHeight(2));
        QSet<QRgb> colours;
        for (int y = 0; y < image.height(); y += 3)
            for (int x = 0; x < image.width(); x += 3)
                colours.insert(image.pixel(x, y));
        QVERIFY(colours.size() > 20);
        // Both controllers' colours are on the page (their curves were drawn, not only the
        // legend): pixels close to the palette colour (antialiasing blends the edges).
        const QColor palette[2] = {QColor(31, 119, 180), QColor(255, 127, 14)};
        for (const QColor &c : palette) {
            int hits = 0;
            for (int y = 0; y < image.height(); ++y)
                for (int x = 0; x < image.width(); ++x) {
                    const QColor p = image.pixelColor(x, y);
                    hits += std::abs(p.red() - c.red()) + std::abs(p.green() - c.green()) +
                                std::abs(p.blue() - c.blue()) <
                            40;
                }
            QVERIFY2(hits > 1000, qPrintable(c.name() + QStringLiteral(": %1").arg(hits)));
        }
    }

    void compareRefusesBadUsage_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QStringList>("mustContain");
        QTest::newRow("unknown controller")
            << QStringList{"--preset", "sma-load-200g", "--controllers", "riasmc,lqr"}
            << QStringList{"lqr", "riasmc-fixed", "flc", "pid"};
        QTest::newRow("twice") << QStringList{"--preset", "sma-load-200g", "--controllers",
                                              "flc,flc"}
                               << QStringList{"flc", "twice"};
        QTest::newRow("plot with all")
            << QStringList{"--all", "--plot", "x.png"} << QStringList{"--plot", "--out-dir"};
        QTest::newRow("no scenario") << QStringList{} << QStringList{"--preset", "--all"};
        QTest::newRow("bad set") << QStringList{"--preset", "sma-load-200g", "--set",
                                                "controller.epsilon=3"}
                                 << QStringList{"controller.epsilon", "3"};
        QTest::newRow("unknown preset")
            << QStringList{"--preset", "sma-nope"} << QStringList{"sma-nope", "sma-load-200g"};
    }
    void compareRefusesBadUsage()
    {
        QFETCH(QStringList, args);
        QFETCH(QStringList, mustContain);
        const Result r = tuner(QStringList{"compare"} + args);
        QCOMPARE(r.code, 2);
        QVERIFY(r.out.isEmpty()); // nothing run
        for (const QString &part : mustContain)
            QVERIFY2(r.err.contains(part), qPrintable(r.err + " lacks " + part));
    }

    void everyControllerRespectsTheLimitsInEveryScenario()
    {
        // Every sma-* scenario with every controller, recorded; the CSVs read back. The doc's
        // generated section is rewritten in place, the hand-written text around it kept.
        const QString csvDir = m_dir.filePath("all-csv");
        const QString doc = m_dir.filePath("results.md");
        QVERIFY(writeFile(doc, QByteArray("# Results\n\nHand-written intro.\n\n") +
                                   app::kGeneratedBegin + "\nstale\n" + app::kGeneratedEnd +
                                   "\n\nHand-written analysis.\n"));
        const Result r = tuner({"compare", "--all", "--controllers", "riasmc,riasmc-fixed,flc,pid",
                                "--csv-dir", csvDir, "--doc", doc});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QStringList scenarios = {"sma-setpoint-500g", "sma-setpoint-700g", "sma-load-200g",
                                       "sma-load-500g",     "sma-force-pulses",  "sma-stochastic"};
        const QStringList controllers = {"riasmc", "riasmc-fixed", "flc", "pid"};
        QCOMPARE(r.out.count('\n'), 2 + scenarios.size() * controllers.size());
        for (const QString &s : scenarios)
            for (const QString &c : controllers) {
                const QString tag = s + '/' + c;
                const test::CsvTable t =
                    test::readCsvFile(QDir(csvDir).filePath(s + '-' + c + ".csv"));
                QVERIFY2(t.error.isEmpty(), qPrintable(tag + ": " + t.error));
                QVERIFY2(t.rows.size() >= 40 * 200, qPrintable(tag)); // >= 40 s at 200 Hz
                QCOMPARE(t.meta.value("controller").toString(), c);
                for (int k = 0; k < t.rows.size(); ++k) {
                    bool okU = false, okY = false;
                    const double u = t.number(k, "u", &okU), y = t.number(k, "y", &okY);
                    QVERIFY2(okU && okY && std::isfinite(u) && std::isfinite(y),
                             qPrintable(tag + QStringLiteral(": row %1 not finite").arg(k)));
                    QVERIFY2(u >= 0.0 && u <= 0.4,
                             qPrintable(tag + QStringLiteral(": u = %1 at row %2").arg(u).arg(k)));
                }
                QVERIFY2(r.out.contains("| " + s + " | " + c + " |"), qPrintable(tag));
            }
        QFile f(doc);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QString page = QString::fromUtf8(f.readAll());
        QVERIFY(page.startsWith("# Results\n\nHand-written intro.\n\n"));
        QVERIFY(page.endsWith("\n\nHand-written analysis.\n"));
        QVERIFY(!page.contains("stale"));
        QVERIFY(page.contains(r.out)); // the table printed is the table written
        QVERIFY(page.contains("riasmc-tuner compare --all"));
    }
};

QTEST_GUILESS_MAIN(TestSmaCli)
#include "tst_sma_cli.moc"
