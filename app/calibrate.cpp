#include "app/calibrate.h"

#include "app/cli_options.h"
#include "app/commands.h"
#include "app/config_error.h"
#include "app/output_paths.h"
#include "app/plot_common.h"
#include "app/run_config.h"

#include "core/csv_reader.h"
#include "core/sample.h"

#include <nlopt.hpp>

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QTextStream>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <thread>

namespace riasmc::app {

namespace {

std::atomic<bool> g_calibStop{false};

extern "C" void onCalibrateSignal(int)
{
    g_calibStop.store(true);
}

[[noreturn]] void refuse(const QString &message)
{
    throw ConfigError{message};
}

int intOpt(const CommandOptions &p, const QString &name, int fallback, int lo, int hi)
{
    if (!p.isSet(name))
        return fallback;
    bool ok = false;
    const int v = p.value(name).toInt(&ok);
    if (!ok || v < lo || v > hi)
        refuse(QStringLiteral("calibrate: --") + name + QLatin1Char(' ') + p.value(name) +
               QStringLiteral(" is invalid: valid is an integer %1 .. %2").arg(lo).arg(hi));
    return v;
}

/// NLopt's BOBYQA on the unit box (the parameters scaled over their bounds).
double bobyqa(const std::function<double(const std::vector<double> &)> &f, std::vector<double> &x,
              int maxEval, const std::atomic<bool> *stop)
{
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(x.size()));
    opt.set_lower_bounds(std::vector<double>(x.size(), 0.0));
    opt.set_upper_bounds(std::vector<double>(x.size(), 1.0));
    opt.set_maxeval(maxEval);
    opt.set_xtol_rel(1e-6);
    opt.set_ftol_rel(1e-9);
    opt.set_initial_step(std::vector<double>(x.size(), 0.05));
    struct Context
    {
        const std::function<double(const std::vector<double> &)> *f;
        const std::atomic<bool> *stop;
        nlopt::opt *opt;
    } context{&f, stop, &opt};
    opt.set_min_objective(
        [](const std::vector<double> &z, std::vector<double> &, void *data) {
            auto *c = static_cast<Context *>(data);
            if (c->stop && c->stop->load())
                c->opt->force_stop();
            return (*c->f)(z);
        },
        &context);
    double value = 0.0;
    try {
        opt.optimize(x, value);
    } catch (const std::exception &) {
        // A round-off limit or a forced stop: x holds the best point so far.
        value = f(x);
    }
    return value;
}

QString num(double v, int digits = 6)
{
    return QString::number(v, 'g', digits);
}

QJsonObject calibrationJson(const SmaCalibResult &r, const QStringList &files)
{
    QJsonObject estimates;
    for (const SmaCalibEstimate &e : r.estimates) {
        QJsonObject o;
        o.insert(QStringLiteral("value"), e.value);
        o.insert(QStringLiteral("identifiable"), e.identifiable);
        if (e.identifiable) {
            o.insert(QStringLiteral("std_error"), e.stdError);
            o.insert(QStringLiteral("ci95"), QJsonArray{e.ci95Lo, e.ci95Hi});
        } else {
            o.insert(QStringLiteral("why"), QString::fromStdString(e.why));
        }
        estimates.insert(QStringLiteral("plant.") + QString::fromStdString(e.key), o);
    }
    double mean = 0.0, var = 0.0;
    for (const SmaFitFigures &f : r.fit) {
        mean += f.residualMean / static_cast<double>(r.fit.size());
        var += f.residualStd * f.residualStd / static_cast<double>(r.fit.size());
    }
    QJsonObject c;
    c.insert(QStringLiteral("recordings"), QJsonArray::fromStringList(files));
    c.insert(QStringLiteral("residual_std_m"), std::sqrt(var));
    c.insert(QStringLiteral("residual_mean_m"), mean);
    c.insert(QStringLiteral("interval_method"),
             QStringLiteral("Fisher information with block (2 s) sandwich correction"));
    c.insert(QStringLiteral("estimates"), estimates);
    return c;
}

/// Measured and simulated y with the residual, as a PNG.
bool fitPlot(const SmaRecording &rec, const SmaParams &calibrated, const SmaParams &base,
             double restSeconds, const QString &path, QString *error)
{
    std::vector<double> ySim, yBase;
    smaFitFigures(calibrated, rec, restSeconds, &ySim);
    smaFitFigures(base, rec, restSeconds, &yBase);
    std::vector<Sample> samples(rec.y.size());
    for (std::size_t k = 0; k < rec.y.size(); ++k) {
        Sample &s = samples[k];
        s.k = static_cast<long>(k);
        s.t = static_cast<double>(k) * rec.samplePeriod;
        s.y = rec.y[k] * 1e3;
        s.yRef = (k < ySim.size() ? ySim[k] : kNaN) * 1e3;
        s.s = (k < yBase.size() ? yBase[k] : kNaN) * 1e3;
        s.e = (rec.y[k] - (k < ySim.size() ? ySim[k] : kNaN)) * 1e6;
        s.u = rec.u[k];
    }
    const auto &pal = plotPalette();
    std::vector<PlotPanel> panels(3);
    panels[0].title = QStringLiteral("measured y and the free-run simulation");
    panels[0].yLabel = QStringLiteral("y [mm]");
    panels[0].series = {
        {QStringLiteral("measured"), pal[0], [](const Sample &s) { return s.y; }},
        {QStringLiteral("calibrated model"), pal[1], [](const Sample &s) { return s.yRef; }},
        {QStringLiteral("uncalibrated defaults"), pal[7], [](const Sample &s) { return s.s; },
         true}};
    panels[0].weight = 2.0;
    panels[1].title = QStringLiteral("residual y - y_sim (calibrated)");
    panels[1].yLabel = QStringLiteral("residual [um]");
    panels[1].series = {{QStringLiteral("residual"), pal[3], [](const Sample &s) { return s.e; }}};
    panels[2].title = QStringLiteral("recorded current");
    panels[2].yLabel = QStringLiteral("u [A]");
    panels[2].series = {{QStringLiteral("u"), pal[2], [](const Sample &s) { return s.u; }}};
    const double t1 = samples.empty() ? 1.0 : samples.back().t;
    return renderPlotPanels(panels, samples, 0.0, t1,
                            QStringLiteral("calibrate: ") + QString::fromStdString(rec.name),
                            QStringLiteral("s"), 1400, 1000, path, error);
}

QString figuresRow(const SmaFitFigures &f, const SmaFitFigures &b, const QString &role)
{
    return QStringLiteral("| %1 | %2 | %3 | %4 | %5 | %6 | %7 |\n")
        .arg(QString::fromStdString(f.name), role, num(f.nrmse, 4), num(f.fitPercent, 4),
             num(f.rms * 1e6, 4), num(b.fitPercent, 4),
             f.fromRest ? QStringLiteral("rest (ambient)")
                        : QStringLiteral("estimated, %1 °C").arg(num(f.initialTemperature, 4)));
}

QString reportText(const SmaCalibResult &r, const std::vector<SmaRecording> &fitted,
                   const std::vector<SmaFitFigures> &valid,
                   const std::vector<SmaFitFigures> &validBase, double cpuSeconds)
{
    QString t;
    t += QStringLiteral("# Calibration report\n\n");
    t += QStringLiteral("Fitted to %1 recording(s) by free-run simulation error (the recorded u "
                        "in, the simulated y compared with the recorded one); NLopt BOBYQA from "
                        "seeded starts, then Levenberg-Marquardt; %2 simulations, %3 s of CPU.\n\n")
             .arg(fitted.size())
             .arg(r.evaluations)
             .arg(num(cpuSeconds, 3));
    t += QStringLiteral("## Fit per recording\n\nNRMSE = rms(y - y_sim) / std(y); fit % = 100 (1 - "
                        "NRMSE). `uncalibrated fit %`: the base preset's plant on the same "
                        "recording.\n\n| recording | role | NRMSE | fit % | rms residual [µm] | "
                        "uncalibrated fit % | initial state |\n|---|---|---|---|---|---|---|\n");
    for (std::size_t i = 0; i < r.fit.size(); ++i)
        t += figuresRow(r.fit[i], r.baseFit[i], QStringLiteral("fit"));
    for (std::size_t i = 0; i < valid.size(); ++i)
        t += figuresRow(valid[i], validBase[i], QStringLiteral("validation"));
    t += QStringLiteral("\nThe plots: `fit-N.png` (measured y, the calibrated and the uncalibrated "
                        "simulation, the residual, the current).\n\n");
    t += QStringLiteral("## Estimates\n\n95 % intervals: the inverse Fisher information at the "
                        "optimum with a sandwich correction over 2 s blocks of the residuals "
                        "(a quantised sensor's residuals are correlated while the wire rests); "
                        "value ± 1.96 standard errors.\n\n| parameter | estimate | 95 % interval | "
                        "started from | bounds | note |\n|---|---|---|---|---|---|\n");
    for (const SmaCalibEstimate &e : r.estimates) {
        const QString unit =
            e.unit.empty() ? QString() : QStringLiteral(" ") + QString::fromStdString(e.unit);
        QString note = e.identifiable ? QString()
                                      : QStringLiteral("**not identifiable**: ") +
                                            QString::fromStdString(e.why);
        if (e.atBound)
            note += (note.isEmpty() ? QString() : QStringLiteral("; ")) +
                    QStringLiteral("at a bound: widen it or check the recording");
        t += QStringLiteral("| plant.%1 (%2) | %3%4 | %5 | %6 | %7 .. %8 | %9 |\n")
                 .arg(QString::fromStdString(e.key), QString::fromStdString(e.name), num(e.value),
                      unit,
                      e.identifiable ? num(e.ci95Lo) + QStringLiteral(" .. ") + num(e.ci95Hi)
                                     : QStringLiteral("–"),
                      num(e.initial), num(e.lo), num(e.hi), note);
    }
    t += QStringLiteral("\n## Correlation of the estimates\n\n|  |");
    for (const SmaCalibEstimate &e : r.estimates)
        t += QStringLiteral(" %1 |").arg(QString::fromStdString(e.key));
    t += QStringLiteral("\n|---|");
    for (std::size_t i = 0; i < r.estimates.size(); ++i)
        t += QStringLiteral("---|");
    t += QLatin1Char('\n');
    for (std::size_t i = 0; i < r.estimates.size(); ++i) {
        t += QStringLiteral("| %1 |").arg(QString::fromStdString(r.estimates[i].key));
        for (std::size_t j = 0; j < r.estimates.size(); ++j)
            t += QStringLiteral(" %1 |").arg(QString::number(r.correlation[i][j], 'f', 2));
        t += QLatin1Char('\n');
    }
    t += QStringLiteral("\n## Residuals\n\nPooled residual std %1 µm over the fitted recordings. "
                        "`run --twin` compares the rig with the model against this figure.\n")
             .arg(num(r.residualStd * 1e6, 4));
    return t;
}

} // namespace

