#pragma once
// SII (EEPROM) images of the emulated terminals, laid out as real slave EEPROMs are
// (ETG.1000.6 / ETG.2010): words 0x00-0x07 ESC configuration with the CRC-8 checksum in
// word 7 (polynomial 0x07, initial 0xFF over bytes 0..13), identity at 0x08-0x0F, standard
// mailbox at 0x18-0x1B, mailbox protocols at 0x1C (CoE = 0x0004), then categories from word
// 0x40: strings (10), general (30), FMMU (40), SM (41), TxPDO (50), RxPDO (51), end 0xFFFF.
//
// Layout used (no authoritative dump for these terminals exists, see the spec): mailboxes at
// 0x1000 (out, 128 B) / 0x1080 (in, 128 B); outputs SM2 at 0x1100; inputs SM3 at 0x1180.
// EL4102: RxPDOs 0x1600/0x1601, one INT16 each, on SM2 (4 bytes). EL3102: as El3102Pdo
// says, by default TxPDOs 0x1A00/0x1A01 (status U8 + value INT16) on SM3 (6 bytes), plus
// the unassigned "AI Standard" PDO 0x1A02 (SM 0xFF) a master must skip. EK1100: no SMs,
// no mailbox.
//
// Threading: pure function.

#include <cstdint>
#include <vector>

namespace riasmc::ec::sim {

enum class TerminalKind
{
    EK1100,
    EL4102,
    EL3102
};
const char *toString(TerminalKind kind);

/// The EL3102's process-data layout in its SII (TxPDO category 50):
///  Legacy:   0x1A00/0x1A01 assigned: 0x3101:01 status U8 + 0x3101:02 value INT16 per
///            channel (0x3102 for channel 2), 3 bytes per channel; the "AI Standard" PDO
///            0x1A02 listed but not assigned (SM 0xFF);
///  Standard: 0x1A02/0x1A04 assigned: 0x6000 (0x6010) :01 underrange, :02 overrange,
///            :03/:05 limits, :07 error, :0F TxPDO state, :10 toggle (16 status bits) +
///            :11 value INT16, 4 bytes per channel;
///  Unknown:  one PDO 0x1A10 with a vendor object 0x2000:01 of 32 bits per channel, which no
///            master of this project can interpret.
enum class El3102Pdo
{
    Legacy,
    Standard,
    Unknown
};
const char *toString(El3102Pdo pdo);
/// Bytes per EL3102 channel in that layout.
int el3102BytesPerChannel(El3102Pdo pdo);

struct TerminalLayout
{
    std::uint16_t mailboxOut = 0x1000;
    std::uint16_t mailboxOutSize = 128;
    std::uint16_t mailboxIn = 0x1080;
    std::uint16_t mailboxInSize = 128;
    std::uint16_t outputs = 0x1100;
    std::uint16_t inputs = 0x1180;
};

/// The SII image in words. productCode 0 means the terminal's real product code.
std::vector<std::uint16_t> buildSiiImage(TerminalKind kind, std::uint32_t productCode = 0,
                                         const TerminalLayout &layout = TerminalLayout(),
                                         El3102Pdo pdo = El3102Pdo::Legacy);
/// The real product code of a kind.
std::uint32_t productCodeOf(TerminalKind kind);
/// CRC-8 of the SII configuration area (bytes 0..13 of the first 7 words).
std::uint8_t siiChecksum(const std::vector<std::uint16_t> &words);

} // namespace riasmc::ec::sim
