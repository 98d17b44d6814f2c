// The mapping between controller units and terminal counts: scale factors checked against
// the terminals' documented full scale, clamping to the EL4102's 0..10 V, channel layout in
// the process image, and clear refusals of bad settings.

#include "devices/ethercat/ec_process_mapping.h"
#include "devices/ethercat/ec_protocol.h"

#include <QtTest>

#include <cmath>
#include <random>
#include <tuple>
#include <vector>

using namespace riasmc::ec;

class TestEcProcessMapping : public QObject
{
    Q_OBJECT

private slots:
    void fullScaleMatchesTerminalDocumentation();
    void currentRoundTripWithinOneCount();
    void displacementRoundTripWithinOneCount();
    void outputsClampToTerminalRange();
    void channelsLandAtTheirBytes();
    void badSettingsAreRefusedWithTheValue_data();
    void badSettingsAreRefusedWithTheValue();
    void standardPdosGiveValueAndStatusBits();
    void misalignedValueIsRefused();
    void everyDocumentedEl41x2LayoutBinds_data();
    void everyDocumentedEl41x2LayoutBinds();
    void el41x4LayoutIsRefusedOnAnEl4102();
    void compactEl3102PdosGiveTheValue();
    void foreignEntryBesideTheValueIsRefused();
};

namespace {

/// Entries laid out one after the other, as the master's SII parser does.
std::vector<EcPdoEntry> layout(std::uint16_t pdo,
                               std::vector<std::tuple<std::uint16_t, std::uint8_t, int>> items,
                               int startBit = 0)
{
    std::vector<EcPdoEntry> out;
    int bit = startBit;
    for (const auto &[index, sub, bits] : items) {
        EcPdoEntry e;
        e.pdo = pdo;
        e.index = index;
        e.subIndex = sub;
        e.bits = static_cast<std::uint8_t>(bits);
        e.bitOffset = bit;
        bit += bits;
        out.push_back(e);
    }
    return out;
}

EcSlave el4102()
{
    EcSlave s;
    s.position = 2;
    s.name = "EL4102";
    s.outputEntries = layout(0x1600, {{0x3001, 1, 16}});
    auto ch2 = layout(0x1601, {{0x3002, 1, 16}}, 16);
    s.outputEntries.insert(s.outputEntries.end(), ch2.begin(), ch2.end());
    return s;
}

} // namespace

void TestEcProcessMapping::standardPdosGiveValueAndStatusBits()
{
    // 0x1A02 and 0x1A04: 16 status bits (:01 under, :02 over, :03/:05 limits, :07 error,
    // a 7-bit gap, :0F, :10) then :11 INT16 per channel: 4 bytes each.
    auto channel = [](std::uint16_t pdo, std::uint16_t obj, int start) {
        return layout(pdo,
                      {{obj, 0x01, 1},
                       {obj, 0x02, 1},
                       {obj, 0x03, 2},
                       {obj, 0x05, 2},
                       {obj, 0x07, 1},
                       {0, 0, 7},
                       {obj, 0x0F, 1},
                       {obj, 0x10, 1},
                       {obj, 0x11, 16}},
                      start);
    };
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    in.inputEntries = channel(0x1A02, 0x6000, 0);
    auto ch2 = channel(0x1A04, 0x6010, 32);
    in.inputEntries.insert(in.inputEntries.end(), ch2.begin(), ch2.end());
    EcProcessMapping m;
    EcMappingSettings s;
    s.inputChannel = 2;
    s.outputChannel = 2;
    QVERIFY(m.configure(s));
    const auto r = m.bind(el4102(), in);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.inputValueByte(), 6);
    QCOMPARE(m.outputValueByte(), 2);
    std::uint8_t img[8] = {0, 0, 0x00, 0x00, 0x42, 0x00, 0x34, 0x12};
    img[4] = 0x01 | 0x40; // channel 2: underrange (bit 0) and error (bit 6 = :07)
    std::uint8_t status = 0;
    QCOMPARE(m.readInput(img, &status), m.countsToDisplacement(0x1234));
    QCOMPARE(status, std::uint8_t(kEl3102Underrange | kEl3102Error));
    img[4] = 0x02;
    m.readInput(img, &status);
    QCOMPARE(status, kEl3102Overrange);
}

