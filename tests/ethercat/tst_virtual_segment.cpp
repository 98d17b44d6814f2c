// The virtual segment's datagram engine and terminal firmware, frame by frame:
// hand-computed frames for the ADP and WKC rules, the EEPROM interface, the AL state machine
// with its refusal codes, the SM watchdog, and the coupling EL4102 -> plant -> EL3102.
// Time is passed explicitly, so nothing here depends on the wall clock. Most tests run the
// terminals with zero-time firmware; the timed model (state changes and EEPROM reads that
// take milliseconds) has its own tests.

#include "devices/common/first_order_plant.h"
#include "devices/ethercat/ec_frame.h"
#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/sim/virtual_segment.h"

#include <QtTest>

#include <cmath>
#include <vector>

using namespace riasmc::ec;
using namespace riasmc::ec::sim;

namespace {

/// The default segment with zero-time firmware: each request is carried out within its
/// frame, each EEPROM read with the next frame (the timed model has tests of its own).
SegmentConfig instantConfig()
{
    SegmentConfig c;
    c.timing = SlaveTiming::instant();
    return c;
}

QByteArray run(VirtualSegment &seg, QByteArray frame, double t = 0.0)
{
    const bool replied = seg.processFrame(reinterpret_cast<std::uint8_t *>(frame.data()),
                                          static_cast<std::size_t>(frame.size()), t);
    return replied ? frame : QByteArray();
}

/// One datagram through the segment (built with the codec, tested in tst_ec_frame).
int dg(VirtualSegment &seg, Cmd cmd, std::uint16_t adp, std::uint16_t ado,
       std::vector<std::uint8_t> &data, double t = 0.0)
{
    EcFrame f;
    f.add(cmd, 0x42, adp, ado, static_cast<std::uint16_t>(data.size()), data.data());
    if (!seg.processFrame(f.payload(), f.size(), t))
        return -1;
    EcDatagramView v[1];
    int n = 0;
    if (EcFrame::parse(f.payload(), f.size(), v, 1, &n))
        return -2;
    std::memcpy(data.data(), v[0].data, data.size());
    return v[0].wkc;
}

int write16(VirtualSegment &seg, Cmd cmd, std::uint16_t adp, std::uint16_t ado, std::uint16_t v,
            double t = 0.0)
{
    std::vector<std::uint8_t> d(2);
    putU16(d.data(), v);
    return dg(seg, cmd, adp, ado, d, t);
}

std::uint16_t read16(VirtualSegment &seg, std::uint16_t station, std::uint16_t ado, double t = 0.0)
{
    std::vector<std::uint8_t> d(2);
    dg(seg, Cmd::FPRD, station, ado, d, t);
    return getU16(d.data());
}

std::vector<std::uint8_t> smBytes(std::uint16_t start, std::uint16_t len, std::uint8_t control,
                                  bool enable)
{
    std::vector<std::uint8_t> d(8, 0);
    putU16(d.data(), start);
    putU16(d.data() + 2, len);
    d[4] = control;
    d[6] = enable ? 1 : 0;
    return d;
}

std::vector<std::uint8_t> fmmuBytes(std::uint32_t logical, std::uint16_t len, std::uint16_t phys,
                                    std::uint8_t type)
{
    std::vector<std::uint8_t> d(16, 0);
    putU32(d.data(), logical);
    putU16(d.data() + 4, len);
    d[7] = 7;
    putU16(d.data() + 8, phys);
    d[11] = type;
    d[12] = 1;
    return d;
}

/// Station addresses 0x1001.. by auto-increment, as a master does.
void assignStations(VirtualSegment &seg)
{
    for (int n = 1; n <= seg.terminalCount(); ++n)
        write16(seg, Cmd::APWR, static_cast<std::uint16_t>(1 - n), reg::kStationAddress,
                static_cast<std::uint16_t>(0x1000 + n));
}

/// Mailboxes and process data of EL4102 (0x1002) and EL3102 (0x1003) set up correctly.
void configureGood(VirtualSegment &seg)
{
    assignStations(seg);
    for (std::uint16_t st : {0x1002, 0x1003}) {
        auto sm0 = smBytes(0x1000, 128, 0x26, true);
        auto sm1 = smBytes(0x1080, 128, 0x22, true);
        QCOMPARE(dg(seg, Cmd::FPWR, st, reg::kSm0, sm0), 1);
        QCOMPARE(dg(seg, Cmd::FPWR, st, reg::kSm0 + 8, sm1), 1);
    }
    auto sm2 = smBytes(0x1100, 4, 0x64, true);
    auto f0 = fmmuBytes(0, 4, 0x1100, kFmmuWrite);
    QCOMPARE(dg(seg, Cmd::FPWR, 0x1002, reg::kSm0 + 16, sm2), 1);
    QCOMPARE(dg(seg, Cmd::FPWR, 0x1002, reg::kFmmu0, f0), 1);
    auto sm3 = smBytes(0x1180, 6, 0x20, true);
    auto f1 = fmmuBytes(4, 6, 0x1180, kFmmuRead);
    QCOMPARE(dg(seg, Cmd::FPWR, 0x1003, reg::kSm0 + 24, sm3), 1);
    QCOMPARE(dg(seg, Cmd::FPWR, 0x1003, reg::kFmmu0 + 16, f1), 1);
}

} // namespace

