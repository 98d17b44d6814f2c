#include "devices/ethercat/sim/virtual_segment.h"

#include "devices/common/first_order_plant.h"

#include <array>
#include <cstring>

namespace riasmc::ec::sim {

VirtualSegment::VirtualSegment(SegmentConfig config, std::unique_ptr<riasmc::Plant> plant)
    : m_config(std::move(config)), m_plant(std::move(plant)), m_rng(m_config.seed)
{
    if (!m_plant)
        m_plant = std::make_unique<riasmc::dev::FirstOrderPlant>(0.02, 0.5, 0.001, 0.0, "m", "A");
    m_terminals.reserve(m_config.terminals.size());
    for (std::size_t i = 0; i < m_config.terminals.size(); ++i) {
        const auto it = m_config.productOverrides.find(static_cast<int>(i + 1));
        m_terminals.emplace_back(
            m_config.terminals[i], it == m_config.productOverrides.end() ? 0u : it->second,
            m_config.layout, m_config.timing,
            terminalPdos(m_config.terminals[i], m_config.el4102Pdo, m_config.el3102Pdo));
    }
    // A line: port 0 towards the master, port 1 to the next slave except on the last one;
    // open ports have link (bits 4-7) and communication (bit 9 + 2n), closed ones loop (8 + 2n).
    for (std::size_t i = 0; i < m_terminals.size(); ++i) {
        const bool last = i + 1 == m_terminals.size();
        m_terminals[i].setLine(last ? 0x5611 : 0x5A31,
                               static_cast<std::uint32_t>(2 * 500 * (m_terminals.size() - 1 - i)));
    }
    for (VirtualTerminal &t : m_terminals) {
        t.setAnswerRepeatedMailboxes(m_config.answerRepeatedMailboxes);
        if (!m_out && t.kind() == TerminalKind::EL4102)
            m_out = &t;
        if (!m_in && t.kind() == TerminalKind::EL3102)
            m_in = &t;
    }
}

bool VirtualSegment::dropLocked(double now)
{
    if (now >= m_dropFrom && now < m_dropTo)
        return true;
    if (m_firstOp >= 0.0 && m_config.dropWindowStart >= 0.0) {
        const double t = now - m_firstOp;
        if (t >= m_config.dropWindowStart && t < m_config.dropWindowEnd)
            return true;
    }
    if (m_config.dropProbability > 0.0) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        if (u(m_rng) < m_config.dropProbability)
            return true;
    }
    return false;
}

void VirtualSegment::advanceLocked(double now)
{
    if (m_origin < 0.0)
        m_origin = now;
    m_now = now;
    if (!m_forced && m_config.forceErrorPosition > 0 && m_config.forceErrorAt >= 0.0 &&
        m_firstOp >= 0.0 && now - m_firstOp >= m_config.forceErrorAt) {
        m_forced = true;
        const int p = m_config.forceErrorPosition;
        if (p <= static_cast<int>(m_terminals.size()))
            m_terminals[static_cast<std::size_t>(p - 1)].forceError(m_config.forceErrorCode);
    }
    if (!m_emergencyPosted && m_config.emergencyPosition > 0 && m_config.emergencyAt >= 0.0 &&
        m_firstOp >= 0.0 && now - m_firstOp >= m_config.emergencyAt) {
        m_emergencyPosted = true;
        const int p = m_config.emergencyPosition;
        const std::uint8_t data[5] = {0x11, 0x22, 0x33, 0x44, 0x55};
        if (p <= static_cast<int>(m_terminals.size()))
            m_terminals[static_cast<std::size_t>(p - 1)].postEmergency(m_config.emergencyCode, 0x01,
                                                                       data);
    }
    for (VirtualTerminal &t : m_terminals)
        t.tick(now);
    const double ts = m_plant->samplePeriod();
    const double target = now - m_origin;
    int steps = 0;
    while (m_plant->time() + ts <= target + 1e-9 && steps < 100000) {
        m_current = m_out ? m_config.viGain * m_out->outputVolts(m_config.outputChannel) : 0.0;
        m_plant->advance(m_current);
        ++steps;
    }
    if (m_in)
        m_in->setInputVolts(m_config.inputChannel,
                            m_plant->output() / m_config.potGain + m_config.potZeroVolts);
}

