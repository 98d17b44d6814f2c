#pragma once
// CoE (CANopen over EtherCAT) through a slave's mailbox: SDO upload and download, expedited
// and normal/segmented, the mailbox counter and repeat, SDO abort codes, emergency messages.
//
// Mailbox (ETG.1000.4/.6): the master writes a request into the slave's receive mailbox
// (SM0, SII words 0x18/0x19) as one FPWR of the whole SM area, after SM0's status (0x0805)
// shows it empty; it polls SM1's status (0x080D) bit 3 (mailbox full) and reads the whole SM1
// area, which empties it. Every mailbox starts with a 6-byte header: length u16 (bytes after
// the header), address u16, channel/priority u8, type (bits 0-3; 3 = CoE) | counter (bits
// 4-6, 1..7, 0 is never sent) u8.
//
// Lost frames: a mailbox write without reply was lost on its way or its reply was; when SM0
// still holds it or SM1 fills within a moment it was taken, otherwise it is written again
// with the same counter (a terminal that took it drops the repeated counter). A mailbox read
// without reply either never reached the terminal (SM1 still full: read again) or the ESC
// released the mail and its reply was lost (SM1 empty): then SM1's repeat bit (0x080E bit 1)
// is toggled, the slave presents the same reply again and acknowledges in 0x080F bit 1.
//
// CoE header u16: bits 0-8 number, bits 12-15 service (1 emergency, 2 SDO request, 3 SDO
// response). SDO (8 bytes): command, index u16, subindex, 4 data bytes.
//   upload request 0x40; expedited response 0x43 | (4 - n) << 2 | 0x03 (n data bytes);
//   normal response 0x41 + complete size u32 + as many data bytes as the mailbox holds, the
//   rest in segments: request 0x60 | toggle << 4, response toggle << 4 | (7 - n) << 1 when
//   fewer than 7 bytes | 0x01 on the last one;
//   download expedited 0x23 | (4 - n) << 2, normal 0x21 + size u32 + data, response 0x60;
//   download segments 0x00 | toggle << 4 | (7 - n) << 1 | last, response 0x20 | toggle << 4;
//   abort 0x80 + abort code u32 (abortText() names them).
// An emergency (service 1: error code u16, error register u8, 5 manufacturer bytes) that
// arrives while a reply is awaited is kept (emergencies()) and the wait goes on.
//
// Threading: non-real-time (allocates, blocks for bounded timeouts); one thread at a time,
// the master's owner, never while the I/O thread cycles.

#include "devices/device.h"
#include "devices/ethercat/ec_frame.h"
#include "devices/ethercat/ec_slave.h"

#include <cstdint>
#include <string>
#include <vector>

namespace riasmc::ec {

class EcMaster;

namespace coe {
constexpr std::uint8_t kMailboxTypeCoe = 3;
constexpr std::uint16_t kServiceEmergency = 1;
constexpr std::uint16_t kServiceSdoRequest = 2;
constexpr std::uint16_t kServiceSdoResponse = 3;
constexpr std::size_t kMailboxHeader = 6;
constexpr std::size_t kCoeHeader = 2;
constexpr std::uint16_t kMailboxProtocolCoe = 0x0004; ///< SII word 0x1C bit 2
/// Abort codes (ETG.1000.6 / CiA 301).
constexpr std::uint32_t kAbortToggle = 0x05030000;
constexpr std::uint32_t kAbortTimeout = 0x05040000;
constexpr std::uint32_t kAbortCommand = 0x05040001;
constexpr std::uint32_t kAbortUnsupportedAccess = 0x06010000;
constexpr std::uint32_t kAbortWriteOnly = 0x06010001;
constexpr std::uint32_t kAbortReadOnly = 0x06010002;
constexpr std::uint32_t kAbortNoObject = 0x06020000;
constexpr std::uint32_t kAbortNotMappable = 0x06040041;
constexpr std::uint32_t kAbortTypeLength = 0x06070010;
constexpr std::uint32_t kAbortTooLong = 0x06070012;
constexpr std::uint32_t kAbortTooShort = 0x06070013;
constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
constexpr std::uint32_t kAbortValueRange = 0x06090030;
constexpr std::uint32_t kAbortGeneral = 0x08000000;
constexpr std::uint32_t kAbortDeviceState = 0x08000022;
} // namespace coe
/// "object does not exist in the object dictionary" for 0x06020000, etc.
const char *abortText(std::uint32_t code);

/// One emergency message as received.
struct EcEmergency
{
    int position = 0;
    std::uint16_t errorCode = 0;
    std::uint8_t errorRegister = 0;
    std::uint8_t data[5] = {};
    /// "EL4102 at position 2 (...): CoE emergency 0xA000, error register 0x01, data 1B 00 ..."
    std::string describe(const EcSlave &slave) const;
    /// The same into buf (truncated to size). Real-time safe.
    void describeTo(char *buf, std::size_t size, const EcSlave &slave) const;
    /// From a whole mailbox as read from SM1 (header, CoE header, 8 bytes): false when it
    /// is not a CoE emergency. Real-time safe.
    static bool parse(const std::uint8_t *mailbox, std::size_t size, int position,
                      EcEmergency *out);
};

/// Emergencies while the I/O thread cycles: the CoE slaves' mailboxes read with one datagram
/// carried in a cyclic frame at a time (EcMaster::exchange(extra)), so the cycle keeps its
/// single frame and its deadline. Every statusEvery cycles the next CoE slave's SM1 status
/// (0x080D) is read; when it shows a mail, the next cycle reads the mail and an emergency is
/// handed out. A lost frame is handled as by EcCoe: the mail read again while SM1 still holds
/// it, the repeat request (0x080E/0x080F bit 1) when the ESC released it. A mail other than
/// an emergency (a late SDO reply) is dropped.
///
/// Threading: prepare() non-real-time; next()/done() real-time safe (no allocation), the I/O
/// thread only.
class EcMailboxPoll
{
public:
    /// The slaves with a CoE mailbox of `slaves`; statusEvery >= 1 cycles between reads.
    void prepare(const std::vector<EcSlave> &slaves, int statusEvery);
    /// The datagram to carry in this cycle's frame, or nullptr.
    EcExtraDatagram *next();
    /// After the exchange that carried next()'s datagram: true when *out got an emergency.
    bool done(EcEmergency *out);
    /// The slave (of prepare()'s) an emergency came from, by position; nullptr if none.
    const EcSlave *slave(int position) const;
    int statusReads() const { return m_statusReads; }
    int repeats() const { return m_repeats; }

private:
    enum class Step
    {
        Wait,
        Status,
        Read,
        StatusAfterLoss,
        RepeatRead,
        RepeatWrite,
        RepeatAck
    };
    void carry(Cmd cmd, std::uint16_t ado, std::uint16_t length);
    std::vector<EcSlave> m_slaves;
    std::vector<std::uint8_t> m_buffer;
    EcExtraDatagram m_datagram;
    std::size_t m_current = 0;
    int m_statusEvery = 1;
    int m_countdown = 0;
    Step m_step = Step::Wait;
    std::uint8_t m_repeatWant = 0;
    int m_ackWaits = 0;
    int m_statusReads = 0;
    int m_repeats = 0;
};

class EcCoe
{
public:
    explicit EcCoe(EcMaster &master);