class TestVirtualSegment : public QObject
{
    Q_OBJECT

private slots:
    void broadcastReadCountsSlavesAndIncrementsAdp();
    void autoIncrementAddressesTheSlaveAtItsPosition();
    void fixedAddressMatchesStationOnly();
    void readWriteCommandCountsThree();
    void readOnlyRegistersIgnoreWrites();
    void logicalReadWriteThroughFmmus();
    void severalDatagramsInOneFrame();
    void eepromReadsTheSiiImage();
    void invalidStateChangesAreRefused();
    void mailboxConfigurationIsChecked();
    void processDataConfigurationIsChecked_data();
    void processDataConfigurationIsChecked();
    void smWatchdogDropsToSafeOpError();
    void outputsDrivePlantAndInputsReadIt();
    void faultInjection();
    void stateChangesTakeTheirTime();
    void requestWithoutWaitingIsRefused();
    void eepromStaysBusyForItsReadTime();
};

void TestVirtualSegment::broadcastReadCountsSlavesAndIncrementsAdp()
{
    VirtualSegment seg(instantConfig());
    // BRD 0x0000, 2 bytes: header 0x100E | 07 01 0000 0000 0200 0000 | 0000 | 0000
    const QByteArray out = run(seg, QByteArray::fromHex("0e10"
                                                        "0701"
                                                        "0000"
                                                        "0000"
                                                        "0200"
                                                        "0000"
                                                        "0000"
                                                        "0000"));
    // Each of the 3 slaves increments ADP and the WKC; the data is the OR of type 0x11.
    QCOMPARE(out.toHex(), QByteArray("0e10"
                                     "0701"
                                     "0300"
                                     "0000"
                                     "0200"
                                     "0000"
                                     "1100"
                                     "0300"));
    SegmentConfig twoTerminals = instantConfig();
    twoTerminals.terminals = {TerminalKind::EK1100, TerminalKind::EL3102};
    VirtualSegment two(twoTerminals);
    const QByteArray out2 = run(two, QByteArray::fromHex("0e10"
                                                         "0701"
                                                         "0000"
                                                         "0000"
                                                         "0200"
                                                         "0000"
                                                         "0000"
                                                         "0000"));
    QCOMPARE(out2.toHex(), QByteArray("0e10"
                                      "0701"
                                      "0200"
                                      "0000"
                                      "0200"
                                      "0000"
                                      "1100"
                                      "0200"));
}

void TestVirtualSegment::autoIncrementAddressesTheSlaveAtItsPosition()
{
    VirtualSegment seg(instantConfig());
    // APWR ADP = -1 (position 2), 0x0010 = 0x1002
    const QByteArray out = run(seg, QByteArray::fromHex("0e10"
                                                        "0202"
                                                        "ffff"
                                                        "1000"
                                                        "0200"
                                                        "0000"
                                                        "0210"
                                                        "0000"));
    // ADP -1 + 3 = 2, one slave wrote: WKC 1.
    QCOMPARE(out.toHex(), QByteArray("0e10"
                                     "0202"
                                     "0200"
                                     "1000"
                                     "0200"
                                     "0000"
                                     "0210"
                                     "0100"));
    // APRD ADP = -1 reads it back; ADP = -3 (position 4) addresses nobody: WKC 0.
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0103"
                                          "ffff"
                                          "1000"
                                          "0200"
                                          "0000"
                                          "0000"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0103"
                        "0200"
                        "1000"
                        "0200"
                        "0000"
                        "0210"
                        "0100"));
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0104"
                                          "fdff"
                                          "1000"
                                          "0200"
                                          "0000"
                                          "0000"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0104"
                        "0000"
                        "1000"
                        "0200"
                        "0000"
                        "0000"
                        "0000"));
}

