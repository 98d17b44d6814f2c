#pragma once
// The "firmware" of one emulated terminal (EK1100, EL4102 or EL3102) on top of its ESC:
// the AL state machine, the checks of the master's SM/FMMU settings on state requests, the
// SM watchdog, and the copy of process data between the SM buffers and the analog I/O.
//
// State machine (AL control 0x0120 -> AL status 0x0130 / code 0x0134). A real terminal's
// firmware takes milliseconds to change state, so do these (SlaveTiming): a request is
// carried out, or refused, only when its time has passed; until then AL status shows the old
// state, and a newer request replaces a pending one. A master must poll AL status.
//  - bit 4 of AL control (Error Ind Ack) clears the error bit and the code; while the error
//    bit is set, requests without the acknowledge are ignored;
//  - allowed: INIT->PREOP, PREOP->SAFEOP, SAFEOP->OP and any step down; other steps up are
//    refused with 0x0011 (invalid requested state change), BOOT and unknown states with
//    0x0011 / 0x0012. A refusal keeps the state and sets the error bit;
//  - INIT->PREOP (terminals with a mailbox): SM0/SM1 must match SII words 0x18-0x1B
//    (start, length, mailbox mode and direction, enabled), else 0x0016;
//  - PREOP->SAFEOP and SAFEOP->OP: the process-data SMs must start where the SII says with
//    3-buffer mode and the right direction (else 0x0017), have the PDO size and be enabled,
//    and be covered by an active FMMU of the right type over their whole length (else
//    0x001D for outputs, 0x001E for inputs);
//  - SM watchdog (EL4102): in OP, if the outputs SM receives no data for the watchdog time
//    (0x0420 x (0x0400 + 2) / 25 MHz, default 100 ms), outputs go to 0 and the terminal
//    drops to SAFEOP+ERR (0x14) with code 0x001B.
//
// Analog I/O: EL4102 INT16 per channel, 0x7FFF = 10 V, negative values give 0 V (0..10 V
// terminal); outputs are 0 V outside OP. EL3102: per channel a status and an INT16 (0x7FFF =
// 10 V), under/overrange bits when the voltage leaves -10..+10 V. Both are laid out as the
// assigned PDOs say (TerminalPdos: El4102Pdo, El3102Pdo), entry by entry.
//
// Threading: not thread-safe; the owning VirtualSegment serialises access.

#include "devices/ethercat/ec_protocol.h"
#include "devices/ethercat/sim/coe_server.h"
#include "devices/ethercat/sim/sii_image.h"
#include "devices/ethercat/sim/virtual_esc.h"

#include <cstdint>

namespace riasmc::ec::sim {

/// How long the terminal's firmware takes (s). The defaults are of the order real EtherCAT
/// I/O terminals show: an EEPROM (I2C) read of 8 bytes in about a quarter millisecond, state
/// changes in a few to a few tens of milliseconds. instant() is the old zero-time model for
/// frame-by-frame tests (then EEPROM reads still end only with the next frame).
struct SlaveTiming
{
    double eepromRead = 250e-6;
    double initToPreOp = 0.005;
    double preOpToSafeOp = 0.020;
    double safeOpToOp = 0.010;
    double stepDown = 0.002;      ///< any request to a lower state, and a refusal
    double mailboxReply = 0.0005; ///< from a mailbox request to its reply in SM1
    static SlaveTiming instant() { return {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}; }
};

class VirtualTerminal
{
public:
    VirtualTerminal(TerminalKind kind, std::uint32_t productOverride = 0,
                    const TerminalLayout &layout = TerminalLayout(),
                    const SlaveTiming &timing = SlaveTiming(),
                    const TerminalPdos &pdos = TerminalPdos());

    TerminalKind kind() const { return m_kind; }
    VirtualEsc &esc() { return m_esc; }
    const VirtualEsc &esc() const { return m_esc; }

