// The EtherCAT Device against the virtual segment over UDP on 127.0.0.1: start-up to OP,
// 3 s closed-loop exchanges at 200 Hz and 1 kHz (a paced loop calling the Device API), and
// the faults: a missing terminal, a wrong product code, a slave dropping to SAFEOP+ERR
// mid-run (SM watchdog after a gap in the frames, and forced), lost frames counted, and the
// device watchdog tripping after the configured number of lost cycles.

#include "devices/common/first_order_plant.h"
#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/ethercat_device.h"
#include "ethercat_test_rig.h"
#include "paced_loop.h"

#include <QtTest>

#include <cmath>
#include <limits>

using namespace riasmc;
using namespace riasmc::ec;
using namespace riasmc::ec::sim;
using riasmc::ec::test::LoopConfig;
using riasmc::ec::test::LoopStats;
using riasmc::ec::test::runPacedLoop;
using riasmc::ec::test::UdpSegmentRig;

namespace {

constexpr double kPlantGain = 0.02; // m/A of the first-order test plant
constexpr int kSimPriority = 60;
constexpr long long kIoPriority = 50;
// This shared 2-vCPU VM wakes even SCHED_FIFO threads several ms late under the other
// builds' load (bench_ethercat_cycle: p99.9 ~2.5 ms, max ~8 ms; single replies beyond 20 ms
// were seen), so the tests give a frame 100 ms to come back and the terminals' SM watchdog
// 1 s: a late reply then delays its cycle but is not lost. With these settings every frame
// must be answered. The fault tests set shorter times where lost frames are the point.
constexpr long long kTestFrameTimeoutUs = 100000;
constexpr long long kTestSmWatchdogMs = 1000;

dev::Settings settingsFor(int port, double period)
{
    dev::Settings s;
    s["transport"] = std::string("udp");
    s["host"] = std::string("127.0.0.1");
    s["port"] = static_cast<long long>(port);
    s["cycle_period"] = period;
    s["io_priority"] = kIoPriority;
    s["frame_timeout_us"] = kTestFrameTimeoutUs;
    s["sm_watchdog_ms"] = kTestSmWatchdogMs;
    return s;
}

std::unique_ptr<riasmc::Plant> testPlant()
{
    return std::make_unique<riasmc::dev::FirstOrderPlant>(kPlantGain, 0.5, 0.001, 0.0, "m", "A");
}

QString states(VirtualSegment &seg)
{
    QString out;
    for (int p = 1; p <= seg.terminalCount(); ++p)
        out += QString(" %1:0x%2").arg(p).arg(seg.alStatus(p), 2, 16, QChar('0'));
    return out;
}

} // namespace

class TestEthercatDevice : public QObject
{
    Q_OBJECT

private slots:
    void startUpToOpAndBack();
    void closedLoop_data();
    void closedLoop();
    void missingTerminalIsRefused();
    void wrongProductCodeIsRefused();
    void badSettingsAreRefused();
    void smWatchdogFaultMakesOutputsSafeAndRecovers();
    void forcedSafeOpErrorIsReportedAndRecovered();
    void randomLostFramesAreCounted();
    void emergencyWhileCyclingIsAnEvent_data();
    void emergencyWhileCyclingIsAnEvent();
    void deviceWatchdogTripsAfterLostFrameLimit();
    void terminalResetGivesWkcErrorsAndTrips();
    void el3102MappingIsReadFromItsSii_data();
    void el3102MappingIsReadFromItsSii();
    void unknownEl3102MappingIsRefused();
    void el41x4LayoutOnAnEl4102IsRefused();
    void startupSdosAreWrittenAndReadBack();
    void refusedStartupSdoNamesTheEntry();
    void badStartupSdoTextIsRefused();
    void coeIdentityMismatchIsRefused();
};