void TestEcProcessMapping::misalignedValueIsRefused()
{
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    // 0x3101:02 after a 4-bit status: not byte-aligned.
    in.inputEntries = layout(0x1A00, {{0x3101, 1, 4}, {0x3101, 2, 16}});
    EcProcessMapping m;
    QVERIFY(m.configure(EcMappingSettings()));
    const auto r = m.bind(el4102(), in);
    QVERIFY(!r.ok);
    QVERIFY2(r.message.find("TxPDO 0x1A00 {0x3101:01 4 bit, 0x3101:02 16 bit}") !=
                 std::string::npos,
             r.message.c_str());
    EcSlave noOutputs = el4102();
    noOutputs.outputEntries.clear();
    const auto r2 = m.bind(noOutputs, in);
    QVERIFY(!r2.ok);
    QVERIFY2(r2.message.find("no PDO") != std::string::npos, r2.message.c_str());
}

void TestEcProcessMapping::fullScaleMatchesTerminalDocumentation()
{
    EcProcessMapping m;
    EcMappingSettings s;
    s.viGain = 0.04;
    s.potGain = 0.001;
    QVERIFY(m.configure(s));
    // EL4102: 0x7FFF = 10 V -> 0.4 A through 0.04 A/V; 0x3FFF ~ 5 V.
    QCOMPARE(m.currentToCounts(0.4), std::int16_t(0x7FFF));
    QCOMPARE(m.currentToCounts(0.2), std::int16_t(0x4000)); // 16383.5 rounds up
    QCOMPARE(m.maxCurrent(), 0.4);
    // EL3102: 0x7FFF = +10 V -> 10 mm; 0x8000 = -10 V (one count beyond -0x7FFF).
    QCOMPARE(m.countsToDisplacement(0x7FFF), 0.01);
    QVERIFY(std::abs(m.countsToDisplacement(std::int16_t(-32768)) + 0.01 * 32768.0 / 32767.0) <
            1e-15);
    QCOMPARE(m.countsToDisplacement(0), 0.0);
    s.potZeroVolts = 2.0; // y = 0 at 2 V
    QVERIFY(m.configure(s));
    QVERIFY(std::abs(m.countsToDisplacement(m.displacementToCounts(0.0))) < 0.001 * 10.0 / 32767);
    QVERIFY(std::abs(m.countsToDisplacement(0x7FFF) - 0.008) < 1e-15);
}

void TestEcProcessMapping::currentRoundTripWithinOneCount()
{
    EcProcessMapping m;
    QVERIFY(m.configure(EcMappingSettings()));
    const double lsb = m.maxCurrent() / 0x7FFF;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, m.maxCurrent());
    for (int i = 0; i < 10000; ++i) {
        const double amps = u(rng);
        const double back = m.countsToCurrent(m.currentToCounts(amps));
        QVERIFY(std::abs(back - amps) <= 0.5 * lsb + 1e-15);
    }
}

void TestEcProcessMapping::displacementRoundTripWithinOneCount()
{
    EcProcessMapping m;
    EcMappingSettings s;
    s.potGain = -0.002; // a potentiometer wired the other way round
    QVERIFY(m.configure(s));
    QVERIFY(m.minDisplacement() < m.maxDisplacement());
    const double lsb = 0.002 * 10.0 / 0x7FFF;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> y(m.minDisplacement() + lsb, m.maxDisplacement() - lsb);
    for (int i = 0; i < 10000; ++i) {
        const double v = y(rng);
        QVERIFY(std::abs(m.countsToDisplacement(m.displacementToCounts(v)) - v) <=
                0.5 * lsb + 1e-15);
    }
}

void TestEcProcessMapping::outputsClampToTerminalRange()
{
    EcProcessMapping m;
    QVERIFY(m.configure(EcMappingSettings()));
    QCOMPARE(m.currentToCounts(-1.0), std::int16_t(0)); // 0..10 V terminal
    QCOMPARE(m.currentToCounts(5.0), std::int16_t(0x7FFF));
    QCOMPARE(m.currentToCounts(std::nan("")), std::int16_t(0));
    QCOMPARE(m.currentToCounts(INFINITY), std::int16_t(0));
}