QString calibrateHelpText()
{
    return QStringLiteral(
        "Usage: riasmc-tuner calibrate RUN.csv [RUN.csv ...] [options]\n"
        "Fits the SMA plant's physical parameters to recordings of the rig (a run's CSV, or any\n"
        "CSV with u and y columns and optionally t) by free-run simulation error.\n\n"
        "  --fit KEY,KEY             the plant.* keys to fit (default: convection,\n"
        "                            resistance_per_m, austenite_start_c, austenite_finish_c,\n"
        "                            martensite_start_c, martensite_finish_c, load_kg,\n"
        "                            sensor_zero_m; also ambient_c, max_strain, damping_ratio,\n"
        "                            young_austenite, young_martensite)\n"
        "  --validate RUN.csv        a recording not used in the fit: its figures in the report\n"
        "                            (repeatable)\n"
        "  --preset BASE             the preset whose plant is the start and the held values\n"
        "                            (default sma-setpoint-500g)\n"
        "  --out PLANT.json          the calibrated preset (run, tune and the GUI take it)\n"
        "  --report DIR              DIR/report.md, DIR/fit-N.png, DIR/estimates.csv\n"
        "  --jobs N                  worker threads (default: the cores)\n"
        "  --seed N                  seed of the starting points (default 1)\n"
        "  --starts N                starting points: the base and N-1 draws (default 3)\n"
        "  --max-evaluations N       simulations per start (default 300)\n"
        "  --sample-period S         of files without a t column (default 0.005)\n\n"
        "Exit status: 0 done; 2 bad input (nothing fitted); 4 interrupted (Ctrl-C: nothing "
        "written).\n");
}