// The EL3102's process data where its SII's PDO entries say: the legacy 3-byte and the
// standard 4-byte layout, on either channel, read the plant's displacement.
void TestEthercatDevice::el3102MappingIsReadFromItsSii_data()
{
    QTest::addColumn<int>("pdo");
    QTest::addColumn<int>("channel");
    QTest::addColumn<int>("outPdo");
    // Every documented EL31x2 layout with each channel, and every documented EL41x2 layout
    // (the output channel is the input's), in pairs.
    const char *in[] = {"legacy", "standard", "compact"};
    const char *out[] = {"default", "standard", "combined"};
    for (int p = 0; p < 3; ++p)
        for (int ch = 1; ch <= 2; ++ch)
            QTest::newRow((std::string("EL3102 ") + in[p] + ", EL4102 " + out[(p + ch) % 3] +
                           ", channel " + std::to_string(ch))
                              .c_str())
                << p << ch << (p + ch) % 3;
}

void TestEthercatDevice::el3102MappingIsReadFromItsSii()
{
    QFETCH(int, pdo);
    QFETCH(int, channel);
    QFETCH(int, outPdo);
    SegmentConfig cfg;
    cfg.el3102Pdo = static_cast<El3102Pdo>(pdo);
    cfg.el4102Pdo = static_cast<El4102Pdo>(outPdo);
    cfg.inputChannel = channel;
    cfg.outputChannel = channel;
    UdpSegmentRig rig(cfg, testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["input_channel"] = static_cast<long long>(channel);
    s["output_channel"] = static_cast<long long>(channel);
    auto r = d.configure(s);
    QVERIFY2(r.ok, r.message.c_str());
    r = d.activate();
    QVERIFY2(r.ok, r.message.c_str());
    // 0.3 A for a while: y rises; the measurement follows the plant within a count or two.
    dev::Measurement m;
    const double lsb = 0.001 * 10.0 / 0x7FFF; // potGain x volts per count
    bool followed = false;
    for (int k = 0; k < 200 && !followed; ++k) {
        QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Ok);
        QTest::qWait(5);
        if (d.read(0.0, m) == dev::IoStatus::Ok && m.y > 0.001)
            followed = std::abs(m.y - rig.segment().plantOutput()) < 0.0002;
    }
    QVERIFY2(followed, qPrintable(QString("y %1, plant %2 (1 count = %3 m)")
                                      .arg(m.y)
                                      .arg(rig.segment().plantOutput())
                                      .arg(lsb)));
    // The known output reached the configured channel, the other one stays at 0.
    QCOMPARE(int(rig.segment().writtenOutput(2, channel)),
             int(std::lround(0.3 / 0.04 / 10.0 * 0x7FFF)));
    QCOMPARE(int(rig.segment().writtenOutput(2, 3 - channel)), 0);
    QVERIFY(d.deactivate().ok);
    d.cleanup();
}

