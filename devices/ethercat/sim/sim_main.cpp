// riasmc-ethercat-sim: a virtual EtherCAT segment (EK1100 + EL4102 + EL3102 coupled to a
// plant) served over UDP on loopback or raw Ethernet on one end of a veth pair.
// Run `riasmc-ethercat-sim --help` for the options.

#include "devices/common/first_order_plant.h"
#include "devices/common/option_parser.h"
#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/ec_raw_transport.h"
#include "devices/ethercat/ec_udp_transport.h"
#include "devices/ethercat/sim/segment_server.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include "core/sma_plant.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

using namespace riasmc::ec;
using namespace riasmc::ec::sim;
using riasmc::dev::OptionParser;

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
    "  --el3102-pdo LAYOUT    EL3102 TxPDO assignment: legacy (0x1A00/0x1A01 -> 0x3101/0x3102\n"
    "                         status + value, 3 bytes per channel, the default), standard\n"
    "                         (0x1A02/0x1A04 -> 0x6000/0x6010, 4 bytes), compact (0x1A03/0x1A05,\n"
    "                         the value alone) or unknown (a vendor layout a master must refuse)\n"
    "  --el4102-pdo LAYOUT    EL4102 RxPDO assignment: default (0x1600/0x1601 -> 0x3001:01/\n"
    "                         0x3002:01, Beckhoff's default), standard (0x1602/0x1603 ->\n"
    "                         0x7010:01/0x7020:01), combined (0x1610 -> 0x6411:01/02) or el41x4\n"
    "                         (the 4-channel EL41x4's 0x7000:01/0x7010:01, a master must refuse)\n"
    "  --slow-slaves F        EEPROM reads and state changes take F times their usual time\n"
    "                         (default 1: 0.25 ms per SII read, 5/20/10 ms to PREOP/SAFEOP/OP)\n"
    "  --product POS=CODE     replace the product code of the terminal at POS (1-based)\n"
    "  --drop-prob P          drop each frame with probability P (0..1)\n"
    "  --drop-window T0:T1    drop every frame between T0 and T1 s\n"
    "  --force-error POS@T[:CODE]  terminal POS drops to SAFEOP+ERR at T s (code default 0x001B)\n"
    "  --emergency POS@T[:CODE]    terminal POS sends a CoE emergency at T s (error code\n"
    "                         default 0x5000, error register 0x01, data 11 22 33 44 55)\n"
    "  --seed N               random seed for dropped frames (default 1)\n"
    "  --priority N           SCHED_FIFO priority of the serving thread (default 0: normal)\n"
    "  --duration S           stop after S seconds (default: run until SIGINT/SIGTERM)\n"
    "  --status S             print the terminals' states every S seconds (default 1, 0: never)\n"
    "  --help, --version      (every option also as --opt=value)\n";

