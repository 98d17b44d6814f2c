// CoE over the mailbox, the master's client against the simulator's SDO server over UDP on
// 127.0.0.1: expedited, normal and segmented uploads, downloads (expedited, segmented),
// abort codes for bad index, subindex, wrong size, read-only and wrong state, a timeout, an
// emergency kept while waiting, every frame of an exchange lost and recovered, the PDO
// assignment read over CoE (and changed in PREOP), the identity cross-check, FMMUs that map
// registers (as an independent master maps SM1's status), the DL status of a line and DC.

#include "devices/ethercat/ec_coe.h"
#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_udp_transport.h"
#include "ethercat_test_rig.h"

#include <QtTest>

using namespace riasmc::ec;
using namespace riasmc::ec::sim;
using riasmc::ec::test::UdpSegmentRig;

constexpr long kPatientTimeoutUs = 50000;

class TestEcCoe : public QObject
{
    Q_OBJECT

private slots:
    void expeditedAndNormalUploads();
    void segmentedUploadThroughASmallMailbox();
    void downloadsChangeWhatTheTerminalSends();
    void segmentedDownloadReachesTheServer();
    void abortCodesAreNamed_data();
    void abortCodesAreNamed();
    void assignmentWritableInPreOpOnly();
    void silentMailboxTimesOut();
    void emergencyIsKeptWhileWaiting();
    void lostReplyIsRepeated();
    void lateWriteReplyDoesNotDeliverTheRequestTwice();
    void lostMailboxFrameIsRecovered_data();
    void lostMailboxFrameIsRecovered();
    void pdoAssignmentReadOverCoe();
    void missingAssignmentObjectKeepsTheSiiPdos();
    void identityMismatchIsRefused();
    void fmmuMapsARegister();
    void lineTopologyAndDc();
};

namespace {

struct Bus
{
    explicit Bus(SegmentConfig cfg = SegmentConfig()) : rig(std::move(cfg))
    {
        if (!t.openClient("127.0.0.1", rig.port()))
            throw std::runtime_error("no UDP client");
        m.setFrameTimeoutUs(kPatientTimeoutUs);
    }
    bool toPreOp() { return m.scan().ok && m.configureMailboxes().ok; }
    const EcSlave &slave(int position)
    {
        return m.slaves()[static_cast<std::size_t>(position - 1)];
    }
    UdpSegmentRig rig;
    EcUdpTransport t;
    EcMaster m{t};
};

std::string str(const std::vector<std::uint8_t> &v)
{
    return std::string(v.begin(), v.end());
}

} // namespace

void TestEcCoe::expeditedAndNormalUploads()
{
    Bus b;
    QVERIFY(b.toPreOp());
    std::uint32_t product = 0;
    auto r = b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 2, &product); // expedited, 4 bytes
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(product, kProductEL3102);
    std::uint32_t count = 0;
    QVERIFY(b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 0, &count).ok); // 1 byte
    QCOMPARE(count, 4u);
    std::vector<std::uint8_t> name;
    r = b.m.coe().upload(b.slave(2), 0x1008, 0, &name); // 6 bytes: normal transfer
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(str(name), std::string("EL4102"));
}

void TestEcCoe::segmentedUploadThroughASmallMailbox()
{
    SegmentConfig cfg;
    cfg.layout.mailboxOutSize = 16; // initiate reply: no room for data, 7 bytes per segment
    cfg.layout.mailboxInSize = 16;
    cfg.layout.mailboxIn = 0x1010;
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    std::vector<std::uint8_t> v;
    auto r = b.m.coe().upload(b.slave(3), 0x1008, 0, &v);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(str(v), std::string("EL3102"));
    // The mapping object entries are 4 bytes: expedited even through 16 bytes.
    std::uint32_t entry = 0;
    QVERIFY(b.m.coe().uploadUnsigned(b.slave(3), 0x1A00, 2, &entry).ok);
    QCOMPARE(entry, 0x31010210u); // 0x3101:02, 16 bit
}