void TestVirtualSegment::fixedAddressMatchesStationOnly()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    // FPRD 0x1003 @0x0010: ADP unchanged, WKC 1, data = 0x1003
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0405"
                                          "0310"
                                          "1000"
                                          "0200"
                                          "0000"
                                          "0000"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0405"
                        "0310"
                        "1000"
                        "0200"
                        "0000"
                        "0310"
                        "0100"));
    // Station 0x1009 does not exist: nothing read, WKC 0.
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0406"
                                          "0910"
                                          "1000"
                                          "0200"
                                          "0000"
                                          "0000"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0406"
                        "0910"
                        "1000"
                        "0200"
                        "0000"
                        "0000"
                        "0000"));
    // An alias matches as well.
    QCOMPARE(write16(seg, Cmd::FPWR, 0x1003, reg::kStationAlias, 0x00AB), 1);
    QCOMPARE(read16(seg, 0x00AB, reg::kStationAddress), std::uint16_t(0x1003));
}

void TestVirtualSegment::readWriteCommandCountsThree()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    // FPRW 0x1002 @0x0012: returns the old alias (0) and writes 0x0077; WKC +1 read +2 write.
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0607"
                                          "0210"
                                          "1200"
                                          "0200"
                                          "0000"
                                          "7700"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0607"
                        "0210"
                        "1200"
                        "0200"
                        "0000"
                        "0000"
                        "0300"));
    QCOMPARE(read16(seg, 0x1002, reg::kStationAlias), std::uint16_t(0x0077));
    // BWR 0x0012 = 0 reaches every slave: WKC 3, ADP 3.
    QCOMPARE(run(seg, QByteArray::fromHex("0e10"
                                          "0808"
                                          "0000"
                                          "1200"
                                          "0200"
                                          "0000"
                                          "0000"
                                          "0000"))
                 .toHex(),
             QByteArray("0e10"
                        "0808"
                        "0300"
                        "1200"
                        "0200"
                        "0000"
                        "0000"
                        "0300"));
    QCOMPARE(read16(seg, 0x1002, reg::kStationAlias), std::uint16_t(0));
}

void TestVirtualSegment::readOnlyRegistersIgnoreWrites()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    const std::uint16_t before = read16(seg, 0x1002, reg::kAlStatus);
    QCOMPARE(write16(seg, Cmd::FPWR, 0x1002, reg::kAlStatus, 0x0008), 1);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus), before);
    QCOMPARE(read16(seg, 0x1002, reg::kType), std::uint16_t(0x0011));
    write16(seg, Cmd::FPWR, 0x1002, reg::kType, 0xBEEF);
    QCOMPARE(read16(seg, 0x1002, reg::kType), std::uint16_t(0x0011));
    // SM start is locked while the SM is enabled.
    auto sm = smBytes(0x1100, 4, 0x64, true);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0 + 16, sm);
    auto moved = smBytes(0x1400, 4, 0x64, true);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0 + 16, moved);
    QCOMPARE(read16(seg, 0x1002, reg::kSm0 + 16), std::uint16_t(0x1100));
}

