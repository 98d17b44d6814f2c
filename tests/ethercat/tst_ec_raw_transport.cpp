// The raw Ethernet transport over a veth pair in a network namespace private to this test
// process (unshare(CLONE_NEWNET), then `ip link add ecm type veth peer name ecs`): the
// virtual segment serves one end, the device drives the other. The namespace, and the veth
// pair with it, disappear when the process exits; nothing is sent anywhere else. Without the
// privileges for that (or without iproute2) the tests skip and say why.

#include "devices/common/first_order_plant.h"
#include "devices/ethercat/ec_ethernet.h"
#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_raw_transport.h"
#include "devices/ethercat/ethercat_device.h"
#include "devices/ethercat/sim/segment_server.h"
#include "devices/ethercat/sim/virtual_segment.h"
#include "paced_loop.h"

#include <QtTest>

#include <arpa/inet.h>
#include <cerrno>
#include <fcntl.h>
#include <linux/capability.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <thread>
#include <unistd.h>

using namespace riasmc;
using namespace riasmc::ec;
using namespace riasmc::ec::sim;

namespace {

const char *kMaster = "ecm";
const char *kSegment = "ecs";

bool writeFile(const char *path, const std::string &text)
{
    const int fd = ::open(path, O_WRONLY);
    if (fd < 0)
        return false;
    const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    ::close(fd);
    return ok;
}

bool linkRunning(const char *name)
{
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, name, IFNAMSIZ - 1);
    const bool up =
        fd >= 0 && ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_RUNNING);
    if (fd >= 0)
        ::close(fd);
    return up;
}

} // namespace

class TestEcRawTransport : public QObject
{
    Q_OBJECT

private slots:
    void initTestCase();
    void unknownInterfaceIsNamed();
    void missingCapNetRawIsExplained();
    void framesOnTheWireArePaddedEtherCat();
    void closedLoopOverVeth();

private:
    QString m_skip;
};

void TestEcRawTransport::initTestCase()
{
    if (::unshare(CLONE_NEWNET) != 0) {
        const int err = errno;
        // Unprivileged: a user namespace makes us root of a new network namespace.
        const uid_t uid = ::getuid();
        const gid_t gid = ::getgid();
        if (::unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) {
            m_skip = QString("cannot create a private network namespace (unshare: %1, with a "
                             "user namespace: %2); run as root or enable user namespaces")
                         .arg(std::strerror(err))
                         .arg(std::strerror(errno));
            return;
        }
        writeFile("/proc/self/setgroups", "deny");
        writeFile("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1");
        writeFile("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1");
    }
    const int rc = std::system("ip link add ecm type veth peer name ecs >/dev/null 2>&1 && "
                               "ip link set ecm up && ip link set ecs up");
    if (rc != 0) {
        m_skip = "could not create the veth pair ecm/ecs in the private namespace (is iproute2's "
                 "`ip` installed? exit status " +
                 QString::number(rc) + ")";
        return;
    }
    for (int i = 0; i < 200 && !(linkRunning(kMaster) && linkRunning(kSegment)); ++i)
        QTest::qWait(10);
    if (!linkRunning(kMaster))
        m_skip = "the veth pair did not come up";
}

void TestEcRawTransport::unknownInterfaceIsNamed()
{
    if (!m_skip.isEmpty())
        QSKIP(qPrintable(m_skip));
    EcRawTransport t;
    const auto r = t.open("nosuch0");
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("no network interface named \"nosuch0\""),
             r.message.c_str());
}