void TestEcCoe::downloadsChangeWhatTheTerminalSends()
{
    Bus b;
    QVERIFY(b.toPreOp());
    // EL3102 user scale on channel 1: offset 100 counts.
    QVERIFY(b.m.coe().download(b.slave(3), 0x8000, 0x11, {100, 0}).ok);
    QVERIFY(b.m.coe().download(b.slave(3), 0x8000, 0x01, {1}).ok);
    QCOMPARE(b.rig.segment().coeValue(3, 0x8000, 0x11), 100LL);
    QVERIFY(b.m.mapProcessData().ok);
    QVERIFY(b.m.goOperational().ok);
    QVERIFY(b.m.exchange().ok());
    // The plant is at rest (y = 0, 0 V): the channel sends the offset.
    const EcSlave &in = b.slave(3);
    QCOMPARE(int(getI16(b.m.inputs() + in.inputOffset + 1)), 100);
    QCOMPARE(int(getI16(b.m.inputs() + in.inputOffset + 4)), 0); // channel 2 unscaled
    QVERIFY(b.m.stop().ok);
}

void TestEcCoe::segmentedDownloadReachesTheServer()
{
    SegmentConfig cfg;
    cfg.layout.mailboxOutSize = 16;
    cfg.layout.mailboxInSize = 16;
    cfg.layout.mailboxIn = 0x1010;
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    // 12 bytes into a 16-byte mailbox: an initiate without data and two segments; the server
    // collects them all and only then judges the size (a UDINT): 0x06070012, too long.
    const std::vector<std::uint8_t> data{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
    const auto r = b.m.coe().download(b.slave(2), 0x8000, 0x12, data);
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find("0x06070012 (data type does not match, length of service parameter "
                            "too high)") != std::string::npos,
             r.message.c_str());
    // The same 4 bytes expedited are taken.
    QVERIFY(b.m.coe().download(b.slave(2), 0x8000, 0x12, {0, 0, 2, 0}).ok);
    QCOMPARE(b.rig.segment().coeValue(2, 0x8000, 0x12), 0x20000LL);
}

void TestEcCoe::abortCodesAreNamed_data()
{
    QTest::addColumn<int>("index");
    QTest::addColumn<int>("sub");
    QTest::addColumn<QByteArray>("data");
    QTest::addColumn<QString>("expected");
    QTest::newRow("no object") << 0x2345 << 1 << QByteArray()
                               << "SDO 0x2345:01 read: aborted with 0x06020000 (object does "
                                  "not exist in the object dictionary)";
    QTest::newRow("no subindex") << 0x1018 << 9 << QByteArray()
                                 << "aborted with 0x06090011 (subindex does not exist)";
    QTest::newRow("read-only") << 0x1018 << 2 << QByteArray("\x01\x02\x03\x04", 4)
                               << "SDO 0x1018:02 write: aborted with 0x06010002 (attempt to "
                                  "write a read-only object)";
    QTest::newRow("wrong size") << 0x8000 << 0x11 << QByteArray("\x01", 1)
                                << "aborted with 0x06070013 (data type does not match, length "
                                   "of service parameter too low)";
    QTest::newRow("bad PDO in the assignment")
        << 0x1C12 << 1 << QByteArray("\x00\x1A", 2) << "0x06090030 (value range of parameter";
}

void TestEcCoe::abortCodesAreNamed()
{
    QFETCH(int, index);
    QFETCH(int, sub);
    QFETCH(QByteArray, data);
    QFETCH(QString, expected);
    Bus b;
    QVERIFY(b.toPreOp());
    riasmc::dev::Result r;
    if (data.isEmpty()) {
        std::vector<std::uint8_t> v;
        r = b.m.coe().upload(b.slave(2), static_cast<std::uint16_t>(index),
                             static_cast<std::uint8_t>(sub), &v);
    } else {
        r = b.m.coe().download(b.slave(2), static_cast<std::uint16_t>(index),
                               static_cast<std::uint8_t>(sub),
                               std::vector<std::uint8_t>(data.begin(), data.end()));
    }
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find(expected.toStdString()) != std::string::npos, r.message.c_str());
    QVERIFY2(r.message.find("EL4102 at position 2") != std::string::npos, r.message.c_str());
}

void TestEcCoe::assignmentWritableInPreOpOnly()
{
    Bus b;
    QVERIFY(b.toPreOp());
    QVERIFY(b.m.mapProcessData().ok); // SAFEOP
    const auto r = b.m.coe().download(b.slave(2), 0x1C12, 0, {0});
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find("0x08000022 (data cannot be transferred or stored because of the "
                            "present device state)") != std::string::npos,
             r.message.c_str());
    QVERIFY(b.m.stop().ok);
}

