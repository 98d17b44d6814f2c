#pragma once
// A virtual EtherCAT segment: a line of emulated terminals (default EK1100, EL4102, EL3102)
// that processes frames by the protocol's rules, coupled to a plant:
//
//   EL4102 channel (volts) -> V/I converter (u = viGain * V) -> plant -> displacement y
//   -> potentiometer (V = y / potGain + potZeroVolts) -> EL3102 channel
//
// Datagram engine: the frame passes the slaves in order. Auto-increment (APxx) and broadcast
// (Bxx, ARMW) commands increment ADP at every slave, the slave seeing ADP = 0 is the
// addressed one; FPxx match the station address or alias; logical commands go through the
// FMMUs. WKC: +1 for a read or a write-only command, RW commands +1 read / +2 write / +3
// both, per slave per datagram, only when the slave was addressed (and, for logical access,
// actually read or wrote through an enabled SM).
//
// Faults: frames dropped at random (probability, seeded) or in a time window; a terminal
// removed or with another product code (SegmentConfig); a terminal forced to SAFEOP+ERR at a
// time; a CoE emergency posted at a time. Times given in SegmentConfig are seconds since the
// segment first reached OP.
//
// Time: every call passes `now` in seconds on one monotonic clock; the plant advances in
// steps of its sample period to follow it; the SM watchdog, EEPROM reads and state changes
// (SegmentConfig::timing) run on it.
//
// Threading: all public methods are thread-safe (one mutex): a server thread processes frames
// while a test or the program's main thread injects faults and reads the plant.

#include "core/plant.h"
#include "devices/ethercat/ec_frame.h"
#include "devices/ethercat/sim/virtual_terminal.h"

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

namespace riasmc::ec::sim {

struct SegmentConfig
{
    std::vector<TerminalKind> terminals{TerminalKind::EK1100, TerminalKind::EL4102,
                                        TerminalKind::EL3102};
    std::map<int, std::uint32_t> productOverrides; ///< 1-based position -> product code
    int outputChannel = 1;                         ///< EL4102 channel driving the V/I converter
    int inputChannel = 1;                          ///< EL3102 channel reading the potentiometer
    double viGain = 0.04;                          ///< A/V
    double potGain = 0.001;                        ///< m/V
    double potZeroVolts = 0.0;
    double dropProbability = 0.0;  ///< 0..1, each frame independently
    double dropWindowStart = -1.0; ///< seconds since first OP; < 0: none
    double dropWindowEnd = -1.0;
    int forceErrorPosition = 0; ///< 1-based; 0: none
    double forceErrorAt = -1.0; ///< seconds since first OP
    std::uint16_t forceErrorCode = 0x001B;
    int emergencyPosition = 0;            ///< 1-based; 0: none
    double emergencyAt = -1.0;            ///< seconds since first OP: a CoE emergency posted
    std::uint16_t emergencyCode = 0x5000; ///< CiA 301: device hardware
    std::uint32_t seed = 1;
    SlaveTiming timing;                       ///< how long EEPROM reads and state changes take
    El3102Pdo el3102Pdo = El3102Pdo::Legacy;  ///< the EL3102's PDO assignment
    El4102Pdo el4102Pdo = El4102Pdo::Default; ///< the EL4102's PDO assignment
    TerminalLayout layout;                    ///< SM addresses and mailbox sizes
    /// Terminals answer a mailbox request that repeats the previous counter again (as some
    /// ESC emulations do) instead of dropping it.
    bool answerRepeatedMailboxes = false;
};

struct SegmentStats
{
    std::uint64_t framesProcessed = 0;
    std::uint64_t framesDropped = 0;
    std::uint64_t framesMalformed = 0;
};

class VirtualSegment
{
public:
    /// plant: null gives the first-order stand-in for the SMA wire (devices/common/
    /// first_order_plant.h): K = 0.02 m/A (0.4 A -> 8 mm), tau = 0.5 s, period 1 ms.
    explicit VirtualSegment(SegmentConfig config = SegmentConfig(),
                            std::unique_ptr<riasmc::Plant> plant = nullptr);

    /// Processes one EtherCAT payload in place. Returns false when the frame is dropped
    /// (fault injection) or malformed: then no reply must be sent.
    bool processFrame(std::uint8_t *payload, std::size_t size, double now);
    /// Advances plant, fault schedule and watchdogs to `now` without a frame.
    void advance(double now);