void TestEcRawTransport::missingCapNetRawIsExplained()
{
    if (!m_skip.isEmpty())
        QSKIP(qPrintable(m_skip));
    // Capabilities are per thread: drop CAP_NET_RAW in a helper thread only.
    std::string message;
    bool dropped = false;
    std::thread worker([&] {
        __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
        __user_cap_data_struct data[2] = {};
        if (::syscall(SYS_capget, &header, data) != 0)
            return;
        data[CAP_NET_RAW / 32].effective &= ~(1u << (CAP_NET_RAW % 32));
        data[CAP_NET_RAW / 32].permitted &= ~(1u << (CAP_NET_RAW % 32));
        if (::syscall(SYS_capset, &header, data) != 0)
            return;
        dropped = true;
        EcRawTransport t;
        message = t.open(kMaster).message;
    });
    worker.join();
    if (!dropped)
        QSKIP("could not drop CAP_NET_RAW in a helper thread");
    QVERIFY2(QString::fromStdString(message).contains("CAP_NET_RAW"), message.c_str());
    QVERIFY2(QString::fromStdString(message).contains("device.transport=udp"), message.c_str());
}

void TestEcRawTransport::framesOnTheWireArePaddedEtherCat()
{
    if (!m_skip.isEmpty())
        QSKIP(qPrintable(m_skip));
    // A capture socket (all protocols) on the master's end sees both directions.
    const int cap = ::socket(AF_PACKET, SOCK_RAW, htons(0x0003 /* ETH_P_ALL */));
    QVERIFY(cap >= 0);
    // The scan is read back afterwards: ~900 frames must fit in the capture's buffer
    // (the default, ~200 kB, holds about 250 of them).
    const int wanted = 8 << 20;
    if (::setsockopt(cap, SOL_SOCKET, SO_RCVBUFFORCE, &wanted, sizeof wanted) != 0)
        ::setsockopt(cap, SOL_SOCKET, SO_RCVBUF, &wanted, sizeof wanted);
    sockaddr_ll sll{};
    sll.sll_family = AF_PACKET;
    sll.sll_protocol = htons(0x0003);
    sll.sll_ifindex = static_cast<int>(if_nametoindex(kMaster));
    QVERIFY(::bind(cap, reinterpret_cast<sockaddr *>(&sll), sizeof sll) == 0);

    VirtualSegment segment;
    auto serverTransport = std::make_unique<EcRawTransport>();
    const std::uint8_t mac[6] = {0x02, 0, 0, 0, 0, 0x02};
    QVERIFY(serverTransport->open(kSegment, mac));
    serverTransport->setAnswerLikeEsc(true);
    SegmentServer server(segment, std::move(serverTransport));
    server.start();
    EcRawTransport t;
    QVERIFY(t.open(kMaster));
    EcMaster m(t);
    m.setFrameTimeoutUs(50000); // a loaded machine can delay the segment's thread
    const auto r = m.scan();
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.slaves().size(), std::size_t(3));
    std::this_thread::sleep_for(std::chrono::milliseconds(100)); // the last reply on the wire
    server.stop();

    int outgoing = 0;
    int incoming = 0;
    std::uint8_t buf[2048];
    for (;;) {
        sockaddr_ll from{};
        socklen_t len = sizeof from;
        const ssize_t n = ::recvfrom(cap, buf, sizeof buf, MSG_DONTWAIT,
                                     reinterpret_cast<sockaddr *>(&from), &len);
        if (n <= 0)
            break;
        // The kernel sends its own frames on a fresh link (IPv6 neighbour discovery):
        // only EtherType 0x88A4 belongs to the master and the segment.
        if (n >= 14 && !(buf[12] == 0x88 && buf[13] == 0xA4))
            continue;
        const std::uint8_t *payload = nullptr;
        std::size_t size = 0;
        QVERIFY2(unwrapEthernet(buf, static_cast<std::size_t>(n), &payload, &size),
                 "a non-EtherCAT frame on the private veth");
        QVERIFY(n >= 60);
        EcDatagramView v[EcFrame::kMaxDatagrams];
        int count = 0;
        std::vector<std::uint8_t> copy(payload, payload + size);
        QVERIFY(EcFrame::parse(copy.data(), copy.size(), v, EcFrame::kMaxDatagrams, &count) ==
                nullptr);
        if (from.sll_pkttype == PACKET_OUTGOING) {
            ++outgoing;
            for (int i = 0; i < 6; ++i)
                QCOMPARE(buf[i], std::uint8_t(0xFF)); // broadcast destination
            QCOMPARE(buf[6], std::uint8_t(0x01));     // SOEM's source 01:01:01:01:01:01
        } else {
            ++incoming;
            // As a real ESC: the destination unchanged, the master's source MAC with the
            // locally administered bit set.
            for (int i = 0; i < 6; ++i)
                QCOMPARE(buf[i], std::uint8_t(0xFF));
            QCOMPARE(buf[6], std::uint8_t(0x03));
            for (int i = 7; i < 12; ++i)
                QCOMPARE(buf[i], std::uint8_t(0x01));
        }
    }
    tpacket_stats stats{};
    socklen_t statsLen = sizeof stats;
    const bool haveStats = ::getsockopt(cap, SOL_PACKET, PACKET_STATISTICS, &stats, &statsLen) == 0;
    ::close(cap);
    if (haveStats && stats.tp_drops > 0)
        QSKIP(qPrintable(QString("the capture socket dropped %1 frames (its buffer could not be "
                                 "enlarged): the count below would be partial")
                             .arg(stats.tp_drops)));
    QVERIFY(outgoing > 10);
    // The wire agrees with the master's own accounting: every frame it sent is on the wire,
    // and every reply on the wire reached it. (Under load a request can go unanswered and be
    // retried: seen once in ~10 parallel runs, the master's counters then show it too.)
    QCOMPARE(std::uint64_t(outgoing), m.framesSent());
    QCOMPARE(std::uint64_t(incoming), m.framesReceived());
    QVERIFY2(incoming >= outgoing - 2,
             qPrintable(QString("%1 of %2 answered").arg(incoming).arg(outgoing)));
}

