// riasmc-serial-sim: a RIASMC serial device on a pseudo-terminal.
//
// The first line on standard output is "PTY /dev/pts/N": open that path as the serial port
// (device.port). The device runs until SIGINT/SIGTERM or --duration, then prints a summary.

#include "core/cli_args.h"
#include "devices/serial/sim/lag_plant.h"
#include "devices/serial/sim/serial_simulator.h"

#include "core/sma_plant.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

using namespace riasmc::serial;

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int)
{
    g_stop.store(true);
}

void usage(FILE *to)
{
    std::fprintf(
        to,
        "usage: riasmc-serial-sim [options]\n"
        "A RIASMC serial-protocol device on a pseudo-terminal. The first output line is\n"
        "'PTY /dev/pts/N', the port to open.\n\n"
        "  --plant lag|sma        plant model (default lag%s)\n"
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
        "  --protocol MAJOR.MINOR announce another protocol version (default 1.0)\n"
        "  --mute                 never answer (an absent device)\n"
        "  --boot-delay MS        deaf for MS ms after the host's first byte (an Arduino's\n"
        "                         reset and bootloader when its port opens)\n"
        "  --help, --version      (every option also as --opt=value)\n",
        "; sma = the SMA wire rig, output m, input A");
}

bool parseDouble(const char *option, const char *text, double min, double max, double *out)
{
    char *end = nullptr;
    const double v = std::strtod(text, &end);
    if (!end || *end != '\0' || !(v >= min && v <= max)) {
        std::fprintf(stderr, "riasmc-serial-sim: %s %s is invalid: expected a number in [%g, %g]\n",
                     option, text, min, max);
        return false;
    }
    *out = v;
    return true;
}

} // namespace

