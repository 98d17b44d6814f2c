// Benchmark (label "bench"): the cyclic round trip over raw Ethernet on a veth pair, in a
// network namespace private to this process, against the virtual segment (served in this
// process, one end of the pair), for this project's master and, side by side in the same run
// on the same segment, an independent master: SOEM's simple_ng sample, when a build of it is
// found (RIASMC_SOEM_SIMPLE_NG, default /work/ext/SOEM/build/samples/simple_ng/simple_ng;
// SOEM is not part of this project: build it from its public source outside the tree).
// simple_ng cycles every 5 ms and prints each round trip (send to receive of the process
// data); ours is timed the same way (exchange(): send, wait, parse) at 5 ms and at 1 ms, the
// 1 ms run in blocks alternating with blocks that carry the device's mailbox poll ("+ poll":
// a CoE slave's SM1 status every 10 ms, as EthercatDevice does while cycling).
// Prints p50/p99 of both and their ratio; asserts nothing about time. Without the namespace
// (no privileges, no iproute2) it skips (77) and says why; without SOEM it prints ours only
// and says so.

#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_raw_transport.h"
#include "devices/ethercat/sim/segment_server.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <sched.h>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace riasmc::ec;

namespace {

double now()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

bool writeFile(const char *path, const std::string &text)
{
    const int fd = ::open(path, O_WRONLY);
    if (fd < 0)
        return false;
    const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    ::close(fd);
    return ok;
}

struct Figures
{
    std::vector<double> us;
    int lost = 0;
    double pct(double p) const
    {
        if (us.empty())
            return 0.0;
        std::vector<double> s = us;
        std::sort(s.begin(), s.end());
        return s[static_cast<std::size_t>(p * static_cast<double>(s.size() - 1))];
    }
};

/// pollEvery > 0: a mailbox datagram carried every pollEvery cycles, as the device's I/O
/// thread does while cycling (EcMailboxPoll, CoE emergencies).
bool ours(double period, int cycles, Figures *f, int pollEvery = 0)
{
    EcRawTransport t;
    if (auto r = t.open("ecm"); !r) {
        std::fprintf(stderr, "%s\n", r.message.c_str());
        return false;
    }
    EcMaster m(t);
    m.setFrameTimeoutUs(20000);
    if (!m.scan() || !m.configureMailboxes() || !m.readCoeConfiguration() || !m.mapProcessData() ||
        !m.goOperational()) {
        std::fprintf(stderr, "our master: start-up failed\n");
        return false;
    }
    m.setFrameTimeoutUs(20000);
    EcMailboxPoll poll;
    if (pollEvery > 0)
        poll.prepare(m.slaves(), pollEvery);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int k = 0; k < cycles; ++k) {
        next.tv_nsec += static_cast<long>(period * 1e9);
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            ++next.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
        const double t0 = now();
        EcExtraDatagram *extra = pollEvery > 0 ? poll.next() : nullptr;
        const EcCycleResult r = m.exchange(extra);
        EcEmergency e;
        if (extra)
            poll.done(&e);
        if (r.ok())
            f->us.push_back((now() - t0) * 1e6);
        else
            ++f->lost;
    }
    m.stop();
    return true;
}

/// Runs simple_ng on ecm for about `seconds` and collects its per-cycle round trips.
bool soem(const std::string &path, double seconds, Figures *f)
{
    const std::string cmd = "timeout -s INT " + std::to_string(seconds) + " " + path + " ecm";
    FILE *p = ::popen(cmd.c_str(), "r");
    if (!p)
        return false;
    std::string line;
    bool operational = false;
    for (int c = std::fgetc(p);; c = std::fgetc(p)) {
        if (c == EOF || c == '\n' || c == '\r') {
            if (line.find("all slaves are now operational") != std::string::npos)
                operational = true;
            const auto at = line.find(" usec  WKC ");
            if (at != std::string::npos) {
                const auto colon = line.rfind(':', at);
                const double us =
                    std::atof(line.c_str() + (colon == std::string::npos ? 0 : colon + 1));
                if (line.find("wrong") != std::string::npos)
                    ++f->lost;
                else
                    f->us.push_back(us);
            }
            line.clear();
            if (c == EOF)
                break;
        } else {
            line.push_back(static_cast<char>(c));
        }
    }
    ::pclose(p);
    return operational && !f->us.empty();
}

