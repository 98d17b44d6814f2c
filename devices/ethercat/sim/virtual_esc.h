#pragma once
// The memory model of one emulated EtherCAT slave controller (ESC): 8 KiB of registers and
// process RAM (registers below 0x1000, process RAM 0x1000-0x1FFF) with the rules the master
// can observe, and the EEPROM (SII) interface.
//
// ECAT-side rules implemented (ESC datasheet section I/II):
//  - read-only: 0x0000-0x000F (type, features), DL status 0x0110, AL status 0x0130-0x0135,
//    EEPROM data 0x0508-0x050F, SM status byte (offset 5) and PDI control byte (offset 7);
//  - SM start/length/control (offsets 0-5) are writable only while the SM is disabled
//    (activate bit 0 clear before the datagram);
//  - EEPROM: a write of cmd 0x0100 to 0x0502 reads 4 words (8 bytes, status bit 6) from the
//    word address at 0x0504; busy (bit 15) stays set for the read time (setEepromReadTime(),
//    at least until the next frame) and only then do the words appear in 0x0508 (until
//    then it holds the previous read's); a command while busy is ignored; an address beyond
//    the image sets the ACK/command error bit 13; writing 0 clears errors;
//  - logical access goes through active FMMUs (byte granular); in process RAM it reaches
//    memory only inside an enabled SM of the right direction (outputs: ECAT writes, inputs:
//    ECAT reads), so a wrongly configured SM gives a lower working counter; an FMMU may
//    also map registers (below 0x1000, e.g. SM1's status 0x080D, as SOEM maps it), read
//    always, written where ECAT may write;
//  - mailbox SMs (mode 10): SM0 (ECAT writes) is full once ECAT wrote its last byte, until
//    the firmware takes the mail (takeMailboxOut()); a write into a full mailbox is not
//    taken (no WKC). SM1 (ECAT reads) is full once the firmware posted a reply
//    (postMailboxIn()) until ECAT read its last byte; a read of an empty one gets no WKC.
//    Status bit 3 (offset 5) shows full. Toggling SM1's repeat bit (offset 6 bit 1) presents
//    the last reply again and toggles the repeat acknowledge (offset 7 bit 1);
//  - DC: system time 0x0910 (64 bit, ns on the segment's clock + offset 0x0920) counts in
//    every frame; a write to 0x0900 latches the port receive times 0x0900-0x090F and the
//    processing unit's 0x0918, as the DC set-up of a master expects.
//
// Threading: not thread-safe; the owning VirtualSegment serialises access.

#include "devices/ethercat/ec_protocol.h"

#include <array>
#include <cstdint>
#include <vector>

namespace riasmc::ec::sim {

class VirtualEsc
{
public:
    static constexpr std::size_t kMemorySize = 0x2000;
    static constexpr int kFmmuCount = 3;
    static constexpr int kSmCount = 4;

    explicit VirtualEsc(std::vector<std::uint16_t> sii);

    /// Start of a frame at time `now` (s): an EEPROM read whose time has passed completes.
    void beginFrame(double now);
    double frameTime() const { return m_frameTime; }
    /// How long one EEPROM read keeps the busy bit set (s; 0: until the next frame).
    void setEepromReadTime(double seconds) { m_eepromReadTime = seconds; }
    /// Reads of 0x0502 that saw the EEPROM busy (a master polling it), and commands written
    /// while it was busy (ignored).
    int eepromBusyReads() const { return m_eepromBusyReads; }
    int eepromIgnoredCommands() const { return m_eepromIgnoredCommands; }

    /// ECAT reads/writes of physical memory (APxx, FPxx, Bxx). Out-of-range bytes read 0.
    /// False when the access was not taken (an empty mailbox read, a full mailbox written):
    /// the WKC stays.
    bool ecatRead(std::uint16_t address, std::uint8_t *out, std::uint16_t length);
    void ecatOrRead(std::uint16_t address, std::uint8_t *inout, std::uint16_t length) const;
    bool ecatWrite(std::uint16_t address, const std::uint8_t *in, std::uint16_t length);
    /// Logical access through the FMMUs for LRD/LWR/LRW (read/write allowed by the command).
    /// Returns bit 0 when something was read, bit 1 when something was written.
    int ecatLogical(std::uint32_t address, std::uint8_t *data, std::uint16_t length, bool mayRead,
                    bool mayWrite);

    /// Configured station address (0x0010) or alias (0x0012, when non-zero) equals adp.
    bool matchesAddress(std::uint16_t adp) const;

    /// Events for the firmware: the AL control register was written (value returned),
    /// the outputs SM received data since the last call.
    bool takeAlControl(std::uint16_t *value);
    bool takeOutputsWritten();
    /// Firmware side of the mailboxes: the master's mail (SM0 full), taken once; a reply into
    /// SM1 (false while SM1 is still full); whether SM1 is empty.
    bool takeMailboxOut(std::vector<std::uint8_t> *mail);
    bool postMailboxIn(const std::vector<std::uint8_t> &mail);
    bool mailboxInEmpty() const { return !m_mbxInFull; }
    /// Mailbox repeats carried out.
    int mailboxRepeats() const { return m_mbxRepeats; }
    /// Features register 0x0008 (bit 2: DC) and the DL status 0x0110 (link/loop bits).
    void setFeatures(std::uint16_t features) { setU16(reg::kFeatures, features); }
    void setDlStatus(std::uint16_t status) { setU16(reg::kDlStatus, status); }
    /// DC: how much later the frame comes back through port 1 (ns), for the receive times.
    void setDcReturnDelayNs(std::uint32_t ns) { m_dcReturnDelayNs = ns; }

    // PDI side (the terminal's firmware): direct memory access without ECAT rules.
    std::uint8_t *memory() { return m_mem.data(); }
    const std::uint8_t *memory() const { return m_mem.data(); }
    std::uint16_t u16(std::uint16_t address) const;
    void setU16(std::uint16_t address, std::uint16_t value);

    struct Sm
    {
        std::uint16_t start = 0, length = 0;
        std::uint8_t control = 0;
        bool enabled = false;
    };
    struct Fmmu
    {
        std::uint32_t logical = 0;
        std::uint16_t length = 0;
        std::uint16_t physical = 0;
        std::uint8_t type = 0;
        bool active = false;
    };
    Sm sm(int n) const;
    Fmmu fmmu(int n) const;
    const std::vector<std::uint16_t> &sii() const { return m_sii; }

private:
    bool writableByEcat(std::uint32_t address) const;
    void eepromCommand(std::uint16_t value);
    int smAt(std::uint32_t physical) const;

    std::array<std::uint8_t, kMemorySize> m_mem{};
    std::vector<std::uint16_t> m_sii;
    bool m_eepromBusy = false;
    double m_frameTime = 0.0;
    double m_eepromReadTime = 0.0;
    double m_eepromDoneAt = 0.0;
    std::uint32_t m_eepromWord = 0;
    mutable int m_eepromBusyReads = 0;
    int m_eepromIgnoredCommands = 0;
    bool m_alControlWritten = false;
    bool m_outputsWritten = false;
    bool m_mbxOutFull = false;
    bool m_mbxInFull = false;
    std::vector<std::uint8_t> m_lastMailboxIn;
    int m_mbxRepeats = 0;
    std::uint32_t m_dcReturnDelayNs = 0;
    void setMailboxStatus();
};

} // namespace riasmc::ec::sim
