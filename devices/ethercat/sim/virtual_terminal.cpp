#include "devices/ethercat/sim/virtual_terminal.h"

#include "devices/ethercat/ec_coe.h"
#include "devices/ethercat/ec_protocol.h"

#include <algorithm>

#include <cmath>

namespace riasmc::ec::sim {

VirtualTerminal::VirtualTerminal(TerminalKind kind, std::uint32_t productOverride,
                                 const TerminalLayout &layout, const SlaveTiming &timing,
                                 const TerminalPdos &pdos)
    : m_kind(kind), m_layout(layout), m_timing(timing),
      m_pdos(pdos.rx.empty() && pdos.tx.empty() ? terminalPdos(kind) : pdos),
      m_esc(buildSiiImage(kind, productOverride, layout, m_pdos))
{
    m_esc.setEepromReadTime(timing.eepromRead);
    if (kind != TerminalKind::EK1100)
        buildDictionary(productOverride ? productOverride : productCodeOf(kind));
    publishStatus();
}

namespace {

// 0x1C12/0x1C13: a count no larger than the subindexes there are, PDOs of the SM's direction.
std::uint32_t validateAssignment(const CoeServer &od, std::uint16_t index, std::uint8_t sub,
                                 std::uint32_t value)
{
    if (index != 0x1C12 && index != 0x1C13)
        return 0;
    if (sub == 0)
        return value == 0 || od.has(index, static_cast<std::uint8_t>(value))
                   ? 0
                   : coe::kAbortValueRange;
    const std::uint16_t base = index == 0x1C12 ? 0x1600 : 0x1A00;
    if (value < base || value > base + 0x1FFu || !od.has(static_cast<std::uint16_t>(value), 0))
        return coe::kAbortValueRange;
    return 0;
}

} // namespace

void VirtualTerminal::buildDictionary(std::uint32_t product)
{
    using A = CoeServer::Access;
    const auto &w = m_esc.sii();
    const std::uint32_t revision = w[sii::kRevision] | (std::uint32_t(w[sii::kRevision + 1]) << 16);
    m_coe.addUnsigned(0x1000, 0, m_kind == TerminalKind::EL4102 ? 0x01901389 : 0x012C1389, 4);
    m_coe.addString(0x1008, toString(m_kind));
    m_coe.addString(0x1009, "07");
    m_coe.addString(0x100A, "03"); // firmware version
    m_coe.addUnsigned(0x1018, 0, 4, 1);
    m_coe.addUnsigned(0x1018, 1, kVendorBeckhoff, 4);
    m_coe.addUnsigned(0x1018, 2, product, 4);
    m_coe.addUnsigned(0x1018, 3, revision, 4);
    m_coe.addUnsigned(0x1018, 4, 0x00000000, 4);
    m_coe.addUnsigned(0x1C00, 0, 4, 1);
    for (std::uint8_t k = 1; k <= 4; ++k)
        m_coe.addUnsigned(0x1C00, k, k, 1);
    for (const bool inputs : {false, true}) {
        const std::vector<SimPdo> &list = inputs ? m_pdos.tx : m_pdos.rx;
        const std::vector<std::uint16_t> &assign = inputs ? m_pdos.txAssign : m_pdos.rxAssign;
        const std::uint16_t object = inputs ? 0x1C13 : 0x1C12;
        m_coe.addUnsigned(object, 0, static_cast<std::uint32_t>(assign.size()), 1, A::PreOpWrite);
        for (std::size_t k = 0; k < list.size(); ++k)
            m_coe.addUnsigned(object, static_cast<std::uint8_t>(k + 1),
                              k < assign.size() ? assign[k] : 0, 2, A::PreOpWrite);
        for (const SimPdo &p : list) {
            m_coe.addUnsigned(p.index, 0, static_cast<std::uint32_t>(p.entries.size()), 1);
            for (std::size_t j = 0; j < p.entries.size(); ++j) {
                const SimPdoEntry &e = p.entries[j];
                m_coe.addUnsigned(
                    p.index, static_cast<std::uint8_t>(j + 1),
                    (std::uint32_t(e.index) << 16) | (std::uint32_t(e.subIndex) << 8) | e.bits, 4);
            }
        }
    }
    for (std::uint16_t ch : {0x8000, 0x8010}) {
        m_coe.addUnsigned(ch, 0, m_kind == TerminalKind::EL4102 ? 0x14 : 0x15, 1);
        m_coe.addUnsigned(ch, 0x01, 0, 1, A::ReadWrite);     // enable user scale
        m_coe.addUnsigned(ch, 0x11, 0, 2, A::ReadWrite);     // offset
        m_coe.addUnsigned(ch, 0x12, 65536, 4, A::ReadWrite); // gain, 65536 = 1
        if (m_kind == TerminalKind::EL4102) {
            m_coe.addUnsigned(ch, 0x05, 0, 1, A::ReadWrite);      // watchdog: 0 default value
            m_coe.addUnsigned(ch, 0x13, 0, 2, A::ReadWrite);      // default output
            m_coe.addUnsigned(ch, 0x14, 0xFFFF, 2, A::ReadWrite); // default output ramp
        } else {
            m_coe.addUnsigned(ch, 0x06, 0, 1, A::ReadWrite); // enable filter
            m_coe.addUnsigned(ch, 0x15, 0, 2, A::ReadWrite); // filter setting
        }
    }
    m_coe.setValidator(&validateAssignment);
}

void VirtualTerminal::applyAssignment()
{
    for (const bool inputs : {false, true}) {
        const std::uint16_t object = inputs ? 0x1C13 : 0x1C12;
        std::vector<std::uint16_t> assign;
        const auto n = static_cast<int>(m_coe.integer(object, 0));
        for (int k = 1; k <= n; ++k)
            assign.push_back(
                static_cast<std::uint16_t>(m_coe.integer(object, static_cast<std::uint8_t>(k))));
        (inputs ? m_pdos.txAssign : m_pdos.rxAssign) = assign;
    }
}

void VirtualTerminal::postEmergency(std::uint16_t errorCode, std::uint8_t errorRegister,
                                    const std::uint8_t data[5])
{
    if (m_kind == TerminalKind::EK1100)
        return;
    m_outbox.push_back(Mail{CoeServer::emergency(errorCode, errorRegister, data),
                            coe::kMailboxTypeCoe, m_esc.frameTime() + m_timing.mailboxReply});
}

void VirtualTerminal::serveMailbox(double now)
{
    std::vector<std::uint8_t> mail;
    if (m_kind != TerminalKind::EK1100 && m_esc.takeMailboxOut(&mail) &&
        mail.size() >= coe::kMailboxHeader) {
        const std::size_t length =
            std::min<std::size_t>(getU16(mail.data()), mail.size() - coe::kMailboxHeader);
        const std::uint8_t type = mail[5] & 0x0F;
        const std::uint8_t counter = (mail[5] >> 4) & 0x07;
        if (counter != 0 && counter == m_lastRequestCounter && !m_answerRepeats) {
            ++m_mailboxDuplicates; // the same mail again: served once
        } else {
            m_lastRequestCounter = counter;
            ++m_mailboxRequests;
            if (type == coe::kMailboxTypeCoe) {
                bool written = false;
                std::vector<std::uint8_t> reply =
                    m_coe.handle(mail.data() + coe::kMailboxHeader, length, m_state,
                                 m_esc.sm(1).length, &written);
                if (written)
                    applyAssignment();
                if (!reply.empty())
                    m_outbox.push_back(
                        Mail{std::move(reply), coe::kMailboxTypeCoe, now + m_timing.mailboxReply});
            } else {
                // Mailbox error reply (type 0): service 1, code 0x0002 unsupported protocol.
                std::vector<std::uint8_t> err(4, 0);
                putU16(err.data(), 0x0001);
                putU16(err.data() + 2, 0x0002);
                m_outbox.push_back(Mail{std::move(err), 0, now + m_timing.mailboxReply});
            }
        }
    }
    if (!m_outbox.empty() && m_outbox.front().due <= now && m_esc.mailboxInEmpty()) {
        const Mail &m = m_outbox.front();
        std::vector<std::uint8_t> out(coe::kMailboxHeader + m.body.size(), 0);
        putU16(out.data(), static_cast<std::uint16_t>(m.body.size()));
        m_replyCounter = static_cast<std::uint8_t>(m_replyCounter >= 7 ? 1 : m_replyCounter + 1);
        out[5] = static_cast<std::uint8_t>(m.type | (m_replyCounter << 4));
        std::copy(m.body.begin(), m.body.end(), out.begin() + coe::kMailboxHeader);
        if (m_esc.postMailboxIn(out))
            m_outbox.erase(m_outbox.begin());
    }
}

int VirtualTerminal::outputValueByte(int channel) const
{
    int bit = 0;
    for (std::uint16_t index : m_pdos.rxAssign)
        if (const SimPdo *p = m_pdos.find(index))
            for (const SimPdoEntry &e : p->entries) {
                if (e.role == PdoRole::Value && e.channel == channel)
                    return bit / 8;
                bit += e.bits;
            }
    return -1;
}

namespace {
void putBits(std::uint8_t *base, int bit, int bits, std::uint32_t v)
{
    for (int k = 0; k < bits; ++k) {
        const int b = bit + k;
        const std::uint8_t mask = static_cast<std::uint8_t>(1u << (b % 8));
        if ((v >> k) & 1u)
            base[b / 8] = static_cast<std::uint8_t>(base[b / 8] | mask);
        else
            base[b / 8] = static_cast<std::uint8_t>(base[b / 8] & ~mask);
    }
}
} // namespace

void VirtualTerminal::setLine(std::uint16_t dlStatus, std::uint32_t returnDelayNs)
{
    m_dlStatus = dlStatus;
    m_returnDelayNs = returnDelayNs;
    m_esc.setDlStatus(dlStatus);
    m_esc.setDcReturnDelayNs(returnDelayNs);
}

void VirtualTerminal::publishStatus()
{
    m_esc.setU16(reg::kAlStatus,
                 static_cast<std::uint16_t>(m_state | (m_error ? kAlErrorFlag : 0)));
    m_esc.setU16(reg::kAlStatusCode, m_code);
}

double VirtualTerminal::watchdogSeconds() const
{
    const double tick = (m_esc.u16(reg::kWatchdogDivider) + 2.0) / 25e6;
    return m_esc.u16(reg::kSmWatchdogTime) * tick;
}

void VirtualTerminal::beginFrame(double now)
{
    m_esc.beginFrame(now);
    if (m_kind != TerminalKind::EL3102)
        return;
    std::int16_t counts[2] = {0, 0};
    std::uint8_t status[2] = {0, 0};
    for (int ch = 0; ch < 2; ++ch) {
        const double v = m_inputVolts[ch];
        double c = std::round(v / kEl3102FullScaleVolts * kAnalogFullScaleCounts);
        if (c > 32767.0) {
            c = 32767.0;
            status[ch] |= kEl3102Overrange;
        }
        if (c < -32768.0) {
            c = -32768.0;
            status[ch] |= kEl3102Underrange;
        }
        if (!std::isfinite(v)) {
            c = 0.0;
            status[ch] |= kEl3102Error;
        }
        counts[ch] = processedCounts(ch, c, now);
    }
    std::uint8_t *base = m_esc.memory() + m_layout.inputs;
    int bit = 0;
    for (std::uint16_t index : m_pdos.txAssign) {
        const SimPdo *p = m_pdos.find(index);
        if (!p)
            continue;
        for (const SimPdoEntry &e : p->entries) {
            const int ch = e.channel - 1;
            std::uint32_t v = 0;
            if (ch >= 0 && ch < 2) {
                switch (e.role) {
                case PdoRole::Value:
                    v = static_cast<std::uint16_t>(counts[ch]);
                    break;
                case PdoRole::StatusByte:
                    v = status[ch];
                    break;
                case PdoRole::Underrange:
                    v = (status[ch] & kEl3102Underrange) ? 1 : 0;
                    break;
                case PdoRole::Overrange:
                    v = (status[ch] & kEl3102Overrange) ? 1 : 0;
                    break;
                case PdoRole::Error:
                    v = (status[ch] & kEl3102Error) ? 1 : 0;
                    break;
                case PdoRole::Gap:
                case PdoRole::Other:
                    break;
                }
                if (e.bits == 32) // the vendor layout: the value in the high word
                    v = static_cast<std::uint32_t>(static_cast<std::int32_t>(counts[ch]) * 65536);
            }
            putBits(base, bit, e.bits, v);
            bit += e.bits;
        }
    }
}

std::int16_t VirtualTerminal::processedCounts(int ch, double c, double now)
{
    const std::uint16_t obj = static_cast<std::uint16_t>(0x8000 + 0x10 * ch);
    if (m_coe.integer(0x8000, 0x06) != 0) {
        // The filter (its setting from 0x8000:15 for both channels), as a first-order lag
        // of about the FIR's group delay or the IIR's corner: 0 50 Hz FIR, 1 60 Hz FIR,
        // 2..9 IIR 1..8.
        const auto setting = static_cast<int>(m_coe.integer(0x8000, 0x15));
        const double tau = setting == 0   ? 0.010
                           : setting == 1 ? 0.0083
                                          : 0.0005 * (1 << std::min(std::max(setting - 1, 0), 10));
        const double dt = m_lastFilterTime < 0.0 ? 1.0 : std::max(0.0, now - m_lastFilterTime);
        m_filtered[ch] += (c - m_filtered[ch]) * (1.0 - std::exp(-dt / tau));
        c = std::round(m_filtered[ch]);
    } else {
        m_filtered[ch] = c;
    }
    if (ch == 1)
        m_lastFilterTime = now;
    if (m_coe.integer(obj, 0x01) != 0) // user scale: gain (65536 = 1) and offset
        c = std::round(c * static_cast<double>(m_coe.integer(obj, 0x12, true)) / 65536.0 +
                       static_cast<double>(m_coe.integer(obj, 0x11, true)));
    return static_cast<std::int16_t>(std::min(32767.0, std::max(-32768.0, c)));
}

void VirtualTerminal::afterAccess(double now)
{
    std::uint16_t control = 0;
    if (m_esc.takeAlControl(&control))
        request(control, now);
    serveMailbox(now);
    if (m_esc.takeOutputsWritten() && m_kind == TerminalKind::EL4102) {
        m_lastOutputWrite = now;
        const std::uint8_t *p = m_esc.memory() + m_layout.outputs;
        std::int16_t written[2] = {0, 0};
        for (int ch = 0; ch < 2; ++ch) {
            const int at = outputValueByte(ch + 1);
            written[ch] = at >= 0 ? getI16(p + at) : std::int16_t(0);
        }
        if (m_error) {
            ++m_writesInError;
            if (written[0] != 0 || written[1] != 0)
                ++m_nonZeroWritesInError;
        }
        if (m_state == kStateOp) {
            m_outputCounts[0] = written[0];
            m_outputCounts[1] = written[1];
        }
    }
}

void VirtualTerminal::tick(double now)
{
    if (m_pending && now >= m_pendingAt) {
        m_pending = false;
        carryOut(m_pendingTarget, now);
    }
    serveMailbox(now);
    if (m_kind == TerminalKind::EL4102 && m_state == kStateOp && !m_error &&
        now - m_lastOutputWrite > watchdogSeconds()) {
        ++m_watchdogTrips;
        forceError(alcode::kSmWatchdog);
    }
}

void VirtualTerminal::forceError(std::uint16_t code)
{
    if (m_state == kStateOp || m_state == kStateSafeOp) {
        m_state = kStateSafeOp;
        m_error = true;
        m_code = code;
        for (int ch = 0; ch < 2; ++ch) {
            // The SM watchdog puts the outputs to their watchdog value: 0x80n0:05 = 0 the
            // default output 0x80n0:13, 2 the last value; any other fault to 0.
            const std::uint16_t obj = static_cast<std::uint16_t>(0x8000 + 0x10 * ch);
            const auto mode = m_coe.integer(obj, 0x05);
            if (code != alcode::kSmWatchdog || m_kind != TerminalKind::EL4102)
                m_outputCounts[ch] = 0;
            else if (mode == 0)
                m_outputCounts[ch] = static_cast<std::int16_t>(m_coe.integer(obj, 0x13, true));
        }
        const std::uint8_t data[5] = {static_cast<std::uint8_t>(code & 0xFF),
                                      static_cast<std::uint8_t>(code >> 8), 0, 0, 0};
        postEmergency(0xA000, 0x01, data); // state machine: left OP with an error
        m_pending = false;
        publishStatus();
    }
}

void VirtualTerminal::powerCycle()
{
    const VirtualEsc fresh(m_esc.sii());
    m_esc = fresh;
    m_esc.setEepromReadTime(m_timing.eepromRead);
    setLine(m_dlStatus, m_returnDelayNs);
    m_pending = false;
    m_state = kStateInit;
    m_error = false;
    m_code = alcode::kNoError;
    m_outputCounts[0] = m_outputCounts[1] = 0;
    publishStatus();
}

double VirtualTerminal::outputVolts(int channel) const
{
    const bool watchdogValue = m_error && m_code == alcode::kSmWatchdog;
    if (m_kind != TerminalKind::EL4102 || channel < 1 || channel > 2 ||
        (m_state != kStateOp && !watchdogValue))
        return 0.0;
    double c = m_outputCounts[channel - 1];
    const std::uint16_t obj = static_cast<std::uint16_t>(0x8000 + 0x10 * (channel - 1));
    if (!watchdogValue && m_coe.integer(obj, 0x01) != 0) // user scale
        c = c * static_cast<double>(m_coe.integer(obj, 0x12, true)) / 65536.0 +
            static_cast<double>(m_coe.integer(obj, 0x11, true));
    return c <= 0 ? 0.0 : std::min(c, 32767.0) * kEl4102FullScaleVolts / kAnalogFullScaleCounts;
}

void VirtualTerminal::setInputVolts(int channel, double volts)
{
    if (channel >= 1 && channel <= 2)
        m_inputVolts[channel - 1] = volts;
}

std::uint16_t VirtualTerminal::checkMailbox() const
{
    if (m_kind == TerminalKind::EK1100)
        return alcode::kNoError;
    const VirtualEsc::Sm out = m_esc.sm(0);
    const VirtualEsc::Sm in = m_esc.sm(1);
    const auto &w = m_esc.sii();
    const bool outOk = out.enabled && out.start == w[sii::kRxMailboxOffset] &&
                       out.length == w[sii::kRxMailboxSize] &&
                       (out.control & smctl::kModeMask) == smctl::kModeMailbox &&
                       (out.control & smctl::kDirMask) == smctl::kDirEcatWrites;
    const bool inOk = in.enabled && in.start == w[sii::kTxMailboxOffset] &&
                      in.length == w[sii::kTxMailboxSize] &&
                      (in.control & smctl::kModeMask) == smctl::kModeMailbox &&
                      (in.control & smctl::kDirMask) == smctl::kDirEcatReads;
    return outOk && inOk ? alcode::kNoError : alcode::kInvalidMailboxConfig;
}

std::uint16_t VirtualTerminal::checkProcessData() const
{
    if (m_kind == TerminalKind::EK1100)
        return alcode::kNoError;
    const bool outputs = m_kind == TerminalKind::EL4102;
    const int smIndex = outputs ? 2 : 3;
    const std::uint16_t start = outputs ? m_layout.outputs : m_layout.inputs;
    const std::uint8_t dir = outputs ? smctl::kDirEcatWrites : smctl::kDirEcatReads;
    const std::uint16_t size = static_cast<std::uint16_t>(outputs ? outputBytes() : inputBytes());
    const std::uint16_t wrongSize =
        outputs ? alcode::kInvalidOutputConfig : alcode::kInvalidInputConfig;
    const VirtualEsc::Sm s = m_esc.sm(smIndex);
    if (s.start != start || (s.control & smctl::kModeMask) != smctl::kModeBuffered ||
        (s.control & smctl::kDirMask) != dir)
        return alcode::kInvalidSmConfig;
    if (!s.enabled || s.length != size)
        return wrongSize;
    bool covered = false;
    for (int n = 0; n < VirtualEsc::kFmmuCount; ++n) {
        const VirtualEsc::Fmmu f = m_esc.fmmu(n);
        const std::uint8_t type = outputs ? kFmmuWrite : kFmmuRead;
        if (f.active && (f.type & type) && f.physical == start && f.length >= size)
            covered = true;
    }
    return covered ? alcode::kNoError : wrongSize;
}

double VirtualTerminal::transitionTime(std::uint8_t target) const
{
    if (target == m_state)
        return 0.0;
    if (m_state == kStateInit && target == kStatePreOp)
        return m_timing.initToPreOp;
    if (m_state == kStatePreOp && target == kStateSafeOp)
        return m_timing.preOpToSafeOp;
    if (m_state == kStateSafeOp && target == kStateOp)
        return m_timing.safeOpToOp;
    return m_timing.stepDown; // a step down, or a refusal
}

void VirtualTerminal::request(std::uint16_t control, double now)
{
    const std::uint8_t target = control & kAlStateMask;
    if (control & kAlErrorFlag) {
        m_error = false;
        m_code = alcode::kNoError;
    } else if (m_error) {
        publishStatus();
        return; // an error must be acknowledged first
    }
    publishStatus();
    // The firmware takes its time; a newer request replaces one not carried out yet.
    m_pending = true;
    m_pendingTarget = target;
    m_pendingAt = now + transitionTime(target);
    tick(now);
}

void VirtualTerminal::carryOut(std::uint8_t target, double now)
{
    std::uint16_t refusal = alcode::kNoError;
    if (target == m_state) {
        // nothing to do
    } else if (target != kStateInit && target != kStatePreOp && target != kStateSafeOp &&
               target != kStateOp) {
        refusal = target == kStateBoot ? alcode::kInvalidStateChange : alcode::kUnknownState;
    } else if (target < m_state) {
        m_state = target;
        if (m_state != kStateOp)
            m_outputCounts[0] = m_outputCounts[1] = 0;
    } else if (m_state == kStateInit && target == kStatePreOp) {
        refusal = checkMailbox();
        if (!refusal)
            m_state = kStatePreOp;
    } else if (m_state == kStatePreOp && target == kStateSafeOp) {
        refusal = checkProcessData();
        if (!refusal)
            m_state = kStateSafeOp;
    } else if (m_state == kStateSafeOp && target == kStateOp) {
        refusal = checkProcessData();
        if (!refusal) {
            m_state = kStateOp;
            m_lastOutputWrite = now; // the watchdog starts with OP
        }
    } else {
        refusal = alcode::kInvalidStateChange;
    }
    if (refusal) {
        m_error = true;
        m_code = refusal;
    }
    publishStatus();
}

} // namespace riasmc::ec::sim