// A terminal whose PDOs carry no value this master knows is refused at configure(), naming
// what its SII maps, before any state change.
void TestEthercatDevice::unknownEl3102MappingIsRefused()
{
    SegmentConfig cfg;
    cfg.el3102Pdo = El3102Pdo::Unknown;
    UdpSegmentRig rig(cfg, testPlant(), kSimPriority);
    EthercatDevice d;
    const auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY(!r.ok);
    for (const char *part : {"EL3102 at position 3", "unknown process-data mapping",
                             "TxPDO 0x1A10 {0x2000:01 32 bit, 0x2000:02 32 bit}", "0x3101:02",
                             "0x6000:11", "accepted for an EL31x2"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
    QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

// The 4-channel EL41x4's layout (0x7000:01/0x7010:01) on an EL4102: refused before any
// state change, naming what it assigns and the documented EL41x2 layouts.
void TestEthercatDevice::el41x4LayoutOnAnEl4102IsRefused()
{
    SegmentConfig cfg;
    cfg.el4102Pdo = El4102Pdo::El41x4;
    UdpSegmentRig rig(cfg, testPlant(), kSimPriority);
    EthercatDevice d;
    const auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY(!r.ok);
    for (const char *part : {"EL4102 at position 2", "RxPDO 0x1600 {0x7000:01 16 bit}",
                             "accepted for an EL41x2", "0x1600 {0x3001:01}"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
    QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

void TestEthercatDevice::startupSdosAreWrittenAndReadBack()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["sdo"] = std::string("EL3102 0x8000:06 bool 1; 3 0x8000:15 u16 1; EL4102 0x8000:13 i16 -5");
    const auto r = d.configure(s);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(rig.segment().coeValue(3, 0x8000, 0x06), 1LL);
    QCOMPARE(rig.segment().coeValue(3, 0x8000, 0x15), 1LL);
    QCOMPARE(rig.segment().coeValue(2, 0x8000, 0x13), -5LL);
    d.cleanup();
}

// A start-up SDO the terminal aborts stops the start-up naming the entry: a configuration
// error (the CLI's exit status 2), the segment back in INIT.
void TestEthercatDevice::refusedStartupSdoNamesTheEntry()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["sdo"] = std::string("EL3102 0x8000:06 bool 1; EL4102 0x1018:02 u32 5");
    const auto r = d.configure(s);
    QVERIFY(!r.ok);
    QCOMPARE(r.message.rfind("device.sdo entry 2", 0), std::size_t(0)); // exit 2 in the CLI
    for (const char *part : {"device.sdo entry 2 (\"EL4102 0x1018:02 u32 5\") was refused",
                             "0x06010002 (attempt to write a read-only object)"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

void TestEthercatDevice::badStartupSdoTextIsRefused()
{
    std::vector<StartupSdo> list;
    struct Case
    {
        const char *text, *expected;
    };
    for (const Case &c :
         {Case{"EL3102 0x8000 u8 1", "object \"0x8000\" is invalid"},
          Case{"EL3102 0x8000:06 float 1", "type \"float\" is invalid"},
          Case{"EL3102 0x8000:06 u8 256", "value \"256\" is invalid (valid for u8: 0..255)"},
          Case{"EL3102 0x8000:06 bool", "expected \"SLAVE INDEX:SUB TYPE VALUE\""},
          Case{"EL9999 0x8000:06 bool 1", "slave \"EL9999\" is invalid"}}) {
        const auto r = parseStartupSdos(std::string("2 0x8000:05 u8 0; ") + c.text, &list);
        QVERIFY(!r.ok);
        QVERIFY2(r.message.find("device.sdo entry 2") != std::string::npos &&
                     r.message.find(c.expected) != std::string::npos,
                 r.message.c_str());
    }
    QVERIFY(parseStartupSdos("2 0x8000:05 u8 0; EL3102 0x8010:11 i16 -0x10", &list).ok);
    QCOMPARE(list.size(), std::size_t(2));
    QCOMPARE(list[1].value, -16LL);
    QCOMPARE(int(list[1].index), 0x8010);
}

void TestEthercatDevice::coeIdentityMismatchIsRefused()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    rig.segment().setCoeProduct(3, 0x0C1F3052);
    EthercatDevice d;
    const auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find("identity mismatch") != std::string::npos, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
}

void TestEthercatDevice::startUpToOpAndBack()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    QCOMPARE(d.info().name, std::string("ethercat"));
    auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(d.state(), dev::DeviceState::Inactive);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateSafeOp));
    // Outputs are not live before activate(): write is refused and nothing reaches the wire.
    QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Refused);
    r = d.activate();
    QVERIFY2(r.ok, r.message.c_str());
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateOp));
    QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Ok);
    QTest::qWait(100);
    QCOMPARE(int(rig.segment().writtenOutput(2, 1)), int(std::lround(0.3 / 0.04 / 10.0 * 0x7FFF)));
    r = d.deactivate();
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(int(rig.segment().writtenOutput(2, 1)), 0); // safe value on the wire
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateSafeOp));
    d.cleanup();
    QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateInit));
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(rig.segment().plantInput()) < 1e-12, 1000);
}

void TestEthercatDevice::closedLoop_data()
{
    QTest::addColumn<double>("period");
    QTest::newRow("200 Hz") << 0.005;
    QTest::newRow("1 kHz") << 0.001;
}

