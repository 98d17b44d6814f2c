// The master against the virtual segment over UDP on 127.0.0.1: scan and SII parsing,
// start-up to OP with the process image laid out as the protocol says, the configuration
// check's messages, a refused transition reported with slave and AL status code, and a
// segment that does not answer.

#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_udp_transport.h"
#include "ethercat_test_rig.h"

#include <QtTest>

#include <arpa/inet.h>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace riasmc::ec;
using namespace riasmc::ec::sim;
using riasmc::ec::test::UdpSegmentRig;

// Replies from the segment thread on a loaded 2-core machine can be several ms late: give
// them 50 ms (SOEM's 2 ms is for a wire), except where a timeout is the point.
constexpr long kPatientTimeoutUs = 50000;

class TestEcMaster : public QObject
{
    Q_OBJECT

private slots:
    void scanFindsTerminalsAndParsesSii();
    void startUpToOpLaysOutTheImage();
    void configurationCheckListsFoundAgainstExpected();
    void refusedTransitionNamesSlaveAndCode();
    void silentSegmentGivesClearMessage();
    void emptyDatagramFloodIsNotATimeout();
    void receiveDeadlineEndsDuringAFlood();
    void startUpResetsDistributedClocks();
    void startUpWaitsForSlowSlaves();
    void startUpSurvivesRepliesLaterThanTheFrameTimeout();
    void readRequestsCarryZeros();
};

// A UDP transport that keeps a copy of every read request's data as sent.
class RecordingTransport : public EcUdpTransport
{
public:
    bool send(const std::uint8_t *payload, std::size_t size) override
    {
        std::vector<std::uint8_t> copy(payload, payload + size);
        std::array<EcDatagramView, EcFrame::kMaxDatagrams> views{};
        int count = 0;
        if (!EcFrame::parse(copy.data(), copy.size(), views.data(), static_cast<int>(views.size()),
                            &count))
            for (int i = 0; i < count; ++i) {
                const EcDatagramView &v = views[static_cast<std::size_t>(i)];
                const Cmd c = static_cast<Cmd>(v.cmd);
                if (c == Cmd::APRD || c == Cmd::FPRD || c == Cmd::BRD || c == Cmd::LRD) {
                    ++reads;
                    for (int k = 0; k < v.length; ++k)
                        if (v.data[k] != 0) {
                            ++dirtyReads;
                            if (firstDirty.empty())
                                firstDirty = std::string(cmdName(v.cmd)) + " of register " +
                                             std::to_string(v.ado);
                            break;
                        }
                }
            }
        return EcUdpTransport::send(payload, size);
    }
    int reads = 0;
    int dirtyReads = 0;
    std::string firstDirty;
};

// A relay on 127.0.0.1 between the master and the segment that holds every frame from the
// master for a fixed delay before passing it on (replies go back at once): a segment, or a
// host, that answers later than the frame timeout for a while.
class DelayRelay
{
public:
    DelayRelay(int segmentPort, std::chrono::microseconds delay) : m_delayUs(delay.count())
    {
        m_front = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        m_back = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        ::bind(m_front, reinterpret_cast<sockaddr *>(&a), sizeof a);
        socklen_t len = sizeof a;
        ::getsockname(m_front, reinterpret_cast<sockaddr *>(&a), &len);
        m_port = ntohs(a.sin_port);
        m_segment.sin_family = AF_INET;
        m_segment.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        m_segment.sin_port = htons(static_cast<std::uint16_t>(segmentPort));
        m_thread = std::thread([this] { run(); });
    }
    ~DelayRelay()
    {
        m_stop = true;
        m_thread.join();
        ::close(m_front);
        ::close(m_back);
    }
    int port() const { return m_port; }
    int relayed() const { return m_relayed.load(); }
    void setDelay(std::chrono::microseconds delay) { m_delayUs = delay.count(); }

private:
    using Clock = std::chrono::steady_clock;
    struct Held
    {
        Clock::time_point due;
        std::vector<std::uint8_t> bytes;
    };
    void run()
    {
        std::vector<Held> held;
        sockaddr_in master{};
        std::uint8_t buffer[2048];
        while (!m_stop) {
            timeval tv{0, 200};
            fd_set fds;
            FD_ZERO(&fds);
            FD_SET(m_front, &fds);
            FD_SET(m_back, &fds);
            if (::select(std::max(m_front, m_back) + 1, &fds, nullptr, nullptr, &tv) > 0) {
                if (FD_ISSET(m_front, &fds)) {
                    socklen_t len = sizeof master;
                    const long n = ::recvfrom(m_front, buffer, sizeof buffer, 0,
                                              reinterpret_cast<sockaddr *>(&master), &len);
                    if (n > 0)
                        held.push_back({Clock::now() + std::chrono::microseconds(m_delayUs.load()),
                                        std::vector<std::uint8_t>(buffer, buffer + n)});
                }
                if (FD_ISSET(m_back, &fds)) {
                    const long n = ::recv(m_back, buffer, sizeof buffer, 0);
                    if (n > 0)
                        ::sendto(m_front, buffer, static_cast<std::size_t>(n), 0,
                                 reinterpret_cast<sockaddr *>(&master), sizeof master);
                }
            }
            const auto now = Clock::now();
            for (auto it = held.begin(); it != held.end();) {
                if (it->due > now) {
                    ++it;
                    continue;
                }
                ::sendto(m_back, it->bytes.data(), it->bytes.size(), 0,
                         reinterpret_cast<sockaddr *>(&m_segment), sizeof m_segment);
                ++m_relayed;
                it = held.erase(it);
            }
        }
    }