void TestEcCoe::silentMailboxTimesOut()
{
    SegmentConfig cfg;
    cfg.timing.mailboxReply = 5.0; // the firmware never answers in time
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    b.m.coe().setResponseTimeoutMs(150);
    std::vector<std::uint8_t> v;
    QElapsedTimer timer;
    timer.start();
    const auto r = b.m.coe().upload(b.slave(3), 0x1008, 0, &v);
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find("SDO 0x1008:00 read: no reply within 150 ms") != std::string::npos,
             r.message.c_str());
    QVERIFY(timer.elapsed() < 2000);
}

void TestEcCoe::emergencyIsKeptWhileWaiting()
{
    Bus b;
    QVERIFY(b.toPreOp());
    b.rig.segment().postEmergency(3, 0x5530, 0x81);
    std::uint32_t product = 0;
    QVERIFY(b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 2, &product).ok);
    QCOMPARE(product, kProductEL3102);
    QCOMPARE(b.m.coe().emergencies().size(), std::size_t(1));
    const EcEmergency &e = b.m.coe().emergencies()[0];
    QCOMPARE(e.position, 3);
    QCOMPARE(e.errorCode, std::uint16_t(0x5530));
    QCOMPARE(e.errorRegister, std::uint8_t(0x81));
    const std::string text = e.describe(b.slave(3));
    QVERIFY2(text.find("EL3102 at position 3") != std::string::npos &&
                 text.find("CoE emergency 0x5530, error register 0x81, data 11 22 33 44 55") !=
                     std::string::npos,
             text.c_str());
}

void TestEcCoe::lostReplyIsRepeated()
{
    Bus b;
    QVERIFY(b.toPreOp());
    // The reply frame of the mailbox read is lost: the read emptied SM1, the data are gone.
    b.rig.segment().loseRepliesOfReads(b.slave(2).mailboxInStart, 1);
    std::vector<std::uint8_t> v;
    const auto r = b.m.coe().upload(b.slave(2), 0x1008, 0, &v);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(str(v), std::string("EL4102"));
    QCOMPARE(b.m.coe().repeats(), 1);
    QCOMPARE(b.rig.segment().mailboxRepeats(2), 1);
}

// The reply to the mailbox write is lost (the request was taken). Resending it would deliver
// it twice; a terminal that does not drop a repeated counter (as an ESC emulation we did not
// write does) then answers twice, and the second answer was taken for the next request's.
void TestEcCoe::lateWriteReplyDoesNotDeliverTheRequestTwice()
{
    SegmentConfig cfg;
    cfg.answerRepeatedMailboxes = true;
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    b.rig.segment().loseRepliesOfWrites(b.slave(3).mailboxOutStart, 1);
    std::uint32_t v = 0;
    auto r = b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 1, &v);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(v, kVendorBeckhoff);
    r = b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 2, &v);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(v, kProductEL3102);
    r = b.m.coe().uploadUnsigned(b.slave(3), 0x1018, 3, &v);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(v, 0x00140000u);
}

// Each frame of an SDO exchange lost on its own, on its way to the terminal or back: the
// mailbox write, the read of the reply, the status polls, the repeat request; in a normal
// upload, a segmented one (the second request or reply lost) and a download. The SDO
// completes with the right value, the repeat asked for exactly when the ESC released a mail
// whose reply was lost, and the next SDO is not confused by it.
void TestEcCoe::lostMailboxFrameIsRecovered_data()
{
    using Lose = VirtualSegment::Lose;
    QTest::addColumn<int>("cmd");
    QTest::addColumn<int>("address"); // -1 mailbox out (SM0), -2 mailbox in (SM1)
    QTest::addColumn<int>("where");
    QTest::addColumn<int>("skip");
    QTest::addColumn<bool>("small"); // 16-byte mailboxes: 0x1008 in segments
    QTest::addColumn<bool>("download");
    QTest::addColumn<int>("repeats"); // mailbox repeats the master must have asked for
    const int fpwr = int(Cmd::FPWR), fprd = int(Cmd::FPRD);
    const int req = int(Lose::Request), rep = int(Lose::Reply);
    QTest::newRow("write lost") << fpwr << -1 << req << 0 << false << false << 0;
    QTest::newRow("write's reply lost") << fpwr << -1 << rep << 0 << false << false << 0;
    QTest::newRow("read lost") << fprd << -2 << req << 0 << false << false << 0;
    QTest::newRow("read's reply lost") << fprd << -2 << rep << 0 << false << false << 1;
    QTest::newRow("SM0/SM1 status read lost") << fprd << 0x0805 << req << 0 << false << false << 0;
    QTest::newRow("SM1 status reply lost") << fprd << 0x080D << rep << 0 << false << false << 0;
    QTest::newRow("segment request lost") << fpwr << -1 << req << 1 << true << false << 0;
    QTest::newRow("segment request's reply lost") << fpwr << -1 << rep << 1 << true << false << 0;
    QTest::newRow("segment read lost") << fprd << -2 << req << 1 << true << false << 0;
    QTest::newRow("segment's reply lost") << fprd << -2 << rep << 1 << true << false << 1;
    QTest::newRow("download write lost") << fpwr << -1 << req << 0 << false << true << 0;
    QTest::newRow("download write's reply lost") << fpwr << -1 << rep << 0 << false << true << 0;
    QTest::newRow("download reply's read lost") << fprd << -2 << rep << 0 << false << true << 1;
}

