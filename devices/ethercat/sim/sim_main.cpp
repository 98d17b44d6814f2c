// riasmc-ethercat-sim: a virtual EtherCAT segment (EK1100 + EL4102 + EL3102 coupled to a
// plant) served over UDP on loopback or raw Ethernet on one end of a veth pair.
// Run `riasmc-ethercat-sim --help` for the options.

#include "core/cli_args.h"
#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/ec_raw_transport.h"
#include "devices/ethercat/ec_udp_transport.h"
#include "devices/ethercat/sim/first_order_plant.h"
#include "devices/ethercat/sim/segment_server.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include "core/sma_plant.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

using namespace riasmc::ec;
using namespace riasmc::ec::sim;

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int)
{
    g_stop = true;
}

const char *kUsage =
    "usage: riasmc-ethercat-sim [options]\n"
    "  A virtual EtherCAT segment: EK1100, EL4102 (V/I converter), EL3102 (potentiometer)\n"
    "  coupled to a plant. Fault times are seconds since the segment first reached OP.\n"
    "\n"
    "  --udp HOST:PORT        serve EtherCAT over UDP (default 127.0.0.1:34980)\n"
    "  --raw IFACE            serve raw EtherCAT frames on IFACE (e.g. one end of a veth)\n"
    "  --plant first-order|sma  plant model (default first-order; sma needs core/sma_plant.h)\n"
    "  --plant-gain K         first-order gain, m/A (default 0.02)\n"
    "  --plant-tau S          first-order time constant, s (default 0.5)\n"
    "  --load-kg M            SMA plant: hanging load in kg (default 0.5)\n"
    "  --vi-gain G            V/I converter, A/V (default 0.04)\n"
    "  --pot-gain G           potentiometer, m/V (default 0.001)\n"
    "  --pot-zero V           potentiometer voltage at y = 0 (default 0)\n"
    "  --output-channel N     EL4102 channel of the converter, 1..2 (default 1)\n"
    "  --input-channel N      EL3102 channel of the potentiometer, 1..2 (default 1)\n"
    "  --remove NAME          leave out a terminal (EK1100, EL4102 or EL3102)\n"
    "  --product POS=CODE     replace the product code of the terminal at POS (1-based)\n"
    "  --drop-prob P          drop each frame with probability P (0..1)\n"
    "  --drop-window T0:T1    drop every frame between T0 and T1 s\n"
    "  --force-error POS@T[:CODE]  terminal POS drops to SAFEOP+ERR at T s (code default 0x001B)\n"
    "  --seed N               random seed for dropped frames (default 1)\n"
    "  --priority N           SCHED_FIFO priority of the serving thread (default 0: normal)\n"
    "  --duration S           stop after S seconds (default: run until SIGINT/SIGTERM)\n"
    "  --status S             print the terminals' states every S seconds (default 1, 0: never)\n"
    "  --help, --version      (every option also as --opt=value)\n";

[[noreturn]] void usageError(const std::string &message)
{
    std::fprintf(stderr, "riasmc-ethercat-sim: %s\n(see --help)\n", message.c_str());
    std::exit(2);
}

double number(const std::string &opt, const std::string &text, double lo, double hi)
{
    char *end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end || !(v >= lo && v <= hi))
        usageError(opt + " " + text + " is invalid: expected a number in [" + std::to_string(lo) +
                   ", " + std::to_string(hi) + "]");
    return v;
}

long integer(const std::string &opt, const std::string &text, long lo, long hi)
{
    char *end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 0);
    if (text.empty() || *end || v < lo || v > hi)
        usageError(opt + " " + text + " is invalid: expected an integer in " + std::to_string(lo) +
                   ".." + std::to_string(hi));
    return v;
}

TerminalKind kindOf(const std::string &opt, const std::string &name)
{
    if (name == "EK1100")
        return TerminalKind::EK1100;
    if (name == "EL4102")
        return TerminalKind::EL4102;
    if (name == "EL3102")
        return TerminalKind::EL3102;
    usageError(opt + " " + name + " is invalid: expected EK1100, EL4102 or EL3102");
}

} // namespace