    std::atomic<long long> m_delayUs;
    int m_front = -1;
    int m_back = -1;
    int m_port = 0;
    sockaddr_in m_segment{};
    std::atomic<bool> m_stop{false};
    std::atomic<int> m_relayed{0};
    std::thread m_thread;
};

// Start-up runs outside the real-time loop, on a host that may be busy for a while: replies
// 6 ms late, three times the default 2 ms frame timeout, through the scan, the SII reads and
// the mapping, delay the start-up but do not fail it (each resend of a start-up frame waits
// twice as long as the one before). Before, every resend waited 2 ms, every reply came in as
// a stale one, and the scan failed. The cyclic exchange keeps its frame timeout: the relay
// answers at once again before OP, which needs process data.
void TestEcMaster::startUpSurvivesRepliesLaterThanTheFrameTimeout()
{
    UdpSegmentRig rig;
    DelayRelay relay(rig.port(), std::chrono::microseconds(6000));
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", relay.port()));
    EcMaster m(t);
    QCOMPARE(m.frameTimeoutUs(), 2000L); // the default
    auto r = m.scan();
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.slaves().size(), std::size_t(3));
    QCOMPARE(m.slaves()[1].product, kProductEL4102);
    r = m.configureMailboxes();
    QVERIFY2(r.ok, r.message.c_str());
    r = m.mapProcessData();
    QVERIFY2(r.ok, r.message.c_str());
    QVERIFY(relay.relayed() > 0);
    relay.setDelay(std::chrono::microseconds(0));
    r = m.goOperational();
    QVERIFY2(r.ok, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateOp));
    r = m.stop();
    QVERIFY2(r.ok, r.message.c_str());
}