void TestEcProcessMapping::channelsLandAtTheirBytes()
{
    EcProcessMapping m;
    EcMappingSettings s;
    s.outputChannel = 2;
    s.inputChannel = 2;
    QVERIFY(m.configure(s));
    std::uint8_t out[4] = {0xAA, 0xAA, 0, 0};
    m.writeOutput(out, 0.4);
    QCOMPARE(out[0], std::uint8_t(0xAA)); // channel 1 untouched
    QCOMPARE(getI16(out + 2), std::int16_t(0x7FFF));
    // EL3102 image: ch1 status, ch1 value, ch2 status, ch2 value.
    std::uint8_t in[6] = {0x00, 0x34, 0x12, kEl3102Overrange, 0xFF, 0x7F};
    std::uint8_t status = 0;
    QCOMPARE(m.readInput(in, &status), 0.01);
    QCOMPARE(status, kEl3102Overrange);
    s.inputChannel = 1;
    QVERIFY(m.configure(s));
    QCOMPARE(m.readInput(in, &status), m.countsToDisplacement(0x1234));
    QCOMPARE(status, std::uint8_t(0));
}

void TestEcProcessMapping::badSettingsAreRefusedWithTheValue_data()
{
    QTest::addColumn<int>("outCh");
    QTest::addColumn<int>("inCh");
    QTest::addColumn<double>("vi");
    QTest::addColumn<double>("pot");
    QTest::addColumn<QString>("needle");
    QTest::newRow("output channel 3")
        << 3 << 1 << 0.04 << 0.001 << "output channel 3 is invalid (valid: 1..2)";
    QTest::newRow("input channel 0")
        << 1 << 0 << 0.04 << 0.001 << "input channel 0 is invalid (valid: 1..2)";
    QTest::newRow("vi gain 0") << 1 << 1 << 0.0 << 0.001 << "V/I converter gain 0 A/V";
    QTest::newRow("pot gain 0") << 1 << 1 << 0.04 << 0.0 << "potentiometer gain 0 m/V";
}

void TestEcProcessMapping::badSettingsAreRefusedWithTheValue()
{
    QFETCH(int, outCh);
    QFETCH(int, inCh);
    QFETCH(double, vi);
    QFETCH(double, pot);
    QFETCH(QString, needle);
    EcProcessMapping m;
    EcMappingSettings s;
    s.outputChannel = outCh;
    s.inputChannel = inCh;
    s.viGain = vi;
    s.potGain = pot;
    const auto r = m.configure(s);
    QVERIFY(!r.ok);
    QVERIFY2(QString::fromStdString(r.message).contains(needle), r.message.c_str());
}

void TestEcProcessMapping::everyDocumentedEl41x2LayoutBinds_data()
{
    QTest::addColumn<int>("layoutNo");
    QTest::addColumn<int>("channel");
    QTest::addColumn<int>("byte");
    for (int ch = 1; ch <= 2; ++ch) {
        const QByteArray c = QByteArray::number(ch);
        QTest::newRow("0x1600/0x1601 (default), channel " + c) << 0 << ch << 2 * (ch - 1);
        QTest::newRow("0x1602/0x1603, channel " + c) << 1 << ch << 2 * (ch - 1);
        QTest::newRow("0x1610, channel " + c) << 2 << ch << 2 * (ch - 1);
        QTest::newRow("0x1600 + 0x1603, channel " + c) << 3 << ch << 2 * (ch - 1);
    }
}

