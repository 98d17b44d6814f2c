#pragma once
// The CoE side of an emulated terminal's firmware: its object dictionary and an SDO server
// (expedited, normal and segmented upload and download) answering through the mailbox.
//
// Object dictionary (what Beckhoff's documentation lists for these terminals):
//   0x1000 device type, 0x1008 device name ("EL4102"), 0x1009 hardware version, 0x100A
//   software (firmware) version, 0x1018 identity (:01 vendor, :02 product, :03 revision,
//   :04 serial), the mapping objects 0x16xx/0x1Axx (:00 count, :nn index << 16 | sub << 8 |
//   bits; read-only: these terminals' PDOs have fixed contents), 0x1C00 SM types, 0x1C12 /
//   0x1C13 the RxPDO / TxPDO assignment (:00 count, :nn PDO index; writable in PREOP only,
//   a PDO of the other direction or unknown is refused with 0x06090030), and the settings:
//   EL4102 0x8000 / 0x8010 per channel: :01 enable user scale (BOOL), :05 watchdog (0
//   default value, 1 ramp, 2 last output value), :11 offset (INT16), :12 gain (INT32, 65536
//   = 1), :13 default output (INT16), :14 default output ramp (UINT16);
//   EL3102 0x8000 / 0x8010: :01 enable user scale, :06 enable filter (BOOL), :11 user offset
//   (INT16), :12 user gain (INT32), :15 filter setting (UINT16, 0 50 Hz FIR, 1 60 Hz FIR,
//   2..9 IIR 1..8; effective from 0x8000 for both channels).
// Abort codes: 0x06020000 no such object, 0x06090011 no such subindex, 0x06010002 read-only,
// 0x08000022 wrong state (0x1C12/0x1C13 outside PREOP), 0x06070010 wrong size, 0x06090030
// value out of range, 0x05040001 unknown command, 0x05030000 toggle bit not changed.
//
// Threading: not thread-safe; the owning terminal (and its segment's mutex) serialises it.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace riasmc::ec::sim {

class CoeServer
{
public:
    enum class Access
    {
        ReadOnly,
        ReadWrite,
        PreOpWrite ///< writable in PREOP only
    };
    struct Object
    {
        std::vector<std::uint8_t> value; ///< little-endian, or the string's bytes
        Access access = Access::ReadOnly;
        bool isString = false;
    };

    void add(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t> value,
             Access access = Access::ReadOnly, bool isString = false);
    void addUnsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int bytes,
                     Access access = Access::ReadOnly);
    void addString(std::uint16_t index, const std::string &text);
    bool has(std::uint16_t index, std::uint8_t sub) const;
    /// Removes every subindex of an object (tests: a terminal without it).
    void remove(std::uint16_t index);
    /// The object's value as a signed/unsigned integer (0 when absent).
    std::int64_t integer(std::uint16_t index, std::uint8_t sub, bool isSigned = false) const;
    void setUnsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value);

    /// A checker the terminal installs for values it must refuse: returns an abort code or 0.
    using Validator = std::uint32_t (*)(const CoeServer &, std::uint16_t index, std::uint8_t sub,
                                        std::uint32_t value);
    void setValidator(Validator v) { m_validator = v; }

    /// Handles one CoE mailbox body (after the 6-byte mailbox header; `coe` starts with the
    /// CoE header) received in AL state `state`. Returns the reply's CoE body, or empty when
    /// none is due (an abort from the master). *written is set when an object was written.
    std::vector<std::uint8_t> handle(const std::uint8_t *coe, std::size_t length,
                                     std::uint8_t state, std::size_t mailboxInSize, bool *written);
    /// An emergency's CoE body (service 1).
    static std::vector<std::uint8_t> emergency(std::uint16_t errorCode, std::uint8_t errorRegister,
                                               const std::uint8_t data[5]);

    int aborts() const { return m_aborts; }
    std::uint32_t lastAbort() const { return m_lastAbort; }

private:
    static std::uint32_t key(std::uint16_t index, std::uint8_t sub)
    {
        return (static_cast<std::uint32_t>(index) << 8) | sub;
    }
    std::vector<std::uint8_t> abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code);
    std::uint32_t write(std::uint16_t index, std::uint8_t sub, const std::vector<std::uint8_t> &d,
                        std::uint8_t state);
    std::uint32_t checkRead(std::uint16_t index, std::uint8_t sub) const;

    std::map<std::uint32_t, Object> m_od;
    Validator m_validator = nullptr;
    // Transfers in progress.
    std::vector<std::uint8_t> m_upload;
    std::size_t m_uploadPos = 0;
    std::uint8_t m_uploadToggle = 0;
    bool m_uploading = false;
    std::vector<std::uint8_t> m_download;
    std::size_t m_downloadSize = 0;
    std::uint16_t m_downloadIndex = 0;
    std::uint8_t m_downloadSub = 0;
    std::uint8_t m_downloadToggle = 0;
    bool m_downloading = false;
    int m_aborts = 0;
    std::uint32_t m_lastAbort = 0;
};

} // namespace riasmc::ec::sim