void TestEcRawTransport::closedLoopOverVeth()
{
    if (!m_skip.isEmpty())
        QSKIP(qPrintable(m_skip));
    VirtualSegment segment(SegmentConfig(), std::make_unique<riasmc::dev::FirstOrderPlant>(
                                                0.02, 0.5, 0.001, 0.0, "m", "A"));
    auto serverTransport = std::make_unique<EcRawTransport>();
    QVERIFY(serverTransport->open(kSegment));
    SegmentServer server(segment, std::move(serverTransport));
    server.start(60);
    EthercatDevice d;
    dev::Settings s;
    s["transport"] = std::string("raw");
    s["interface"] = std::string(kMaster);
    s["cycle_period"] = 0.005;
    s["io_priority"] = 50LL;
    s["frame_timeout_us"] = 100000LL; // see tst_ethercat_device: this VM wakes threads late
    s["sm_watchdog_ms"] = 1000LL;
    auto r = d.configure(s);
    QVERIFY2(r.ok, r.message.c_str());
    r = d.activate();
    QVERIFY2(r.ok, r.message.c_str());
    test::LoopConfig c;
    c.duration = 1.5;
    const test::LoopStats ls = test::runPacedLoop(d, c);
    const dev::DeviceStats ds = d.stats();
    QVERIFY(d.deactivate());
    d.cleanup();
    server.stop();
    // Fresh every cycle, unless the host delayed a reply by more than 50 ms (see
    // tst_ethercat_device).
    QVERIFY2(ls.ok == ls.cycles || d.ethercatStats().maxRoundTripUs > 50000.0,
             qPrintable(QString("ok %1 of %2").arg(ls.ok).arg(ls.cycles)));
    QCOMPARE(ds.lostFrames, std::uint64_t(0));
    QCOMPARE(ds.errorFrames, std::uint64_t(0));
    QCOMPARE(ds.framesSent, ds.framesReceived);
    QCOMPARE(d.ethercatStats().wkcErrors, std::uint64_t(0));
    const double yExpected = 4.0 * c.reference / 5.0; // K kp = 0.02 * 200 = 4
    QVERIFY2(std::abs(ls.lastY - yExpected) < 0.01 * yExpected,
             qPrintable(QString("y %1, expected %2").arg(ls.lastY).arg(yExpected)));
}

QTEST_GUILESS_MAIN(TestEcRawTransport)
#include "tst_ec_raw_transport.moc"