int main(int argc, char **argv)
{
    SegmentConfig cfg;
    std::string udp = "127.0.0.1:34980";
    std::string raw;
    std::string plantType = "first-order";
    double plantGain = 0.02;
    double plantTau = 0.5;
    [[maybe_unused]] double loadKg = 0.5;
    double duration = 0.0;
    double statusEvery = 1.0;
    int priority = 0;
    riasmc::cli::Argv split(argc, argv); // "--opt=value" is "--opt value"
    argc = split.argc();
    argv = split.argv();
    for (int i = 1; i < argc; ++i) {
        const std::string opt = argv[i];
        if (opt == "--help" || opt == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (opt == "--version") {
            std::printf("riasmc-ethercat-sim %s\n", RIASMC_VERSION);
            return 0;
        }
        if (i + 1 >= argc)
            usageError(opt == "" ? "empty option" : opt + " needs a value or is unknown");
        const std::string val = argv[++i];
        if (opt == "--udp")
            udp = val;
        else if (opt == "--raw")
            raw = val;
        else if (opt == "--plant") {
            if (val != "first-order" && val != "sma")
                usageError("--plant " + val + " is invalid: expected first-order or sma");
            plantType = val;
        } else if (opt == "--plant-gain")
            plantGain = number(opt, val, -10.0, 10.0);
        else if (opt == "--plant-tau")
            plantTau = number(opt, val, 1e-4, 1e4);
        else if (opt == "--load-kg")
            loadKg = number(opt, val, 0.0, 10.0);
        else if (opt == "--vi-gain")
            cfg.viGain = number(opt, val, 1e-6, 10.0);
        else if (opt == "--pot-gain")
            cfg.potGain = number(opt, val, -1.0, 1.0);
        else if (opt == "--pot-zero")
            cfg.potZeroVolts = number(opt, val, -10.0, 10.0);
        else if (opt == "--output-channel")
            cfg.outputChannel = static_cast<int>(integer(opt, val, 1, 2));
        else if (opt == "--input-channel")
            cfg.inputChannel = static_cast<int>(integer(opt, val, 1, 2));
        else if (opt == "--remove") {
            const TerminalKind k = kindOf(opt, val);
            bool removed = false;
            for (auto it = cfg.terminals.begin(); it != cfg.terminals.end(); ++it)
                if (*it == k) {
                    cfg.terminals.erase(it);
                    removed = true;
                    break;
                }
            if (!removed)
                usageError("--remove " + val + ": no such terminal left on the segment");
        } else if (opt == "--product") {
            const auto eq = val.find('=');
            if (eq == std::string::npos)
                usageError("--product " + val +
                           " is invalid: expected POS=CODE, e.g. 3=0x0C1E3053");
            const int pos = static_cast<int>(integer(opt, val.substr(0, eq), 1, 64));
            cfg.productOverrides[pos] =
                static_cast<std::uint32_t>(integer(opt, val.substr(eq + 1), 1, 0xFFFFFFFFL));
        } else if (opt == "--drop-prob")
            cfg.dropProbability = number(opt, val, 0.0, 1.0);
        else if (opt == "--drop-window") {
            const auto c = val.find(':');
            if (c == std::string::npos)
                usageError("--drop-window " + val + " is invalid: expected T0:T1 in seconds");
            cfg.dropWindowStart = number(opt, val.substr(0, c), 0.0, 1e6);
            cfg.dropWindowEnd = number(opt, val.substr(c + 1), cfg.dropWindowStart, 1e6);
        } else if (opt == "--force-error") {
            const auto at = val.find('@');
            if (at == std::string::npos)
                usageError("--force-error " + val + " is invalid: expected POS@T[:CODE]");
            cfg.forceErrorPosition = static_cast<int>(integer(opt, val.substr(0, at), 1, 64));
            std::string rest = val.substr(at + 1);
            const auto c = rest.find(':');
            if (c != std::string::npos) {
                cfg.forceErrorCode =
                    static_cast<std::uint16_t>(integer(opt, rest.substr(c + 1), 1, 0xFFFF));
                rest = rest.substr(0, c);
            }
            cfg.forceErrorAt = number(opt, rest, 0.0, 1e6);
        } else if (opt == "--seed")
            cfg.seed = static_cast<std::uint32_t>(integer(opt, val, 0, 0x7FFFFFFF));
        else if (opt == "--priority")
            priority = static_cast<int>(integer(opt, val, 0, 99));
        else if (opt == "--duration")
            duration = number(opt, val, 0.0, 1e7);
        else if (opt == "--status")
            statusEvery = number(opt, val, 0.0, 3600.0);
        else
            usageError("unknown option " + opt);
    }

    if (cfg.forceErrorPosition > static_cast<int>(cfg.terminals.size()))
        usageError("--force-error " + std::to_string(cfg.forceErrorPosition) +
                   "@...: the segment has " + std::to_string(cfg.terminals.size()) +
                   " terminals (valid positions: 1.." + std::to_string(cfg.terminals.size()) + ")");
    for (const auto &[pos, code] : cfg.productOverrides)
        if (pos > static_cast<int>(cfg.terminals.size()))
            usageError("--product " + std::to_string(pos) + "=...: the segment has " +
                       std::to_string(cfg.terminals.size()) + " terminals (valid positions: 1.." +
                       std::to_string(cfg.terminals.size()) + ")");

    std::unique_ptr<riasmc::Plant> plant;
    if (plantType == "sma") {
        riasmc::SmaParams params;
        params.loadKg = loadKg;
        params.seed = cfg.seed;
        try {
            plant = std::make_unique<riasmc::SmaPlant>(params);
        } catch (const std::exception &e) {
            usageError(std::string("--plant sma: ") + e.what());
        }
    } else {
        plant = std::make_unique<FirstOrderPlant>(plantGain, plantTau, 0.001);
    }
    VirtualSegment segment(cfg, std::move(plant));

    std::unique_ptr<EcTransport> transport;
    std::string where;
    if (!raw.empty()) {
        auto t = std::make_unique<EcRawTransport>();
        const std::uint8_t mac[6] = {0x02, 0x01, 0x01, 0x01, 0x01, 0x01};
        if (auto r = t->open(raw, mac); !r) {
            std::fprintf(stderr, "riasmc-ethercat-sim: %s\n", r.message.c_str());
            return 1;
        }
        t->setAnswerLikeEsc(true); // the master's source MAC with bit 1 set, as an ESC does
        where = t->describe();
        transport = std::move(t);
    } else {
        const auto c = udp.rfind(':');
        if (c == std::string::npos)
            usageError("--udp " + udp + " is invalid: expected HOST:PORT, e.g. 127.0.0.1:34980");
        const std::string host = udp.substr(0, c);
        const int port = static_cast<int>(integer("--udp", udp.substr(c + 1), 0, 65535));
        auto t = std::make_unique<EcUdpTransport>();
        if (auto r = t->openServer(host, port); !r) {
            std::fprintf(stderr, "riasmc-ethercat-sim: %s\n", r.message.c_str());
            return 1;
        }
        where = t->describe();
        transport = std::move(t);
    }
    SegmentServer server(segment, std::move(transport));
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    server.start(priority);
    std::printf("riasmc-ethercat-sim: serving %d terminal(s) on %s\n", segment.terminalCount(),
                where.c_str());
    std::fflush(stdout);

    const auto start = std::chrono::steady_clock::now();
    auto lastStatus = start;
    while (!g_stop) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const auto now = std::chrono::steady_clock::now();
        const double elapsed = std::chrono::duration<double>(now - start).count();
        if (duration > 0.0 && elapsed >= duration)
            break;
        if (statusEvery > 0.0 &&
            std::chrono::duration<double>(now - lastStatus).count() >= statusEvery) {
            lastStatus = now;
            std::string states;
            for (int p = 1; p <= segment.terminalCount(); ++p) {
                const std::uint8_t st = segment.alStatus(p);
                char buf[96];
                std::snprintf(buf, sizeof buf, "%s%d:%s%s", p > 1 ? " " : "", p, alStateName(st),
                              (st & kAlErrorFlag) ? "+ERR" : "");
                states += buf;
            }
            const SegmentStats s = segment.stats();
            std::printf("t=%.1f s  %s  u=%.4f A  y=%.6f m  frames=%llu dropped=%llu\n", elapsed,
                        states.c_str(), segment.plantInput(), segment.plantOutput(),
                        static_cast<unsigned long long>(s.framesProcessed),
                        static_cast<unsigned long long>(s.framesDropped));
            std::fflush(stdout);
        }
    }
    server.stop();
    return 0;
}
