#pragma once
// What the master knows about one slave after the scan: identity and mailbox from the SII
// words 0x08-0x1C, sync managers from SII category 41, the process data layout (entries and
// sizes) from the PDO categories 50 (TxPDO, inputs) and 51 (RxPDO, outputs), and its place
// in the process image.
//
// Threading: plain data; written by the master while it configures, read afterwards.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace riasmc::ec {

/// One SII category-41 entry (or an SM register to program).
struct EcSmConfig
{
    std::uint16_t start = 0;
    std::uint16_t length = 0;
    std::uint8_t control = 0;
    std::uint8_t enable = 0;
    std::uint8_t type = 0; ///< sii::kSmMailboxOut .. sii::kSmInputs, 0 unused
};

/// One entry of a PDO assigned to a sync manager (SII category 50 TxPDO or 51 RxPDO), at
/// its place in the slave's process data.
struct EcPdoEntry
{
    std::uint16_t pdo = 0;   ///< the PDO it belongs to (e.g. 0x1A00)
    std::uint16_t index = 0; ///< object index; 0 is a gap
    std::uint8_t subIndex = 0;
    std::uint8_t bits = 0;
    int bitOffset = 0; ///< from the first bit of the slave's inputs (TxPDO) or outputs (RxPDO)
};

struct EcSlave
{
    int position = 0;          ///< 1-based position on the segment
    std::uint16_t station = 0; ///< configured station address, 0x1000 + position
    std::uint32_t vendor = 0;
    std::uint32_t product = 0;
    std::uint32_t revision = 0;
    std::uint32_t serial = 0;
    std::string name;        ///< SII order string ("EL4102"), else the known terminal name
    std::string description; ///< SII device name string ("EL4102 2Ch. Ana. Output 0-10V")
    std::uint16_t mailboxOutStart = 0; ///< SII 0x18: master -> slave mailbox (SM0)
    std::uint16_t mailboxOutSize = 0;  ///< SII 0x19
    std::uint16_t mailboxInStart = 0;  ///< SII 0x1A: slave -> master mailbox (SM1)
    std::uint16_t mailboxInSize = 0;   ///< SII 0x1B
    std::uint16_t mailboxProtocols = 0;
    std::vector<EcSmConfig> syncManagers;  ///< SII category 41, index = SM number
    int outputBits = 0;                    ///< sum of the RxPDO entries assigned to an SM
    int inputBits = 0;                     ///< sum of the TxPDO entries assigned to an SM
    std::vector<EcPdoEntry> outputEntries; ///< the assigned RxPDOs' entries, in order
    std::vector<EcPdoEntry> inputEntries;  ///< the assigned TxPDOs' entries, in order
    int outputSm = -1;                     ///< SM number carrying the outputs (type 3), -1 none
    int inputSm = -1;                      ///< SM number carrying the inputs (type 4), -1 none
    int outputOffset = 0; ///< byte offset of its outputs in the output image (= logical address)
    int inputOffset = 0;  ///< byte offset of its inputs in the input image
    std::uint8_t alStatus = 0;
    std::uint16_t alStatusCode = 0;
    std::uint8_t foundAlStatus = 0;      ///< AL status as the scan found it (before INIT)
    std::uint16_t foundAlStatusCode = 0; ///< and its AL status code
    std::uint16_t features = 0;          ///< ESC features 0x0008 (bit 2: DC supported)
    std::uint16_t dlStatus = 0;          ///< DL status 0x0110 (link bits 4-7, loop/comm bits 8-15)
    std::vector<std::uint8_t> fmmuUsage; ///< SII category 40: 1 outputs, 2 inputs, 3 SM status
    bool pdosFromCoe = false;            ///< entries read over CoE (else from the SII)
    std::string coeName;                 ///< CoE 0x1008 (scan)
    std::string coeHardware;             ///< CoE 0x1009
    std::string coeSoftware;             ///< CoE 0x100A (firmware version)

    bool hasMailbox() const { return mailboxOutSize > 0 && mailboxInSize > 0; }
    bool hasCoe() const { return hasMailbox() && (mailboxProtocols & 0x0004); }
    bool hasDc() const { return (features & 0x0004) != 0; }
    /// Port n has a link and communication (DL status bits 4 + n and 9 + 2n).
    bool portOpen(int n) const
    {
        return (dlStatus & (0x10 << n)) && (dlStatus & (0x0200 << (2 * n)));
    }
    int outputBytes() const { return (outputBits + 7) / 8; }
    int inputBytes() const { return (inputBits + 7) / 8; }
    /// "EL4102 at position 2 (station 0x1002, product 0x10063052)".
    std::string describe() const;
    /// The same into buf (truncated to size). Real-time safe.
    void describeTo(char *buf, std::size_t size) const;
    /// "SAFEOP+ERR, AL status code 0x001B (sync manager watchdog)" or "OP".
    std::string describeState() const;
    /// "TxPDO 0x1A00 {0x3101:01 8 bit, 0x3101:02 16 bit}, TxPDO 0x1A01 {...}" (inputs) or
    /// the RxPDOs (outputs); "no PDO" when none is assigned.
    std::string describePdos(bool inputs) const;
};

} // namespace riasmc::ec
