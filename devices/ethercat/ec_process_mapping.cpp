#include "devices/ethercat/ec_process_mapping.h"

#include "devices/ethercat/ec_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace riasmc::ec {

namespace {
std::string num(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}
} // namespace

dev::Result EcProcessMapping::configure(const EcMappingSettings &s)
{
    if (s.outputChannel < 1 || s.outputChannel > kEl4102Channels)
        return dev::Result::failure("EL4102 output channel " + std::to_string(s.outputChannel) +
                                    " is invalid (valid: 1..2)");
    if (s.inputChannel < 1 || s.inputChannel > kEl3102Channels)
        return dev::Result::failure("EL3102 input channel " + std::to_string(s.inputChannel) +
                                    " is invalid (valid: 1..2)");
    if (!(s.viGain > 0.0) || !std::isfinite(s.viGain))
        return dev::Result::failure("V/I converter gain " + num(s.viGain) +
                                    " A/V is invalid (valid: a finite number > 0)");
    if (!(s.potGain != 0.0) || !std::isfinite(s.potGain))
        return dev::Result::failure("potentiometer gain " + num(s.potGain) +
                                    " m/V is invalid (valid: a finite number other than 0)");
    if (!(s.outputFullScaleVolts > 0.0) || !(s.inputFullScaleVolts > 0.0))
        return dev::Result::failure("full-scale voltages must be > 0 (got output " +
                                    num(s.outputFullScaleVolts) + " V, input " +
                                    num(s.inputFullScaleVolts) + " V)");
    if (!std::isfinite(s.potZeroVolts))
        return dev::Result::failure("potentiometer zero " + num(s.potZeroVolts) +
                                    " V is invalid (valid: a finite number)");
    m_settings = s;
    useLegacyLayout();
    return dev::Result::success();
}

void EcProcessMapping::useLegacyLayout()
{
    m_outValueByte = kEl4102BytesPerChannel * (m_settings.outputChannel - 1);
    m_inStatusByte = kEl3102BytesPerChannel * (m_settings.inputChannel - 1);
    m_inValueByte = m_inStatusByte + 1;
    m_inStatusBits[0] = m_inStatusBits[1] = m_inStatusBits[2] = -1;
}

namespace {

const EcPdoEntry *findEntry(const std::vector<EcPdoEntry> &entries, std::uint16_t index,
                            std::uint8_t subIndex)
{
    for (const EcPdoEntry &e : entries)
        if (e.index == index && e.subIndex == subIndex)
            return &e;
    return nullptr;
}

bool isByteInt16(const EcPdoEntry *e)
{
    return e && e->bits == 16 && e->bitOffset % 8 == 0;
}

std::string hex4(unsigned v)
{
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%04X", v);
    return buf;
}

} // namespace

namespace {

/// The objects Beckhoff documents in the 2-channel EL41x2's RxPDOs, with the channel each
/// carries: 0x1600/0x1601 (default) -> 0x3001:01/0x3002:01, 0x1602/0x1603 ->
/// 0x7010:01/0x7020:01, 0x1610 -> 0x6411:01/02.
struct KnownEntry
{
    std::uint16_t index;
    std::uint8_t subIndex;
    int channel;
};
constexpr KnownEntry kEl41x2Values[] = {{0x3001, 0x01, 1}, {0x3002, 0x01, 2}, {0x7010, 0x01, 1},
                                        {0x7020, 0x01, 2}, {0x6411, 0x01, 1}, {0x6411, 0x02, 2}};
constexpr const char *kEl41x2Accepted =
    "RxPDO 0x1600 {0x3001:01} + 0x1601 {0x3002:01} (the default), 0x1602 {0x7010:01} + "
    "0x1603 {0x7020:01}, or 0x1610 {0x6411:01, 0x6411:02}, each value a byte-aligned INT16";

/// An EL31x2 entry is one of the channel objects: legacy 0x3101/0x3102 (:01 status, :02
/// value), standard/compact 0x6000/0x6010 (:01..:10 status bits, :11 value), or a gap.
bool isEl31x2Entry(const EcPdoEntry &e)
{
    if (e.index == 0)
        return true;
    if ((e.index == 0x3101 || e.index == 0x3102) && (e.subIndex == 1 || e.subIndex == 2))
        return true;
    return (e.index == 0x6000 || e.index == 0x6010) && e.subIndex >= 1 && e.subIndex <= 0x11;
}
constexpr const char *kEl31x2Accepted =
    "TxPDO 0x1A00 {0x3101:01, 0x3101:02} + 0x1A01 {0x3102:01, 0x3102:02} (legacy, the "
    "default), 0x1A02 {0x6000:01..11} + 0x1A04 {0x6010:01..11} (standard), or 0x1A03 "
    "{0x6000:11} + 0x1A05 {0x6010:11} (compact), each value a byte-aligned INT16";

} // namespace

