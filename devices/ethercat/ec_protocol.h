#pragma once
// EtherCAT protocol constants shared by the master and the virtual segment, and the
// little-endian helpers every codec uses. No class here: numbers with their sources.
//
// Facts (of the EtherCAT specification, ETG.1000; docs/ethercat.md):
//  - All multi-byte fields on the wire are little-endian, except the Ethernet EtherType.
//  - EtherCAT header (2 bytes): bits 0-10 length of the datagrams, bit 11 reserved,
//    bits 12-15 type (1 = datagrams, the only type ESCs process).
//  - Datagram: Cmd u8, Idx u8, ADP u16, ADO u16 (or a 32-bit logical address), Len/flags u16
//    (bits 0-10 length, bit 14 circulating, bit 15 "more datagrams follow"), IRQ u16,
//    data[Len], WKC u16. Header 10 bytes + data + 2 bytes WKC.
//  - Over raw Ethernet: EtherType 0x88A4, frame padded to the 60-byte minimum.
//    Over UDP: destination port 0x88A4 (34980), the EtherCAT header follows the UDP header.

#include <cstddef>
#include <cstdint>

namespace riasmc::ec {

constexpr std::uint16_t kEtherType = 0x88A4;
constexpr std::uint16_t kUdpPort = 0x88A4; // 34980
constexpr std::size_t kEthernetHeaderSize = 14;
constexpr std::size_t kEthernetMinFrame = 60; // without FCS
constexpr std::size_t kEthernetMaxFrame = 1514;
constexpr std::size_t kEcHeaderSize = 2;
constexpr std::size_t kDatagramHeaderSize = 10;
constexpr std::size_t kWkcSize = 2;
constexpr std::size_t kDatagramOverhead = kDatagramHeaderSize + kWkcSize;
/// Largest EtherCAT payload (header + datagrams) in one Ethernet frame: 1514 - 14.
constexpr std::size_t kMaxPayload = kEthernetMaxFrame - kEthernetHeaderSize;
/// Largest data of one datagram in a full frame (1500 - 2 - 12).
constexpr std::size_t kMaxDatagramData = 1486;
constexpr std::uint16_t kEcTypeDatagrams = 1;

/// Datagram commands (ESC datasheet section I, tables 6 and 7).
enum class Cmd : std::uint8_t
{
    NOP = 0,
    APRD = 1,
    APWR = 2,
    APRW = 3,
    FPRD = 4,
    FPWR = 5,
    FPRW = 6,
    BRD = 7,
    BWR = 8,
    BRW = 9,
    LRD = 10,
    LWR = 11,
    LRW = 12,
    ARMW = 13,
    FRMW = 14,
};
const char *cmdName(std::uint8_t cmd);

/// ESC registers used by this master.
namespace reg {
constexpr std::uint16_t kType = 0x0000;
constexpr std::uint16_t kFeatures = 0x0008;
constexpr std::uint16_t kStationAddress = 0x0010;
constexpr std::uint16_t kStationAlias = 0x0012;
constexpr std::uint16_t kDlControl = 0x0100;
constexpr std::uint16_t kDlStatus = 0x0110;
constexpr std::uint16_t kAlControl = 0x0120;
constexpr std::uint16_t kAlStatus = 0x0130;
constexpr std::uint16_t kAlStatusCode = 0x0134;
constexpr std::uint16_t kPdiControl = 0x0140;
constexpr std::uint16_t kEventMask = 0x0200;
constexpr std::uint16_t kRxErrorCounters = 0x0300;
constexpr std::uint16_t kWatchdogDivider = 0x0400;
constexpr std::uint16_t kSmWatchdogTime = 0x0420;
constexpr std::uint16_t kEepromConfig = 0x0500;
constexpr std::uint16_t kEepromControl = 0x0502;
constexpr std::uint16_t kEepromAddress = 0x0504;
constexpr std::uint16_t kEepromData = 0x0508;
constexpr std::uint16_t kFmmu0 = 0x0600; ///< FMMU n at 0x0600 + 16 n
constexpr std::uint16_t kSm0 = 0x0800;   ///< SM n at 0x0800 + 8 n
constexpr std::uint16_t kDcSystemTime = 0x0910;
constexpr std::uint16_t kDcSpeedCounterStart = 0x0930;
constexpr std::uint16_t kDcTimeFilterDepth = 0x0934;
constexpr std::uint16_t kDcSyncActivation = 0x0981;
constexpr std::size_t kFmmuSize = 16;
constexpr std::size_t kSmSize = 8;
} // namespace reg

/// EEPROM control/status bits (register 0x0502).
namespace eeprom {
constexpr std::uint16_t kCmdRead = 0x0100;
constexpr std::uint16_t kCmdMask = 0x0700;
constexpr std::uint16_t kBusy = 0x8000;
constexpr std::uint16_t kRead8Bytes = 0x0040;
constexpr std::uint16_t kErrorMask = 0x7800;
constexpr std::uint16_t kAckError = 0x2000;
} // namespace eeprom

/// AL states (register 0x0120 requested / 0x0130 current, bits 3:0) and the error bit 4.
enum AlState : std::uint8_t
{
    kStateNone = 0x00,
    kStateInit = 0x01,
    kStatePreOp = 0x02,
    kStateBoot = 0x03,
    kStateSafeOp = 0x04,
    kStateOp = 0x08,
};
constexpr std::uint8_t kAlStateMask = 0x0F;
constexpr std::uint8_t kAlErrorFlag = 0x10; ///< status: error indication; control: error ack
const char *alStateName(std::uint8_t state);

/// AL status codes (register 0x0134) this code produces or explains.
namespace alcode {
constexpr std::uint16_t kNoError = 0x0000;
constexpr std::uint16_t kUnspecified = 0x0001;
constexpr std::uint16_t kInvalidStateChange = 0x0011;
constexpr std::uint16_t kUnknownState = 0x0012;
constexpr std::uint16_t kInvalidMailboxConfig = 0x0016;
constexpr std::uint16_t kInvalidSmConfig = 0x0017;
constexpr std::uint16_t kSmWatchdog = 0x001B;
constexpr std::uint16_t kInvalidOutputConfig = 0x001D;
constexpr std::uint16_t kInvalidInputConfig = 0x001E;
} // namespace alcode
const char *alStatusCodeText(std::uint16_t code);

/// SII (EEPROM) word addresses and category types.
namespace sii {
constexpr std::uint16_t kVendor = 0x08;
constexpr std::uint16_t kProduct = 0x0A;
constexpr std::uint16_t kRevision = 0x0C;
constexpr std::uint16_t kSerial = 0x0E;
constexpr std::uint16_t kRxMailboxOffset = 0x18; ///< master -> slave mailbox (SM0)
constexpr std::uint16_t kRxMailboxSize = 0x19;
constexpr std::uint16_t kTxMailboxOffset = 0x1A; ///< slave -> master mailbox (SM1)
constexpr std::uint16_t kTxMailboxSize = 0x1B;
constexpr std::uint16_t kMailboxProtocols = 0x1C;
constexpr std::uint16_t kFirstCategory = 0x40;
constexpr std::uint16_t kCatStrings = 10;
constexpr std::uint16_t kCatGeneral = 30;
constexpr std::uint16_t kCatFmmu = 40;
constexpr std::uint16_t kCatSm = 41;
constexpr std::uint16_t kCatTxPdo = 50; ///< inputs (slave -> master)
constexpr std::uint16_t kCatRxPdo = 51; ///< outputs (master -> slave)
constexpr std::uint16_t kCatEnd = 0xFFFF;
/// SM type byte of a category-41 entry.
constexpr std::uint8_t kSmMailboxOut = 1;
constexpr std::uint8_t kSmMailboxIn = 2;
constexpr std::uint8_t kSmOutputs = 3;
constexpr std::uint8_t kSmInputs = 4;
} // namespace sii

/// SM control byte (offset 4 of an SM register): bits 1:0 mode, bits 3:2 direction.
namespace smctl {
constexpr std::uint8_t kModeMask = 0x03;
constexpr std::uint8_t kModeBuffered = 0x00; ///< 3-buffer (process data)
constexpr std::uint8_t kModeMailbox = 0x02;
constexpr std::uint8_t kDirMask = 0x0C;
constexpr std::uint8_t kDirEcatReads = 0x00;
constexpr std::uint8_t kDirEcatWrites = 0x04;
constexpr std::uint8_t kMailboxOut = 0x26; ///< typical: mailbox, ECAT writes, PDI IRQ
constexpr std::uint8_t kMailboxIn = 0x22;
constexpr std::uint8_t kOutputs = 0x64; ///< 3-buffer, ECAT writes, PDI IRQ, watchdog trigger
constexpr std::uint8_t kInputs = 0x20;
} // namespace smctl

/// FMMU type byte (offset 11).
constexpr std::uint8_t kFmmuRead = 0x01;  ///< inputs: ECAT reads physical memory
constexpr std::uint8_t kFmmuWrite = 0x02; ///< outputs: ECAT writes physical memory

/// Vendor and product codes of the terminals this backend knows.
constexpr std::uint32_t kVendorBeckhoff = 0x00000002;
constexpr std::uint32_t kProductEK1100 = 0x044C2C52;
constexpr std::uint32_t kProductEL3102 = 0x0C1E3052;
constexpr std::uint32_t kProductEL4102 = 0x10063052;
/// "EK1100", "EL3102", "EL4102", or nullptr for an unknown product code.
const char *terminalName(std::uint32_t productCode);

/// EL3102 input: 3 bytes per channel (status u8, value int16); 0x7FFF = +10 V.
constexpr int kEl3102BytesPerChannel = 3;
constexpr int kEl3102Channels = 2;
constexpr double kEl3102FullScaleVolts = 10.0;
constexpr std::uint8_t kEl3102Underrange = 0x01;
constexpr std::uint8_t kEl3102Overrange = 0x02;
constexpr std::uint8_t kEl3102Error = 0x40;
/// EL4102 output: int16 per channel; 0 = 0 V, 0x7FFF = 10 V (0..10 V terminal).
constexpr int kEl4102BytesPerChannel = 2;
constexpr int kEl4102Channels = 2;
constexpr double kEl4102FullScaleVolts = 10.0;
constexpr int kAnalogFullScaleCounts = 0x7FFF;

inline std::uint16_t getU16(const std::uint8_t *p)
{
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t getU32(const std::uint8_t *p)
{
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void putU16(std::uint8_t *p, std::uint16_t v)
{
    p[0] = static_cast<std::uint8_t>(v & 0xFF);
    p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void putU32(std::uint8_t *p, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
inline std::int16_t getI16(const std::uint8_t *p)
{
    return static_cast<std::int16_t>(getU16(p));
}
inline void putI16(std::uint8_t *p, std::int16_t v)
{
    putU16(p, static_cast<std::uint16_t>(v));
}

} // namespace riasmc::ec