// Terminals far slower than the defaults: the master must poll the EEPROM busy bit and AL
// status rather than assume instant transitions (the simulator refuses a request made before
// the previous one was carried out, and shows stale EEPROM data while busy:
// tst_virtual_segment's requestWithoutWaitingIsRefused and eepromStaysBusyForItsReadTime).
void TestEcMaster::startUpWaitsForSlowSlaves()
{
    SegmentConfig cfg;
    cfg.timing.eepromRead = 0.002;
    cfg.timing.initToPreOp = 0.100;
    cfg.timing.preOpToSafeOp = 0.300;
    cfg.timing.safeOpToOp = 0.200;
    cfg.timing.stepDown = 0.050;
    UdpSegmentRig rig(cfg);
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    m.setEepromTimeoutMs(200);
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point since) {
        return std::chrono::duration<double>(Clock::now() - since).count();
    };
    auto r = m.scan();
    QVERIFY2(r.ok, r.message.c_str());
    const std::uint32_t products[] = {kProductEK1100, kProductEL4102, kProductEL3102};
    for (int i = 0; i < 3; ++i) {
        const EcSlave &s = m.slaves()[static_cast<std::size_t>(i)];
        QCOMPARE(s.vendor, kVendorBeckhoff);
        QCOMPARE(s.product, products[i]); // the SII read right despite the slow EEPROM
        QCOMPARE(s.name, std::string(terminalName(products[i])));
        QVERIFY2(rig.segment().eepromBusyReads(i + 1) > 0, "the master polled the busy bit");
    }
    QCOMPARE(m.slaves()[2].inputBytes(), 6);
    auto t0 = Clock::now();
    r = m.configureMailboxes();
    QVERIFY2(r.ok, r.message.c_str());
    const double preop = seconds(t0);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStatePreOp));
    t0 = Clock::now();
    r = m.mapProcessData();
    QVERIFY2(r.ok, r.message.c_str());
    const double safeop = seconds(t0);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateSafeOp));
    t0 = Clock::now();
    r = m.goOperational();
    QVERIFY2(r.ok, r.message.c_str());
    const double op = seconds(t0);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateOp));
    // It waited as long as the terminals took (and returned only when they were there).
    QVERIFY2(preop >= 0.100 && safeop >= 0.300 && op >= 0.200,
             qPrintable(QString("%1 %2 %3").arg(preop).arg(safeop).arg(op)));
    qInfo("PREOP after %.0f ms, SAFEOP after %.0f ms, OP after %.0f ms", preop * 1e3, safeop * 1e3,
          op * 1e3);
    r = m.stop();
    QVERIFY2(r.ok, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

void TestEcMaster::startUpResetsDistributedClocks()
{
    UdpSegmentRig rig;
    for (int p = 1; p <= 3; ++p) {
        rig.segment().setRegisterByte(p, reg::kDcSyncActivation, 0x07); // SYNC0+1 left active
    }
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    QVERIFY(m.scan());
    for (int p = 1; p <= 3; ++p) {
        QCOMPARE(rig.segment().registerByte(p, reg::kDcSyncActivation), std::uint8_t(0));
        QCOMPARE(rig.segment().registerByte(p, reg::kDcSpeedCounterStart + 1), std::uint8_t(0x10));
        // (The system time 0x0910 keeps running: a write there only feeds the drift filter.)
        QVERIFY(m.slaves()[static_cast<std::size_t>(p - 1)].hasDc());
    }
}

// A UDP injector: a flood of empty datagrams, then a real payload, to a UDP endpoint (the
// segment side, which accepts datagrams from anyone; the master's side shares the same
// receive()). The empty ones are neither a reply nor a timeout.
void TestEcMaster::emptyDatagramFloodIsNotATimeout()
{
    EcUdpTransport server;
    QVERIFY(server.openServer("127.0.0.1", 0));
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    QVERIFY(fd >= 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(server.boundPort()));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::atomic<bool> stop{false};
    std::thread flood([&] {
        for (int i = 0; i < 150 && !stop; ++i) // fewer than the socket buffer holds
            ::sendto(fd, "", 0, 0, reinterpret_cast<sockaddr *>(&to), sizeof to);
        const std::uint8_t real[4] = {1, 2, 3, 4};
        ::sendto(fd, real, sizeof real, 0, reinterpret_cast<sockaddr *>(&to), sizeof to);
    });
    std::uint8_t buffer[64];
    const long n = server.receive(buffer, sizeof buffer, 2000000);
    stop = true;
    flood.join();
    ::close(fd);
    qInfo("%llu empty datagrams skipped", static_cast<unsigned long long>(server.emptyDatagrams()));
    QCOMPARE(n, 4L);
    QCOMPARE(buffer[3], std::uint8_t(4));
    QVERIFY(server.emptyDatagrams() > 0);
    // Only empty datagrams until the timeout: a timeout (0), after the whole wait.
    const int fd2 = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    for (int i = 0; i < 50; ++i)
        ::sendto(fd2, "", 0, 0, reinterpret_cast<sockaddr *>(&to), sizeof to);
    const auto t0 = std::chrono::steady_clock::now();
    QCOMPARE(server.receive(buffer, sizeof buffer, 100000), 0L);
    QVERIFY(std::chrono::steady_clock::now() - t0 >= std::chrono::milliseconds(99));
    ::close(fd2);
}

// The wait both transports' receive() share: a socket that never stops being readable (a
// flood of frames to skip) does not hold it past its deadline: one last look, then 0.
void TestEcMaster::receiveDeadlineEndsDuringAFlood()
{
    int fds[2];
    QVERIFY(::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0, fds) == 0);
    std::atomic<bool> stop{false};
    std::atomic<bool> flooding{true};
    std::thread flood([&] {
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (!stop && std::chrono::steady_clock::now() < until)
            ::send(fds[1], "x", 1, MSG_DONTWAIT);
        flooding = false;
    });
    ReceiveDeadline deadline(50000); // 50 ms
    int looks = 0, r = 0;
    char byte = 0;
    while ((r = deadline.wait(fds[0])) > 0) {
        ++looks;
        ::recv(fds[0], &byte, 1, MSG_DONTWAIT); // skipped, as a frame that is not a reply
    }
    const bool floodStillOn = flooding;
    const int again = deadline.wait(fds[0]); // past the deadline: 0 from then on
    stop = true;
    flood.join();
    ::close(fds[0]);
    ::close(fds[1]);
    qInfo("%d frames skipped before the deadline", looks);
    QCOMPARE(r, 0);
    QCOMPARE(again, 0);
    QVERIFY(looks > 0);
    QVERIFY2(floodStillOn, "the wait ended only when the flood did");
}