std::string kindOf(const std::string &name, TerminalKind *kind)
{
    for (TerminalKind k : {TerminalKind::EK1100, TerminalKind::EL4102, TerminalKind::EL3102})
        if (name == toString(k)) {
            *kind = k;
            return {};
        }
    return "expected EK1100, EL4102 or EL3102";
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
    OptionParser parser("riasmc-ethercat-sim", kUsage, RIASMC_VERSION);
    parser.text("--udp", &udp);
    parser.text("--raw", &raw);
    parser.choice("--plant", {"first-order", "sma"}, &plantType);
    parser.number("--plant-gain", -10.0, 10.0, &plantGain);
    parser.number("--plant-tau", 1e-4, 1e4, &plantTau);
    parser.number("--load-kg", 0.0, 10.0, &loadKg);
    parser.number("--vi-gain", 1e-6, 10.0, &cfg.viGain);
    parser.number("--pot-gain", -1.0, 1.0, &cfg.potGain);
    parser.number("--pot-zero", -10.0, 10.0, &cfg.potZeroVolts);
    parser.integer("--output-channel", 1, 2, [&](long long n) { cfg.outputChannel = int(n); });
    parser.integer("--input-channel", 1, 2, [&](long long n) { cfg.inputChannel = int(n); });
    parser.custom("--remove", [&](const std::string &val) {
        TerminalKind k{};
        if (std::string error = kindOf(val, &k); !error.empty())
            return error;
        for (auto it = cfg.terminals.begin(); it != cfg.terminals.end(); ++it)
            if (*it == k) {
                cfg.terminals.erase(it);
                return std::string();
            }
        return std::string("no such terminal left on the segment");
    });
    parser.custom("--product", [&](const std::string &val) {
        const auto eq = val.find('=');
        long long pos = 0, code = 0;
        if (eq == std::string::npos ||
            !OptionParser::checkInteger(val.substr(0, eq), 1, 64, &pos).empty() ||
            !OptionParser::checkInteger(val.substr(eq + 1), 1, 0xFFFFFFFFLL, &code).empty())
            return std::string("expected POS=CODE (POS 1..64, CODE 1..0xFFFFFFFF), e.g. "
                               "3=0x0C1E3053");
        cfg.productOverrides[static_cast<int>(pos)] = static_cast<std::uint32_t>(code);
        return std::string();
    });
    std::string el3102Pdo = "legacy";
    parser.choice("--el3102-pdo", {"legacy", "standard", "compact", "unknown"}, &el3102Pdo);
    std::string el4102Pdo = "default";
    parser.choice("--el4102-pdo", {"default", "standard", "combined", "el41x4"}, &el4102Pdo);
    double slowSlaves = 1.0;
    parser.number("--slow-slaves", 0.0, 1000.0, &slowSlaves);
    parser.number("--drop-prob", 0.0, 1.0, &cfg.dropProbability);
    parser.custom("--drop-window", [&](const std::string &val) {
        const auto c = val.find(':');
        double t0 = 0.0, t1 = 0.0;
        if (c == std::string::npos ||
            !OptionParser::checkNumber(val.substr(0, c), 0.0, 1e6, &t0).empty() ||
            !OptionParser::checkNumber(val.substr(c + 1), t0, 1e6, &t1).empty())
            return std::string("expected T0:T1 in seconds, 0 <= T0 <= T1 <= 1e+06");
        cfg.dropWindowStart = t0;
        cfg.dropWindowEnd = t1;
        return std::string();
    });
    // POS@T[:CODE] (--force-error, --emergency).
    auto positionAtTime = [](const std::string &val, long long *pos, double *t,
                             long long *code) -> std::string {
        const auto at = val.find('@');
        const std::string syntax =
            "expected POS@T[:CODE] (POS 1..64, T in [0, 1e+06] s, CODE 1..0xFFFF)";
        if (at == std::string::npos ||
            !OptionParser::checkInteger(val.substr(0, at), 1, 64, pos).empty())
            return syntax;
        std::string rest = val.substr(at + 1);
        const auto c = rest.find(':');
        if (c != std::string::npos) {
            if (!OptionParser::checkInteger(rest.substr(c + 1), 1, 0xFFFF, code).empty())
                return syntax;
            rest = rest.substr(0, c);
        }
        if (!OptionParser::checkNumber(rest, 0.0, 1e6, t).empty())
            return syntax;
        return std::string();
    };
    parser.custom("--force-error", [&](const std::string &val) {
        long long pos = 0, code = cfg.forceErrorCode;
        const std::string e = positionAtTime(val, &pos, &cfg.forceErrorAt, &code);
        cfg.forceErrorPosition = static_cast<int>(pos);
        cfg.forceErrorCode = static_cast<std::uint16_t>(code);
        return e;
    });
    parser.custom("--emergency", [&](const std::string &val) {
        long long pos = 0, code = cfg.emergencyCode;
        const std::string e = positionAtTime(val, &pos, &cfg.emergencyAt, &code);
        cfg.emergencyPosition = static_cast<int>(pos);
        cfg.emergencyCode = static_cast<std::uint16_t>(code);
        return e;
    });
    parser.integer("--seed", 0, 0x7FFFFFFF, [&](long long n) { cfg.seed = std::uint32_t(n); });
    parser.integer("--priority", 0, 99, [&](long long n) { priority = int(n); });
    parser.number("--duration", 0.0, 1e7, &duration);
    parser.number("--status", 0.0, 3600.0, &statusEvery);
    if (const std::optional<int> status = parser.parse(argc, argv))
        return *status;
    cfg.el3102Pdo = el3102Pdo == "standard"  ? El3102Pdo::Standard
                    : el3102Pdo == "compact" ? El3102Pdo::Compact
                    : el3102Pdo == "unknown" ? El3102Pdo::Unknown
                                             : El3102Pdo::Legacy;
    cfg.el4102Pdo = el4102Pdo == "standard"   ? El4102Pdo::Standard
                    : el4102Pdo == "combined" ? El4102Pdo::Combined
                    : el4102Pdo == "el41x4"   ? El4102Pdo::El41x4
                                              : El4102Pdo::Default;
    for (double *t : {&cfg.timing.eepromRead, &cfg.timing.initToPreOp, &cfg.timing.preOpToSafeOp,
                      &cfg.timing.safeOpToOp, &cfg.timing.stepDown})
        *t *= slowSlaves;

    if (cfg.forceErrorPosition > static_cast<int>(cfg.terminals.size()))
        return parser.fail("--force-error " + std::to_string(cfg.forceErrorPosition) +
                           "@...: the segment has " + std::to_string(cfg.terminals.size()) +
                           " terminals (valid positions: 1.." +
                           std::to_string(cfg.terminals.size()) + ")");
    if (cfg.emergencyPosition > static_cast<int>(cfg.terminals.size()))
        return parser.fail("--emergency " + std::to_string(cfg.emergencyPosition) +
                           "@...: the segment has " + std::to_string(cfg.terminals.size()) +
                           " terminals (valid positions: 1.." +
                           std::to_string(cfg.terminals.size()) + ")");
    for (const auto &[pos, code] : cfg.productOverrides)
        if (pos > static_cast<int>(cfg.terminals.size()))
            return parser.fail("--product " + std::to_string(pos) + "=...: the segment has " +
                               std::to_string(cfg.terminals.size()) +
                               " terminals (valid positions: 1.." +
                               std::to_string(cfg.terminals.size()) + ")");

    std::unique_ptr<riasmc::Plant> plant;
    if (plantType == "sma") {
        riasmc::SmaParams params;
        params.loadKg = loadKg;
        params.seed = cfg.seed;
        try {
            plant = std::make_unique<riasmc::SmaPlant>(params);
        } catch (const std::exception &e) {
            return parser.fail(std::string("--plant sma: ") + e.what());
        }
    } else {
        plant = std::make_unique<riasmc::dev::FirstOrderPlant>(plantGain, plantTau, 0.001, 0.0, "m",
                                                               "A");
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
            return parser.fail("--udp " + OptionParser::quoted(udp) +
                               " is invalid: expected HOST:PORT, e.g. 127.0.0.1:34980");
        const std::string host = udp.substr(0, c);
        long long port = 0;
        if (std::string e = OptionParser::checkInteger(udp.substr(c + 1), 0, 65535, &port);
            !e.empty())
            return parser.fail("--udp " + OptionParser::quoted(udp) + " is invalid: port " + e);
        auto t = std::make_unique<EcUdpTransport>();
        if (auto r = t->openServer(host, static_cast<int>(port)); !r) {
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