SmaRecording readRecording(const QString &path, double fallbackPeriod)
{
    CsvReader reader;
    std::string error;
    if (!reader.open(path.toStdString(), &error))
        refuse(QStringLiteral("calibrate: ") + QString::fromStdString(error));
    std::vector<std::string> fields;
    if (reader.next(fields) != CsvReader::Next::Record)
        refuse(QStringLiteral("calibrate: %1: empty file: a header naming u and y is needed")
                   .arg(path));
    int ct = -1, cu = -1, cy = -1;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const QString name = QString::fromStdString(trimmedField(fields[i])).toLower();
        if (name == QLatin1String("t"))
            ct = static_cast<int>(i);
        else if (name == QLatin1String("u"))
            cu = static_cast<int>(i);
        else if (name == QLatin1String("y"))
            cy = static_cast<int>(i);
    }
    if (cu < 0 || cy < 0)
        refuse(QStringLiteral("calibrate: %1 line %2: no %3 column (the header must name u and "
                              "y: the applied current and the measured displacement)")
                   .arg(path)
                   .arg(reader.lineNumber())
                   .arg(cu < 0 ? QStringLiteral("u") : QStringLiteral("y")));
    SmaRecording r;
    r.name = QFileInfo(path).fileName().toStdString();
    std::vector<double> t;
    for (;;) {
        const CsvReader::Next n = reader.next(fields);
        if (n == CsvReader::Next::End)
            break;
        if (n == CsvReader::Next::TooLong)
            refuse(QStringLiteral("calibrate: %1 line %2: longer than 1 MiB")
                       .arg(path)
                       .arg(reader.lineNumber()));
        auto field = [&](int c, const char *what) {
            if (c >= static_cast<int>(fields.size()))
                refuse(QStringLiteral("calibrate: %1 line %2: no %3 value")
                           .arg(path)
                           .arg(reader.lineNumber())
                           .arg(QLatin1String(what)));
            const std::optional<double> v = csvNumber(fields[static_cast<std::size_t>(c)]);
            if (!v)
                refuse(QStringLiteral("calibrate: %1 line %2: %3 = '%4' is not a number")
                           .arg(path)
                           .arg(reader.lineNumber())
                           .arg(QLatin1String(what), elided(QString::fromStdString(
                                                         fields[static_cast<std::size_t>(c)]))));
            if (!std::isfinite(*v))
                refuse(QStringLiteral("calibrate: %1 line %2: %3 = %4: every u and y must be a "
                                      "finite number")
                           .arg(path)
                           .arg(reader.lineNumber())
                           .arg(QLatin1String(what),
                                QString::fromStdString(fields[static_cast<std::size_t>(c)])));
            return *v;
        };
        r.u.push_back(field(cu, "u"));
        r.y.push_back(field(cy, "y"));
        if (ct >= 0)
            t.push_back(field(ct, "t"));
    }
    r.samplePeriod = fallbackPeriod;
    if (t.size() >= 2) {
        r.samplePeriod = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
        if (!(r.samplePeriod > 0.0))
            refuse(QStringLiteral("calibrate: %1: t does not increase (sample period %2 s)")
                       .arg(path, num(r.samplePeriod)));
    }
    return r;
}