    /// Before the frame passes at time `now`: inputs into the SM buffer, EEPROM completion.
    void beginFrame(double now);
    /// After each datagram touched this ESC: AL control requests, output latching.
    void afterAccess(double now);
    /// Time-driven work: a pending state change whose time has come, the SM watchdog.
    void tick(double now);
    /// Its place in the line: DL status 0x0110 (port bits) and the DC return delay (ns).
    void setLine(std::uint16_t dlStatus, std::uint32_t returnDelayNs);
    /// The CoE object dictionary and SDO server (terminals with a mailbox).
    CoeServer &coe() { return m_coe; }
    const CoeServer &coe() const { return m_coe; }
    /// Posts a CoE emergency into the mailbox (after any reply already queued).
    void postEmergency(std::uint16_t errorCode, std::uint8_t errorRegister,
                       const std::uint8_t data[5]);
    /// Answer a request with the previous counter again instead of dropping it.
    void setAnswerRepeatedMailboxes(bool on) { m_answerRepeats = on; }
    /// Mailbox requests served, and those dropped as repeats of the previous counter.
    int mailboxRequests() const { return m_mailboxRequests; }
    int mailboxDuplicates() const { return m_mailboxDuplicates; }
    /// Whether a state change is under way (requested, not yet carried out).
    bool transitionPending() const { return m_pending; }
    /// Fault injection: the terminal drops to SAFEOP+ERR with the given code (if it was in
    /// SAFEOP or OP), outputs to 0.
    void forceError(std::uint16_t code);
    /// Fault injection: a power glitch. The ESC restarts with cleared registers (no station
    /// address, SMs and FMMUs off), the terminal is in INIT, outputs 0.
    void powerCycle();

    std::uint8_t alState() const { return m_state; }
    bool alError() const { return m_error; }
    std::uint16_t alStatusCode() const { return m_code; }

    /// Bytes of the assigned PDOs (SM2 outputs, SM3 inputs).
    int outputBytes() const { return (m_pdos.assignedBits(false) + 7) / 8; }
    int inputBytes() const { return (m_pdos.assignedBits(true) + 7) / 8; }
    const TerminalPdos &pdos() const { return m_pdos; }
    /// Where channel 1..2's INT16 value sits in the outputs SM (bytes; -1 not assigned).
    int outputValueByte(int channel) const;
    /// EL4102: the voltage at channel ch (1..2) now (0 outside OP or after the watchdog).
    double outputVolts(int channel) const;
    /// EL3102: the voltage seen by channel ch (1..2).
    void setInputVolts(int channel, double volts);
    /// Watchdog expiries so far.
    int watchdogTrips() const { return m_watchdogTrips; }
    /// Frames that wrote the outputs SM while the terminal was in an error state, and those
    /// of them carrying a non-zero output value (a master should send its safe value 0).
    int writesInError() const { return m_writesInError; }
    int nonZeroWritesInError() const { return m_nonZeroWritesInError; }

private:
    void request(std::uint16_t control, double now);
    void carryOut(std::uint8_t target, double now);
    double transitionTime(std::uint8_t target) const;
    std::uint16_t checkMailbox() const;
    std::uint16_t checkProcessData() const;
    void publishStatus();
    double watchdogSeconds() const;
    void buildDictionary(std::uint32_t product);
    void serveMailbox(double now);
    void applyAssignment();
    /// EL3102: the counts a channel sends after the user scale and the filter.
    std::int16_t processedCounts(int ch, double rawCounts, double now);

    TerminalKind m_kind;
    TerminalLayout m_layout;
    SlaveTiming m_timing;
    TerminalPdos m_pdos;
    CoeServer m_coe;
    struct Mail
    {
        std::vector<std::uint8_t> body; ///< CoE body (or a mailbox error's) after the header
        std::uint8_t type = 3;
        double due = 0.0;
    };
    std::vector<Mail> m_outbox;
    std::uint8_t m_lastRequestCounter = 0;
    std::uint8_t m_replyCounter = 0;
    int m_mailboxRequests = 0;
    bool m_answerRepeats = false;
    int m_mailboxDuplicates = 0;
    double m_filtered[2] = {0.0, 0.0};
    double m_lastFilterTime = -1.0;
    std::uint16_t m_dlStatus = 0x0211;
    std::uint32_t m_returnDelayNs = 0;
    bool m_pending = false;
    std::uint8_t m_pendingTarget = 0;
    double m_pendingAt = 0.0;
    VirtualEsc m_esc;
    std::uint8_t m_state = kStateInit;
    bool m_error = false;
    std::uint16_t m_code = 0;
    std::int16_t m_outputCounts[2] = {0, 0};
    double m_inputVolts[2] = {0.0, 0.0};
    double m_lastOutputWrite = 0.0;
    int m_watchdogTrips = 0;
    int m_writesInError = 0;
    int m_nonZeroWritesInError = 0;
};

} // namespace riasmc::ec::sim