void TestEcCoe::lostMailboxFrameIsRecovered()
{
    QFETCH(int, cmd);
    QFETCH(int, address);
    QFETCH(int, where);
    QFETCH(int, skip);
    QFETCH(bool, small);
    QFETCH(bool, download);
    QFETCH(int, repeats);
    SegmentConfig cfg;
    if (small) {
        cfg.layout.mailboxOutSize = 16;
        cfg.layout.mailboxInSize = 16;
        cfg.layout.mailboxIn = 0x1010;
    }
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    const EcSlave &el3102 = b.slave(3);
    const auto ado = static_cast<std::uint16_t>(address == -1   ? el3102.mailboxOutStart
                                                : address == -2 ? el3102.mailboxInStart
                                                                : address);
    b.rig.segment().loseFrames(static_cast<Cmd>(cmd), ado, static_cast<VirtualSegment::Lose>(where),
                               1, skip);
    if (download) {
        const auto r = b.m.coe().download(el3102, 0x8000, 0x11, {100, 0});
        QVERIFY2(r.ok, r.message.c_str());
        QCOMPARE(b.rig.segment().coeValue(3, 0x8000, 0x11), 100LL);
    } else {
        std::vector<std::uint8_t> v;
        const auto r = b.m.coe().upload(el3102, 0x1008, 0, &v);
        QVERIFY2(r.ok, r.message.c_str());
        QCOMPARE(str(v), std::string("EL3102"));
    }
    QCOMPARE(b.rig.segment().framesLostByRule(), 1); // the fault did happen
    QCOMPARE(b.m.coe().repeats(), repeats);
    QCOMPARE(b.rig.segment().mailboxRepeats(3), repeats);
    // The next exchange is not confused by the one that lost a frame.
    std::uint32_t product = 0;
    const auto r = b.m.coe().uploadUnsigned(el3102, 0x1018, 2, &product);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(product, kProductEL3102);
}

void TestEcCoe::pdoAssignmentReadOverCoe()
{
    SegmentConfig cfg;
    cfg.el3102Pdo = El3102Pdo::Legacy;
    Bus b(cfg);
    QVERIFY(b.toPreOp());
    // Another tool changed the assignment in PREOP: standard PDOs instead of the SII's.
    QVERIFY(b.m.coe().download(b.slave(3), 0x1C13, 0, {0}).ok);
    QVERIFY(b.m.coe().download(b.slave(3), 0x1C13, 1, {0x02, 0x1A}).ok);
    QVERIFY(b.m.coe().download(b.slave(3), 0x1C13, 2, {0x04, 0x1A}).ok);
    QVERIFY(b.m.coe().download(b.slave(3), 0x1C13, 0, {2}).ok);
    const auto r = b.m.readCoeConfiguration();
    QVERIFY2(r.ok, r.message.c_str());
    const EcSlave &in = b.slave(3);
    QVERIFY(in.pdosFromCoe);
    QCOMPARE(in.inputBytes(), 8);
    QVERIFY2(in.describePdos(true).rfind("TxPDO 0x1A02 {0x6000:01 1 bit, ", 0) == 0,
             in.describePdos(true).c_str());
    QCOMPARE(in.coeName, std::string("EL3102"));
    QCOMPARE(in.coeSoftware, std::string("03"));
    const EcSlave &out = b.slave(2);
    QCOMPARE(out.describePdos(false),
             std::string("RxPDO 0x1600 {0x3001:01 16 bit}, RxPDO 0x1601 {0x3002:01 16 bit}"));
    // And the terminal sends that: SAFEOP needs the 8-byte SM3.
    QVERIFY(b.m.mapProcessData().ok);
    QVERIFY(b.m.stop().ok);
}