void VirtualSegment::processDatagram(std::uint8_t *payload, const EcDatagramView &v, double now)
{
    std::uint16_t adp = v.adp;
    std::uint16_t wkc = v.wkc;
    const Cmd cmd = static_cast<Cmd>(v.cmd);
    std::array<std::uint8_t, kMaxDatagramData> tmp{};
    for (VirtualTerminal &t : m_terminals) {
        VirtualEsc &e = t.esc();
        switch (cmd) {
        case Cmd::NOP:
            break;
        case Cmd::APRD:
        case Cmd::APWR:
        case Cmd::APRW:
        case Cmd::FPRD:
        case Cmd::FPWR:
        case Cmd::FPRW: {
            const bool autoInc = cmd == Cmd::APRD || cmd == Cmd::APWR || cmd == Cmd::APRW;
            const bool addressed = autoInc ? adp == 0 : e.matchesAddress(adp);
            if (addressed) {
                // An empty mailbox read or a full mailbox written is not taken: no WKC.
                if (cmd == Cmd::APRD || cmd == Cmd::FPRD) {
                    if (e.ecatRead(v.ado, v.data, v.length))
                        wkc += 1;
                } else if (cmd == Cmd::APWR || cmd == Cmd::FPWR) {
                    if (e.ecatWrite(v.ado, v.data, v.length))
                        wkc += 1;
                } else {
                    std::memcpy(tmp.data(), v.data, v.length);
                    const bool read = e.ecatRead(v.ado, v.data, v.length);
                    const bool written = e.ecatWrite(v.ado, tmp.data(), v.length);
                    wkc += static_cast<std::uint16_t>((read ? 1 : 0) + (written ? 2 : 0));
                }
            }
            if (autoInc)
                ++adp;
            break;
        }
        case Cmd::BRD:
            e.ecatOrRead(v.ado, v.data, v.length);
            wkc += 1;
            ++adp;
            break;
        case Cmd::BWR:
            e.ecatWrite(v.ado, v.data, v.length);
            wkc += 1;
            ++adp;
            break;
        case Cmd::BRW:
            std::memcpy(tmp.data(), v.data, v.length);
            e.ecatOrRead(v.ado, v.data, v.length);
            e.ecatWrite(v.ado, tmp.data(), v.length);
            wkc += 3;
            ++adp;
            break;
        case Cmd::LRD:
        case Cmd::LWR:
        case Cmd::LRW: {
            const int r = e.ecatLogical(v.logicalAddress(), v.data, v.length, cmd != Cmd::LWR,
                                        cmd != Cmd::LRD);
            if (cmd == Cmd::LRW)
                wkc += static_cast<std::uint16_t>(((r & 1) ? 1 : 0) + ((r & 2) ? 2 : 0));
            else if (r)
                wkc += 1;
            break;
        }
        case Cmd::ARMW:
        case Cmd::FRMW: {
            const bool addressed = cmd == Cmd::ARMW ? adp == 0 : e.matchesAddress(adp);
            if (addressed)
                e.ecatRead(v.ado, v.data, v.length);
            else
                e.ecatWrite(v.ado, v.data, v.length);
            wkc += 1;
            if (cmd == Cmd::ARMW)
                ++adp;
            break;
        }
        default:
            break; // unknown commands pass unchanged
        }
        t.afterAccess(now);
    }
    std::uint8_t *d = payload + v.offset;
    if (cmd != Cmd::LRD && cmd != Cmd::LWR && cmd != Cmd::LRW)
        putU16(d + 2, adp);
    putU16(v.data + v.length, wkc);
}

bool VirtualSegment::processFrame(std::uint8_t *payload, std::size_t size, double now)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    advanceLocked(now);
    if (dropLocked(now)) {
        ++m_stats.framesDropped;
        return false;
    }
    std::array<EcDatagramView, EcFrame::kMaxDatagrams> views{};
    int count = 0;
    if (EcFrame::parse(payload, size, views.data(), static_cast<int>(views.size()), &count)) {
        ++m_stats.framesMalformed;
        return false;
    }
    if (loseByRuleLocked(views.data(), count, Lose::Request)) {
        ++m_stats.framesDropped;
        return false;
    }
    for (VirtualTerminal &t : m_terminals)
        t.beginFrame(now);
    for (int i = 0; i < count; ++i)
        processDatagram(payload, views[static_cast<std::size_t>(i)], now);
    if (loseByRuleLocked(views.data(), count, Lose::Reply)) {
        ++m_stats.framesDropped;
        return false;
    }
    if (m_firstOp < 0.0 && !m_terminals.empty()) {
        bool allOp = true;
        for (const VirtualTerminal &t : m_terminals)
            allOp = allOp && t.alState() == kStateOp && !t.alError();
        if (allOp)
            m_firstOp = now;
    }
    ++m_stats.framesProcessed;
    return true;
}

void VirtualSegment::advance(double now)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    advanceLocked(now);
}

