#include "app/commands.h"

#include "app/calibrate.h"

#include "app/cli_options.h"
#include "app/commands_ethercat.h"
#include "app/commands_sma.h"
#include "app/commands_tune.h"
#include "app/file_names.h"
#include "app/output_paths.h"
#include "app/plot_renderer.h"
#include "app/run_config.h"
#include "app/run_controller.h"
#include "app/runner.h"
#include "app/version.h"
#include "core/cli_args.h"

#include <QDateTime>
#include <QFile>
#include <QJsonDocument>
#include <QTextStream>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>

namespace riasmc::app {

QTextStream &out()
{
    static QTextStream s(stdout);
    return s;
}

QTextStream &err()
{
    static QTextStream s(stderr);
    return s;
}

QString cutMessage(const QString &message)
{
    // A message may echo a bad value of any size (a megabyte preset string, a long
    // argument): keep its beginning (the key) and its end (what is valid).
    constexpr int kHead = 600, kTail = 300;
    if (message.size() <= kHead + kTail + 100)
        return message;
    return message.left(kHead) +
           QStringLiteral(" …(%1 characters cut)… ").arg(message.size() - kHead - kTail) +
           message.right(kTail);
}

int usageError(const QString &message)
{
    err() << "riasmc-tuner: " << cutMessage(message) << "\n";
    err().flush();
    return kExitUsage;
}

int finishOutput(const QString &command)
{
    out().flush();
    if (out().status() != QTextStream::Ok || std::fflush(stdout) != 0 || std::ferror(stdout)) {
        err() << "riasmc-tuner: " << command
              << ": writing to standard output failed (a full disk or a closed pipe)\n";
        err().flush();
        return kExitFault;
    }
    return kExitOk;
}

namespace {

std::atomic<bool> g_stopRequested{false};
volatile std::sig_atomic_t g_stopSignal = 0;

extern "C" void onStopSignal(int signal)
{
    g_stopSignal = signal;
    g_stopRequested.store(true);
}

/// SIGINT, SIGTERM and SIGHUP end a run the same way: the loop stops at the next cycle
/// boundary (or within 20 ms of a paced wait), the record is closed, exit kExitInterrupted.
/// A second one of the same signal kills at once (the handler resets itself).
void installStopHandlers()
{
    struct sigaction sa
    {
    };
    sa.sa_handler = onStopSignal;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    for (int s : {SIGINT, SIGTERM, SIGHUP})
        sigaction(s, &sa, nullptr);
}

void restoreDefaultSignals()
{
    for (int s : {SIGINT, SIGTERM, SIGHUP})
        std::signal(s, SIG_DFL);
}

} // namespace

void installEarlyStopHandlers()
{
    installStopHandlers();
}

void releaseEarlyStopHandlers()
{
    restoreDefaultSignals();
    if (g_stopSignal != 0) // it came before the command could handle it: its default action
        std::raise(g_stopSignal);
}

namespace {

QString signalName(int signal)
{
    switch (signal) {
    case SIGINT:
        return QStringLiteral("SIGINT");
    case SIGTERM:
        return QStringLiteral("SIGTERM");
    case SIGHUP:
        return QStringLiteral("SIGHUP");
    }
    return QStringLiteral("signal %1").arg(signal);
}

struct RunArgs
{
    QString preset = QStringLiteral("paper-section5");
    QStringList sets;
    QString csv, metrics, plot, pace, stream, streamRate, twin;
    bool csvComments = false, health = false;
};

QString formatValue(double v)
{
    return std::isfinite(v) ? QString::number(v, 'g', 6) : QStringLiteral("-");
}

/// The twin of `run --twin PLANT.json`: the calibrated preset's plant, started as the run's
/// plant is (its initial temperature, when the run simulates one), with the calibration's
/// residual statistics (calibrate's "calibration" section). @throws ConfigError.
SmaTwinSettings twinSettings(const QString &path, const RunConfig &run)
{
    const QJsonObject preset = loadPreset(path);
    const RunConfig twin = buildRunConfig(preset);
    if (twin.plant.type != PlantConfig::Type::Sma)
        throw ConfigError{QStringLiteral("--twin %1: plant.type is \"%2\": the twin is the SMA "
                                         "plant (a preset calibrate wrote)")
                              .arg(path, twin.plantType)};
    SmaTwinSettings s;
    s.params = twin.plant.sma;
    if (run.plant.type == PlantConfig::Type::Sma &&
        run.plantJson.contains(QStringLiteral("initial_temperature_c")))
        s.params.initialTemperature = run.plant.sma.initialTemperature;
    const CalibrationSummary c = calibrationSummary(preset);
    if (c.found && c.residualStd > 0.0) {
        s.residualStd = c.residualStd;
        s.residualMean = c.residualMean;
    } else {
        // No calibration section: the sensor's own noise (white noise and quantisation).
        const double lsb = s.params.quantBits > 0
                               ? s.params.sensorStroke / std::ldexp(1.0, s.params.quantBits)
                               : 0.0;
        s.residualStd = std::sqrt(s.params.noiseStd * s.params.noiseStd + lsb * lsb / 12.0);
    }
    return s;
}

int commandRun(const QStringList &args)
{
    RunArgs a;
    CommandOptions o(QStringLiteral("run"),
                     {"--preset", "--csv", "--metrics", "--plot", "--pace", "--stream",
                      "--stream-rate", "--twin"},
                     {"--set"}, {"--csv-comments", "--health"});
    o.parse(args); // a refusal: ConfigError, exit 2 (runCommandLine)
    if (!o.positional().isEmpty())
        return usageError(QStringLiteral("run: unexpected argument '") +
                          elided(o.positional().first()) + QStringLiteral("' (see --help)"));
    a.preset = o.value(QStringLiteral("--preset"), a.preset);
    a.sets = o.values(QStringLiteral("--set"));
    for (const auto &[name, field] :
         {std::pair<QString, QString *>{QStringLiteral("--csv"), &a.csv},
          {QStringLiteral("--metrics"), &a.metrics},
          {QStringLiteral("--plot"), &a.plot},
          {QStringLiteral("--pace"), &a.pace},
          {QStringLiteral("--stream"), &a.stream},
          {QStringLiteral("--stream-rate"), &a.streamRate},
          {QStringLiteral("--twin"), &a.twin}})
        *field = o.value(name);
    a.csvComments = o.isSet(QStringLiteral("--csv-comments"));
    a.health = o.isSet(QStringLiteral("--health"));

    RunConfig config;
    QStringList notes;
    {
        RunRequest request;
        request.preset = loadPreset(a.preset);
        request.overrides = a.sets;
        config = RunController::compose(request, &notes);
    }
    double streamRate = 50.0;
    if (!a.streamRate.isEmpty()) {
        const std::optional<double> v = cli::parseNumber(a.streamRate.toStdString());
        if (!v || !(*v > 0.0) || *v > 1e6)
            return usageError(QStringLiteral("--stream-rate ") + a.streamRate +
                              QStringLiteral(" is invalid: expected samples per second, > 0"));
        streamRate = *v;
    }
    if (!a.streamRate.isEmpty() && a.stream.isEmpty())
        return usageError(QStringLiteral("--stream-rate needs --stream udp://HOST:PORT"));
    if (a.csvComments && a.csv.isEmpty())
        return usageError(QStringLiteral("--csv-comments needs --csv FILE"));
    std::optional<Pacing> asked;
    if (!a.pace.isEmpty()) {
        asked = Pacing::parse(a.pace.toStdString());
        if (!asked)
            return usageError(QStringLiteral("--pace ") + elided(a.pace) +
                              QStringLiteral(" is invalid: expected realtime, fast or a factor "
                                             "from %1 to %2 (times real time)")
                                  .arg(Pacing::kMinFactor, 0, 'g', 6)
                                  .arg(Pacing::kMaxFactor, 0, 'g', 6));
    }
    // Hardware runs in real time (the device sets the rate); the simulated plant as asked
    // (default: as fast as possible).
    QString paceNote;
    const Pacing pacing = RunController::pacingFor(config.deviceType, asked, &paceNote);
    if (!paceNote.isEmpty())
        notes << paceNote;
    checkOutputFiles({recordOutput(QStringLiteral("--csv"), a.csv),
                      {QStringLiteral("--metrics"), a.metrics, true, {}},
                      {QStringLiteral("--plot"), a.plot, false, {}}}); // refusal: exit 2
    for (const QString &n : notes)
        err() << "riasmc-tuner: note: " << n << "\n";
    for (const QString &w : config.warnings)
        err() << "riasmc-tuner: warning: " << w << "\n";
    err().flush();

    RunOptions options;
    if (!a.twin.isEmpty())
        options.twin = twinSettings(a.twin, config);
    options.pacing = pacing;
    options.csvPath = a.csv;
    options.csvComments = a.csvComments;
    options.health = a.health;
    options.startUtc = QDateTime::currentDateTimeUtc();
    options.streamUrl = a.stream;
    options.streamRateHz = streamRate;
    options.collect = false;          // streamed: memory does not grow with the run
    options.plot = !a.plot.isEmpty(); // a bounded min/max envelope for the plot
    options.stop = &g_stopRequested;
    options.stopReason = [] { return "interrupted by " + signalName(g_stopSignal).toStdString(); };
    // A refusal (ConfigError) leaves the handlers too; runCommandLine() makes it exit 2.
    struct StopHandlers
    {
        StopHandlers() { installStopHandlers(); }
        ~StopHandlers() { restoreDefaultSignals(); }
    };
    const RunResult result = [&] {
        const StopHandlers handlers;
        return executeRun(config, options);
    }();
    int status = kExitOk;
    const QString record = result.recordPath.isEmpty() ? a.csv : result.recordPath;
    if (result.status == RunResult::Status::Fault) {
        err() << "riasmc-tuner: run ended by a fault: " << cutMessage(result.message) << "\n";
        if (!a.csv.isEmpty() && result.cycles == 0 && QFile::exists(a.csv))
            err() << "riasmc-tuner: no samples were taken; the record says why: "
                  << printableName(a.csv) << " (header only) and its events.csv and meta.json\n";
        else if (!a.csv.isEmpty() && result.recordedRows > 0)
            err() << "riasmc-tuner: the record so far is kept: " << record << " ("
                  << result.recordedRows << " samples"
                  << (result.unrecordedSamples
                          ? QStringLiteral(", %1 more not recorded").arg(result.unrecordedSamples)
                          : QString())
                  << ")\n";
        status = kExitFault;
    } else if (result.outcome.end == LoopOutcome::End::Stopped && g_stopSignal != 0) {
        err() << "riasmc-tuner: run " << QString::fromStdString(result.outcome.message)
              << " at k = " << result.outcome.cycles
              << "; the device was driven to its safe output";
        if (!a.csv.isEmpty())
            err() << ", the record is kept: " << record << " (" << result.recordedRows
                  << " samples)";
        err() << "\n";
        status = kExitInterrupted;
    }
    if (options.twin) {
        const double band =
            std::max(options.twin->bandSigmas * options.twin->residualStd, options.twin->minBand);
        if (result.twinAlarms > 0)
            err() << "riasmc-tuner: warning: twin: the rig left its model " << result.twinAlarms
                  << " time(s), first at t = " << formatValue(result.twinFirstAlarm)
                  << " s (residual beyond +-" << formatValue(band * 1e6)
                  << " um; the events say when)\n";
        else
            err() << "riasmc-tuner: twin: the residual stayed inside +-" << formatValue(band * 1e6)
                  << " um\n";
    }
    QString error;
    if (!result.deviceNotice.isEmpty())
        err() << "riasmc-tuner: device notice: " << result.deviceNotice << "\n";
    for (const QString &w : result.warnings) {
        err() << "riasmc-tuner: " << cutMessage(w) << "\n";
        status = status ? status : kExitFault;
    }
    QJsonObject metrics = metricsJson(result.metrics, &config, options.startUtc);
    if (!result.plantNote.isEmpty()) {
        err() << "riasmc-tuner: note: " << result.plantNote << "\n";
        metrics.insert(QStringLiteral("plant_used"), false);
        metrics.insert(QStringLiteral("plant_note"), result.plantNote);
    }
    // How the run ended, and why a fault left fewer samples (none: the device never connected).
    metrics.insert(QStringLiteral("end"),
                   QString::fromLatin1(result.status == RunResult::Status::Fault ? "fault"
                                       : status == kExitInterrupted              ? "stopped"
                                                                                 : "completed"));
    if (result.status == RunResult::Status::Fault) {
        metrics.insert(QStringLiteral("fault"), result.message);
        if (result.cycles == 0)
            metrics.insert(QStringLiteral("reason"),
                           QStringLiteral("no samples: the run ended by a fault before its first "
                                          "cycle (") +
                               cutMessage(result.message) + QLatin1Char(')'));
    }
    if (const dev::DeviceStats &d = result.deviceStats;
        d.framesSent + d.framesReceived + d.staleCycles > 0)
        metrics.insert(QStringLiteral("device"), deviceStatsJson(d));
    if (result.health)
        metrics.insert(QStringLiteral("health"), healthSummaryJson(*result.health));
    if (!a.metrics.isEmpty()) {
        const QByteArray json = QJsonDocument(metrics).toJson(QJsonDocument::Indented);
        if (!writeOutputFile(a.metrics, json, &error)) {
            err() << "riasmc-tuner: --metrics: " << error << "\n";
            status = status ? status : kExitFault;
        }
    }
    if (!a.plot.isEmpty() && result.cycles > 0) {
        PlotInfo info;
        info.title = config.presetName + QStringLiteral(" — ") + config.controllerType;
        info.timeUnit = result.timeUnit;
        info.yUnit = result.yUnit;
        info.uUnit = result.uUnit;
        info.uMin = std::isfinite(config.riasmc.uMin) ? config.riasmc.uMin : -1e300;
        info.uMax = std::isfinite(config.riasmc.uMax) ? config.riasmc.uMax : 1e300;
        if (!renderRunPlot(result.plot, info, a.plot, &error)) {
            err() << "riasmc-tuner: --plot " << a.plot << ": " << error << "\n";
            status = status ? status : kExitFault;
        }
    }
    QTextStream &summary = a.metrics == QLatin1String("-") ? err() : out();
    const Metrics &m = result.metrics;
    if (result.cycles == 0) { // the run never started: its error said why
        out().flush();
        err().flush();
        return status;
    }
    summary << "run " << config.presetName << ": " << result.cycles << " samples, RMSE "
            << formatValue(m.rmse) << ", MAD " << formatValue(m.mad) << ", IAE "
            << formatValue(m.iae) << ", max overshoot "
            << (m.segments > 0 ? formatValue(m.maxOvershootPct) + QStringLiteral(" %")
                               : QStringLiteral("— (no set-point step)"))
            << ", settling time "
            << (m.segments == 0                 ? QStringLiteral("—")
                : std::isfinite(m.settlingTime) ? formatValue(m.settlingTime)
                                                : QStringLiteral("not settled"))
            << ", TV(u) " << formatValue(m.totalVariationU) << "\n";
    if (pacing.mode != Pacing::Mode::Fast) {
        const LatencySummary &l = result.latency;
        summary << "timing: " << l.count << " cycles at " << formatValue(1.0 / result.samplePeriod)
                << " Hz (" << QString::fromStdString(pacing.toString()) << "), wake-up latency p50 "
                << formatValue(l.p50Us) << " us, p99 " << formatValue(l.p99Us) << " us, max "
                << formatValue(l.maxUs) << " us, overruns " << l.overruns << "; "
                << result.realtimeStatus << "\n";
        const dev::DeviceStats &d = result.deviceStats;
        if (d.framesSent + d.framesReceived + d.staleCycles > 0) {
            summary << "device " << config.deviceType << ": frames sent " << d.framesSent
                    << ", received " << d.framesReceived << ", lost " << d.lostFrames << ", late "
                    << d.lateFrames << ", errors " << d.errorFrames << ", device errors "
                    << d.deviceErrors << ", stale cycles " << d.staleCycles << ", skipped samples "
                    << d.skippedSamples;
            if (d.clockRatio > 0.0)
                summary << "; device clock " << QString::number(d.clockRatio, 'f', 6)
                        << " x the host's ("
                        << QString::asprintf("%+.0f", (d.clockRatio - 1.0) * 1e6) << " ppm)";
            summary << "\n";
        }
        if (result.droppedSamples)
            summary << "telemetry: " << result.droppedSamples
                    << " samples dropped by a slow consumer\n";
    }
    if (const std::optional<HealthSummary> &h = result.health)
        summary << "health: " << healthSummaryText(*h) << "\n";
    if (!a.stream.isEmpty())
        summary << "stream: " << result.streamSent << " samples sent to " << a.stream << ", "
                << result.streamDropped << " dropped\n";
    if (!a.csv.isEmpty() && status != kExitFault)
        summary << "csv: " << printableName(record) << "\n";
    if (!a.plot.isEmpty() && result.cycles > 0)
        summary << "plot: " << printableName(a.plot) << "\n";
    summary.flush();
    out().flush();
    err().flush();
    if (out().status() != QTextStream::Ok) { // e.g. standard output on a full disk
        err() << "riasmc-tuner: writing to standard output failed\n";
        err().flush();
        status = status ? status : kExitFault;
    }
    return status;
}

int commandPresets(const QStringList &args)
{
    if (!args.isEmpty())
        return usageError(QStringLiteral("presets takes no arguments"));
    // A user preset's file name (or description) may hold anything: escaped, never raw.
    for (const auto &[name, description] : availablePresets())
        out() << printableName(name) << "\t" << printableName(description) << "\n";
    return finishOutput(QStringLiteral("presets"));
}

/// A default as dev::toText() writes it, reals with 10 significant digits (0.005, not
/// 0.0050000000000000001).
QString settingValueText(const dev::SettingValue &v)
{
    if (const double *d = std::get_if<double>(&v))
        return QString::number(*d, 'g', 10);
    return QString::fromStdString(dev::toText(v));
}

/// `devices NAME`: the backend's settings schema, one `device.KEY` per line.
int describeDevice(const dev::PluginRegistry &registry, const QString &name)
{
    dev::DeviceFactory *factory = registry.factory(name);
    if (!factory)
        return usageError(QStringLiteral("devices: no backend '") + name +
                          QStringLiteral("' (found: ") +
                          registry.backendNames().join(QStringLiteral(", ")) + QLatin1Char(')'));
    const dev::DeviceInfo info = factory->describe();
    static const char *const kTypes[] = {"bool", "int", "real", "text", "choice"};
    out() << QString::fromStdString(info.displayName) << " (device.type=" << name << ", version "
          << QString::fromStdString(info.version) << ")\n"
          << "  input  " << QString::fromStdString(info.yName) << " ["
          << QString::fromStdString(info.yUnit) << "], output "
          << QString::fromStdString(info.uName) << " [" << QString::fromStdString(info.uUnit)
          << "], safe output " << info.safeOutput << "\n";
    if (info.simulatesPlant)
        out() << "  simulates the preset's plant (the plant section, plant.KEY; docs/presets.md)\n";
    out() << "settings (--set device.KEY=VALUE):" << (info.settings.empty() ? " none" : "") << "\n";
    for (const dev::SettingSpec &s : info.settings) {
        QString line = QStringLiteral("  device.") + QString::fromStdString(s.key);
        line = line.leftJustified(26) + QLatin1Char(' ') +
               QString::fromLatin1(kTypes[static_cast<int>(s.type)]).leftJustified(7) +
               QStringLiteral(" default ") + settingValueText(s.defaultValue);
        if (s.hasRange)
            line += QStringLiteral(", %1..%2").arg(s.min, 0, 'g', 10).arg(s.max, 0, 'g', 10);
        if (!s.choices.empty()) {
            QStringList c;
            for (const std::string &x : s.choices)
                c << QString::fromStdString(x);
            line += QStringLiteral(", one of ") + c.join(QLatin1Char('|'));
        }
        if (!s.unit.empty())
            line += QLatin1Char(' ') + QString::fromStdString(s.unit);
        out() << line << "\n      " << QString::fromStdString(s.label);
        if (!s.help.empty())
            out() << ": " << QString::fromStdString(s.help);
        out() << "\n";
    }
    return finishOutput(QStringLiteral("devices"));
}

int commandDevices(const QStringList &args)
{
    if (args.size() > 1)
        return usageError(QStringLiteral("devices takes at most one argument, a backend name"));
    const dev::PluginRegistry &registry = pluginRegistry();
    if (args.size() == 1)
        return describeDevice(registry, args.front());
    for (const dev::PluginRecord &r : registry.records()) {
        if (r.loaded)
            out() << r.name << "\t" << r.version << "\t"
                  << QString::fromStdString(r.factory->describe().displayName) << "\t" << r.path
                  << "\n";
    }
    for (const dev::PluginRecord &r : registry.records())
        if (!r.loaded)
            err() << "riasmc-tuner: skipped plugin " << r.path << ": " << r.error << "\n";
    if (registry.backendNames().isEmpty())
        err() << "riasmc-tuner: no device backends found in "
              << dev::PluginRegistry::defaultSearchPath().join(QLatin1Char(':')) << "\n";
    err().flush();
    return finishOutput(QStringLiteral("devices"));
}

} // namespace

QString helpText()
{
    return QStringLiteral(
        "riasmc-tuner " RIASMC_VERSION " — tuning and monitoring of a robust indirect adaptive\n"
        "sliding-mode controller (RIASMC).\n"
        "\n"
        "Usage:\n"
        "  riasmc-tuner [--gui] [--preset P] [--overlay RUN.csv]\n"
        "                                            the GUI (default preset sma-setpoint-500g)\n"
        "  riasmc-tuner --gui-available              exit 0 if the GUI is built and can start "
        "here\n"
        "  riasmc-tuner --screenshot FILE.png --duration S [--preset P] [--size WxH]\n"
        "               [--overlay RUN.csv] [--tab NAME] [--tune N]\n"
        "                                            run P in the GUI for S s of simulated time,\n"
        "                                            save the window to FILE.png and exit (--tab:\n"
        "                                            the side tab shown; --tune: a search of N\n"
        "                                            evaluations in the Tuning tab first)\n"
        "  riasmc-tuner run [options]                a run without any window\n"
        "  riasmc-tuner ethercat scan [--set device.KEY=VALUE] [--preset P] [--json]\n"
        "                                            what is on the EtherCAT bus (same transport\n"
        "                                            settings as run)\n"
        "  riasmc-tuner identify FILE.csv [options]  theta(0) of an ARX model from recorded u, y "
        "(JSON)\n"
        "  riasmc-tuner identify --generate [opts]   the same on a PRBS excitation of the "
        "simulated "
        "rig\n"
        "  riasmc-tuner calibrate RUN.csv ... [opts] the SMA plant's parameters fitted to "
        "recordings\n"
        "                                            (calibrate --help)\n"
        "  riasmc-tuner compare --preset NAME|--all [options]\n"
        "                                            controllers on the same scenario: table, "
        "plots\n"
        "  riasmc-tuner tune --preset P.. --budget N [options]\n"
        "                                            search controller settings: Pareto front, "
        "BEST.json\n"
        "                                            (riasmc-tuner tune --help: its options)\n"
        "  riasmc-tuner presets                      built-in presets: name and description\n"
        "  riasmc-tuner devices [NAME]               device backends found; NAME: its settings\n"
        "  riasmc-tuner --help | --version            (and COMMAND --help)\n"
        "\n"
        "run options:\n"
        "  --preset NAME|FILE.json   a built-in preset by name, or a preset file (default "
        "paper-section5)\n"
        "  --set KEY=VALUE           override one preset value (repeatable); VALUE is JSON or a "
        "bare string\n"
        "  --csv FILE                write the run, one row per sample, the column names on line "
        "1;\n"
        "                            units, parameters, device: FILE's NAME.meta.json, events: "
        "NAME.events.csv\n"
        "  --csv-comments            also put the metadata as '#' lines before the header (the "
        "old layout)\n"
        "  --health                  watch the adaptation: columns health_* (dead-zone updates,\n"
        "                            excitation, drift, sigma growth, placement rcond), warnings\n"
        "                            as events, a summary in --metrics (docs/health.md)\n"
        "  --metrics FILE            write the metrics as JSON ('-' = standard output)\n"
        "  --plot FILE.png           render the standard plots of the run\n"
        "  --pace realtime|fast|N    pacing of the simulated plant (default fast); a device "
        "always runs\n"
        "                            in real time\n"
        "  --stream udp://HOST:PORT  send the samples live as JSON datagrams (PlotJuggler's UDP "
        "server)\n"
        "  --stream-rate HZ          samples per second of run time in the stream (default 50)\n"
        "  --twin PLANT.json         the calibrated plant (calibrate --out) beside the run: "
        "columns\n"
        "                            y_twin, residual, twin_alarm; a warning when the rig leaves\n"
        "                            its model (it never acts on the output)\n"
        "\n"
        "identify options (RLS as in the paper's Section VI-C, and batch least squares):\n"
        "  --na N --nb N             ARX orders, 1..6 (default 2, 2)\n"
        "  --method rls|ls           which estimate is theta0 (default rls; both are reported)\n"
        "  --u COL --y COL           columns of FILE.csv by header name or 1-based number "
        "(default u, y)\n"
        "  --remove-means            identify deviations from the mean operating point\n"
        "  --p0 X --forgetting L     RLS P(0) = X I (default 1e6), forgetting factor in (0, 1] "
        "(default 1)\n"
        "  --generate                excite the simulated SMA rig of --preset (default "
        "sma-setpoint-500g)\n"
        "                            without its scenario events: PRBS current around a bias\n"
        "  --bias A --amplitude A    PRBS levels bias +- amplitude (default 0.34, 0.02 A)\n"
        "  --warm-up S --duration S  time at the bias before recording, time recorded (60, 60 s)\n"
        "  --switch-period S --prbs-seed N   PRBS bit length (0.25 s) and seed (7)\n"
        "  --set plant.KEY=VALUE     override the plant of --preset (repeatable)\n"
        "  --csv FILE                write the generated u, y (identify FILE reads it back)\n"
        "  --write-presets DIR       rewrite theta0 of every DIR/sma-*.json from an identification "
        "on\n"
        "                            its own plant (nothing else in the file changes):\n"
        "                            riasmc-tuner identify --generate --write-presets "
        "resources/presets\n"
        "\n"
        "compare options (every controller on the same scenario and plant seed):\n"
        "  --preset NAME|FILE.json   a scenario (repeatable), or --all: every built-in sma-* one\n"
        "  --controllers a,b,..      of riasmc, riasmc-fixed, riasmc-fixed-paper, "
        "riasmc-fixed-placed,\n"
        "                            riasmc-fixed-model, flc, pid (default "
        "riasmc,riasmc-fixed,flc,pid);\n"
        "                            -placed: fixed weights of eq. 18 solved once from theta0 "
        "and gamma;\n"
        "                            -model: the same with gamma keeping theta0's fast poles, "
        "the rest at 0.985\n"
        "                            tuned-riasmc, tuned-flc, tuned-pid: the built-in tuned "
        "presets;\n"
        "                            tuned:FILE.json: a tuned preset (tune --out)\n"
        "  --tuned                   add every controller at its tuned best (tuned-*); with "
        "--doc,\n"
        "                            the page's tuned section\n"
        "  --set KEY=VALUE           override a value of every run (repeatable)\n"
        "  --plot FILE.png           overlay plot of one scenario: y with y*, u of each "
        "controller\n"
        "  --out-dir DIR             one DIR/SCENARIO.png per scenario\n"
        "  --csv-dir DIR             record every run to DIR/SCENARIO-CONTROLLER.csv\n"
        "  --doc FILE.md             rewrite the generated section of FILE.md (table, command, "
        "plots)\n"
        "  --width PX --height PX    size of the plots\n"
        "  --test-seeds N [--test-seed S] [--jobs J]   no single runs: every controller on N\n"
        "                            seeds from S (default 1) x the nominal plant and the\n"
        "                            variation box's 8 corners, paired with the paper's online\n"
        "                            settings: median ratio with its 95 % interval, p90, worst,\n"
        "                            win rate, Wilcoxon p; and the first controller against\n"
        "                            each other one (--doc: the page's test-set section)\n"
        "  The markdown table of the metrics (y in mm when it is in m) goes to standard output.\n"
        "\n"
        "Keys: "
        "controller.{type,na,nb,epsilon,chi_bar,gamma,theta0,sigma0,r0,p_fixed,q_fixed,u_min,u_max}"
        ",\n"
        "      plant.{type,noise_std,seed}, scenario.{steps,duration_s,metrics_from_s,reference},\n"
        "      device.type and device.* (the backend's settings). See docs/presets.md.\n"
        "\n"
        "GUI keys: Esc E-STOP, F5 start, Shift+F5 stop, Ctrl+Return apply parameters, F6 pause "
        "plots.\n"
        "\n"
        "Every option is also accepted as --option=value.\n"
        "User presets: JSON files in $XDG_DATA_HOME/riasmc-tuner/presets (default\n"
        "~/.local/share/riasmc-tuner/presets) are listed by `presets` and found by name.\n"
        "\n"
        "Exit status: 0 done; 2 bad usage or invalid value (nothing run); 3 a device or runtime "
        "fault\n"
        "ended the run (the record so far is kept); 4 SIGINT, SIGTERM or SIGHUP ended the run "
        "(the\n"
        "record is kept). See docs/guarantees.md.\n");
}

QString commandHelpText(const QString &command)
{
    // The command's usage line(s) and its options section of helpText().
    const QStringList lines = helpText().split(QLatin1Char('\n'));
    QStringList usage, section;
    const QString usagePrefix = QStringLiteral("  riasmc-tuner ") + command + QLatin1Char(' ');
    for (int i = 0; i < lines.size(); ++i) {
        if (lines[i].startsWith(usagePrefix) || lines[i] == usagePrefix.trimmed()) {
            usage << lines[i];
            while (i + 1 < lines.size() && lines[i + 1].startsWith(QLatin1String("      ")))
                usage << lines[++i];
        }
        if (lines[i].startsWith(command + QStringLiteral(" options"))) {
            while (i < lines.size() && !lines[i].isEmpty())
                section << lines[i++];
        }
    }
    QString text = QStringLiteral("Usage:\n") + usage.join(QLatin1Char('\n')) + QLatin1Char('\n');
    if (!section.isEmpty())
        text += QLatin1Char('\n') + section.join(QLatin1Char('\n')) + QLatin1Char('\n');
    text += QStringLiteral("\nEvery option is also accepted as --option=value. The whole "
                           "program's help: riasmc-tuner --help.\n");
    return text;
}

int runCommandLine(const QStringList &args)
{
    if (args.isEmpty())
        return usageError(
            QStringLiteral("no command given (the GUI is not part of this build); see --help"));
    // A closed pipe is a write error the command reports (exit 3), not a silent death.
    std::signal(SIGPIPE, SIG_IGN);
    const QString command = args.first();
    const QStringList rest = args.mid(1);
    // The commands; tune has a help text of its own (tune --help).
    using Command = int (*)(const QStringList &);
    static const QList<QPair<QString, Command>> kCommands = {
        {QStringLiteral("run"), commandRun},
        {QStringLiteral("presets"), commandPresets},
        {QStringLiteral("devices"), commandDevices},
        {QStringLiteral("identify"), commandIdentify},
        {QStringLiteral("compare"), commandCompare},
        {QStringLiteral("tune"), commandTune},
        {QStringLiteral("ethercat"), commandEthercat},
        {QStringLiteral("calibrate"), commandCalibrate}};
    const auto found = std::find_if(kCommands.begin(), kCommands.end(),
                                    [&](const auto &c) { return c.first == command; });
    if (found != kCommands.end()) {
        // COMMAND --help / -h: that command's help; COMMAND --version: the version (as the
        // one option parser reads them: before a "--", not as an option's value).
        const QStringList options =
            rest.mid(0, rest.indexOf(QLatin1String("--")) < 0 ? rest.size()
                                                              : rest.indexOf(QLatin1String("--")));
        if (options.contains(QLatin1String("--version"))) {
            out() << "riasmc-tuner " << RIASMC_VERSION << "\n";
            out().flush();
            return kExitOk;
        }
        if (command != QLatin1String("tune") && command != QLatin1String("calibrate") &&
            (options.contains(QLatin1String("--help")) || options.contains(QLatin1String("-h")))) {
            out() << commandHelpText(command);
            out().flush();
            return kExitOk;
        }
    }
    // GUI commands reach here only when the GUI is not part of this build.
    if (command == QLatin1String("--gui-available")) {
        err() << "riasmc-tuner: the GUI is not part of this build\n";
        err().flush();
        return 1;
    }
    if (command == QLatin1String("--gui") || command.startsWith(QLatin1String("--screenshot")))
        return usageError(command + QStringLiteral(": the GUI is not part of this build"));
    if (command == QLatin1String("--help") || command == QLatin1String("-h") ||
        command == QLatin1String("help")) {
        out() << helpText();
        out().flush();
        return kExitOk;
    }
    if (command == QLatin1String("--version")) {
        out() << "riasmc-tuner " << RIASMC_VERSION << "\n";
        out().flush();
        return kExitOk;
    }
    // Only run ends on SIGINT, SIGTERM, SIGHUP as a run (exit 4, main() installed the
    // handlers first so that a signal in the first milliseconds is not lost); every other
    // command takes their default action, or its own.
    if (command != QLatin1String("run"))
        releaseEarlyStopHandlers();
    // A refusal anywhere in a command (ConfigError, app/config_error.h) is bad usage: exit 2.
    if (found != kCommands.end()) {
        try {
            return found->second(rest);
        } catch (const ConfigError &e) {
            return usageError(e.message);
        }
    }
    return usageError(QStringLiteral("unknown command '") + command +
                      QStringLiteral("' (see --help)"));
}

} // namespace riasmc::app