// An output terminal whose dictionary has no 0x1C13 (as an independent ESC emulation builds
// it from an ESI without TxPDOs): its inputs stay the SII's (none), its outputs from CoE.
void TestEcCoe::missingAssignmentObjectKeepsTheSiiPdos()
{
    Bus b;
    QVERIFY(b.toPreOp());
    b.rig.segment().removeCoeObject(2, 0x1C13);
    const auto r = b.m.readCoeConfiguration();
    QVERIFY2(r.ok, r.message.c_str());
    QVERIFY(b.slave(2).pdosFromCoe);
    QCOMPARE(b.slave(2).outputBytes(), 4);
    QCOMPARE(b.slave(2).inputBytes(), 0);
    // Without 0x1C12 as well as an abort other than "no object", it is refused.
    b.rig.segment().removeCoeObject(3, 0x1A00);
    const auto r2 = b.m.readCoeConfiguration();
    QVERIFY(!r2.ok);
    QVERIFY2(r2.message.find("SDO 0x1A00:00 read: aborted with 0x06020000") != std::string::npos,
             r2.message.c_str());
}

void TestEcCoe::identityMismatchIsRefused()
{
    Bus b;
    QVERIFY(b.toPreOp());
    b.rig.segment().setCoeProduct(3, 0x0C1F3052); // an EL3103's firmware under an EL3102's SII
    const auto r = b.m.readCoeConfiguration();
    QVERIFY(!r.ok);
    for (const char *part : {"EL3102 at position 3", "identity mismatch",
                             "product code 0x0C1F3052 in CoE 0x1018:02 but 0x0C1E3052 in the SII"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
}

void TestEcCoe::fmmuMapsARegister()
{
    Bus b;
    QVERIFY(b.toPreOp());
    // As SOEM does: an FMMU of the EL4102 reads its SM1 status 0x080D into logical 0x100.
    std::uint8_t f[16] = {};
    putU32(f, 0x100);
    putU16(f + 4, 1);
    f[7] = 7;
    putU16(f + 8, 0x080D);
    f[11] = kFmmuRead;
    f[12] = 1;
    QCOMPARE(b.m.command(Cmd::FPWR, b.slave(2).station, reg::kFmmu0 + 2 * reg::kFmmuSize, f, 16),
             1);
    b.rig.segment().postEmergency(2, 0x1234); // fills SM1: status bit 3
    QTest::qWait(20);
    std::uint8_t d[1] = {};
    for (int k = 0; k < 20 && !(d[0] & 0x08); ++k) {
        QCOMPARE(b.m.command(Cmd::LRD, 0x100, 0, d, 1), 1);
        QTest::qWait(2);
    }
    QCOMPARE(int(d[0] & 0x08), 0x08);
}

void TestEcCoe::lineTopologyAndDc()
{
    Bus b;
    QVERIFY(b.m.scan().ok);
    for (int p = 1; p <= 3; ++p) {
        const EcSlave &s = b.slave(p);
        QVERIFY(s.hasDc());
        QVERIFY(s.portOpen(0));
        QCOMPARE(s.portOpen(1), p < 3); // the last slave closes the line
        QVERIFY(!s.portOpen(2) && !s.portOpen(3));
    }
    // SII size word 0x3E: 0x000F (16 KiBit = 2 KiB, as real terminals), and the image with
    // every PDO category fits in it (a dump tool reads only the declared size).
    for (TerminalKind k : {TerminalKind::EL4102, TerminalKind::EL3102}) {
        const auto image = buildSiiImage(k, 0, TerminalLayout(), terminalPdos(k));
        QCOMPARE(image[0x3E], std::uint16_t(0x000F));
        QVERIFY(image.size() * 2 <= 2048);
    }
}

QTEST_GUILESS_MAIN(TestEcCoe)
#include "tst_ec_coe.moc"