void print(const char *who, double period, const Figures &f)
{
    std::printf("  %-28s %4.0f Hz: %5zu cycles, p50 %6.0f us, p99 %6.0f us, max %6.0f us, "
                "lost %d\n",
                who, 1.0 / period, f.us.size(), f.pct(0.5), f.pct(0.99),
                f.us.empty() ? 0.0 : *std::max_element(f.us.begin(), f.us.end()), f.lost);
}

} // namespace

int main()
{
    if (::unshare(CLONE_NEWNET) != 0) {
        const uid_t uid = ::getuid();
        const gid_t gid = ::getgid();
        if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
            std::printf("skipped: cannot create a private network namespace (%s)\n",
                        std::strerror(errno));
            return 77;
        }
        writeFile("/proc/self/setgroups", "deny");
        writeFile("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1");
        writeFile("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1");
    }
    if (std::system("ip link add ecm type veth peer name ecs >/dev/null 2>&1 && ip link set ecm "
                    "up && ip link set ecs up") != 0) {
        std::printf("skipped: could not create the veth pair (is iproute2 installed?)\n");
        return 77;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    sim::VirtualSegment segment;
    auto serverSide = std::make_unique<EcRawTransport>();
    const std::uint8_t mac[6] = {0x02, 0x01, 0x01, 0x01, 0x01, 0x01};
    if (auto r = serverSide->open("ecs", mac); !r) {
        std::printf("skipped: %s\n", r.message.c_str());
        return 77;
    }
    serverSide->setAnswerLikeEsc(true);
    sim::SegmentServer server(segment, std::move(serverSide));
    server.start(60);

    std::printf("EtherCAT round trip over a veth pair (raw Ethernet), virtual segment EK1100 + "
                "EL4102 + EL3102:\n");
    Figures ours5, ours1, polled1;
    if (!ours(0.005, 1000, &ours5)) {
        server.stop();
        return 1;
    }
    // At 1 kHz without and with the mailbox poll in alternating blocks of 1000 cycles, so
    // that the machine's load drifts alike over both.
    for (int block = 0; block < 10; ++block)
        if (!ours(0.001, 1000, block % 2 ? &polled1 : &ours1, block % 2 ? 10 : 0)) {
            server.stop();
            return 1;
        }
    print("riasmc master", 0.005, ours5);
    print("riasmc master", 0.001, ours1);
    print("riasmc master + poll", 0.001, polled1);
    const char *env = std::getenv("RIASMC_SOEM_SIMPLE_NG");
    const std::string path = env && *env ? env : "/work/ext/SOEM/build/samples/simple_ng/simple_ng";
    struct stat st
    {
    };
    if (::stat(path.c_str(), &st) != 0) {
        std::printf("  SOEM's simple_ng not found at %s: no side-by-side figures (build SOEM from "
                    "its public source outside the tree, or set RIASMC_SOEM_SIMPLE_NG)\n",
                    path.c_str());
        server.stop();
        return 0;
    }
    Figures other;
    if (!soem(path, 6.5, &other)) {
        std::printf("  SOEM's simple_ng did not reach OP on the segment\n");
        server.stop();
        return 1;
    }
    print("SOEM simple_ng", 0.005, other);
    std::printf("  ratio ours / SOEM at 200 Hz: p50 %.2f, p99 %.2f\n",
                ours5.pct(0.5) / std::max(1.0, other.pct(0.5)),
                ours5.pct(0.99) / std::max(1.0, other.pct(0.99)));
    server.stop();
    return 0;
}