// Beckhoff's EL41xx documentation for the 2-channel EL41x2: RxPDO 0x1600 -> 0x3001:01, 0x1601
// -> 0x3002:01 (default); 0x1602 -> 0x7010:01, 0x1603 -> 0x7020:01; 0x1610 -> 0x6411:01/02.
void TestEcProcessMapping::everyDocumentedEl41x2LayoutBinds()
{
    QFETCH(int, layoutNo);
    QFETCH(int, channel);
    QFETCH(int, byte);
    EcSlave out;
    out.position = 2;
    out.name = "EL4102";
    if (layoutNo == 0) {
        out = el4102();
    } else if (layoutNo == 1) {
        out.outputEntries = layout(0x1602, {{0x7010, 1, 16}});
        auto ch2 = layout(0x1603, {{0x7020, 1, 16}}, 16);
        out.outputEntries.insert(out.outputEntries.end(), ch2.begin(), ch2.end());
    } else if (layoutNo == 2) {
        out.outputEntries = layout(0x1610, {{0x6411, 1, 16}, {0x6411, 2, 16}});
    } else {
        out.outputEntries = layout(0x1600, {{0x3001, 1, 16}});
        auto ch2 = layout(0x1603, {{0x7020, 1, 16}}, 16);
        out.outputEntries.insert(out.outputEntries.end(), ch2.begin(), ch2.end());
    }
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    in.inputEntries = layout(0x1A00, {{0x3101, 1, 8}, {0x3101, 2, 16}});
    EcProcessMapping m;
    EcMappingSettings s;
    s.outputChannel = channel;
    QVERIFY(m.configure(s));
    const auto r = m.bind(out, in);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.outputValueByte(), byte);
    std::uint8_t img[4] = {};
    m.writeOutput(img, 0.2);
    QCOMPARE(getI16(img + byte), m.currentToCounts(0.2));
    QCOMPARE(getI16(img + (2 - byte)), std::int16_t(0)); // the other channel untouched
}

// 0x1600 {0x7000:01}, 0x1601 {0x7010:01} is the 4-channel EL41x4's layout: on an EL4102 its
// 0x7010:01 would be read as channel 1 at the wrong byte. Refused, naming what is accepted.
void TestEcProcessMapping::el41x4LayoutIsRefusedOnAnEl4102()
{
    EcSlave out;
    out.position = 2;
    out.name = "EL4102";
    out.outputEntries = layout(0x1600, {{0x7000, 1, 16}});
    auto ch2 = layout(0x1601, {{0x7010, 1, 16}}, 16);
    out.outputEntries.insert(out.outputEntries.end(), ch2.begin(), ch2.end());
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    in.inputEntries = layout(0x1A00, {{0x3101, 1, 8}, {0x3101, 2, 16}});
    EcProcessMapping m;
    QVERIFY(m.configure(EcMappingSettings()));
    const auto r = m.bind(out, in);
    QVERIFY(!r.ok);
    for (const char *part : {"EL4102 at position 2", "output channel 1",
                             "RxPDO 0x1600 {0x7000:01 16 bit}, RxPDO 0x1601 {0x7010:01 16 bit}",
                             "0x1600 {0x3001:01}", "0x1602 {0x7010:01}", "0x1610 {0x6411:01"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
}

void TestEcProcessMapping::compactEl3102PdosGiveTheValue()
{
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    in.inputEntries = layout(0x1A03, {{0x6000, 0x11, 16}});
    auto ch2 = layout(0x1A05, {{0x6010, 0x11, 16}}, 16);
    in.inputEntries.insert(in.inputEntries.end(), ch2.begin(), ch2.end());
    EcProcessMapping m;
    EcMappingSettings s;
    s.inputChannel = 2;
    QVERIFY(m.configure(s));
    const auto r = m.bind(el4102(), in);
    QVERIFY2(r.ok, r.message.c_str());
    QCOMPARE(m.inputValueByte(), 2);
    const std::uint8_t img[4] = {0xFF, 0xFF, 0x34, 0x12};
    std::uint8_t status = 0xEE;
    QCOMPARE(m.readInput(img, &status), m.countsToDisplacement(0x1234));
    QCOMPARE(status, std::uint8_t(0)); // no status in the compact PDOs
}

void TestEcProcessMapping::foreignEntryBesideTheValueIsRefused()
{
    EcSlave in;
    in.position = 3;
    in.name = "EL3102";
    in.inputEntries = layout(0x1A00, {{0x3101, 1, 8}, {0x3101, 2, 16}, {0x2000, 1, 32}});
    EcProcessMapping m;
    QVERIFY(m.configure(EcMappingSettings()));
    const auto r = m.bind(el4102(), in);
    QVERIFY(!r.ok);
    for (const char *part : {"0x2000:01 32 bit", "accepted for an EL31x2", "0x1A03 {0x6000:11}"})
        QVERIFY2(r.message.find(part) != std::string::npos, r.message.c_str());
}
QTEST_GUILESS_MAIN(TestEcProcessMapping)
#include "tst_ec_process_mapping.moc"