void TestVirtualSegment::logicalReadWriteThroughFmmus()
{
    VirtualSegment seg(instantConfig());
    configureGood(seg);
    // LRW logical 0, 10 bytes: EL4102 writes 0..3 (+2), EL3102 reads 4..9 (+1) -> WKC 3.
    const QByteArray lrw = QByteArray::fromHex("1610"
                                               "0c09"
                                               "0000"
                                               "0000"
                                               "0a00"
                                               "0000"
                                               "ff3f"
                                               "0000"
                                               "0000"
                                               "0000"
                                               "0000"
                                               "0000");
    QByteArray out = run(seg, lrw);
    QCOMPARE(getU16(reinterpret_cast<const std::uint8_t *>(out.constData()) + 2 + 10 + 10),
             std::uint16_t(3));
    // LRD only reads (+1), LWR only writes (+1).
    std::vector<std::uint8_t> d(10);
    QCOMPARE(dg(seg, Cmd::LRD, 0, 0, d), 1);
    QCOMPARE(dg(seg, Cmd::LWR, 0, 0, d), 1);
    // A logical range nobody maps: WKC 0.
    std::vector<std::uint8_t> far(4);
    QCOMPARE(dg(seg, Cmd::LRW, 0x0100, 0, far), 0);
    // The EL3102 input SM disabled: its FMMU reaches no enabled SM -> WKC 2.
    auto off = smBytes(0x1180, 6, 0x20, false);
    dg(seg, Cmd::FPWR, 0x1003, reg::kSm0 + 24, off);
    out = run(seg, lrw);
    QCOMPARE(getU16(reinterpret_cast<const std::uint8_t *>(out.constData()) + 2 + 10 + 10),
             std::uint16_t(2));
}

void TestVirtualSegment::severalDatagramsInOneFrame()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    // FPRD 0x1001 @0x0010 (M bit) + BRD 0x0130 (AL status of all, INIT = 1)
    const QByteArray out = run(seg, QByteArray::fromHex("1c10"
                                                        "0401"
                                                        "0110"
                                                        "1000"
                                                        "0280"
                                                        "0000"
                                                        "0000"
                                                        "0000"
                                                        "0702"
                                                        "0000"
                                                        "3001"
                                                        "0200"
                                                        "0000"
                                                        "0000"
                                                        "0000"));
    QCOMPARE(out.toHex(), QByteArray("1c10"
                                     "0401"
                                     "0110"
                                     "1000"
                                     "0280"
                                     "0000"
                                     "0110"
                                     "0100"
                                     "0702"
                                     "0300"
                                     "3001"
                                     "0200"
                                     "0000"
                                     "0100"
                                     "0300"));
}

void TestVirtualSegment::eepromReadsTheSiiImage()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    for (const auto &[station, product] : std::vector<std::pair<std::uint16_t, std::uint32_t>>{
             {0x1001, kProductEK1100}, {0x1002, kProductEL4102}, {0x1003, kProductEL3102}}) {
        std::vector<std::uint8_t> cmd(6, 0);
        putU16(cmd.data(), eeprom::kCmdRead);
        putU32(cmd.data() + 2, sii::kVendor);
        QCOMPARE(dg(seg, Cmd::FPWR, station, reg::kEepromControl, cmd), 1);
        const std::uint16_t status = read16(seg, station, reg::kEepromControl);
        QVERIFY(!(status & eeprom::kBusy));
        QVERIFY(!(status & eeprom::kErrorMask));
        QVERIFY(status & eeprom::kRead8Bytes);
        std::vector<std::uint8_t> data(8);
        QCOMPARE(dg(seg, Cmd::FPRD, station, reg::kEepromData, data), 1);
        QCOMPARE(getU32(data.data()), kVendorBeckhoff);
        QCOMPARE(getU32(data.data() + 4), product);
    }
    // An address beyond the image sets the command error bit.
    std::vector<std::uint8_t> cmd(6, 0);
    putU16(cmd.data(), eeprom::kCmdRead);
    putU32(cmd.data() + 2, 0x7FFF);
    dg(seg, Cmd::FPWR, 0x1002, reg::kEepromControl, cmd);
    QVERIFY(read16(seg, 0x1002, reg::kEepromControl) & eeprom::kAckError);
}

void TestVirtualSegment::invalidStateChangesAreRefused()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    // INIT -> SAFEOP directly: refused, INIT + ERR, code 0x0011.
    write16(seg, Cmd::FPWR, 0x1001, reg::kAlControl, kStateSafeOp);
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatus), std::uint16_t(kStateInit | kAlErrorFlag));
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatusCode), alcode::kInvalidStateChange);
    // Without an acknowledge a new request is ignored.
    write16(seg, Cmd::FPWR, 0x1001, reg::kAlControl, kStatePreOp);
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatus), std::uint16_t(kStateInit | kAlErrorFlag));
    // PREOP|ACK: error cleared, and the EK1100 (no mailbox) enters PREOP.
    write16(seg, Cmd::FPWR, 0x1001, reg::kAlControl, kStatePreOp | kAlErrorFlag);
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatus), std::uint16_t(kStatePreOp));
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatusCode), alcode::kNoError);
    // BOOT is not supported by these terminals, 5 is no state at all.
    write16(seg, Cmd::FPWR, 0x1001, reg::kAlControl, kStateBoot);
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatusCode), alcode::kInvalidStateChange);
    write16(seg, Cmd::FPWR, 0x1001, reg::kAlControl, 0x05 | kAlErrorFlag);
    QCOMPARE(read16(seg, 0x1001, reg::kAlStatusCode), alcode::kUnknownState);
}