// A read request carries zeros: the EEPROM status polls used to resend the last reply's
// bytes (e.g. 0x0040, the 8-byte-read bit) in their data.
void TestEcMaster::readRequestsCarryZeros()
{
    UdpSegmentRig rig;
    RecordingTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    const auto r = m.scan();
    QVERIFY2(r.ok, r.message.c_str());
    QVERIFY(m.configureMailboxes().ok);
    QVERIFY(t.reads > 100);
    QVERIFY2(t.dirtyReads == 0, (std::to_string(t.dirtyReads) + " of " + std::to_string(t.reads) +
                                 " reads carried data, first " + t.firstDirty)
                                    .c_str());
}

void TestEcMaster::scanFindsTerminalsAndParsesSii()
{
    UdpSegmentRig rig;
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    const auto r = m.scan();
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.slaves().size(), std::size_t(3));
    const std::uint32_t products[] = {kProductEK1100, kProductEL4102, kProductEL3102};
    for (int i = 0; i < 3; ++i) {
        const EcSlave &s = m.slaves()[static_cast<std::size_t>(i)];
        QCOMPARE(s.position, i + 1);
        QCOMPARE(s.station, std::uint16_t(0x1001 + i));
        QCOMPARE(s.vendor, kVendorBeckhoff);
        QCOMPARE(s.product, products[i]);
        QCOMPARE(s.name, std::string(terminalName(products[i])));
        QVERIFY(s.description.rfind(s.name, 0) == 0); // "EL4102 2Ch. Ana. Output 0-10V"
        QCOMPARE(s.hasMailbox(), i > 0);
    }
    const EcSlave &el4102 = m.slaves()[1];
    QCOMPARE(el4102.mailboxOutStart, std::uint16_t(0x1000));
    QCOMPARE(el4102.mailboxOutSize, std::uint16_t(128));
    QCOMPARE(el4102.mailboxInStart, std::uint16_t(0x1080));
    QCOMPARE(el4102.syncManagers.size(), std::size_t(4));
    QCOMPARE(el4102.outputSm, 2);
    QCOMPARE(el4102.syncManagers[2].start, std::uint16_t(0x1100));
    QCOMPARE(el4102.outputBytes(), 4); // 2 x INT16
    QCOMPARE(el4102.inputBytes(), 0);
    const EcSlave &el3102 = m.slaves()[2];
    QCOMPARE(el3102.inputSm, 3);
    QCOMPARE(el3102.inputBytes(), 6); // 2 x (U8 + INT16); the unassigned 0x1A02 is skipped
    QCOMPARE(el3102.outputBytes(), 0);
    // Every slave answered the station address it was given.
    std::uint8_t st[2] = {};
    QCOMPARE(m.command(Cmd::FPRD, 0x1003, reg::kStationAddress, st, 2), 1);
    QCOMPARE(getU16(st), std::uint16_t(0x1003));
}

