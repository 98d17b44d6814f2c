#pragma once
// SII (EEPROM) images of the emulated terminals, laid out as real slave EEPROMs are
// (ETG.1000.6 / ETG.2010): words 0x00-0x07 ESC configuration with the CRC-8 checksum in
// word 7 (polynomial 0x07, initial 0xFF over bytes 0..13), identity at 0x08-0x0F, standard
// mailbox at 0x18-0x1B, mailbox protocols at 0x1C (CoE = 0x0004), then categories from word
// 0x40: strings (10), general (30), FMMU (40), SM (41), TxPDO (50), RxPDO (51), end 0xFFFF.
//
// Layout used (no authoritative dump for these terminals exists, see the spec): mailboxes at
// 0x1000 (out, 128 B) / 0x1080 (in, 128 B); outputs SM2 at 0x1100; inputs SM3 at 0x1180.
// EL4102: RxPDOs as El4102Pdo says, by default 0x1600/0x1601 -> 0x3001:01/0x3002:01, one
// INT16 each, on SM2 (4 bytes). EL3102: as El3102Pdo says, by default TxPDOs 0x1A00/0x1A01
// (status U8 + value INT16) on SM3 (6 bytes). PDOs not assigned are listed with SM 0xFF (a
// master must skip them). EK1100: no SMs, no mailbox. Word 0x3E (EEPROM size in KiBit - 1)
// is 0x000F, 2 KiB, as real terminals declare, and the image fits in it.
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

/// The EL4102's process-data layout: which of its RxPDOs are assigned to SM2. All five PDOs
/// of Beckhoff's EL41x2 documentation are listed in the SII and the object dictionary:
/// 0x1600 {0x3001:01}, 0x1601 {0x3002:01} (one INT16 per channel), 0x1602 {0x7010:01},
/// 0x1603 {0x7020:01}, 0x1610 {0x6411:01, 0x6411:02}.
///  Default:  0x1600 + 0x1601 (the terminal's documented default), 4 bytes;
///  Standard: 0x1602 + 0x1603 (the optional "AO" PDOs), 4 bytes;
///  Combined: 0x1610 alone (both channels in one PDO), 4 bytes;
///  El41x4:   the 4-channel EL41x4's layout 0x1600 {0x7000:01}, 0x1601 {0x7010:01}, which is
///            not the EL41x2's: a master must refuse it on an EL4102.
enum class El4102Pdo
{
    Default,
    Standard,
    Combined,
    El41x4
};
const char *toString(El4102Pdo pdo);

/// The EL3102's process-data layout: which TxPDOs are assigned to SM3.
///  Legacy:   0x1A00/0x1A01: 0x3101:01 status U8 + 0x3101:02 value INT16 per channel
///            (0x3102 for channel 2), 3 bytes per channel (the default);
///  Standard: 0x1A02/0x1A04 ("AI Standard"): 0x6000 (0x6010) :01 underrange, :02 overrange,
///            :03/:05 limits, :07 error, :0F TxPDO state, :10 toggle (16 status bits) +
///            :11 value INT16, 4 bytes per channel;
///  Compact:  0x1A03/0x1A05 ("AI Compact"): the value 0x6000:11 (0x6010:11) alone, 2 bytes;
///  Unknown:  one PDO 0x1A10 with a vendor object 0x2000:01 of 32 bits per channel, which no
///            master of this project can interpret.
/// The PDOs not assigned are listed in the SII with SM 0xFF, as a real terminal's are.
enum class El3102Pdo
{
    Legacy,
    Standard,
    Compact,
    Unknown
};
const char *toString(El3102Pdo pdo);

/// What an emulated PDO entry carries (for the terminal's firmware to fill or take it).
enum class PdoRole : std::uint8_t
{
    Gap,        ///< padding (index 0)
    Value,      ///< the channel's INT16 value
    StatusByte, ///< legacy U8 status: bit 0 under, 1 over, 6 error
    Underrange, ///< one status bit
    Overrange,
    Error,
    Other ///< a status bit this emulation keeps at 0 (limits, TxPDO state, toggle)
};

struct SimPdoEntry
{
    std::uint16_t index = 0;
    std::uint8_t subIndex = 0;
    std::uint8_t dataType = 0; ///< CoE data type: 1 BOOL, 3 INT16, 5 USINT, 7 UDINT, 0x31 BIT2
    std::uint8_t bits = 0;
    int channel = 0; ///< 1..2, 0 none
    PdoRole role = PdoRole::Gap;
};

struct SimPdo
{
    std::uint16_t index = 0;
    std::vector<SimPdoEntry> entries;
};

/// A terminal's PDOs and their current assignment (SM2 RxPDOs, SM3 TxPDOs): what its SII
/// lists and what its CoE objects 0x1C12/0x1C13 and 0x16xx/0x1Axx say.
struct TerminalPdos
{
    std::vector<SimPdo> rx; ///< outputs
    std::vector<SimPdo> tx; ///< inputs
    std::vector<std::uint16_t> rxAssign;
    std::vector<std::uint16_t> txAssign;
    const SimPdo *find(std::uint16_t index) const;
    /// Bits of the assigned PDOs of one direction.
    int assignedBits(bool inputs) const;
};
TerminalPdos terminalPdos(TerminalKind kind, El4102Pdo out = El4102Pdo::Default,
                          El3102Pdo in = El3102Pdo::Legacy);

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
                                         const TerminalPdos &pdos = TerminalPdos());
/// The real product code of a kind.
std::uint32_t productCodeOf(TerminalKind kind);
/// CRC-8 of the SII configuration area (bytes 0..13 of the first 7 words).
std::uint8_t siiChecksum(const std::vector<std::uint16_t> &words);

} // namespace riasmc::ec::sim