void TestVirtualSegment::mailboxConfigurationIsChecked()
{
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    // EL4102 without mailbox SMs: INIT -> PREOP refused with 0x0016.
    write16(seg, Cmd::FPWR, 0x1002, reg::kAlControl, kStatePreOp);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus), std::uint16_t(kStateInit | kAlErrorFlag));
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatusCode), alcode::kInvalidMailboxConfig);
    // Mailbox out with the wrong size: still refused.
    auto sm0 = smBytes(0x1000, 64, 0x26, true);
    auto sm1 = smBytes(0x1080, 128, 0x22, true);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0, sm0);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0 + 8, sm1);
    write16(seg, Cmd::FPWR, 0x1002, reg::kAlControl, kStatePreOp | kAlErrorFlag);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatusCode), alcode::kInvalidMailboxConfig);
    // The SII's values: accepted.
    auto off = smBytes(0, 0, 0, false);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0, off);
    sm0 = smBytes(0x1000, 128, 0x26, true);
    dg(seg, Cmd::FPWR, 0x1002, reg::kSm0, sm0);
    write16(seg, Cmd::FPWR, 0x1002, reg::kAlControl, kStatePreOp | kAlErrorFlag);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus), std::uint16_t(kStatePreOp));
}

void TestVirtualSegment::processDataConfigurationIsChecked_data()
{
    QTest::addColumn<int>("station");
    QTest::addColumn<int>("smStart");
    QTest::addColumn<int>("smLength");
    QTest::addColumn<int>("smControl");
    QTest::addColumn<bool>("fmmu");
    QTest::addColumn<int>("expectedCode");
    QTest::newRow("EL4102 good") << 0x1002 << 0x1100 << 4 << 0x64 << true << 0;
    QTest::newRow("EL4102 SM2 wrong start") << 0x1002 << 0x1200 << 4 << 0x64 << true << 0x17;
    QTest::newRow("EL4102 SM2 wrong direction") << 0x1002 << 0x1100 << 4 << 0x20 << true << 0x17;
    QTest::newRow("EL4102 SM2 wrong length") << 0x1002 << 0x1100 << 2 << 0x64 << true << 0x1D;
    QTest::newRow("EL4102 no FMMU") << 0x1002 << 0x1100 << 4 << 0x64 << false << 0x1D;
    QTest::newRow("EL3102 good") << 0x1003 << 0x1180 << 6 << 0x20 << true << 0;
    QTest::newRow("EL3102 SM3 wrong length") << 0x1003 << 0x1180 << 4 << 0x20 << true << 0x1E;
    QTest::newRow("EL3102 no FMMU") << 0x1003 << 0x1180 << 6 << 0x20 << false << 0x1E;
    QTest::newRow("EL3102 SM3 mailbox mode") << 0x1003 << 0x1180 << 6 << 0x22 << true << 0x17;
}

