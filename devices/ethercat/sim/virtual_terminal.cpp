#include "devices/ethercat/sim/virtual_terminal.h"

#include "devices/ethercat/ec_protocol.h"

#include <cmath>

namespace riasmc::ec::sim {

VirtualTerminal::VirtualTerminal(TerminalKind kind, std::uint32_t productOverride,
                                 const TerminalLayout &layout)
    : m_kind(kind), m_layout(layout), m_esc(buildSiiImage(kind, productOverride, layout))
{
    publishStatus();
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

void VirtualTerminal::beginFrame()
{
    m_esc.beginFrame();
    if (m_kind == TerminalKind::EL3102) {
        std::uint8_t *p = m_esc.memory() + m_layout.inputs;
        for (int ch = 0; ch < 2; ++ch) {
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
            p[3 * ch] = status;
            putI16(p + 3 * ch + 1, static_cast<std::int16_t>(c));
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
        publishStatus();
    }
}

void VirtualTerminal::powerCycle()
{
    const VirtualEsc fresh(m_esc.sii());
    m_esc = fresh;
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