void TestEthercatDevice::closedLoop()
{
    QFETCH(double, period);
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    auto r = d.configure(settingsFor(rig.port(), period));
    QVERIFY2(r.ok, r.message.c_str());
    r = d.activate();
    QVERIFY2(r.ok, r.message.c_str());
    LoopConfig c;
    c.period = period;
    c.duration = 3.0;
    c.reference = 0.005;
    c.kp = 200.0;
    const LoopStats s = runPacedLoop(d, c);
    QVERIFY(d.deactivate()); // stops the I/O thread: the counters hold still (sent is counted
                             // before received in a cycle, so a snapshot could fall between)
    const dev::DeviceStats ds = d.stats();
    const EthercatStats es = d.ethercatStats();
    const QString summary =
        QString("cycles %1 ok %2 stale %3 err %4; sent %5 recv %6 lost %7 late %8 errFrames %9 "
                "wkcErr %10 io cycles %11")
            .arg(s.cycles)
            .arg(s.ok)
            .arg(s.stale)
            .arg(s.error)
            .arg(ds.framesSent)
            .arg(ds.framesReceived)
            .arg(ds.lostFrames)
            .arg(ds.lateFrames)
            .arg(ds.errorFrames)
            .arg(es.wkcErrors)
            .arg(es.cycles) +
        QString(" overruns %1 max round trip %2 us").arg(es.overruns).arg(es.maxRoundTripUs);
    qInfo("%s", qPrintable(summary));
    QCOMPARE(s.cycles, static_cast<int>(3.0 / period + 0.5));
    // Every cycle read a fresh value; the one excuse is a reply the host delayed by more than
    // half the (100 ms) frame timeout, which the device rightly reports as stale.
    QVERIFY2(s.ok == s.cycles || es.maxRoundTripUs > 0.5 * kTestFrameTimeoutUs,
             qPrintable(summary));
    QVERIFY2(ds.lostFrames == 0 && ds.errorFrames == 0 && es.wkcErrors == 0, qPrintable(summary));
    QVERIFY2(ds.framesSent == ds.framesReceived, qPrintable(summary));
    QVERIFY2(es.cycles >= static_cast<std::uint64_t>(0.9 * 3.0 / period), qPrintable(summary));
    QCOMPARE(es.slaveFaults, std::uint64_t(0));
    // Proportional control of K/(tau s + 1): y -> K kp r / (1 + K kp) (here 0.8 r). This
    // checks the whole chain: A -> counts -> volts -> A and m -> volts -> counts -> m.
    const double loopGain = kPlantGain * c.kp;
    const double yExpected = loopGain * c.reference / (1.0 + loopGain);
    QVERIFY2(std::abs(s.lastY - yExpected) < 0.01 * yExpected,
             qPrintable(QString("y %1, expected %2").arg(s.lastY).arg(yExpected)));
    d.cleanup();
}

void TestEthercatDevice::missingTerminalIsRefused()
{
    SegmentConfig cfg;
    cfg.terminals = {TerminalKind::EK1100, TerminalKind::EL4102};
    UdpSegmentRig rig(cfg, testPlant());
    EthercatDevice d;
    const auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY(!r.ok);
    const QString msg = QString::fromStdString(r.message);
    QVERIFY2(msg.contains("position 3: EL3102 (0x0C1E3052) is missing"), qPrintable(msg));
    QVERIFY2(msg.contains("Found: 1: EK1100 (0x044C2C52), 2: EL4102 (0x10063052)."),
             qPrintable(msg));
    QVERIFY2(msg.contains("Expected: 1: EK1100 (0x044C2C52), 2: EL4102 (0x10063052), 3: EL3102 "
                          "(0x0C1E3052)."),
             qPrintable(msg));
    QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    QCOMPARE(d.lastError(), r.message);
    // Nothing was brought up.
    QCOMPARE(rig.segment().alStatus(2) & kAlStateMask, int(kStateInit));
}

void TestEthercatDevice::wrongProductCodeIsRefused()
{
    SegmentConfig cfg;
    cfg.productOverrides[3] = 0x0C1E3053;
    UdpSegmentRig rig(cfg, testPlant());
    EthercatDevice d;
    const auto r = d.configure(settingsFor(rig.port(), 0.005));
    QVERIFY(!r.ok);
    const QString msg = QString::fromStdString(r.message);
    QVERIFY2(msg.contains("position 3: found unknown terminal (0x0C1E3053), expected EL3102 "
                          "(0x0C1E3052)"),
             qPrintable(msg));
    QVERIFY2(msg.contains("Found: 1: EK1100 (0x044C2C52), 2: EL4102 (0x10063052), 3: unknown "
                          "terminal (0x0C1E3053)."),
             qPrintable(msg));
    QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
}