CalibrationSummary calibrationSummary(const QJsonObject &preset)
{
    CalibrationSummary s;
    const QJsonValue cv = preset.value(QStringLiteral("calibration"));
    if (!cv.isObject())
        return s;
    const QJsonObject c = cv.toObject();
    s.found = true;
    s.residualStd = c.value(QStringLiteral("residual_std_m")).toDouble();
    s.residualMean = c.value(QStringLiteral("residual_mean_m")).toDouble();
    const QJsonObject est = c.value(QStringLiteral("estimates")).toObject();
    for (auto it = est.begin(); it != est.end(); ++it) {
        const QJsonObject o = it.value().toObject();
        CalibrationSummary::Interval iv;
        iv.key = it.key();
        iv.value = o.value(QStringLiteral("value")).toDouble();
        iv.identifiable = o.value(QStringLiteral("identifiable")).toBool(true);
        const QJsonArray ci = o.value(QStringLiteral("ci95")).toArray();
        iv.lo = ci.size() == 2 ? ci[0].toDouble() : iv.value;
        iv.hi = ci.size() == 2 ? ci[1].toDouble() : iv.value;
        s.intervals << iv;
    }
    return s;
}

int commandCalibrate(const QStringList &args)
{
    CommandOptions p(
        QStringLiteral("calibrate"),
        {"preset", "out", "report", "jobs", "seed", "starts", "max-evaluations", "sample-period"},
        {"fit", "validate"}, {"help"});
    p.parse(args);
    if (p.isSet(QStringLiteral("help"))) {
        out() << calibrateHelpText();
        out().flush();
        return kExitOk;
    }
    const QStringList files = p.positional();
    if (files.isEmpty())
        return usageError(QStringLiteral("calibrate: give at least one RUN.csv (see --help)"));
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    SmaCalibOptions options;
    options.jobs = intOpt(p, QStringLiteral("jobs"), cores, 1, 1024);
    options.seed = static_cast<std::uint64_t>(intOpt(p, QStringLiteral("seed"), 1, 0, 2147483647));
    options.starts = intOpt(p, QStringLiteral("starts"), 3, 1, 1000);
    options.maxEvaluations = intOpt(p, QStringLiteral("max-evaluations"), 300, 10, 1000000);
    double fallbackPeriod = 0.005;
    if (p.isSet(QStringLiteral("sample-period"))) {
        bool ok = false;
        fallbackPeriod = p.value(QStringLiteral("sample-period")).toDouble(&ok);
        if (!ok || !(fallbackPeriod > 0.0 && fallbackPeriod <= 1.0))
            refuse(QStringLiteral("calibrate: --sample-period %1 is invalid: valid is 0 < S <= 1 s")
                       .arg(p.value(QStringLiteral("sample-period"))));
    }
    for (const QString &list : p.values(QStringLiteral("fit")))
        for (const QString &key : list.split(QLatin1Char(','), Qt::SkipEmptyParts)) {
            const std::string k = key.trimmed().toStdString();
            if (!findSmaCalibParam(k)) {
                QStringList valid;
                for (const SmaCalibParam &c : smaCalibParams())
                    valid << QString::fromStdString(c.key);
                refuse(QStringLiteral("calibrate: --fit %1: not a parameter calibrate fits "
                                      "(valid: %2)")
                           .arg(key.trimmed(), valid.join(QStringLiteral(", "))));
            }
            options.fit.push_back(k);
        }
    if (p.isSet(QStringLiteral("fit")) && options.fit.empty())
        refuse(QStringLiteral("calibrate: --fit is empty: name at least one plant.* key"));

    // The base: the preset's plant (its sensor, its held values).
    const QString baseName = p.value(QStringLiteral("preset"), QStringLiteral("sma-setpoint-500g"));
    QJsonObject preset = loadPreset(baseName);
    const RunConfig baseConfig = buildRunConfig(preset);
    if (baseConfig.plant.type != PlantConfig::Type::Sma)
        refuse(QStringLiteral("calibrate: --preset %1 has plant.type \"%2\": calibrate fits the "
                              "SMA plant (plant.type \"sma\")")
                   .arg(baseName, baseConfig.plantType));
    const SmaParams base = smaDeterministic(baseConfig.plant.sma);

    QList<OutputFile> outputs;
    if (p.isSet(QStringLiteral("out")))
        outputs << OutputFile{QStringLiteral("--out"), p.value(QStringLiteral("out")), false, {}};
    checkOutputFiles(outputs);
    const QString reportDir = p.value(QStringLiteral("report"));
    if (!reportDir.isEmpty() && QFileInfo(reportDir).exists() && !QFileInfo(reportDir).isDir())
        refuse(QStringLiteral("calibrate: --report %1 exists and is not a folder").arg(reportDir));

    const double minSeconds = smaSlowestTimeConstant(base);
    auto load = [&](const QStringList &paths) {
        std::vector<SmaRecording> recs;
        for (const QString &f : paths) {
            SmaRecording r = readRecording(f, fallbackPeriod);
            r.name = f.toStdString();
            if (auto why = checkSmaRecording(r, minSeconds))
                refuse(QStringLiteral("calibrate: ") + QString::fromStdString(*why));
            if (std::abs(r.samplePeriod - base.samplePeriod) > 1e-6 * base.samplePeriod)
                refuse(QStringLiteral("calibrate: %1: sample period %2 s differs from the plant's "
                                      "%3 s (plant.sample_period_s of --preset %4)")
                           .arg(f, num(r.samplePeriod), num(base.samplePeriod), baseName));
            recs.push_back(std::move(r));
        }
        return recs;
    };
    const std::vector<SmaRecording> recs = load(files);
    const std::vector<SmaRecording> validation = load(p.values(QStringLiteral("validate")));

    g_calibStop.store(false);
    std::signal(SIGINT, onCalibrateSignal);
    std::signal(SIGTERM, onCalibrateSignal);
    options.stop = &g_calibStop;
    options.progress = [](int done, int total, double best) {
        err() << "calibrate: start " << done << "/" << total << " done, best cost " << num(best, 4)
              << "\n";
        err().flush();
    };
    err() << "calibrate: " << recs.size() << " recording(s), " << options.starts << " start(s), "
          << options.jobs << " job(s)\n";
    err().flush();
    const std::clock_t c0 = std::clock();
    const SmaCalibResult result = fitSmaPlant(base, recs, options, bobyqa);
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (result.interrupted || g_calibStop.load()) {
        err() << "calibrate: interrupted: nothing written\n";
        err().flush();
        return kExitInterrupted;
    }
    if (!result.ok)
        return usageError(QStringLiteral("calibrate: ") + QString::fromStdString(result.error));

    std::vector<SmaFitFigures> valid, validBase;
    for (const SmaRecording &r : validation) {
        valid.push_back(smaFitFigures(result.params, r, options.restSeconds));
        validBase.push_back(smaFitFigures(base, r, options.restSeconds));
    }

    // The summary on standard output.
    QTextStream &o = out();
    for (const SmaCalibEstimate &e : result.estimates) {
        o << "plant." << QString::fromStdString(e.key) << " = " << num(e.value);
        if (e.identifiable)
            o << "  (95 % " << num(e.ci95Lo) << " .. " << num(e.ci95Hi) << ")";
        else
            o << "  not identifiable: " << QString::fromStdString(e.why);
        o << "\n";
    }
    for (std::size_t i = 0; i < result.fit.size(); ++i)
        o << "fit " << QString::fromStdString(result.fit[i].name) << ": NRMSE "
          << num(result.fit[i].nrmse, 4) << ", fit " << num(result.fit[i].fitPercent, 4)
          << " % (uncalibrated " << num(result.baseFit[i].fitPercent, 4) << " %)\n";
    for (std::size_t i = 0; i < valid.size(); ++i)
        o << "validation " << QString::fromStdString(valid[i].name) << ": NRMSE "
          << num(valid[i].nrmse, 4) << ", fit " << num(valid[i].fitPercent, 4)
          << " % (uncalibrated " << num(validBase[i].fitPercent, 4) << " %)\n";
    o.flush();

    if (p.isSet(QStringLiteral("out"))) {
        QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
        for (const SmaCalibEstimate &e : result.estimates)
            plant.insert(QString::fromStdString(e.key), e.value);
        preset.insert(QStringLiteral("plant"), plant);
        preset.insert(QStringLiteral("name"),
                      QFileInfo(p.value(QStringLiteral("out"))).completeBaseName());
        preset.insert(QStringLiteral("description"),
                      QStringLiteral("%1 with the plant calibrated to %2")
                          .arg(baseConfig.presetName, files.join(QStringLiteral(", "))));
        preset.insert(QStringLiteral("calibration"), calibrationJson(result, files));
        buildRunConfig(preset); // what run will refuse, refused here
        QString error;
        if (!writeOutputFile(p.value(QStringLiteral("out")),
                             QJsonDocument(preset).toJson(QJsonDocument::Indented), &error))
            refuse(QStringLiteral("calibrate: --out ") + error);
        err() << "calibrate: wrote " << p.value(QStringLiteral("out")) << "\n";
    }
    if (!reportDir.isEmpty()) {
        if (!QDir().mkpath(reportDir))
            refuse(
                QStringLiteral("calibrate: --report %1: cannot create the folder").arg(reportDir));
        QString error;
        const QString text = reportText(result, recs, valid, validBase, cpu);
        if (!writeOutputFile(reportDir + QStringLiteral("/report.md"), text.toUtf8(), &error))
            refuse(QStringLiteral("calibrate: --report ") + error);
        QString csv = QStringLiteral("key,value,std_error,ci95_lo,ci95_hi,identifiable,lo,hi\n");
        for (const SmaCalibEstimate &e : result.estimates)
            csv += QStringLiteral("plant.%1,%2,%3,%4,%5,%6,%7,%8\n")
                       .arg(QString::fromStdString(e.key), num(e.value, 17), num(e.stdError, 17),
                            num(e.ci95Lo, 17), num(e.ci95Hi, 17),
                            e.identifiable ? QStringLiteral("true") : QStringLiteral("false"),
                            num(e.lo, 17), num(e.hi, 17));
        if (!writeOutputFile(reportDir + QStringLiteral("/estimates.csv"), csv.toUtf8(), &error))
            refuse(QStringLiteral("calibrate: --report ") + error);
        int n = 1;
        for (const std::vector<SmaRecording> *set : {&recs, &validation})
            for (const SmaRecording &r : *set)
                if (!fitPlot(r, result.params, base, options.restSeconds,
                             reportDir + QStringLiteral("/fit-%1.png").arg(n++), &error))
                    refuse(QStringLiteral("calibrate: --report ") + error);
        err() << "calibrate: report in " << reportDir << "\n";
    }
    err().flush();
    return kExitOk;
}

} // namespace riasmc::app