int main(int argc, char **argv)
{
    SimulatorOptions options;
    std::string plantType = "lag";
    double tau = 0.1;
    double duration = -1.0;
    riasmc::cli::Argv split(argc, argv); // "--opt=value" is "--opt value"
    argc = split.argc();
    argv = split.argv();
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](const char *name) -> const char * {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "riasmc-serial-sim: %s needs a value\n", name);
                std::exit(2);
            }
            return argv[++i];
        };
        double d = 0.0;
        if (arg == "--help" || arg == "-h") {
            usage(stdout);
            return 0;
        } else if (arg == "--version") {
            std::printf("riasmc-serial-sim %s\n", RIASMC_VERSION);
            return 0;
        } else if (arg == "--plant") {
            plantType = value("--plant");
            if (plantType != "lag" && plantType != "sma") {
                std::fprintf(stderr,
                             "riasmc-serial-sim: --plant %s is invalid: expected lag or sma\n",
                             plantType.c_str());
                return 2;
            }
        } else if (arg == "--tau") {
            if (!parseDouble("--tau", value("--tau"), 1e-4, 1e4, &tau))
                return 2;
        } else if (arg == "--rate") {
            if (!parseDouble("--rate", value("--rate"), 1, 1000, &d))
                return 2;
            options.info.defaultRateHz = static_cast<std::uint16_t>(d);
            bool listed = false;
            for (std::uint8_t r = 0; r < options.info.rateCount; ++r)
                listed = listed || options.info.rates[r] == options.info.defaultRateHz;
            if (!listed || d != static_cast<double>(options.info.defaultRateHz)) {
                std::fprintf(stderr,
                             "riasmc-serial-sim: --rate %g is invalid: expected one of 50, 100, "
                             "200, 500, 1000\n",
                             d);
                return 2;
            }
        } else if (arg == "--duration") {
            if (!parseDouble("--duration", value("--duration"), 0, 1e9, &duration))
                return 2;
        } else if (arg == "--seed") {
            if (!parseDouble("--seed", value("--seed"), 0, 4294967295.0, &d))
                return 2;
            options.seed = static_cast<std::uint32_t>(d);
        } else if (arg == "--garbage") {
            if (!parseDouble("--garbage", value("--garbage"), 0, 10000,
                             &options.garbageBurstsPerSecond))
                return 2;
        } else if (arg == "--garbage-bytes") {
            if (!parseDouble("--garbage-bytes", value("--garbage-bytes"), 1, 256, &d))
                return 2;
            options.garbageBurstMaxBytes = static_cast<int>(d);
        } else if (arg == "--drop") {
            if (!parseDouble("--drop", value("--drop"), 0, 1, &options.dropProbability))
                return 2;
        } else if (arg == "--truncate") {
            if (!parseDouble("--truncate", value("--truncate"), 0, 1, &options.truncateProbability))
                return 2;
        } else if (arg == "--delay") {
            if (!parseDouble("--delay", value("--delay"), 0, 60000, &options.delayMs))
                return 2;
        } else if (arg == "--delay-probability") {
            if (!parseDouble("--delay-probability", value("--delay-probability"), 0, 1,
                             &options.delayProbability))
                return 2;
        } else if (arg == "--corrupt-rx") {
            if (!parseDouble("--corrupt-rx", value("--corrupt-rx"), 0, 1,
                             &options.rxCorruptProbability))
                return 2;
        } else if (arg == "--silent") {
            const std::string v = value("--silent");
            const auto comma = v.find(',');
            if (comma == std::string::npos ||
                !parseDouble("--silent START", v.substr(0, comma).c_str(), 0, 1e9,
                             &options.silentStart) ||
                !parseDouble("--silent DUR", v.substr(comma + 1).c_str(), 0, 1e9,
                             &options.silentDuration)) {
                std::fprintf(stderr,
                             "riasmc-serial-sim: --silent %s is invalid: expected START,DURATION "
                             "in seconds\n",
                             v.c_str());
                return 2;
            }
        } else if (arg == "--boot-delay") {
            if (!parseDouble("--boot-delay", value("--boot-delay"), 0, 60000, &options.bootDelayMs))
                return 2;
        } else if (arg == "--hangup") {
            if (!parseDouble("--hangup", value("--hangup"), 0, 1e9, &options.hangupAt))
                return 2;
        } else if (arg == "--protocol") {
            const std::string v = value("--protocol");
            unsigned major = 0, minor = 0;
            if (std::sscanf(v.c_str(), "%u.%u", &major, &minor) != 2 || major > 255 ||
                minor > 255) {
                std::fprintf(stderr,
                             "riasmc-serial-sim: --protocol %s is invalid: expected MAJOR.MINOR, "
                             "each 0..255\n",
                             v.c_str());
                return 2;
            }
            options.info.protocolVersion = static_cast<std::uint16_t>(major << 8 | minor);
        } else if (arg == "--mute") {
            options.mute = true;
        } else {
            std::fprintf(stderr, "riasmc-serial-sim: unknown option %s (see --help)\n",
                         arg.c_str());
            return 2;
        }
    }

    std::unique_ptr<riasmc::Plant> plant;
    if (plantType == "sma") {
        riasmc::SmaParams params;
        plant = std::make_unique<riasmc::SmaPlant>(params);
        InfoMessage &info = options.info;
        info.inputMin = static_cast<float>(params.sensorOffset);
        info.inputMax = static_cast<float>(params.sensorOffset + params.sensorStroke);
        info.outputMin = 0.0f;
        info.outputMax = 0.4f;
        info.safeOutput = 0.0f;
        std::snprintf(info.name, sizeof info.name, "%s", "riasmc-serial-sim (sma)");
        std::snprintf(info.inputUnit, sizeof info.inputUnit, "%s", "m");
        std::snprintf(info.outputUnit, sizeof info.outputUnit, "%s", "A");
    } else {
        try {
            plant = std::make_unique<LagPlant>(tau, 1.0, 0.005, 0.0);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "riasmc-serial-sim: %s\n", e.what());
            return 2;
        }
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