void TestEthercatDevice::badSettingsAreRefused()
{
    EthercatDevice d;
    dev::Settings s;
    s["transport"] = std::string("ethernet");
    auto r = d.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("\"udp\", \"raw\""), r.message.c_str());
    s = {{"transport", std::string("raw")}};
    r = d.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("device.interface is empty"),
             r.message.c_str());
    s = {{"terminals", std::string("EK1100,EL9999")}};
    r = d.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("\"EL9999\" is not a known terminal"),
             r.message.c_str());
    s = {{"host", std::string("localhost.example")}};
    r = d.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("expected an IPv4 address"),
             r.message.c_str());
    s = {{"cycle_period", 5.0}};
    r = d.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains("device.cycle_period = 5"),
             r.message.c_str());
}

void TestEthercatDevice::smWatchdogFaultMakesOutputsSafeAndRecovers()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["lost_frame_limit"] = 1000LL; // the gap must not trip the device watchdog
    s["sm_watchdog_ms"] = 200LL;    // written by the master to 0x0420 of every terminal
    s["frame_timeout_us"] = 3000LL; // lost frames are the point here: give up on them soon
    QVERIFY(d.configure(s));
    QVERIFY(d.activate());
    const SegmentStats before = rig.segment().stats();
    LoopConfig c;
    c.duration = 4.0;
    int staleDuringFault = 0;
    bool sawSafeOpError = false;
    const LoopStats ls = runPacedLoop(d, c, [&](int k, const LoopStats &) {
        if (k == 200) { // 1 s: no frame reaches the segment for 500 ms (> 200 ms SM watchdog)
            const double now = SegmentServer::monotonicNow();
            rig.segment().setDropWindow(now, now + 0.5);
        }
        sawSafeOpError =
            sawSafeOpError || rig.segment().alStatus(2) == (kStateSafeOp | kAlErrorFlag);
    });
    staleDuringFault = ls.stale;
    const EthercatStats es = d.ethercatStats();
    const dev::DeviceStats ds = d.stats();
    const SegmentStats after = rig.segment().stats();
    const QString fault = QString::fromStdString(d.lastFault());
    qInfo("fault: %s", qPrintable(fault));
    qInfo("loop ok %d stale %d error %d; lost %llu; faults %llu recoveries %llu", ls.ok, ls.stale,
          ls.error, static_cast<unsigned long long>(ds.lostFrames),
          static_cast<unsigned long long>(es.slaveFaults),
          static_cast<unsigned long long>(es.recoveries));
    QVERIFY(sawSafeOpError);
    // At least the one trip provoked here (a >200 ms stall of this VM could add another).
    QVERIFY(rig.segment().watchdogTrips(2) >= 1);
    QCOMPARE(ls.error, 0);
    QCOMPARE(d.state(), dev::DeviceState::Active);
    QVERIFY2(es.slaveFaults >= 1 && es.recoveries == es.slaveFaults, qPrintable(fault));
    QVERIFY2(fault.contains("EL4102 at position 2") && fault.contains("SAFEOP+ERR") &&
                 fault.contains("0x001B (sync manager watchdog)") &&
                 fault.contains("outputs set to 0") && fault.contains("recovered to OP"),
             qPrintable(fault));
    // Outputs safe: while the EL4102 was faulted the master wrote 0. After 500 ms without a
    // reply (over the 200 ms SM watchdog) the master holds 0 before any reply shows the fault:
    // the frame that discovers it carries 0 too, and so do frames whose replies the host
    // delays past the frame timeout (13 frames in error with live outputs were seen so).
    // Only an extra trip, from a stall of this VM, may let one live frame through.
    QVERIFY(rig.segment().writesInError(2) >= 1);
    QVERIFY2(rig.segment().nonZeroWritesInError(2) == 0 ||
                 (rig.segment().nonZeroWritesInError(2) <= 1 && rig.segment().watchdogTrips(2) > 1),
             qPrintable(QString("%1 of %2 frames in error carried non-zero outputs (%3 trips)")
                            .arg(rig.segment().nonZeroWritesInError(2))
                            .arg(rig.segment().writesInError(2))
                            .arg(rig.segment().watchdogTrips(2))));
    // The hold is an event of the run: it began, and it ended with the segment's answer.
    QStringList notices;
    for (dev::Device::Notice n; d.takeNotice(n);)
        notices << QString::fromUtf8(n.text);
    QVERIFY2(
        notices.filter("no reply for over the SM watchdog (200 ms): outputs held at 0").size() >=
                1 &&
            notices.filter("the segment answers again").size() >= 1,
        qPrintable(notices.join(" | ")));
    // The fault's notice whole, all three terminals and what was done (it was cut at 192
    // characters, in the middle of the EL4102's AL status code).
    QVERIFY2(notices.filter("slave fault during operation")
                     .filter("EL3102 at position 3")
                     .filter("outputs set to 0, recovery started")
                     .size() >= 1,
             qPrintable(notices.join(" | ")));
    QVERIFY(staleDuringFault > 0); // the engine is told the actuation is not applied
    // Every frame the segment dropped was counted as lost by the device; a reply that came
    // after its timeout is counted as lost and then as late.
    const std::uint64_t dropped = after.framesDropped - before.framesDropped;
    QVERIFY2(ds.lostFrames >= dropped && ds.lostFrames <= dropped + ds.lateFrames,
             qPrintable(QString("lost %1 dropped %2 late %3")
                            .arg(ds.lostFrames)
                            .arg(dropped)
                            .arg(ds.lateFrames)));
    QVERIFY(ds.lostFrames >= 50);
    for (int p = 1; p <= 3; ++p)
        QCOMPARE(rig.segment().alStatus(p), std::uint8_t(kStateOp));
    // Back in control: the loop settles again after the recovery.
    const double loopGain = kPlantGain * c.kp;
    const double yExpected = loopGain * c.reference / (1.0 + loopGain);
    QVERIFY2(std::abs(ls.lastY - yExpected) < 0.02 * yExpected,
             qPrintable(QString("y %1, expected %2").arg(ls.lastY).arg(yExpected)));
    d.cleanup();
}

