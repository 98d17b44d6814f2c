#include "app/commands.h"

#include "app/commands_sma.h"
#include "app/plot_renderer.h"
#include "app/run_config.h"
#include "app/runner.h"
#include "app/version.h"

#include <QFile>
#include <QJsonDocument>
#include <QTextStream>
#include <atomic>
#include <csignal>
#include <cstdio>

namespace riasmc::app {

namespace {

std::atomic<bool> g_stopRequested{false};

extern "C" void onStopSignal(int)
{
    g_stopRequested.store(true);
}

void installStopHandler()
{
    struct sigaction sa
    {
    };
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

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

int usageError(const QString &message)
{
    err() << "riasmc-tuner: " << message << "\n";
    err().flush();
    return kExitUsage;
}

struct RunArgs
{
    QString preset = QStringLiteral("paper-section5");
    QStringList sets;
    QString csv, metrics, plot, pace;
};

QString formatValue(double v)
{
    return std::isfinite(v) ? QString::number(v, 'g', 6) : QStringLiteral("-");
}

int commandRun(const QStringList &args)
{
    RunArgs a;
    for (int i = 0; i < args.size(); ++i) {
        const QString &arg = args[i];
        auto value = [&](const QString &name) -> std::optional<QString> {
            if (arg.startsWith(name + QLatin1Char('=')))
                return arg.mid(name.size() + 1);
            if (arg == name) {
                if (i + 1 >= args.size())
                    return std::nullopt;
                return args[++i];
            }
            return QString();
        };
        bool matched = false;
        for (const auto &[name, field] :
             {std::pair<QString, QString *>{QStringLiteral("--preset"), &a.preset},
              {QStringLiteral("--csv"), &a.csv},
              {QStringLiteral("--metrics"), &a.metrics},
              {QStringLiteral("--plot"), &a.plot},
              {QStringLiteral("--pace"), &a.pace}}) {
            if (arg == name || arg.startsWith(name + QLatin1Char('='))) {
                auto v = value(name);
                if (!v)
                    return usageError(name + QStringLiteral(" needs a value"));
                *field = *v;
                matched = true;
            }
        }
        if (arg == QLatin1String("--set") || arg.startsWith(QLatin1String("--set="))) {
            auto v = value(QStringLiteral("--set"));
            if (!v)
                return usageError(QStringLiteral("--set needs KEY=VALUE"));
            a.sets << *v;
            matched = true;
        }
        if (!matched)
            return usageError(QStringLiteral("run: unknown option '") + arg +
                              QStringLiteral("' (see --help)"));
    }

    RunConfig config;
    try {
        QJsonObject preset = loadPreset(a.preset);
        for (const QString &s : a.sets)
            applyOverride(preset, s);
        config = buildRunConfig(preset);
    } catch (const ConfigError &e) {
        return usageError(e.message);
    }
    Pacing pacing;
    if (!a.pace.isEmpty()) {
        auto p = Pacing::parse(a.pace.toStdString());
        if (!p)
            return usageError(
                QStringLiteral("--pace ") + a.pace +
                QStringLiteral(" is invalid: expected realtime, fast or a factor > 0"));
        pacing = *p;
    } else if (config.deviceType != QLatin1String("sim")) {
        pacing.mode = Pacing::Mode::RealTime; // hardware runs in real time by default
    }
    for (const QString &w : config.warnings)
        err() << "riasmc-tuner: warning: " << w << "\n";
    err().flush();

    RunOptions options;
    options.pacing = pacing;
    options.csvPath = a.csv;
    options.stop = &g_stopRequested;
    installStopHandler();
    const RunResult result = executeRun(config, options);
    if (result.status == RunResult::Status::Invalid)
        return usageError(result.message);
    int status = kExitOk;
    if (result.status == RunResult::Status::Fault) {
        err() << "riasmc-tuner: run ended by a fault: " << result.message << "\n";
        if (!a.csv.isEmpty() && result.recordedRows > 0)
            err() << "riasmc-tuner: the record so far is kept: " << a.csv << " ("
                  << result.recordedRows << " samples)\n";
        status = kExitFault;
    }
    QString error;
    for (const QString &w : result.warnings) {
        err() << "riasmc-tuner: " << w << "\n";
        status = status ? status : kExitFault;
    }
    const QJsonObject metrics = metricsJson(result.metrics);
    if (!a.metrics.isEmpty()) {
        const QByteArray json = QJsonDocument(metrics).toJson(QJsonDocument::Indented);
        if (a.metrics == QLatin1String("-")) {
            out() << json;
        } else {
            QFile f(a.metrics);
            if (!f.open(QIODevice::WriteOnly) || f.write(json) != json.size()) {
                err() << "riasmc-tuner: --metrics " << a.metrics << ": " << f.errorString() << "\n";
                status = status ? status : kExitFault;
            }
        }
    }
    if (!a.plot.isEmpty()) {
        PlotInfo info;
        info.title = config.presetName + QStringLiteral(" — ") + config.controllerType;
        info.timeUnit = result.timeUnit;
        info.outputUnit = result.outputUnit;
        info.inputUnit = result.inputUnit;
        info.uMin = std::isfinite(config.riasmc.uMin) ? config.riasmc.uMin : -1e300;
        info.uMax = std::isfinite(config.riasmc.uMax) ? config.riasmc.uMax : 1e300;
        if (!renderRunPlot(result.samples, info, a.plot, &error)) {
            err() << "riasmc-tuner: --plot " << a.plot << ": " << error << "\n";
            status = status ? status : kExitFault;
        }
    }
    QTextStream &summary = a.metrics == QLatin1String("-") ? err() : out();
    const Metrics &m = result.metrics;
    summary << "run " << config.presetName << ": " << result.samples.size() << " samples, RMSE "
            << formatValue(m.rmse) << ", MAD " << formatValue(m.mad) << ", IAE "
            << formatValue(m.iae) << ", max overshoot " << formatValue(m.maxOvershootPct)
            << " %, settling time "
            << (std::isfinite(m.settlingTime) ? formatValue(m.settlingTime)
                                              : QStringLiteral("not settled"))
            << ", TV(u) " << formatValue(m.totalVariationU) << "\n";
    if (pacing.mode != Pacing::Mode::Fast) {
        const LatencySummary &l = result.latency;
        summary << "timing: " << l.count << " cycles at " << formatValue(1.0 / result.samplePeriod)
                << " Hz (" << QString::fromStdString(pacing.toString()) << "), wake-up latency p50 "
                << formatValue(l.p50Us) << " us, p99 " << formatValue(l.p99Us) << " us, max "
                << formatValue(l.maxUs) << " us, overruns " << l.overruns << "; "
                << result.realtimeStatus << "\n";
        if (result.droppedSamples)
            summary << "telemetry: " << result.droppedSamples
                    << " samples dropped by a slow consumer\n";
    }
    if (!a.csv.isEmpty() && status != kExitFault)
        summary << "csv: " << a.csv << "\n";
    if (!a.plot.isEmpty())
        summary << "plot: " << a.plot << "\n";
    summary.flush();
    out().flush();
    err().flush();
    return status;
}

int commandPresets(const QStringList &args)
{
    if (!args.isEmpty())
        return usageError(QStringLiteral("presets takes no arguments"));
    for (const auto &[name, description] : builtinPresets())
        out() << name << "\t" << description << "\n";
    out().flush();
    return kExitOk;
}

int commandDevices(const QStringList &args)
{
    if (!args.isEmpty())
        return usageError(QStringLiteral("devices takes no arguments"));
    const dev::PluginRegistry &registry = pluginRegistry();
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
    out().flush();
    err().flush();
    return kExitOk;
}

} // namespace

QString helpText()
{
    return QStringLiteral(
        "riasmc-tuner " RIASMC_VERSION " — tuning and monitoring of a robust indirect adaptive\n"
        "sliding-mode controller (RIASMC).\n"
        "\n"
        "Usage:\n"
        "  riasmc-tuner                              the GUI\n"
        "  riasmc-tuner run [options]                a run without any window\n"
        "  riasmc-tuner presets                      built-in presets: name and description\n"
        "  riasmc-tuner devices                      device backends found\n"
        "  riasmc-tuner --help | --version\n"
        "\n"
        "run options:\n"
        "  --preset NAME|FILE.json   a built-in preset by name, or a preset file (default "
        "paper-section5)\n"
        "  --set KEY=VALUE           override one preset value (repeatable); VALUE is JSON or a "
        "bare string\n"
        "  --csv FILE                write the run, one row per sample\n"
        "  --metrics FILE            write the metrics as JSON ('-' = standard output)\n"
        "  --plot FILE.png           render the standard plots of the run\n"
        "  --pace realtime|fast|N    pacing of the loop (default fast for simulated plants)\n"
        "\n"
        "Keys: "
        "controller.{type,na,nb,epsilon,chi_bar,gamma,theta0,sigma0,r0,p_fixed,q_fixed,u_min,u_max}"
        ",\n"
        "      plant.{type,noise_std,seed}, scenario.{steps,duration_s,metrics_from_s,reference},\n"
        "      device.type and device.* (the backend's settings). See docs/presets.md.\n"
        "\n"
        "Exit status: 0 done; 2 bad usage or invalid value (nothing run); 3 a device or runtime "
        "fault\n"
        "ended the run (the record so far is kept).\n");
}

int runCommandLine(const QStringList &args)
{
    if (args.isEmpty())
        return usageError(
            QStringLiteral("no command given (the GUI is not part of this build); see --help"));
    const QString command = args.first();
    const QStringList rest = args.mid(1);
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
    if (command == QLatin1String("run"))
        return commandRun(rest);
    if (command == QLatin1String("presets"))
        return commandPresets(rest);
    if (command == QLatin1String("devices"))
        return commandDevices(rest);
    if (command == QLatin1String("identify"))
        return commandIdentify(rest);
    if (command == QLatin1String("compare"))
        return commandCompare(rest);
    return usageError(QStringLiteral("unknown command '") + command +
                      QStringLiteral("' (see --help)"));
}

} // namespace riasmc::app