dev::Result EcProcessMapping::bind(const EcSlave &el4102, const EcSlave &el3102)
{
    const int oc = m_settings.outputChannel;
    const EcPdoEntry *out = nullptr;
    bool outKnown = true;
    for (const EcPdoEntry &e : el4102.outputEntries) {
        bool known = e.index == 0;
        for (const KnownEntry &k : kEl41x2Values)
            if (e.index == k.index && e.subIndex == k.subIndex) {
                known = true;
                if (k.channel == oc && !out)
                    out = &e;
            }
        outKnown = outKnown && known;
    }
    if (!outKnown || !isByteInt16(out))
        return dev::Result::failure("EtherCAT: " + el4102.describe() +
                                    ": unknown process-data mapping for output channel " +
                                    std::to_string(oc) + ": it assigns " +
                                    el4102.describePdos(false) +
                                    "; accepted for an EL41x2: " + kEl41x2Accepted);
    const int ic = m_settings.inputChannel - 1;
    const auto legacyIndex = static_cast<std::uint16_t>(0x3101 + ic);
    const auto standardIndex = static_cast<std::uint16_t>(0x6000 + 0x10 * ic);
    const EcPdoEntry *legacy = findEntry(el3102.inputEntries, legacyIndex, 0x02);
    const EcPdoEntry *standard = findEntry(el3102.inputEntries, standardIndex, 0x11);
    bool inKnown = true;
    for (const EcPdoEntry &e : el3102.inputEntries)
        inKnown = inKnown && isEl31x2Entry(e);
    if (!inKnown || (!isByteInt16(legacy) && !isByteInt16(standard)))
        return dev::Result::failure(
            "EtherCAT: " + el3102.describe() + ": unknown process-data mapping for input channel " +
            std::to_string(m_settings.inputChannel) + ": it assigns " + el3102.describePdos(true) +
            "; accepted for an EL31x2: " + kEl31x2Accepted + " (channel " +
            std::to_string(m_settings.inputChannel) + ": " + hex4(legacyIndex) + ":02 or " +
            hex4(standardIndex) + ":11)");
    m_outValueByte = out->bitOffset / 8;
    m_inStatusByte = -1;
    m_inStatusBits[0] = m_inStatusBits[1] = m_inStatusBits[2] = -1;
    if (isByteInt16(legacy)) {
        m_inValueByte = legacy->bitOffset / 8;
        const EcPdoEntry *status = findEntry(el3102.inputEntries, legacyIndex, 0x01);
        if (status && status->bits == 8 && status->bitOffset % 8 == 0)
            m_inStatusByte = status->bitOffset / 8;
    } else {
        m_inValueByte = standard->bitOffset / 8;
        const std::uint8_t subs[3] = {0x01, 0x02, 0x07}; // underrange, overrange, error
        for (int k = 0; k < 3; ++k) {
            const EcPdoEntry *bit = findEntry(el3102.inputEntries, standardIndex, subs[k]);
            if (bit && bit->bits == 1)
                m_inStatusBits[k] = bit->bitOffset;
        }
    }
    return dev::Result::success();
}

double EcProcessMapping::displacementAtVolts(double volts) const
{
    return m_settings.potGain * (volts - m_settings.potZeroVolts);
}

double EcProcessMapping::minDisplacement() const
{
    const double fullScale = m_settings.inputFullScaleVolts;
    return std::min(displacementAtVolts(-fullScale), displacementAtVolts(fullScale));
}

double EcProcessMapping::maxDisplacement() const
{
    const double fullScale = m_settings.inputFullScaleVolts;
    return std::max(displacementAtVolts(-fullScale), displacementAtVolts(fullScale));
}

std::int16_t EcProcessMapping::currentToCounts(double amps) const
{
    if (!std::isfinite(amps))
        return 0;
    const double volts = amps / m_settings.viGain;
    double c = std::round(volts / m_settings.outputFullScaleVolts * kAnalogFullScaleCounts);
    if (c < 0.0)
        c = 0.0;
    if (c > kAnalogFullScaleCounts)
        c = kAnalogFullScaleCounts;
    return static_cast<std::int16_t>(c);
}

double EcProcessMapping::countsToCurrent(std::int16_t counts) const
{
    return counts * m_settings.outputFullScaleVolts / kAnalogFullScaleCounts * m_settings.viGain;
}

double EcProcessMapping::countsToDisplacement(std::int16_t counts) const
{
    return displacementAtVolts(counts * m_settings.inputFullScaleVolts / kAnalogFullScaleCounts);
}

std::int16_t EcProcessMapping::displacementToCounts(double metres) const
{
    const double volts = metres / m_settings.potGain + m_settings.potZeroVolts;
    double c = std::round(volts / m_settings.inputFullScaleVolts * kAnalogFullScaleCounts);
    if (c < -32768.0)
        c = -32768.0;
    if (c > 32767.0)
        c = 32767.0;
    return static_cast<std::int16_t>(c);
}

void EcProcessMapping::writeOutput(std::uint8_t *el4102Outputs, double amps) const
{
    putI16(el4102Outputs + m_outValueByte, currentToCounts(amps));
}

double EcProcessMapping::readInput(const std::uint8_t *el3102Inputs, std::uint8_t *status) const
{
    if (status) {
        *status = m_inStatusByte >= 0 ? el3102Inputs[m_inStatusByte] : 0;
        const std::uint8_t flags[3] = {kEl3102Underrange, kEl3102Overrange, kEl3102Error};
        for (int k = 0; k < 3; ++k) {
            const int bit = m_inStatusBits[k];
            if (bit >= 0 && (el3102Inputs[bit / 8] >> (bit % 8)) & 1)
                *status = static_cast<std::uint8_t>(*status | flags[k]);
        }
    }
    return countsToDisplacement(getI16(el3102Inputs + m_inValueByte));
}

} // namespace riasmc::ec