void TestEthercatDevice::forcedSafeOpErrorIsReportedAndRecovered()
{
    SegmentConfig cfg;
    cfg.forceErrorPosition = 3; // the EL3102 this time
    cfg.forceErrorAt = 0.5;
    cfg.forceErrorCode = 0x001E;
    UdpSegmentRig rig(cfg, testPlant(), kSimPriority);
    EthercatDevice d;
    QVERIFY(d.configure(settingsFor(rig.port(), 0.005)));
    QVERIFY(d.activate());
    LoopConfig c;
    c.duration = 1.5;
    const LoopStats ls = runPacedLoop(d, c);
    const EthercatStats es = d.ethercatStats();
    const QString fault = QString::fromStdString(d.lastFault());
    qInfo("fault: %s", qPrintable(fault));
    QCOMPARE(es.slaveFaults, std::uint64_t(1));
    QCOMPARE(es.recoveries, std::uint64_t(1));
    QVERIFY2(fault.contains("EL3102 at position 3") &&
                 fault.contains("SAFEOP+ERR, AL status code 0x001E (invalid input configuration)"),
             qPrintable(fault));
    QCOMPARE(ls.error, 0);
    QVERIFY(ls.stale > 0);
    QCOMPARE(d.stats().lostFrames, std::uint64_t(0));
    QCOMPARE(rig.segment().alStatus(3), std::uint8_t(kStateOp));
    d.cleanup();
}

