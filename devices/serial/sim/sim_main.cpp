// riasmc-serial-sim: a RIASMC serial device on a pseudo-terminal.
//
// The first line on standard output is "PTY /dev/pts/N": open that path as the serial port
// (device.port). The device runs until SIGINT/SIGTERM or --duration, then prints a summary.

#include "devices/common/first_order_plant.h"
#include "devices/common/option_parser.h"
#include "devices/serial/sim/serial_simulator.h"

#include "core/plant_factory.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <thread>

using namespace riasmc::serial;
using riasmc::dev::FirstOrderPlant;
using riasmc::dev::OptionParser;

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int)
{
    g_stop.store(true);
}

const char *const kUsage =
    "usage: riasmc-serial-sim [options]\n"
    "A RIASMC serial-protocol device on a pseudo-terminal. The first output line is\n"
    "'PTY /dev/pts/N', the port to open.\n\n"
    "  --plant lag|sma        plant model (default lag; sma = the SMA wire rig, output m,\n"
    "                         input A)\n"
    "  --tau S                lag time constant in s (default 0.1)\n"
    "  --rate HZ              default sample rate announced in INFO (default 200)\n"
    "  --duration S           exit after S seconds (default: run until a signal)\n"
    "  --seed N               random seed of the fault injection (default 1)\n"
    "  --garbage RATE         bursts of random bytes per second (default 0)\n"
    "  --garbage-bytes N      longest burst (default 24)\n"
    "  --drop P               probability of dropping a MEASUREMENT (default 0)\n"
    "  --truncate P           probability of truncating a MEASUREMENT (default 0)\n"
    "  --delay MS             delay MEASUREMENT frames by MS milliseconds\n"
    "  --delay-probability P  probability that a MEASUREMENT is delayed (default 1)\n"
    "  --corrupt-rx P         per received byte, probability of a flipped bit\n"
    "  --silent START,DUR     send nothing from START for DUR seconds\n"
    "  --hangup T             close the pty master at T seconds (cable pulled)\n"
    "  --error-at T           send one ERROR frame (4 BAD_VALUE) at T seconds\n"
    "  --protocol MAJOR.MINOR announce another protocol version (default 1.0)\n"
    "  --mute                 never answer (an absent device)\n"
    "  --boot-delay MS        deaf for MS ms after the host's first byte (an Arduino's\n"
    "                         reset and bootloader when its port opens)\n"
    "  --help, --version      (every option also as --opt=value)\n";

} // namespace

int main(int argc, char **argv)
{
    SimulatorOptions options;
    std::string plantType = "lag";
    double tau = 0.1;
    double duration = -1.0;
    OptionParser parser("riasmc-serial-sim", kUsage, RIASMC_VERSION);
    parser.choice("--plant", {"lag", "sma"}, &plantType);
    parser.number("--tau", 1e-4, 1e4, &tau);
    parser.custom("--rate", [&](const std::string &v) {
        InfoMessage &info = options.info;
        long long hz = 0;
        const bool integer = OptionParser::checkInteger(v, 1, 1000, &hz).empty();
        for (std::uint8_t r = 0; integer && r < info.rateCount; ++r)
            if (info.rates[r] == hz) {
                info.defaultRateHz = static_cast<std::uint16_t>(hz);
                return std::string();
            }
        std::string list;
        for (std::uint8_t r = 0; r < info.rateCount; ++r)
            list += (r ? ", " : "") + std::to_string(info.rates[r]);
        return "expected one of " + list;
    });
    parser.number("--duration", 0, 1e9, &duration);
    parser.integer("--seed", 0, 4294967295LL,
                   [&](long long n) { options.seed = static_cast<std::uint32_t>(n); });
    parser.number("--garbage", 0, 10000, &options.garbageBurstsPerSecond);
    parser.integer("--garbage-bytes", 1, 256,
                   [&](long long n) { options.garbageBurstMaxBytes = static_cast<int>(n); });
    parser.number("--drop", 0, 1, &options.dropProbability);
    parser.number("--truncate", 0, 1, &options.truncateProbability);
    parser.number("--delay", 0, 60000, &options.delayMs);
    parser.number("--delay-probability", 0, 1, &options.delayProbability);
    parser.number("--corrupt-rx", 0, 1, &options.rxCorruptProbability);
    parser.custom("--silent", [&](const std::string &v) {
        const auto comma = v.find(',');
        if (comma == std::string::npos ||
            !OptionParser::checkNumber(v.substr(0, comma), 0, 1e9, &options.silentStart).empty() ||
            !OptionParser::checkNumber(v.substr(comma + 1), 0, 1e9, &options.silentDuration)
                 .empty())
            return std::string("expected START,DURATION in seconds, each in [0, 1e+09]");
        return std::string();
    });
    parser.number("--boot-delay", 0, 60000, &options.bootDelayMs);
    parser.number("--hangup", 0, 1e9, &options.hangupAt);
    parser.number("--error-at", 0, 1e9, &options.errorAt);
    parser.custom("--protocol", [&](const std::string &v) {
        const auto dot = v.find('.');
        long long major = 0, minor = 0;
        if (dot == std::string::npos ||
            !OptionParser::checkInteger(v.substr(0, dot), 0, 255, &major).empty() ||
            !OptionParser::checkInteger(v.substr(dot + 1), 0, 255, &minor).empty())
            return std::string("expected MAJOR.MINOR, each 0..255");
        options.info.protocolVersion = static_cast<std::uint16_t>(major << 8 | minor);
        return std::string();
    });
    parser.flag("--mute", &options.mute);
    if (const std::optional<int> status = parser.parse(argc, argv))
        return *status;

    std::unique_ptr<riasmc::Plant> plant;
    if (plantType == "sma") {
        // The simulated rig from the one plant factory: its current driver's range and the
        // units come from the plant (describePlant()), the sensor's range from its parameters.
        riasmc::PlantConfig config;
        config.type = riasmc::PlantConfig::Type::Sma;
        plant = riasmc::makePlant(config);
        InfoMessage &info = options.info;
        info.inputMin = static_cast<float>(config.sma.sensorOffset);
        info.inputMax = static_cast<float>(config.sma.sensorOffset + config.sma.sensorStroke);
        info.safeOutput = 0.0f;
        std::snprintf(info.name, sizeof info.name, "%s", "riasmc-serial-sim (sma)");
    } else {
        plant = std::make_unique<FirstOrderPlant>(1.0, tau, 0.005); // tau checked above
    }

    SerialSimulator sim(options, std::move(plant));
    std::string error;
    if (!sim.start(&error)) {
        std::fprintf(stderr, "riasmc-serial-sim: %s\n", error.c_str());
        return 1;
    }
    std::printf("PTY %s\n", sim.slavePath().c_str());
    std::fflush(stdout);

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const auto start = std::chrono::steady_clock::now();
    while (!g_stop.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (duration >= 0 &&
            std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration))
            break;
    }
    sim.stop();
    const auto outputs = sim.appliedOutputs();
    std::size_t hostOutputs = 0;
    for (const AppliedOutput &o : outputs)
        hostOutputs += o.safe ? 0 : 1;
    std::printf("SUMMARY measurements=%u dropped=%u truncated=%u garbage_bytes=%u rx_frames=%u "
                "rx_errors=%u outputs_applied=%zu safe_outputs=%zu hung_up=%s\n",
                sim.measurementsSent(), sim.framesDropped(), sim.framesTruncated(),
                sim.garbageBytesSent(), sim.rxFrames(), sim.rxErrors(), hostOutputs,
                outputs.size() - hostOutputs, sim.hungUp() ? "yes" : "no");
    return 0;
}
