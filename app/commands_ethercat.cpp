#include "app/commands_ethercat.h"

#include "app/cli_options.h"
#include "app/commands.h"
#include "app/run_config.h"
#include "app/run_controller.h"
#include "devices/ethercat/ec_scan.h"
#include "devices/ethercat/ethercat_device.h"

#include <QTextStream>

#include <cstdio>

namespace riasmc::app {

int commandEthercat(const QStringList &args)
{
    QTextStream out(stdout);
    QTextStream err(stderr);
    if (args.isEmpty() || args.first() != QLatin1String("scan")) {
        err << "riasmc-tuner: ethercat: expected the subcommand 'scan' (riasmc-tuner ethercat "
               "scan [--preset P] [--set device.KEY=VALUE] [--json])\n";
        return kExitUsage;
    }
    CommandOptions o(QStringLiteral("ethercat scan"), {"--preset"}, {"--set"}, {"--json"});
    o.parse(args.mid(1)); // a refusal: ConfigError, exit 2 (runCommandLine)
    if (!o.positional().isEmpty()) {
        err << "riasmc-tuner: ethercat scan: unexpected argument '" << o.positional().first()
            << "' (see --help)\n";
        return kExitUsage;
    }
    // The device settings as a run composes them (preset + --set), for the EtherCAT backend.
    RunRequest request;
    request.preset =
        loadPreset(o.value(QStringLiteral("--preset"), QStringLiteral("sma-setpoint-500g")));
    request.overrides = o.values(QStringLiteral("--set"));
    QStringList notes;
    const RunConfig config = RunController::compose(request, &notes);
    dev::Settings settings = config.deviceSettings;
    dev::Settings checked;
    if (const dev::Result v =
            dev::Device::validateSettings(ec::EthercatDevice::describe(), settings, &checked);
        !v) {
        err << "riasmc-tuner: ethercat scan: " << QString::fromStdString(v.message) << "\n";
        return kExitUsage;
    }
    ec::EcBusReport report;
    if (const dev::Result r = ec::scanBus(checked, &report); !r) {
        err << "riasmc-tuner: ethercat scan: " << QString::fromStdString(r.message) << "\n";
        return kExitFault;
    }
    const std::string text =
        o.isSet(QStringLiteral("--json")) ? ec::toJson(report) : ec::toText(report);
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return kExitOk;
}

} // namespace riasmc::app