// A CoE emergency raised mid-run reaches the run's event log while the loop cycles (it was
// read only at the next start-up), also when the frame carrying the mailbox read is lost on
// its way (read again) or back (the ESC released the mail: the repeat request brings it
// back). The loop keeps its one frame per cycle: nothing else lost.
void TestEthercatDevice::emergencyWhileCyclingIsAnEvent_data()
{
    QTest::addColumn<int>("position");
    QTest::addColumn<int>("lose"); // -1: nothing, else VirtualSegment::Lose of the mail read
    QTest::addColumn<int>("repeats");
    QTest::newRow("EL3102") << 3 << -1 << 0;
    QTest::newRow("EL4102") << 2 << -1 << 0;
    QTest::newRow("mail read lost") << 3 << int(VirtualSegment::Lose::Request) << 0;
    QTest::newRow("mail read's reply lost") << 3 << int(VirtualSegment::Lose::Reply) << 1;
}

void TestEthercatDevice::emergencyWhileCyclingIsAnEvent()
{
    QFETCH(int, position);
    QFETCH(int, lose);
    QFETCH(int, repeats);
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    QVERIFY(d.configure(settingsFor(rig.port(), 0.001)));
    const EcSlave terminal = d.master()->slaves()[static_cast<std::size_t>(position - 1)];
    QVERIFY(d.activate());
    if (lose >= 0)
        rig.segment().loseFrames(Cmd::FPRD, terminal.mailboxInStart,
                                 static_cast<VirtualSegment::Lose>(lose), 1);
    LoopConfig c;
    c.period = 0.001;
    c.duration = 1.0;
    const LoopStats ls = runPacedLoop(d, c, [&](int k, const LoopStats &) {
        if (k == 300)
            rig.segment().postEmergency(position, 0x5530, 0x81);
    });
    QVERIFY(d.deactivate());
    QCOMPARE(ls.error, 0);
    QCOMPARE(d.ethercatStats().emergencies, std::uint64_t(1));
    QCOMPARE(rig.segment().framesLostByRule(), lose >= 0 ? 1 : 0);
    QCOMPARE(d.stats().lostFrames, std::uint64_t(lose >= 0 ? 1 : 0));
    QCOMPARE(rig.segment().mailboxRepeats(position), repeats);
    QStringList notices;
    for (dev::Device::Notice n; d.takeNotice(n);)
        notices << QString::fromUtf8(n.text);
    const QString expected = QString::asprintf(
        "EtherCAT: %s at position %d (station 0x%04X, product 0x%08X): CoE emergency 0x5530, "
        "error register 0x81, data 11 22 33 44 55",
        terminal.name.c_str(), position, terminal.station, terminal.product);
    QVERIFY2(notices.contains(expected), qPrintable(expected + "\n" + notices.join(" | ")));
    d.cleanup();
}

void TestEthercatDevice::randomLostFramesAreCounted()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["lost_frame_limit"] = 1000LL;
    QVERIFY(d.configure(s));
    QVERIFY(d.activate());
    const SegmentStats before = rig.segment().stats();
    rig.segment().setDropProbability(0.1);
    LoopConfig c;
    c.duration = 1.0;
    const LoopStats ls = runPacedLoop(d, c);
    rig.segment().setDropProbability(0.0);
    QCOMPARE(d.state(), dev::DeviceState::Active);
    // The device's I/O thread cycles on its own: the counts are compared once it has stopped.
    // A frame dropped just before the drops ended is counted lost only after its frame
    // timeout (100 ms here), and a snapshot taken in between (after a wait of 50 ms, as this
    // test did) found one frame more dropped than lost, now and then.
    QVERIFY(d.deactivate());
    const SegmentStats after = rig.segment().stats();
    const dev::DeviceStats ds = d.stats();
    QCOMPARE(ls.error, 0);
    QVERIFY(after.framesDropped > before.framesDropped);
    const std::uint64_t dropped = after.framesDropped - before.framesDropped;
    QVERIFY2(ds.lostFrames >= dropped && ds.lostFrames <= dropped + ds.lateFrames,
             qPrintable(QString("lost %1 dropped %2 late %3")
                            .arg(ds.lostFrames)
                            .arg(dropped)
                            .arg(ds.lateFrames)));
    QCOMPARE(ds.framesSent - ds.framesReceived, ds.lostFrames);
    QCOMPARE(d.ethercatStats().slaveFaults, std::uint64_t(0));
    d.cleanup();
}

