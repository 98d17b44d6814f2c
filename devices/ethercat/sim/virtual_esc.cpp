#include "devices/ethercat/sim/virtual_esc.h"

#include "devices/ethercat/ec_protocol.h"

#include <cstring>

namespace riasmc::ec::sim {

VirtualEsc::VirtualEsc(std::vector<std::uint16_t> sii) : m_sii(std::move(sii))
{
    m_mem[0x0000] = 0x11; // type
    m_mem[0x0004] = kFmmuCount;
    m_mem[0x0005] = kSmCount;
    m_mem[0x0006] = 8; // process RAM in KiB
    m_mem[0x0007] = 0x0F;
    // DC supported (bit 2) with 64-bit system time (bit 3), as the ET1100/ET1200 of these
    // terminals; DL status until the segment sets the port bits: PDI operational, port 0.
    setU16(reg::kFeatures, 0x000C);
    setU16(reg::kDlStatus, 0x0211);
    setU16(reg::kAlStatus, kStateInit);
    setU16(reg::kWatchdogDivider, 2498); // 25 MHz / 2500 -> 100 us ticks
    setU16(reg::kSmWatchdogTime, 1000);  // 100 ms
    setU16(reg::kEepromControl, eeprom::kRead8Bytes);
}

void VirtualEsc::beginFrame(double now)
{
    m_frameTime = now;
    if (m_mem[reg::kFeatures] & 0x04) { // DC: the system time runs
        std::uint64_t offset = 0;
        for (int i = 0; i < 8; ++i)
            offset |= static_cast<std::uint64_t>(m_mem[0x0920 + i]) << (8 * i);
        const std::uint64_t t = static_cast<std::uint64_t>(now * 1e9) + offset;
        for (int i = 0; i < 8; ++i)
            m_mem[reg::kDcSystemTime + i] = static_cast<std::uint8_t>(t >> (8 * i));
    }
    if (m_eepromBusy && now >= m_eepromDoneAt) {
        m_eepromBusy = false;
        for (std::uint32_t i = 0; m_eepromWord < m_sii.size() && i < 4; ++i) {
            const std::uint32_t w = m_eepromWord + i;
            putU16(m_mem.data() + reg::kEepromData + 2 * i, w < m_sii.size() ? m_sii[w] : 0xFFFF);
        }
        setU16(reg::kEepromControl,
               static_cast<std::uint16_t>(u16(reg::kEepromControl) & ~eeprom::kBusy));
    }
}

std::uint16_t VirtualEsc::u16(std::uint16_t address) const
{
    return getU16(m_mem.data() + address);
}

void VirtualEsc::setU16(std::uint16_t address, std::uint16_t value)
{
    putU16(m_mem.data() + address, value);
}

VirtualEsc::Sm VirtualEsc::sm(int n) const
{
    const std::uint8_t *p = m_mem.data() + reg::kSm0 + reg::kSmSize * n;
    Sm s;
    s.start = getU16(p);
    s.length = getU16(p + 2);
    s.control = p[4];
    s.enabled = (p[6] & 1) != 0;
    return s;
}

VirtualEsc::Fmmu VirtualEsc::fmmu(int n) const
{
    const std::uint8_t *p = m_mem.data() + reg::kFmmu0 + reg::kFmmuSize * n;
    Fmmu f;
    f.logical = getU32(p);
    f.length = getU16(p + 4);
    f.physical = getU16(p + 8);
    f.type = p[11];
    f.active = (p[12] & 1) != 0;
    return f;
}

bool VirtualEsc::matchesAddress(std::uint16_t adp) const
{
    const std::uint16_t alias = u16(reg::kStationAlias);
    return adp == u16(reg::kStationAddress) || (alias != 0 && adp == alias);
}

bool VirtualEsc::writableByEcat(std::uint32_t a) const
{
    if (a < 0x0010)
        return false;
    if (a >= reg::kDlStatus && a < reg::kDlStatus + 2)
        return false;
    if (a >= reg::kAlStatus && a < reg::kAlStatus + 6)
        return false;
    if (a >= reg::kEepromData && a < reg::kEepromData + 8)
        return false;
    if (a >= reg::kSm0 && a < reg::kSm0 + reg::kSmSize * kSmCount) {
        const int n = static_cast<int>((a - reg::kSm0) / reg::kSmSize);
        const int off = static_cast<int>((a - reg::kSm0) % reg::kSmSize);
        if (off == 5 || off == 7)
            return false;
        if (off < 5 && sm(n).enabled)
            return false;
    }
    return true;
}

void VirtualEsc::setMailboxStatus()
{
    for (int n = 0; n < kSmCount; ++n) {
        const Sm s = sm(n);
        if ((s.control & smctl::kModeMask) != smctl::kModeMailbox)
            continue;
        const bool out = (s.control & smctl::kDirMask) == smctl::kDirEcatWrites;
        std::uint8_t &status = m_mem[reg::kSm0 + reg::kSmSize * n + 5];
        const bool full = out ? m_mbxOutFull : m_mbxInFull;
        status = static_cast<std::uint8_t>(full ? (status | 0x08) : (status & ~0x08));
    }
}

namespace {
bool overlaps(std::uint32_t a, std::uint32_t len, std::uint32_t start, std::uint32_t slen)
{
    return a < start + slen && start < a + len;
}
} // namespace

bool VirtualEsc::ecatRead(std::uint16_t address, std::uint8_t *out, std::uint16_t length)
{
    if (m_eepromBusy && address <= reg::kEepromControl + 1u &&
        address + length > reg::kEepromControl)
        ++m_eepromBusyReads;
    bool emptiesMailbox = false;
    for (int n = 0; n < kSmCount; ++n) {
        const Sm s = sm(n);
        if (!s.enabled || (s.control & smctl::kModeMask) != smctl::kModeMailbox ||
            (s.control & smctl::kDirMask) != smctl::kDirEcatReads ||
            !overlaps(address, length, s.start, s.length))
            continue;
        if (!m_mbxInFull) {
            std::memset(out, 0, length);
            return false; // an empty mailbox: nothing read, no WKC
        }
        emptiesMailbox = address + length >= s.start + s.length;
    }
    for (std::uint32_t i = 0; i < length; ++i) {
        const std::uint32_t a = address + i;
        out[i] = a < kMemorySize ? m_mem[a] : 0;
    }
    if (emptiesMailbox) {
        m_mbxInFull = false;
        setMailboxStatus();
    }
    return true;
}

bool VirtualEsc::takeMailboxOut(std::vector<std::uint8_t> *mail)
{
    if (!m_mbxOutFull)
        return false;
    const Sm s = sm(0);
    mail->assign(m_mem.begin() + s.start, m_mem.begin() + s.start + s.length);
    m_mbxOutFull = false;
    setMailboxStatus();
    return true;
}

bool VirtualEsc::postMailboxIn(const std::vector<std::uint8_t> &mail)
{
    const Sm s = sm(1);
    if (m_mbxInFull || !s.enabled || mail.size() > s.length)
        return false;
    std::memset(m_mem.data() + s.start, 0, s.length);
    std::memcpy(m_mem.data() + s.start, mail.data(), mail.size());
    m_lastMailboxIn = mail;
    m_mbxInFull = true;
    setMailboxStatus();
    return true;
}

void VirtualEsc::ecatOrRead(std::uint16_t address, std::uint8_t *inout, std::uint16_t length) const
{
    for (std::uint32_t i = 0; i < length; ++i) {
        const std::uint32_t a = address + i;
        if (a < kMemorySize)
            inout[i] = static_cast<std::uint8_t>(inout[i] | m_mem[a]);
    }
}

bool VirtualEsc::ecatWrite(std::uint16_t address, const std::uint8_t *in, std::uint16_t length)
{
    bool fillsMailbox = false;
    for (int n = 0; n < kSmCount; ++n) {
        const Sm s = sm(n);
        if (!s.enabled || (s.control & smctl::kModeMask) != smctl::kModeMailbox ||
            (s.control & smctl::kDirMask) != smctl::kDirEcatWrites ||
            !overlaps(address, length, s.start, s.length))
            continue;
        if (m_mbxOutFull)
            return false; // the firmware has not taken the last mail: not written, no WKC
        fillsMailbox = address + length >= s.start + s.length;
    }
    const std::uint8_t repeatBefore = m_mem[reg::kSm0 + reg::kSmSize + 6] & 0x02;
    // Writability is judged on the state before this datagram (SM enable in the same write
    // does not unlock or lock its own start/length).
    std::array<bool, 64> smLocked{};
    for (int n = 0; n < kSmCount; ++n)
        smLocked[static_cast<std::size_t>(n)] = sm(n).enabled;
    bool eeprom = false;
    for (std::uint32_t i = 0; i < length; ++i) {
        const std::uint32_t a = address + i;
        if (a >= kMemorySize)
            continue;
        bool ok = writableByEcat(a);
        if (a >= reg::kSm0 && a < reg::kSm0 + reg::kSmSize * kSmCount) {
            const int n = static_cast<int>((a - reg::kSm0) / reg::kSmSize);
            const int off = static_cast<int>((a - reg::kSm0) % reg::kSmSize);
            ok = off != 5 && off != 7 && !(off < 5 && smLocked[static_cast<std::size_t>(n)]);
        }
        if (!ok)
            continue;
        m_mem[a] = in[i];
        if (a == reg::kAlControl || a == reg::kAlControl + 1u)
            m_alControlWritten = true;
        if (a == reg::kEepromControl || a == reg::kEepromControl + 1u)
            eeprom = true;
        const int smIndex = a >= 0x1000 ? smAt(a) : -1;
        if (smIndex >= 0 && (sm(smIndex).control & smctl::kDirMask) == smctl::kDirEcatWrites &&
            (sm(smIndex).control & smctl::kModeMask) == smctl::kModeBuffered)
            m_outputsWritten = true;
    }
    if (eeprom)
        eepromCommand(u16(reg::kEepromControl));
    if (fillsMailbox) {
        m_mbxOutFull = true;
        setMailboxStatus();
    }
    if ((m_mem[reg::kSm0 + reg::kSmSize + 6] & 0x02) != repeatBefore) {
        // Repeat request: the last reply again, then the acknowledge (PDI control bit 1).
        const Sm s = sm(1);
        if (!m_lastMailboxIn.empty() && m_lastMailboxIn.size() <= s.length) {
            std::memcpy(m_mem.data() + s.start, m_lastMailboxIn.data(), m_lastMailboxIn.size());
            m_mbxInFull = true;
            ++m_mbxRepeats;
        }
        std::uint8_t &ack = m_mem[reg::kSm0 + reg::kSmSize + 7];
        ack =
            static_cast<std::uint8_t>((ack & ~0x02) | (m_mem[reg::kSm0 + reg::kSmSize + 6] & 0x02));
        setMailboxStatus();
    }
    if (address <= 0x0900 && address + length > 0x0900 && (m_mem[reg::kFeatures] & 0x04)) {
        // DC: latch the receive times of the ports (32 bit) and of the processing unit.
        const std::uint64_t t = static_cast<std::uint64_t>(m_frameTime * 1e9);
        putU32(m_mem.data() + 0x0900, static_cast<std::uint32_t>(t));
        const bool port1Open = (m_mem[reg::kDlStatus] & 0x20) != 0;
        putU32(m_mem.data() + 0x0904,
               port1Open ? static_cast<std::uint32_t>(t + m_dcReturnDelayNs) : 0u);
        putU32(m_mem.data() + 0x0908, 0);
        putU32(m_mem.data() + 0x090C, 0);
        for (int i = 0; i < 8; ++i)
            m_mem[0x0918 + i] = static_cast<std::uint8_t>(t >> (8 * i));
    }
    return true;
}

int VirtualEsc::smAt(std::uint32_t physical) const
{
    for (int n = 0; n < kSmCount; ++n) {
        const Sm s = sm(n);
        if (s.enabled && s.length > 0 && physical >= s.start && physical < s.start + s.length)
            return n;
    }
    return -1;
}

int VirtualEsc::ecatLogical(std::uint32_t address, std::uint8_t *data, std::uint16_t length,
                            bool mayRead, bool mayWrite)
{
    int done = 0;
    for (int n = 0; n < kFmmuCount; ++n) {
        const Fmmu f = fmmu(n);
        if (!f.active || f.length == 0)
            continue;
        const std::uint64_t lo = std::max<std::uint64_t>(address, f.logical);
        const std::uint64_t hi = std::min<std::uint64_t>(std::uint64_t(address) + length,
                                                         std::uint64_t(f.logical) + f.length);
        for (std::uint64_t l = lo; l < hi; ++l) {
            const std::uint32_t phys = static_cast<std::uint32_t>(f.physical + (l - f.logical));
            if (phys >= kMemorySize)
                continue;
            std::uint8_t &byte = data[l - address];
            if (phys < 0x1000) { // a register: read always, written where ECAT may write
                if ((f.type & kFmmuRead) && mayRead) {
                    byte = m_mem[phys];
                    done |= 1;
                }
                if ((f.type & kFmmuWrite) && mayWrite && writableByEcat(phys)) {
                    m_mem[phys] = byte;
                    done |= 2;
                }
                continue;
            }
            const int smIndex = smAt(phys);
            if (smIndex < 0)
                continue; // FMMU points outside every enabled SM: no access
            const std::uint8_t dir = sm(smIndex).control & smctl::kDirMask;
            std::uint8_t &d = data[l - address];
            if ((f.type & kFmmuRead) && mayRead && dir == smctl::kDirEcatReads) {
                d = m_mem[phys];
                done |= 1;
            }
            if ((f.type & kFmmuWrite) && mayWrite && dir == smctl::kDirEcatWrites) {
                m_mem[phys] = d;
                done |= 2;
                m_outputsWritten = true;
            }
        }
    }
    return done;
}

void VirtualEsc::eepromCommand(std::uint16_t value)
{
    if (m_eepromBusy) {
        ++m_eepromIgnoredCommands; // a command while busy: ignored, as by a real ESC
        setU16(reg::kEepromControl,
               static_cast<std::uint16_t>(eeprom::kRead8Bytes | eeprom::kBusy));
        return;
    }
    std::uint16_t status = eeprom::kRead8Bytes;
    if ((value & eeprom::kCmdMask) == 0) {
        setU16(reg::kEepromControl, status); // clears the error bits
        return;
    }
    if ((value & eeprom::kCmdMask) == eeprom::kCmdRead) {
        const std::uint32_t word = getU32(m_mem.data() + reg::kEepromAddress);
        if (word >= m_sii.size())
            status |= eeprom::kAckError;
        else
            m_eepromWord = word; // the words appear in 0x0508 when the read is done
    } else {
        status |= eeprom::kAckError; // write/reload are not supported by this emulation
    }
    status |= eeprom::kBusy;
    m_eepromBusy = true;
    m_eepromDoneAt = m_frameTime + m_eepromReadTime;
    if (status & eeprom::kAckError)
        m_eepromWord = 0x7FFFFFFF; // nothing to load: the data registers keep the old words
    setU16(reg::kEepromControl, status);
}

bool VirtualEsc::takeAlControl(std::uint16_t *value)
{
    if (!m_alControlWritten)
        return false;
    m_alControlWritten = false;
    *value = u16(reg::kAlControl);
    return true;
}

bool VirtualEsc::takeOutputsWritten()
{
    const bool w = m_outputsWritten;
    m_outputsWritten = false;
    return w;
}

} // namespace riasmc::ec::sim
