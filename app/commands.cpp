#include "app/commands.h"

#include "app/plot_renderer.h"
#include "app/run_config.h"
#include "app/runner.h"
#include "app/version.h"

#include <QFile>
#include <QJsonDocument>
#include <QTextStream>
#include <cstdio>

namespace riasmc::app {

namespace {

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
    }
    if (config.deviceType != QLatin1String("sim"))
        return usageError(QStringLiteral("device.type = \"") + config.deviceType +
                          QStringLiteral("\" is not available in this build (available: sim)"));

    const RunResult result = executeRun(config, pacing);
    int status = kExitOk;
    if (result.outcome.end == LoopOutcome::End::Fault) {
        err() << "riasmc-tuner: run ended by a fault: "
              << QString::fromStdString(result.outcome.message) << "\n";
        status = kExitFault;
    }
    QString error;
    if (!a.csv.isEmpty() && !writeCsv(a.csv, result, config, &error)) {
        err() << "riasmc-tuner: " << error << "\n";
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
        info.title = config.presetName + QStringLiteral(" — ") +
                     QString::fromUtf8(makeController(config)->typeName());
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
    if (a.metrics != QLatin1String("-")) {
        const Metrics &m = result.metrics;
        out() << "run " << config.presetName << ": " << result.samples.size() << " samples, RMSE "
              << formatValue(m.rmse) << ", MAD " << formatValue(m.mad) << ", IAE "
              << formatValue(m.iae) << ", max overshoot " << formatValue(m.maxOvershootPct)
              << " %, settling time "
              << (std::isfinite(m.settlingTime) ? formatValue(m.settlingTime)
                                                : QStringLiteral("not settled"))
              << ", TV(u) " << formatValue(m.totalVariationU) << "\n";
        if (!a.csv.isEmpty())
            out() << "csv: " << a.csv << "\n";
        if (!a.plot.isEmpty())
            out() << "plot: " << a.plot << "\n";
    }
    out().flush();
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
    out() << "sim\tbuilt-in simulated plant\n";
    out().flush();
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
    return usageError(QStringLiteral("unknown command '") + command +
                      QStringLiteral("' (see --help)"));
}

} // namespace riasmc::app