void TestVirtualSegment::processDataConfigurationIsChecked()
{
    QFETCH(int, station);
    QFETCH(int, smStart);
    QFETCH(int, smLength);
    QFETCH(int, smControl);
    QFETCH(bool, fmmu);
    QFETCH(int, expectedCode);
    VirtualSegment seg(instantConfig());
    assignStations(seg);
    const auto st = static_cast<std::uint16_t>(station);
    auto sm0 = smBytes(0x1000, 128, 0x26, true);
    auto sm1 = smBytes(0x1080, 128, 0x22, true);
    dg(seg, Cmd::FPWR, st, reg::kSm0, sm0);
    dg(seg, Cmd::FPWR, st, reg::kSm0 + 8, sm1);
    write16(seg, Cmd::FPWR, st, reg::kAlControl, kStatePreOp);
    QCOMPARE(read16(seg, st, reg::kAlStatus), std::uint16_t(kStatePreOp));
    const bool outputs = station == 0x1002;
    auto sm = smBytes(static_cast<std::uint16_t>(smStart), static_cast<std::uint16_t>(smLength),
                      static_cast<std::uint8_t>(smControl), true);
    dg(seg, Cmd::FPWR, st, static_cast<std::uint16_t>(reg::kSm0 + (outputs ? 16 : 24)), sm);
    if (fmmu) {
        auto f = fmmuBytes(0, static_cast<std::uint16_t>(smLength),
                           static_cast<std::uint16_t>(smStart), outputs ? kFmmuWrite : kFmmuRead);
        dg(seg, Cmd::FPWR, st, reg::kFmmu0, f);
    }
    write16(seg, Cmd::FPWR, st, reg::kAlControl, kStateSafeOp);
    if (expectedCode == 0) {
        QCOMPARE(read16(seg, st, reg::kAlStatus), std::uint16_t(kStateSafeOp));
        write16(seg, Cmd::FPWR, st, reg::kAlControl, kStateOp);
        QCOMPARE(read16(seg, st, reg::kAlStatus), std::uint16_t(kStateOp));
    } else {
        QCOMPARE(read16(seg, st, reg::kAlStatus), std::uint16_t(kStatePreOp | kAlErrorFlag));
        QCOMPARE(int(read16(seg, st, reg::kAlStatusCode)), expectedCode);
    }
}

void TestVirtualSegment::smWatchdogDropsToSafeOpError()
{
    VirtualSegment seg(instantConfig());
    configureGood(seg);
    for (std::uint16_t target : {kStatePreOp, kStateSafeOp, kStateOp})
        QCOMPARE(write16(seg, Cmd::BWR, 0, reg::kAlControl, target, 1.0), 3);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus), std::uint16_t(kStateOp));
    std::vector<std::uint8_t> image(10, 0);
    putI16(image.data(), 0x3FFF);
    // Process data every 50 ms keep it in OP (watchdog 100 ms by default).
    for (double t = 1.0; t <= 1.5; t += 0.05) {
        std::vector<std::uint8_t> d = image;
        QCOMPARE(dg(seg, Cmd::LRW, 0, 0, d, t), 3);
        seg.advance(t + 0.04);
        QCOMPARE(seg.alStatus(2), std::uint8_t(kStateOp));
    }
    // 150 ms without outputs: SAFEOP + ERR, code 0x001B.
    seg.advance(1.5 + 0.15);
    QCOMPARE(seg.alStatus(2), std::uint8_t(kStateSafeOp | kAlErrorFlag));
    QCOMPARE(seg.alStatusCode(2), alcode::kSmWatchdog);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus), std::uint16_t(0x14));
    QCOMPARE(seg.watchdogTrips(2), 1);
    // The EL3102 has no outputs and stays in OP.
    QCOMPARE(seg.alStatus(3), std::uint8_t(kStateOp));
    // Ack, then OP again.
    write16(seg, Cmd::FPWR, 0x1002, reg::kAlControl, kStateSafeOp | kAlErrorFlag, 1.7);
    write16(seg, Cmd::FPWR, 0x1002, reg::kAlControl, kStateOp, 1.7);
    QCOMPARE(seg.alStatus(2), std::uint8_t(kStateOp));
}

void TestVirtualSegment::outputsDrivePlantAndInputsReadIt()
{
    SegmentConfig cfg = instantConfig();
    cfg.viGain = 0.04;
    cfg.potGain = 0.001;
    VirtualSegment seg(
        cfg, std::make_unique<riasmc::dev::FirstOrderPlant>(0.02, 0.5, 0.001, 0.0, "m", "A"));
    configureGood(seg);
    for (std::uint16_t target : {kStatePreOp, kStateSafeOp, kStateOp})
        write16(seg, Cmd::BWR, 0, reg::kAlControl, target, 0.0);
    // 0x3FFF on channel 1 = 5 V (half of 0x7FFF) -> 0.2 A -> y -> 0.004 m (K u).
    std::vector<std::uint8_t> image(10, 0);
    std::int16_t counts = 0;
    for (int k = 1; k <= 300; ++k) { // 3 s at 100 Hz, 6 time constants
        std::vector<std::uint8_t> d(10, 0);
        putI16(d.data(), 0x3FFF);
        QCOMPARE(dg(seg, Cmd::LRW, 0, 0, d, k * 0.01), 3);
        counts = getI16(d.data() + 4 + 1);
        QCOMPARE(d[4], std::uint8_t(0)); // status: no under/overrange
    }
    const double volts = 0x3FFF * 10.0 / 0x7FFF;
    QVERIFY(std::abs(seg.plantInput() - 0.04 * volts) < 1e-12);
    const double ySteady = 0.02 * 0.04 * volts;
    const double yExpected = ySteady * (1.0 - std::exp(-2.99 / 0.5));
    QVERIFY2(std::abs(seg.plantOutput() - yExpected) < 2e-5 * ySteady + 1e-6,
             qPrintable(QString("y %1, expected %2").arg(seg.plantOutput()).arg(yExpected)));
    // EL3102 counts = V / 10 V * 0x7FFF with V = y / potGain.
    const double expectedCounts = seg.plantOutput() / 0.001 / 10.0 * 0x7FFF;
    QVERIFY2(std::abs(counts - expectedCounts) <= 2.0,
             qPrintable(QString("counts %1, expected %2").arg(counts).arg(expectedCounts)));
}