void VirtualSegment::postEmergency(int position, std::uint16_t errorCode,
                                   std::uint8_t errorRegister)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    const std::uint8_t data[5] = {0x11, 0x22, 0x33, 0x44, 0x55};
    m_terminals.at(static_cast<std::size_t>(position - 1))
        .postEmergency(errorCode, errorRegister, data);
}

void VirtualSegment::loseRepliesOfReads(std::uint16_t address, int count)
{
    loseFrames(Cmd::FPRD, address, Lose::Reply, count);
}

void VirtualSegment::loseRepliesOfWrites(std::uint16_t address, int count)
{
    loseFrames(Cmd::FPWR, address, Lose::Reply, count);
}

void VirtualSegment::loseFrames(Cmd cmd, std::uint16_t address, Lose where, int count, int skip)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_loseRules.push_back(LoseRule{static_cast<std::uint8_t>(cmd), address, where, skip, count});
}

int VirtualSegment::framesLostByRule() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_lostByRule;
}

bool VirtualSegment::loseByRuleLocked(const EcDatagramView *views, int count, Lose where)
{
    bool lose = false;
    for (LoseRule &rule : m_loseRules) {
        if (rule.where != where || rule.count <= 0)
            continue;
        bool match = false;
        for (int i = 0; i < count && !match; ++i)
            match = views[i].cmd == rule.cmd && views[i].ado == rule.address;
        if (!match)
            continue;
        if (rule.skip > 0) {
            --rule.skip;
            continue;
        }
        --rule.count;
        lose = true;
    }
    if (lose)
        ++m_lostByRule;
    return lose;
}

void VirtualSegment::setCoeProduct(int position, std::uint32_t product)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_terminals.at(static_cast<std::size_t>(position - 1)).coe().setUnsigned(0x1018, 2, product);
}

void VirtualSegment::removeCoeObject(int position, std::uint16_t index)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_terminals.at(static_cast<std::size_t>(position - 1)).coe().remove(index);
}

long long VirtualSegment::coeValue(int position, std::uint16_t index, std::uint8_t sub) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).coe().integer(index, sub, true);
}

int VirtualSegment::mailboxRepeats(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).esc().mailboxRepeats();
}

int VirtualSegment::mailboxDuplicates(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).mailboxDuplicates();
}

void VirtualSegment::forceError(int position, std::uint16_t code)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    if (position >= 1 && position <= static_cast<int>(m_terminals.size()))
        m_terminals[static_cast<std::size_t>(position - 1)].forceError(code);
}

void VirtualSegment::powerCycle(int position)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    if (position >= 1 && position <= static_cast<int>(m_terminals.size()))
        m_terminals[static_cast<std::size_t>(position - 1)].powerCycle();
}

void VirtualSegment::setDropWindow(double from, double to)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_dropFrom = from;
    m_dropTo = to;
}

void VirtualSegment::setDropProbability(double p)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_config.dropProbability = p;
}

std::int16_t VirtualSegment::writtenOutput(int position, int channel) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    const VirtualTerminal &t = m_terminals.at(static_cast<std::size_t>(position - 1));
    const int at = t.outputValueByte(channel);
    return at < 0 ? std::int16_t(0) : getI16(t.esc().memory() + m_config.layout.outputs + at);
}

int VirtualSegment::writesInError(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).writesInError();
}

int VirtualSegment::nonZeroWritesInError(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).nonZeroWritesInError();
}

int VirtualSegment::terminalCount() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return static_cast<int>(m_terminals.size());
}

std::uint8_t VirtualSegment::registerByte(int position, std::uint16_t address) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).esc().memory()[address & 0x1FFF];
}

void VirtualSegment::setRegisterByte(int position, std::uint16_t address, std::uint8_t value)
{
    std::lock_guard<std::mutex> lock(m_mutex);
    m_terminals.at(static_cast<std::size_t>(position - 1)).esc().memory()[address & 0x1FFF] = value;
}

std::uint8_t VirtualSegment::alStatus(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    const VirtualTerminal &t = m_terminals.at(static_cast<std::size_t>(position - 1));
    return static_cast<std::uint8_t>(t.alState() | (t.alError() ? kAlErrorFlag : 0));
}

std::uint16_t VirtualSegment::alStatusCode(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).alStatusCode();
}

int VirtualSegment::watchdogTrips(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).watchdogTrips();
}

int VirtualSegment::eepromBusyReads(int position) const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_terminals.at(static_cast<std::size_t>(position - 1)).esc().eepromBusyReads();
}

double VirtualSegment::firstOpTime() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_firstOp;
}

double VirtualSegment::time() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_now;
}

double VirtualSegment::plantOutput() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_plant->output();
}

double VirtualSegment::plantInput() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_current;
}

SegmentStats VirtualSegment::stats() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_stats;
}

} // namespace riasmc::ec::sim