void TestEcMaster::startUpToOpLaysOutTheImage()
{
    UdpSegmentRig rig;
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    QVERIFY(m.scan());
    QVERIFY(m.checkConfiguration({kProductEK1100, kProductEL4102, kProductEL3102}));
    auto r = m.configureMailboxes();
    QVERIFY2(r.ok, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStatePreOp));
    r = m.mapProcessData();
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.outputSize(), 4);
    QCOMPARE(m.inputSize(), 6);
    QCOMPARE(m.expectedWkc(), 3); // 2 x 1 output slave + 1 input slave
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateSafeOp));
    // Outputs from logical 0 (EL4102 FMMU0, write), then inputs (EL3102 FMMU0, read).
    std::uint8_t f[16] = {};
    QCOMPARE(m.command(Cmd::FPRD, 0x1002, reg::kFmmu0, f, 16), 1);
    QCOMPARE(getU32(f), 0u);
    QCOMPARE(getU16(f + 4), std::uint16_t(4));
    QCOMPARE(getU16(f + 8), std::uint16_t(0x1100));
    QCOMPARE(f[11], kFmmuWrite);
    QCOMPARE(m.command(Cmd::FPRD, 0x1003, reg::kFmmu0, f, 16), 1);
    QCOMPARE(getU32(f), 4u);
    QCOMPARE(getU16(f + 4), std::uint16_t(6));
    QCOMPARE(f[11], kFmmuRead);
    r = m.goOperational();
    QVERIFY2(r.ok, r.message.c_str());
    const EcCycleResult c = m.exchange();
    QVERIFY(c.ok());
    QCOMPARE(c.wkc, std::uint16_t(3));
    QVERIFY(c.alValid);
    QCOMPARE(c.alStatusOr, std::uint8_t(kStateOp));
    r = m.stop();
    QVERIFY2(r.ok, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

void TestEcMaster::configurationCheckListsFoundAgainstExpected()
{
    UdpSegmentRig rig;
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    QVERIFY(m.scan());
    auto r = m.checkConfiguration({kProductEK1100, kProductEL4102, kProductEL3102, kProductEL3102});
    QVERIFY(!r.ok);
    QString msg = QString::fromStdString(r.message);
    QVERIFY2(msg.contains("position 4: EL3102 (0x0C1E3052) is missing"), qPrintable(msg));
    QVERIFY2(msg.contains("Found: 1: EK1100 (0x044C2C52), 2: EL4102 (0x10063052), 3: EL3102 "
                          "(0x0C1E3052)."),
             qPrintable(msg));
    QVERIFY2(msg.contains("Expected: 1: EK1100"), qPrintable(msg));
    r = m.checkConfiguration({kProductEK1100, kProductEL3102, kProductEL4102});
    QVERIFY(!r.ok);
    msg = QString::fromStdString(r.message);
    QVERIFY2(msg.contains("position 2: found EL4102 (0x10063052), expected EL3102 (0x0C1E3052)"),
             qPrintable(msg));
    QVERIFY2(msg.contains("position 3: found EL3102 (0x0C1E3052), expected EL4102 (0x10063052)"),
             qPrintable(msg));
    r = m.checkConfiguration({kProductEK1100, kProductEL4102});
    QVERIFY(!r.ok);
    QVERIFY(QString::fromStdString(r.message).contains("position 3: unexpected EL3102"));
}

void TestEcMaster::refusedTransitionNamesSlaveAndCode()
{
    UdpSegmentRig rig;
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", rig.port()));
    EcMaster m(t);
    m.setFrameTimeoutUs(kPatientTimeoutUs);
    QVERIFY(m.scan());
    QVERIFY(m.configureMailboxes());
    // The EL3102's input SM with 4 instead of 6 bytes and no FMMU, then SAFEOP.
    std::uint8_t sm[8] = {0x80, 0x11, 4, 0, 0x20, 0, 1, 0};
    QCOMPARE(m.command(Cmd::FPWR, 0x1003, reg::kSm0 + 24, sm, 8), 1);
    const auto r = m.requestState(kStateSafeOp);
    QVERIFY(!r.ok);
    const QString msg = QString::fromStdString(r.message);
    QVERIFY2(msg.contains("transition to SAFEOP was refused"), qPrintable(msg));
    QVERIFY2(msg.contains("EL3102 at position 3 (station 0x1003, product 0x0C1E3052) is in "
                          "PREOP+ERR, AL status code 0x001E (invalid input configuration)"),
             qPrintable(msg));
    // The EL4102's SM2 was cleared by the scan: wrong start -> 0x0017.
    QVERIFY2(msg.contains("EL4102 at position 2") && msg.contains("0x0017"), qPrintable(msg));
    QCOMPARE(rig.segment().alStatusCode(3), std::uint16_t(0x001E));
}

void TestEcMaster::silentSegmentGivesClearMessage()
{
    int port = 0;
    {
        EcUdpTransport probe; // find a free port, then leave it closed: nobody listens
        QVERIFY(probe.openServer("127.0.0.1", 0));
        port = probe.boundPort();
    }
    EcUdpTransport t;
    QVERIFY(t.openClient("127.0.0.1", port));
    EcMaster m(t);
    m.setFrameTimeoutUs(3000);
    const auto r = m.scan();
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains(
                 QString("no reply from the segment over udp 127.0.0.1:%1").arg(port)),
             r.message.c_str());
}

QTEST_GUILESS_MAIN(TestEcMaster)
#include "tst_ec_master.moc"