void TestVirtualSegment::faultInjection()
{
    SegmentConfig cfg = instantConfig();
    cfg.productOverrides[3] = 0x0C1E3099;
    cfg.terminals = {TerminalKind::EK1100, TerminalKind::EL4102, TerminalKind::EL3102};
    VirtualSegment seg(cfg);
    assignStations(seg);
    std::vector<std::uint8_t> cmd(6, 0);
    putU16(cmd.data(), eeprom::kCmdRead);
    putU32(cmd.data() + 2, sii::kProduct);
    dg(seg, Cmd::FPWR, 0x1003, reg::kEepromControl, cmd);
    std::vector<std::uint8_t> data(4);
    dg(seg, Cmd::FPRD, 0x1003, reg::kEepromData, data);
    QCOMPARE(getU32(data.data()), 0x0C1E3099u);
    // A drop window: frames inside it get no reply, frames after it do.
    seg.setDropWindow(2.0, 3.0);
    std::vector<std::uint8_t> d(2);
    QCOMPARE(dg(seg, Cmd::BRD, 0, 0, d, 2.5), -1);
    QCOMPARE(dg(seg, Cmd::BRD, 0, 0, d, 3.0), 3);
    QCOMPARE(seg.stats().framesDropped, std::uint64_t(1));
    // Forced error at 0.5 s after the first OP.
    SegmentConfig forced = instantConfig();
    forced.forceErrorPosition = 2;
    forced.forceErrorAt = 0.5;
    forced.forceErrorCode = alcode::kSmWatchdog;
    VirtualSegment f(forced);
    configureGood(f);
    for (std::uint16_t target : {kStatePreOp, kStateSafeOp, kStateOp})
        write16(f, Cmd::BWR, 0, reg::kAlControl, target, 10.0);
    QCOMPARE(f.firstOpTime(), 10.0);
    std::vector<std::uint8_t> img(10, 0);
    for (int k = 1; k <= 9; ++k) { // process data every 50 ms: the SM watchdog stays quiet
        QCOMPARE(dg(f, Cmd::LRW, 0, 0, img, 10.0 + 0.05 * k), 3);
        QCOMPARE(f.alStatus(2), std::uint8_t(kStateOp));
    }
    dg(f, Cmd::LRW, 0, 0, img, 10.51);
    QCOMPARE(f.alStatus(2), std::uint8_t(kStateSafeOp | kAlErrorFlag));
    QCOMPARE(f.alStatusCode(2), alcode::kSmWatchdog);
    // A power glitch of the EL3102: INIT, no station address, no FMMU -> LRW WKC 2 (the
    // EL4102 still writes), and FP addressing of 0x1003 reaches nobody.
    f.powerCycle(3);
    QCOMPARE(f.alStatus(3), std::uint8_t(kStateInit));
    QCOMPARE(dg(f, Cmd::LRW, 0, 0, img, 10.52), 2);
    std::vector<std::uint8_t> st(2);
    QCOMPARE(dg(f, Cmd::FPRD, 0x1003, reg::kAlStatus, st, 10.52), 0);
}

