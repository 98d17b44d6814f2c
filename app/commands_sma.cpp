#include "app/commands_sma.h"

#include "app/json_reader.h"

#include "app/cli_options.h"
#include "app/commands.h"
#include "app/compare.h"
#include "app/compare_test_set.h"
#include "app/identify.h"
#include "app/output_paths.h"
#include "app/run_config.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QMap>
#include <QTextStream>
#include <cmath>
#include <optional>
#include <thread>
#include <tuple>

namespace riasmc::app {

namespace {

/// A number option in [lo, hi] (open at lo when loOpen); the message names it and the range.
double numberOption(const CommandOptions &o, const QString &name, double fallback, double lo,
                    double hi, bool loOpen, const QString &unit)
{
    if (!o.isSet(name))
        return fallback;
    const QString text = o.value(name);
    bool ok = false;
    const double v = text.toDouble(&ok);
    if (!ok || !std::isfinite(v) || (loOpen ? v <= lo : v < lo) || v > hi)
        throw ConfigError{name + QLatin1Char(' ') + text + QStringLiteral(" is invalid: valid ") +
                          (loOpen ? QStringLiteral("(") : QStringLiteral("[")) +
                          QString::number(lo) + QStringLiteral(", ") + QString::number(hi) +
                          QStringLiteral("]") +
                          (unit.isEmpty() ? QString() : QLatin1Char(' ') + unit)};
    return v;
}

int orderOption(const CommandOptions &o, const QString &name)
{
    const QString text = o.value(name, QStringLiteral("2"));
    bool ok = false;
    const int v = text.toInt(&ok);
    if (!ok || v < 1 || v > kMaxOrder)
        throw ConfigError{name + QLatin1Char(' ') + text +
                          QStringLiteral(" is invalid: valid is an integer 1..") +
                          QString::number(kMaxOrder)};
    return v;
}

void writeJson(const QJsonObject &json)
{
    out() << QJsonDocument(json).toJson(QJsonDocument::Indented);
    out().flush();
}

/// The excitation from the options, checked against the rig's input range.
SmaExcitation excitationFrom(const CommandOptions &o, double uMax)
{
    SmaExcitation e;
    e.bias = numberOption(o, QStringLiteral("--bias"), e.bias, 0.0, uMax, false, "A");
    e.amplitude = numberOption(o, QStringLiteral("--amplitude"), e.amplitude, 0.0,
                               std::min(e.bias, uMax - e.bias), false,
                               QStringLiteral("A (bias - amplitude >= 0, bias + amplitude <= ") +
                                   QString::number(uMax) + QStringLiteral(" A)"));
    e.warmUp = numberOption(o, QStringLiteral("--warm-up"), e.warmUp, 0.0, 3600.0, false, "s");
    e.duration = numberOption(o, QStringLiteral("--duration"), e.duration, 0.0, 3600.0, true, "s");
    e.switchingPeriod = numberOption(o, QStringLiteral("--switch-period"), e.switchingPeriod, 0.0,
                                     e.duration, true, "s");
    const double seed =
        numberOption(o, QStringLiteral("--prbs-seed"), 7.0, 0.0, 9007199254740992.0, false, "");
    if (seed != std::floor(seed))
        throw ConfigError{QStringLiteral("--prbs-seed ") + o.value(QStringLiteral("--prbs-seed")) +
                          QStringLiteral(" is invalid: valid is an integer >= 0")};
    e.seed = static_cast<std::uint64_t>(seed);
    if (e.bias - e.amplitude < 0.0 || e.bias + e.amplitude > uMax)
        throw ConfigError{QStringLiteral("--bias %1 with --amplitude %2 leaves the rig's input "
                                         "range: valid is 0 <= bias - amplitude and bias + "
                                         "amplitude <= %3 A")
                              .arg(e.bias)
                              .arg(e.amplitude)
                              .arg(uMax)};
    return e;
}

/// The input range of the rig a preset describes: controller.u_max if finite, else the SMA
/// rig's current driver's (0.4 A).
double presetInputMax(const QJsonObject &preset)
{
    const QJsonValue v = valueAt(preset, QStringLiteral("controller.u_max"));
    return v.isDouble() && std::isfinite(v.toDouble()) && v.toDouble() > 0
               ? v.toDouble()
               : SmaParams().driverMaxCurrent;
}

struct Generated
{
    std::vector<double> u, y;
    SmaParams plant;
};

Generated generate(const QJsonObject &preset, const SmaExcitation &excitation)
{
    Generated g;
    g.plant = identificationPlant(preset);
    if (excitation.bias + excitation.amplitude > g.plant.maxCurrent)
        throw ConfigError{QStringLiteral("--bias + --amplitude = ") +
                          QString::number(excitation.bias + excitation.amplitude) +
                          QStringLiteral(" A exceeds the plant's maximum current ") +
                          QString::number(g.plant.maxCurrent) + QStringLiteral(" A")};
    if (excitation.switchingPeriod < g.plant.samplePeriod)
        throw ConfigError{QStringLiteral("--switch-period %1 is invalid: valid [%2, %3] s (one "
                                         "sample period at least, the duration at most)")
                              .arg(excitation.switchingPeriod)
                              .arg(g.plant.samplePeriod)
                              .arg(excitation.duration)};
    std::string error;
    if (!exciteSmaPlant(g.plant, excitation, g.u, g.y, &error))
        throw ConfigError{QString::fromStdString(error)};
    return g;
}

int identifyWritePresets(const CommandOptions &o, const IdentificationOptions &options,
                         IdentifyMethod method)
{
    const QDir dir(o.value(QStringLiteral("--write-presets")));
    const QStringList files =
        dir.entryList({QStringLiteral("sma-*.json")}, QDir::Files, QDir::Name);
    if (!dir.exists() || files.isEmpty())
        return usageError(QStringLiteral("--write-presets ") + dir.path() +
                          QStringLiteral(": no sma-*.json presets in this directory"));
    struct Pending
    {
        QString path, text;
        QJsonObject summary;
    };
    std::vector<Pending> pending;
    for (const QString &file : files) {
        const QString path = dir.filePath(file);
        const QJsonObject preset = loadPreset(path);
        if (preset.value(QStringLiteral("controller")).toObject().value(QStringLiteral("type")) ==
            QLatin1String("excitation")) {
            err() << "riasmc-tuner: " << path
                  << ": skipped (the calibration experiment: open loop, no theta0)\n";
            continue;
        }
        const SmaExcitation excitation = excitationFrom(o, presetInputMax(preset));
        const Generated g = generate(preset, excitation);
        IdentificationResult result;
        std::string error;
        if (!identifyArx(g.u, g.y, options, result, &error))
            throw ConfigError{path + QStringLiteral(": ") + QString::fromStdString(error)};
        const ArxFit &fit = method == IdentifyMethod::Rls ? result.rls : result.batch;
        QString text = QString::fromUtf8(readInputFile(path, path));
        QString why;
        if (!replacePresetTheta0(text, fit.theta, &why))
            throw ConfigError{path + QStringLiteral(": ") + why};
        QJsonObject summary = identificationJson(result, method, int(g.u.size()));
        summary.remove(QStringLiteral("estimators"));
        summary.insert(QStringLiteral("file"), path);
        summary.insert(QStringLiteral("load_kg"), g.plant.loadKg);
        summary.insert(QStringLiteral("excitation"), excitationJson(excitation));
        pending.push_back({path, text, summary});
    }
    // Every preset identified: only now are the files written.
    QJsonArray written;
    for (const Pending &p : pending) {
        QString why;
        if (!writeOutputFile(p.path, p.text.toUtf8(), &why)) {
            err() << "riasmc-tuner: --write-presets: " << why << "\n";
            err().flush();
            return kExitFault;
        }
        written.append(p.summary);
        err() << "riasmc-tuner: theta0 rewritten in " << p.path << "\n";
    }
    err().flush();
    writeJson({{QStringLiteral("presets"), written}});
    return kExitOk;
}

/// The scenarios of --all: every built-in sma-* preset that closes the loop, in the paper's
/// order (set-points, load changes, force pulses, stochastic), others after them by name.
/// The calibration experiment (controller.type excitation: open loop) is not a scenario.
QStringList smaScenarios()
{
    static const QStringList order = {
        QStringLiteral("sma-setpoint-500g"), QStringLiteral("sma-setpoint-700g"),
        QStringLiteral("sma-load-200g"),     QStringLiteral("sma-load-500g"),
        QStringLiteral("sma-force-pulses"),  QStringLiteral("sma-stochastic")};
    QStringList builtin;
    for (const auto &p : builtinPresets())
        if (p.first.startsWith(QLatin1String("sma-")) &&
            loadPreset(p.first)
                    .value(QStringLiteral("controller"))
                    .toObject()
                    .value(QStringLiteral("type"))
                    .toString() != QLatin1String("excitation"))
            builtin << p.first;
    QStringList result;
    for (const QString &name : order)
        if (builtin.contains(name))
            result << name;
    for (const QString &name : builtin)
        if (!result.contains(name))
            result << name;
    return result;
}

/// A file-name-safe name of a scenario (a preset path gives its base name).
QString scenarioFileName(const Comparison &c, const QString &presetArg)
{
    QString name = c.preset.isEmpty() ? QFileInfo(presetArg).completeBaseName() : c.preset;
    for (QChar &ch : name)
        if (!ch.isLetterOrNumber() && ch != QLatin1Char('-') && ch != QLatin1Char('_'))
            ch = QLatin1Char('_');
    return name;
}

bool ensureDir(const QString &option, const QString &path, QString *error)
{
    if (path.isEmpty() || QDir().mkpath(path))
        return true;
    *error = option + QLatin1Char(' ') + path + QStringLiteral(": cannot create the directory");
    return false;
}

} // namespace

int commandIdentify(const QStringList &args)
{
    CommandOptions o(QStringLiteral("identify"),
                     {"--na", "--nb", "--method", "--u", "--y", "--preset", "--csv",
                      "--write-presets", "--bias", "--amplitude", "--warm-up", "--duration",
                      "--switch-period", "--prbs-seed", "--p0", "--forgetting"},
                     {"--set"}, {"--generate", "--remove-means"});
    o.parse(args); // a refusal: ConfigError, exit 2 (runCommandLine)
    const bool generated = o.isSet(QStringLiteral("--generate"));
    if (o.positional().size() > 1)
        return usageError(QStringLiteral("identify: one FILE.csv at most (got ") +
                          o.positional().join(QStringLiteral(", ")) + QLatin1Char(')'));
    if (generated == !o.positional().isEmpty())
        return usageError(QStringLiteral(
            "identify: give either FILE.csv (recorded u, y) or --generate (see --help)"));
    auto only = [&](const char *option, bool allowed, const char *why) -> std::optional<int> {
        if (o.isSet(QLatin1String(option)) && !allowed)
            return usageError(QStringLiteral("identify: ") + QLatin1String(option) +
                              QLatin1Char(' ') + QLatin1String(why));
        return std::nullopt;
    };
    const bool writePresets = o.isSet(QStringLiteral("--write-presets"));
    for (const auto &[option, allowed, why] :
         {std::tuple<const char *, bool, const char *>{"--u", !generated, "needs FILE.csv"},
          {"--y", !generated, "needs FILE.csv"},
          {"--preset", generated && !writePresets,
           "needs --generate (and no --write-presets: each preset is identified on its own "
           "plant)"},
          {"--set", generated && !writePresets, "needs --generate and no --write-presets"},
          {"--csv", generated && !writePresets, "needs --generate and no --write-presets"},
          {"--write-presets", generated, "needs --generate"},
          {"--bias", generated, "needs --generate"},
          {"--amplitude", generated, "needs --generate"},
          {"--warm-up", generated, "needs --generate"},
          {"--duration", generated, "needs --generate"},
          {"--switch-period", generated, "needs --generate"},
          {"--prbs-seed", generated, "needs --generate"}})
        if (auto r = only(option, allowed, why))
            return *r;

    // The generated record and its metadata sidecar: checked before anything runs.
    if (o.isSet(QStringLiteral("--csv"))) {
        const QString csv = o.value(QStringLiteral("--csv"));
        checkOutputFiles({{QStringLiteral("--csv"),
                           csv,
                           false,
                           {uyMetadataPath(csv), uyMetadataPath(csv) + QStringLiteral(".part")}}});
    }
    IdentificationOptions options;
    IdentifyMethod method = IdentifyMethod::Rls;
    options.na = orderOption(o, QStringLiteral("--na"));
    options.nb = orderOption(o, QStringLiteral("--nb"));
    const QString m = o.value(QStringLiteral("--method"), QStringLiteral("rls"));
    if (m == QLatin1String("ls"))
        method = IdentifyMethod::Ls;
    else if (m != QLatin1String("rls"))
        throw ConfigError{QStringLiteral("--method ") + m +
                          QStringLiteral(" is invalid: valid is rls or ls")};
    options.removeMeans = o.isSet(QStringLiteral("--remove-means"));
    options.rls.p0 =
        numberOption(o, QStringLiteral("--p0"), options.rls.p0, 0.0, 1e300, true, QString());
    options.rls.forgetting = numberOption(o, QStringLiteral("--forgetting"), options.rls.forgetting,
                                          0.0, 1.0, true, QString());
    if (writePresets)
        return identifyWritePresets(o, options, method);

    std::vector<double> u, y;
    QJsonObject source;
    if (generated) {
        QJsonObject preset =
            loadPreset(o.value(QStringLiteral("--preset"), QStringLiteral("sma-setpoint-500g")));
        for (const QString &s : o.values(QStringLiteral("--set"))) {
            if (!s.startsWith(QLatin1String("plant.")))
                throw ConfigError{QStringLiteral("--set ") + s +
                                  QStringLiteral(": identify --generate takes plant.* keys "
                                                 "only (the excitation has its own options)")};
            QStringList notes;
            applyOverride(preset, s, &notes);
            for (const QString &n : notes)
                err() << "riasmc-tuner: note: " << n << "\n";
        }
        const SmaExcitation excitation = excitationFrom(o, presetInputMax(preset));
        Generated g = generate(preset, excitation);
        u = std::move(g.u);
        y = std::move(g.y);
        source = {{QStringLiteral("type"), QStringLiteral("generated")},
                  {QStringLiteral("preset"), preset.value(QStringLiteral("name"))},
                  {QStringLiteral("load_kg"), g.plant.loadKg},
                  {QStringLiteral("plant_seed"), static_cast<double>(g.plant.seed)},
                  {QStringLiteral("sample_period_s"), g.plant.samplePeriod},
                  {QStringLiteral("units"),
                   QJsonObject{{QStringLiteral("u"), "A"}, {QStringLiteral("y"), "m"}}},
                  {QStringLiteral("excitation"), excitationJson(excitation)}};
        const QString csv = o.value(QStringLiteral("--csv"));
        if (!csv.isEmpty()) {
            QString error;
            const QJsonObject metadata{
                {QStringLiteral("written_by"),
                 QStringLiteral("riasmc-tuner identify --generate: PRBS current around a bias on "
                                "the simulated SMA rig")},
                {QStringLiteral("preset"), preset.value(QStringLiteral("name"))},
                {QStringLiteral("excitation"), excitationJson(excitation)},
                {QStringLiteral("sample_period_s"), g.plant.samplePeriod},
                {QStringLiteral("note"),
                 QStringLiteral("u in A, y in m; u(k) is applied after y(k) is measured")}};
            if (!writeUyCsv(csv, u, y, g.plant.samplePeriod, metadata, &error)) {
                err() << "riasmc-tuner: --csv " << error << "\n";
                err().flush();
                return kExitFault;
            }
            source.insert(QStringLiteral("csv"), csv);
        }
    } else {
        const QString file = o.positional().first();
        const QString uCol = o.value(QStringLiteral("--u"), QStringLiteral("u"));
        const QString yCol = o.value(QStringLiteral("--y"), QStringLiteral("y"));
        std::string error;
        if (!readUyCsv(file.toStdString(), uCol.toStdString(), yCol.toStdString(), u, y, &error))
            throw ConfigError{QString::fromStdString(error)};
        source = {{QStringLiteral("type"), QStringLiteral("file")},
                  {QStringLiteral("file"), file},
                  {QStringLiteral("columns"),
                   QJsonObject{{QStringLiteral("u"), uCol}, {QStringLiteral("y"), yCol}}}};
    }
    IdentificationResult result;
    std::string error;
    if (!identifyArx(u, y, options, result, &error)) {
        const QString file = source.value(QStringLiteral("file")).toString();
        return usageError(QStringLiteral("identify: ") +
                          (file.isEmpty() ? QString() : file + QStringLiteral(": ")) +
                          QString::fromStdString(error));
    }
    QJsonObject json = identificationJson(result, method, int(u.size()));
    json.insert(QStringLiteral("source"), source);
    writeJson(json);
    return kExitOk;
}

namespace {

/// compare --test-seeds N: the paired statistics over a test set (app/compare_test_set.h).
int compareOnTestSet(const CommandOptions &o, const QStringList &presets,
                     const QStringList &controllers, const QStringList &sets,
                     const QStringList &args)
{
    for (const char *other : {"--plot", "--out-dir", "--csv-dir"})
        if (o.isSet(QLatin1String(other)))
            return usageError(QStringLiteral("compare: ") + QLatin1String(other) +
                              QStringLiteral(" is for single runs, not with --test-seeds"));
    TestSetOptions t;
    t.testSeeds = int(numberOption(o, QStringLiteral("--test-seeds"), 30, 1, 10000, false, ""));
    t.testSeed = quint64(numberOption(o, QStringLiteral("--test-seed"), 1, 0, 4e9, false, ""));
    t.jobs =
        int(numberOption(o, QStringLiteral("--jobs"),
                         std::max(1u, std::thread::hardware_concurrency()), 1, 1024, false, ""));
    const QString table = testSetComparison(presets, controllers, sets, t);
    out() << table;
    out().flush();
    const QString doc = o.value(QStringLiteral("--doc"));
    if (doc.isEmpty())
        return kExitOk;
    const QString section = QStringLiteral("Regenerate this section (from the repository root, "
                                           "after a build) with:\n\n```sh\nriasmc-tuner "
                                           "compare ") +
                            args.join(QLatin1Char(' ')) + QStringLiteral("\n```\n\n") + table +
                            QLatin1Char('\n');
    QString error;
    if (!writeGeneratedSection(
            doc, section,
            QStringLiteral("<!-- generated by riasmc-tuner compare --test-seeds: begin -->"),
            QStringLiteral("<!-- generated by riasmc-tuner compare --test-seeds: end -->"),
            &error)) {
        err() << "riasmc-tuner: --doc " << error << "\n";
        err().flush();
        return kExitFault;
    }
    err() << "riasmc-tuner: doc: " << doc << " (generated section)\n";
    err().flush();
    return kExitOk;
}

} // namespace

int commandCompare(const QStringList &args)
{
    CommandOptions o(QStringLiteral("compare"),
                     {"--controllers", "--plot", "--out-dir", "--csv-dir", "--doc", "--width",
                      "--height", "--test-seeds", "--test-seed", "--jobs"},
                     {"--preset", "--set"}, {"--all", "--tuned"});
    o.parse(args); // a refusal: ConfigError, exit 2 (runCommandLine)
    if (!o.positional().isEmpty())
        return usageError(QStringLiteral("compare: unexpected argument '") +
                          o.positional().first() + QStringLiteral("' (see --help)"));
    const bool all = o.isSet(QStringLiteral("--all"));
    QStringList presets = o.values(QStringLiteral("--preset"));
    if (all && !presets.isEmpty())
        return usageError(QStringLiteral("compare: give --preset NAME or --all, not both"));
    if (all)
        presets = smaScenarios();
    if (presets.isEmpty())
        return usageError(
            QStringLiteral("compare: give --preset NAME (repeatable) or --all (every sma-* "
                           "scenario)"));
    const QString plot = o.value(QStringLiteral("--plot"));
    if (!plot.isEmpty() && presets.size() != 1)
        return usageError(QStringLiteral("compare: --plot FILE.png is for one scenario; with ") +
                          QString::number(presets.size()) +
                          QStringLiteral(" use --out-dir DIR (one DIR/SCENARIO.png each)"));
    QStringList controllers =
        o.value(QStringLiteral("--controllers"), QStringLiteral("riasmc,riasmc-fixed,flc,pid"))
            .split(QLatin1Char(','), Qt::SkipEmptyParts);
    for (QString &c : controllers)
        c = c.trimmed();
    // --tuned: every controller at its tuned best (the built-in tuned presets) beside them.
    const bool tuned = o.isSet(QStringLiteral("--tuned"));
    if (tuned)
        for (const QString &t : tunedControllers())
            if (!controllers.contains(t))
                controllers << t;
    if (controllers.isEmpty())
        return usageError(QStringLiteral("compare: --controllers needs at least one of ") +
                          comparisonControllers().join(QStringLiteral(", ")));
    for (int i = 0; i < controllers.size(); ++i)
        if (controllers.indexOf(controllers[i]) != i)
            return usageError(QStringLiteral("--controllers: '") + controllers[i] +
                              QStringLiteral("' is listed twice"));
    const QStringList sets = o.values(QStringLiteral("--set"));
    if (o.isSet(QStringLiteral("--test-seeds")))
        return compareOnTestSet(o, presets, controllers, sets, args);
    int width = 1400, height = comparisonPlotHeight(int(controllers.size()));
    width = int(numberOption(o, QStringLiteral("--width"), width, 400, 8000, false, "px"));
    height = int(numberOption(o, QStringLiteral("--height"), height, 300, 8000, false, "px"));
    // Everything is checked before anything runs; a PNG never goes through the table's
    // standard output ("-" wrote a corrupt image followed by the table).
    checkOutputFiles({{QStringLiteral("--plot"), plot, false, {}},
                      {QStringLiteral("--doc"), o.value(QStringLiteral("--doc")), false, {}}});
    QStringList notes;
    for (const QString &preset : presets) {
        QJsonObject base = loadPreset(preset);
        for (const QString &s : sets)
            applyOverride(base, s, &notes);
        for (const QString &c : controllers)
            buildRunConfig(controllerPreset(base, c));
    }
    notes.removeDuplicates();
    for (const QString &n : notes)
        err() << "riasmc-tuner: note: " << n << "\n";
    err().flush();
    const QString outDir = o.value(QStringLiteral("--out-dir"));
    const QString csvDir = o.value(QStringLiteral("--csv-dir"));
    const QString doc = o.value(QStringLiteral("--doc"));
    QString error;
    if (!ensureDir(QStringLiteral("--out-dir"), outDir, &error) ||
        !ensureDir(QStringLiteral("--csv-dir"), csvDir, &error))
        return usageError(error);

    std::vector<Comparison> comparisons;
    QStringList plots;
    int status = kExitOk;
    for (const QString &preset : presets) {
        Comparison c;
        c = runComparison(preset, controllers, sets, csvDir);
        for (const ComparisonRun &r : c.runs) {
            if (r.result.status == RunResult::Status::Fault) {
                err() << "riasmc-tuner: " << c.preset << " / " << r.controller
                      << ": the run ended by a fault: " << r.result.message << "\n";
                status = kExitFault;
            }
            for (const QString &w : r.result.warnings)
                err() << "riasmc-tuner: " << c.preset << " / " << r.controller << ": " << w << "\n";
        }
        QStringList targets;
        if (!plot.isEmpty())
            targets << plot;
        if (!outDir.isEmpty())
            targets << QDir(outDir).filePath(scenarioFileName(c, preset) + QStringLiteral(".png"));
        for (const QString &target : targets) {
            if (!renderComparisonPlot(c, target, &error, width, height)) {
                err() << "riasmc-tuner: plot " << target << ": " << error << "\n";
                status = kExitFault;
            } else {
                err() << "riasmc-tuner: plot: " << target << "\n";
                plots << target;
            }
        }
        comparisons.push_back(std::move(c));
    }
    const QString table = comparisonTable(comparisons);
    out() << table;
    out().flush();

    if (!doc.isEmpty()) {
        QString section;
        section += QStringLiteral("Regenerate this section (from the repository root, after a "
                                  "build) with:\n\n```sh\nriasmc-tuner compare ") +
                   args.join(QLatin1Char(' ')) + QStringLiteral("\n```\n\n");
        section += QStringLiteral("Scenarios:\n\n");
        for (const Comparison &c : comparisons)
            section += QStringLiteral("- `") + c.preset + QStringLiteral("`: ") + c.description +
                       QLatin1Char('\n');
        section += QLatin1Char('\n') + table + QLatin1Char('\n');
        const QDir docDir = QFileInfo(doc).absoluteDir();
        for (size_t i = 0; i < comparisons.size() && !outDir.isEmpty(); ++i) {
            const QString png = QDir(outDir).filePath(
                scenarioFileName(comparisons[i], presets[int(i)]) + QStringLiteral(".png"));
            section += QStringLiteral("![") + comparisons[i].preset + QStringLiteral("](") +
                       docDir.relativeFilePath(QFileInfo(png).absoluteFilePath()) +
                       QStringLiteral(")\n\n");
        }
        const bool written =
            tuned ? writeGeneratedSection(
                        doc, section,
                        QStringLiteral("<!-- generated by riasmc-tuner compare --tuned: begin -->"),
                        QStringLiteral("<!-- generated by riasmc-tuner compare --tuned: end -->"),
                        &error)
                  : writeGeneratedSection(doc, section, &error);
        if (!written) {
            err() << "riasmc-tuner: --doc " << error << "\n";
            status = kExitFault;
        } else {
            err() << "riasmc-tuner: doc: " << doc << " (generated section)\n";
        }
    }
    err().flush();
    return status;
}

} // namespace riasmc::app