void TestEthercatDevice::deviceWatchdogTripsAfterLostFrameLimit()
{
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["lost_frame_limit"] = 5LL;
    // 15 ms: lost frames are the point, but five replies in a row later than 3 ms were seen
    // on this loaded VM before any drop (the watchdog tripped at cycle 50 of 100).
    s["frame_timeout_us"] = 15000LL;
    QVERIFY(d.configure(s));
    QVERIFY(d.activate());
    LoopConfig c;
    c.duration = 2.0;
    int dropStart = -1;
    const LoopStats ls = runPacedLoop(d, c, [&](int k, const LoopStats &) {
        if (k == 100) {
            dropStart = k;
            rig.segment().setDropWindow(SegmentServer::monotonicNow(),
                                        std::numeric_limits<double>::infinity());
        }
    });
    QVERIFY(ls.firstErrorCycle > dropStart);
    // 5 lost cycles, each one frame timeout of 15 ms: the error shows after about 15 loop
    // cycles of 5 ms, not before 4.
    QVERIFY2(
        ls.firstErrorCycle - dropStart >= 4 && ls.firstErrorCycle - dropStart <= 60,
        qPrintable(
            QString("error at cycle %1, drops from %2").arg(ls.firstErrorCycle).arg(dropStart)));
    QCOMPARE(d.state(), dev::DeviceState::Error);
    const QString msg = QString::fromStdString(d.lastError());
    QVERIFY2(msg.contains("EtherCAT watchdog: 5 consecutive cycles without a valid reply over udp "
                          "127.0.0.1:") &&
                 msg.contains("device.lost_frame_limit = 5") && msg.contains("frame lost"),
             qPrintable(msg));
    QVERIFY(d.stats().lostFrames >= 5);
    QCOMPARE(d.write(3.0, 0.2), dev::IoStatus::Error);
    dev::Measurement m;
    QCOMPARE(d.read(3.0, m), dev::IoStatus::Error);
    rig.segment().setDropWindow(0.0, 0.0);
    d.deactivate();
    QCOMPARE(d.state(), dev::DeviceState::Inactive);
    d.cleanup();
    Q_UNUSED(states);
}

void TestEthercatDevice::terminalResetGivesWkcErrorsAndTrips()
{
    // A power glitch of the EL3102: its FMMU and SM are gone, so the LRW comes back with
    // WKC 2 instead of 3 and the AL status shows INIT. Every such cycle is invalid; the
    // device's watchdog trips after the limit, naming the working counter.
    UdpSegmentRig rig(SegmentConfig(), testPlant(), kSimPriority);
    EthercatDevice d;
    dev::Settings s = settingsFor(rig.port(), 0.005);
    s["lost_frame_limit"] = 10LL;
    QVERIFY(d.configure(s));
    QVERIFY(d.activate());
    LoopConfig c;
    c.duration = 2.0;
    const LoopStats ls = runPacedLoop(d, c, [&](int k, const LoopStats &) {
        if (k == 60)
            rig.segment().powerCycle(3);
    });
    QCOMPARE(d.state(), dev::DeviceState::Error);
    const QString msg = QString::fromStdString(d.lastError());
    d.deactivate(); // stops the I/O thread: the counters hold still
    const EthercatStats es = d.ethercatStats();
    QVERIFY(ls.firstErrorCycle > 60);
    QVERIFY2(msg.contains("10 consecutive cycles without a valid reply") &&
                 msg.contains("working counter mismatch (WKC 2, expected 3)"),
             qPrintable(msg));
    QVERIFY(es.wkcErrors >= 10);
    QCOMPARE(d.stats().errorFrames, es.wkcErrors);
    QCOMPARE(d.stats().lostFrames, std::uint64_t(0));
    // The supervision saw the terminal leave OP and made the outputs safe.
    QVERIFY(es.slaveFaults >= 1);
    QVERIFY2(QString::fromStdString(d.lastFault()).contains("outputs set to 0"),
             d.lastFault().c_str());
    d.cleanup();
}

QTEST_GUILESS_MAIN(TestEthercatDevice)
#include "tst_ethercat_device.moc"