void TestVirtualSegment::stateChangesTakeTheirTime()
{
    SegmentConfig cfg; // the default, realistic timing
    const SlaveTiming t = cfg.timing;
    QVERIFY(t.initToPreOp >= 0.001 && t.preOpToSafeOp >= 0.01 && t.safeOpToOp >= 0.005);
    VirtualSegment seg(cfg);
    configureGood(seg);
    write16(seg, Cmd::BWR, 0, reg::kAlControl, kStatePreOp, 1.0);
    // Until the firmware is done, AL status shows the old state.
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus, 1.0), std::uint16_t(kStateInit));
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus, 1.0 + 0.9 * t.initToPreOp),
             std::uint16_t(kStateInit));
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus, 1.0 + 1.1 * t.initToPreOp),
             std::uint16_t(kStatePreOp));
    write16(seg, Cmd::BWR, 0, reg::kAlControl, kStateSafeOp, 2.0);
    QCOMPARE(read16(seg, 0x1003, reg::kAlStatus, 2.0 + 0.9 * t.preOpToSafeOp),
             std::uint16_t(kStatePreOp));
    // Time passing without frames counts too (advance()).
    seg.advance(2.0 + 1.1 * t.preOpToSafeOp);
    QCOMPARE(seg.alStatus(3), std::uint8_t(kStateSafeOp));
    write16(seg, Cmd::BWR, 0, reg::kAlControl, kStateOp, 3.0);
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus, 3.0 + 0.9 * t.safeOpToOp),
             std::uint16_t(kStateSafeOp));
    QCOMPARE(read16(seg, 0x1002, reg::kAlStatus, 3.0 + 1.1 * t.safeOpToOp),
             std::uint16_t(kStateOp));
    QCOMPARE(seg.firstOpTime(), 3.0 + 1.1 * t.safeOpToOp);
}

void TestVirtualSegment::requestWithoutWaitingIsRefused()
{
    // A master that assumes INIT -> PREOP is instant asks for SAFEOP right away: the newer
    // request replaces the pending one, and INIT -> SAFEOP is refused (0x0011).
    VirtualSegment seg{SegmentConfig()};
    configureGood(seg);
    write16(seg, Cmd::BWR, 0, reg::kAlControl, kStatePreOp, 1.0);
    write16(seg, Cmd::BWR, 0, reg::kAlControl, kStateSafeOp, 1.0001);
    seg.advance(1.1);
    QCOMPARE(seg.alStatus(2), std::uint8_t(kStateInit | kAlErrorFlag));
    QCOMPARE(seg.alStatusCode(2), alcode::kInvalidStateChange);
}

void TestVirtualSegment::eepromStaysBusyForItsReadTime()
{
    SegmentConfig cfg;
    cfg.timing.eepromRead = 0.002;
    VirtualSegment seg(cfg);
    assignStations(seg);
    auto command = [&](std::uint32_t word, double t) {
        std::vector<std::uint8_t> c(6, 0);
        putU16(c.data(), eeprom::kCmdRead);
        putU32(c.data() + 2, word);
        return dg(seg, Cmd::FPWR, 0x1003, reg::kEepromControl, c, t);
    };
    auto data32 = [&](double t) {
        std::vector<std::uint8_t> d(4);
        dg(seg, Cmd::FPRD, 0x1003, reg::kEepromData, d, t);
        return getU32(d.data());
    };
    QCOMPARE(command(sii::kVendor, 1.0), 1);
    QVERIFY(read16(seg, 0x1003, reg::kEepromControl, 1.001) & eeprom::kBusy);
    QCOMPARE(data32(1.001), 0u); // not there yet: a master must wait for the busy bit
    QCOMPARE(command(sii::kProduct, 1.0015), 1); // while busy: ignored
    QVERIFY(!(read16(seg, 0x1003, reg::kEepromControl, 1.0021) & eeprom::kBusy));
    QCOMPARE(data32(1.0021), kVendorBeckhoff);
    QVERIFY(seg.eepromBusyReads(3) >= 1);
    // The next read, waited for: the product code.
    QCOMPARE(command(sii::kProduct, 1.003), 1);
    QVERIFY(read16(seg, 0x1003, reg::kEepromControl, 1.004) & eeprom::kBusy);
    QVERIFY(!(read16(seg, 0x1003, reg::kEepromControl, 1.0051) & eeprom::kBusy));
    QCOMPARE(data32(1.0051), kProductEL3102);
}

QTEST_GUILESS_MAIN(TestVirtualSegment)
#include "tst_virtual_segment.moc"