    /// Fault injection, effective immediately.
    void forceError(int position, std::uint16_t code);
    /// Fault injection: the terminal at position restarts (see VirtualTerminal::powerCycle).
    void powerCycle(int position);
    /// Fault injection: the terminal posts a CoE emergency.
    void postEmergency(int position, std::uint16_t errorCode, std::uint8_t errorRegister = 0x01);
    /// Fault injection: the next `count` frames that read `address` (FPRD) are processed
    /// but their replies lost (e.g. a mailbox read: the mailbox is emptied, the data lost).
    void loseRepliesOfReads(std::uint16_t address, int count);
    /// The same for writes (FPWR), e.g. of a mailbox request: taken, the reply lost.
    void loseRepliesOfWrites(std::uint16_t address, int count);
    /// Where a frame is lost: on its way to the terminals (they never see it) or on its way
    /// back (processed, the reply lost).
    enum class Lose
    {
        Request,
        Reply
    };
    /// Fault injection: of the frames with a datagram `cmd` at `address` (its ADO), the
    /// `skip` next ones pass and the `count` after them are lost `where`. Rules added
    /// together apply independently (a frame matching one is lost).
    void loseFrames(Cmd cmd, std::uint16_t address, Lose where, int count, int skip = 0);
    /// Frames lost so far by loseFrames() rules (and the two above).
    int framesLostByRule() const;
    /// Fault injection: the terminal's CoE identity 0x1018:02 says another product code
    /// than its SII.
    void setCoeProduct(int position, std::uint32_t product);
    /// Fault injection: the terminal's object dictionary has no object `index`.
    void removeCoeObject(int position, std::uint16_t index);
    /// A CoE object's value as the terminal holds it (tests).
    long long coeValue(int position, std::uint16_t index, std::uint8_t sub) const;
    int mailboxRepeats(int position) const;
    int mailboxDuplicates(int position) const;
    /// Drops every frame whose `now` is in [from, to).
    void setDropWindow(double from, double to);
    /// Drops each frame with probability p from now on (0 stops dropping).
    void setDropProbability(double p);

    int terminalCount() const;
    std::uint8_t alStatus(int position) const; ///< state | error bit, as register 0x0130
    /// A register byte of the terminal at `position` (tests: what a previous master left).
    std::uint8_t registerByte(int position, std::uint16_t address) const;
    void setRegisterByte(int position, std::uint16_t address, std::uint8_t value);
    std::uint16_t alStatusCode(int position) const;
    int watchdogTrips(int position) const;
    /// Reads of the EEPROM control register that found it busy (see VirtualEsc).
    int eepromBusyReads(int position) const;
    /// The INT16 the master last wrote into an EL4102's outputs SM for channel 1..2 (what
    /// is on the wire, whether or not the terminal applies it).
    std::int16_t writtenOutput(int position, int channel) const;
    /// See VirtualTerminal::writesInError() / nonZeroWritesInError().
    int writesInError(int position) const;
    int nonZeroWritesInError(int position) const;
    double firstOpTime() const; ///< < 0 before the segment first reached OP
    double time() const;        ///< last `now` seen
    double plantOutput() const;
    double plantInput() const; ///< current applied to the plant, A
    SegmentStats stats() const;
    const SegmentConfig &config() const { return m_config; }

private:
    void advanceLocked(double now);
    void processDatagram(std::uint8_t *payload, const EcDatagramView &view, double now);
    bool dropLocked(double now);

    mutable std::mutex m_mutex;
    SegmentConfig m_config;
    std::unique_ptr<riasmc::Plant> m_plant;
    std::vector<VirtualTerminal> m_terminals;
    VirtualTerminal *m_out = nullptr;
    VirtualTerminal *m_in = nullptr;
    std::mt19937 m_rng;
    double m_origin = -1.0;
    double m_now = 0.0;
    double m_firstOp = -1.0;
    double m_dropFrom = 0.0;
    double m_dropTo = 0.0;
    bool m_forced = false;
    bool m_emergencyPosted = false;
    struct LoseRule
    {
        std::uint8_t cmd = 0;
        std::uint16_t address = 0;
        Lose where = Lose::Reply;
        int skip = 0;
        int count = 0;
    };
    /// Whether a frame (views[0..count)) matches a rule that loses it `where`; counts it.
    bool loseByRuleLocked(const EcDatagramView *views, int count, Lose where);
    std::vector<LoseRule> m_loseRules;
    int m_lostByRule = 0;
    double m_current = 0.0;
    SegmentStats m_stats;
};

} // namespace riasmc::ec::sim