    /// How long a reply may take (SOEM: 700 ms). Non-real-time.
    void setResponseTimeoutMs(int ms) { m_timeoutMs = ms; }

    /// SDO upload (read) of index:subIndex into *out. The message names slave, object and,
    /// for an abort, its code and meaning.
    dev::Result upload(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                       std::vector<std::uint8_t> *out);
    /// SDO download (write); up to 4 bytes expedited, longer normal + segmented.
    dev::Result download(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                         const std::vector<std::uint8_t> &data);
    /// Convenience: an unsigned value of 1..4 bytes (little-endian).
    dev::Result uploadUnsigned(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                               std::uint32_t *value);

    /// Reads the PDO assignment 0x1C12 (outputs) / 0x1C13 (inputs) and each assigned PDO's
    /// mapping object into slave's entries, bit sizes and bit offsets (replacing the SII's).
    /// A terminal without the object of one direction (abort 0x06020000, e.g. an output
    /// terminal without 0x1C13) keeps the SII's PDOs of that direction.
    dev::Result readPdoAssignment(EcSlave &slave);
    /// Reads 0x1018 (identity) and refuses a vendor, product or revision other than the SII's.
    dev::Result checkIdentity(const EcSlave &slave);

    /// Emergencies received so far (also while waiting for replies), oldest first.
    const std::vector<EcEmergency> &emergencies() const { return m_emergencies; }
    /// Takes the emergencies received so far.
    std::vector<EcEmergency> takeEmergencies();
    /// The abort code of the last transfer (0: it was not aborted).
    std::uint32_t lastAbort() const { return m_lastAbort; }
    /// Mailbox repeats asked for (replies the ESC released and the wire lost, recovered).
    int repeats() const { return m_repeats; }
    /// Mailbox writes sent again because neither they nor a reply were seen (lost frames).
    int resends() const { return m_resends; }

private:
    bool send(const EcSlave &slave, const std::vector<std::uint8_t> &coeAndSdo, std::string *error);
    /// Waits for the next CoE SDO reply; keeps emergencies. *sdo gets the CoE payload after
    /// the CoE header.
    bool receiveSdo(const EcSlave &slave, std::vector<std::uint8_t> *sdo, std::string *error);
    bool readMailbox(const EcSlave &slave, std::vector<std::uint8_t> *mbx, std::string *error);
    bool repeat(const EcSlave &slave);
    /// After a mailbox write without reply: whether the terminal took it. replyWaiting: SM1
    /// was full before the write (then it proves nothing).
    bool wasTaken(const EcSlave &slave, bool replyWaiting);
    std::uint8_t nextCounter(int position);
    std::string what(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex) const;

    EcMaster &m_master;
    int m_timeoutMs = 700;
    std::vector<std::uint8_t> m_counters; ///< last counter per position
    std::vector<EcEmergency> m_emergencies;
    int m_repeats = 0;
    int m_resends = 0;
    std::uint32_t m_lastAbort = 0;
};

} // namespace riasmc::ec
