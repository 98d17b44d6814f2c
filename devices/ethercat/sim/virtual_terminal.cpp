#include "devices/ethercat/sim/virtual_terminal.h"

#include "devices/ethercat/ec_protocol.h"

#include <cmath>

namespace riasmc::ec::sim {

VirtualTerminal::VirtualTerminal(TerminalKind kind, std::uint32_t productOverride,
                                 const TerminalLayout &layout, const SlaveTiming &timing,
                                 El3102Pdo pdo)
    : m_kind(kind), m_layout(layout), m_timing(timing), m_pdo(pdo),
      m_esc(buildSiiImage(kind, productOverride, layout, pdo))
{
    m_esc.setEepromReadTime(timing.eepromRead);
    publishStatus();
}

int VirtualTerminal::inputBytes() const
{
    return m_kind == TerminalKind::EL3102 ? kEl3102Channels * el3102BytesPerChannel(m_pdo) : 0;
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
    if (m_kind == TerminalKind::EL3102) {
        const int stride = el3102BytesPerChannel(m_pdo);
        for (int ch = 0; ch < 2; ++ch) {
            std::uint8_t *p = m_esc.memory() + m_layout.inputs + stride * ch;
            const double v = m_inputVolts[ch];
            std::uint8_t status = 0;
            double c = std::round(v / kEl3102FullScaleVolts * kAnalogFullScaleCounts);
            if (c > 32767.0) {
                c = 32767.0;
                status |= kEl3102Overrange;
            }
            if (c < -32768.0) {
                c = -32768.0;
                status |= kEl3102Underrange;
            }
            if (!std::isfinite(v)) {
                c = 0.0;
                status |= kEl3102Error;
            }
            if (m_pdo == El3102Pdo::Legacy) {
                p[0] = status;
                putI16(p + 1, static_cast<std::int16_t>(c));
            } else if (m_pdo == El3102Pdo::Standard) {
                // 16 status bits: 0 underrange, 1 overrange, 6 error (0x6000:07).
                putU16(p, status);
                putI16(p + 2, static_cast<std::int16_t>(c));
            } else {
                putU32(p, static_cast<std::uint32_t>(static_cast<std::int32_t>(c) * 65536));
            }
        }
    }
}

void VirtualTerminal::afterAccess(double now)
{
    std::uint16_t control = 0;
    if (m_esc.takeAlControl(&control))
        request(control, now);
    if (m_esc.takeOutputsWritten() && m_kind == TerminalKind::EL4102) {
        m_lastOutputWrite = now;
        if (m_error) {
            const std::uint8_t *p = m_esc.memory() + m_layout.outputs;
            ++m_writesInError;
            if (getI16(p) != 0 || getI16(p + 2) != 0)
                ++m_nonZeroWritesInError;
        }
        if (m_state == kStateOp) {
            const std::uint8_t *p = m_esc.memory() + m_layout.outputs;
            m_outputCounts[0] = getI16(p);
            m_outputCounts[1] = getI16(p + 2);
        }
    }
}

void VirtualTerminal::tick(double now)
{
    if (m_pending && now >= m_pendingAt) {
        m_pending = false;
        carryOut(m_pendingTarget, now);
    }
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
        m_outputCounts[0] = m_outputCounts[1] = 0; // "default output" 0x80n0:13 = 0
        m_pending = false;
        publishStatus();
    }
}

void VirtualTerminal::powerCycle()
{
    const VirtualEsc fresh(m_esc.sii());
    m_esc = fresh;
    m_esc.setEepromReadTime(m_timing.eepromRead);
    m_pending = false;
    m_state = kStateInit;
    m_error = false;
    m_code = alcode::kNoError;
    m_outputCounts[0] = m_outputCounts[1] = 0;
    publishStatus();
}

double VirtualTerminal::outputVolts(int channel) const
{
    if (m_kind != TerminalKind::EL4102 || channel < 1 || channel > 2 || m_state != kStateOp)
        return 0.0;
    const int c = m_outputCounts[channel - 1];
    return c <= 0 ? 0.0 : c * kEl4102FullScaleVolts / kAnalogFullScaleCounts;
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
