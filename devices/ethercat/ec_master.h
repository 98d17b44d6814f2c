#pragma once
// A small EtherCAT master for a segment of simple terminals with fixed process data
// (EK1100 coupler + EL4102 analog outputs + EL3102 analog inputs), after SOEM's start-up:
//
//  scan():         BWR 0x0103 = 0; BWR 0x0120 = INIT|ACK (twice); BRD 0x0000 -> WKC = slave
//                  count; defaults by BWR (0x0101, event mask 0x0200 = 4, clear error
//                  counters, FMMU 0-2, SM 0-3, EEPROM to master); per slave APWR 0x0010 =
//                  0x1000 + position; SII identity (0x08..0x0F), mailbox words 0x18..0x1C,
//                  categories 10 (strings), 41 (SM), 50/51 (PDOs), read through the EEPROM
//                  registers 0x0502/0x0504/0x0508.
//  checkConfiguration(): the expected product codes, position by position, against the scan.
//  configureMailboxes(): SM0/SM1 from SII words 0x18..0x1B, then INIT -> PREOP.
//  mapProcessData(): SM2/SM3 sizes from the PDO categories; per slave one FMMU per direction
//                  in use, numbered from 0 (outputs first): write FMMUs map the outputs from
//                  logical 0, read FMMUs the inputs after all outputs; PREOP -> SAFEOP.
//  goOperational(): cyclic exchanges while requesting OP, until every slave reports OP.
//  exchange():     one cyclic frame: LRW over the whole image + BRD 0x0130 (the ORed AL status
//                  of all slaves). Expected WKC of the LRW = 2 x (slaves with outputs) +
//                  (slaves with inputs); of the BRD = slave count.
//  stop():         SAFEOP, then INIT.
//
// State transitions are checked through AL status 0x0130 (bit 4 = error) and the AL status
// code 0x0134; a refused transition returns a message naming the slave, its state and code.
//
// Threading: one thread at a time. Everything but exchange(), outputs() and inputs() is
// non-real-time (allocates, blocks for bounded timeouts). exchange() does not allocate and
// blocks at most the frame timeout: the device's I/O thread calls it every cycle.

#include "devices/device.h"
#include "devices/ethercat/ec_coe.h"
#include "devices/ethercat/ec_frame.h"
#include "devices/ethercat/ec_slave.h"
#include "devices/ethercat/ec_transport.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace riasmc::ec {

struct EcCycleResult
{
    enum class Status
    {
        Ok,
        Lost,
        WkcMismatch,
        Corrupt,
        SendFailed
    };
    Status status = Status::Lost;
    std::uint16_t wkc = 0; ///< WKC of the LRW
    std::uint16_t expectedWkc = 0;
    std::uint8_t alStatusOr = 0; ///< ORed AL status of all slaves (valid when alValid)
    bool alValid = false;        ///< the BRD 0x0130 was answered by every slave
    int lateReplies = 0;         ///< stale replies skipped while waiting for this one
    bool ok() const { return status == Status::Ok; }
};
const char *toString(EcCycleResult::Status status);

class EcMaster
{
public:
    explicit EcMaster(EcTransport &transport);

    /// Reply timeout of one frame in microseconds (SOEM: 2000). Non-real-time.
    void setFrameTimeoutUs(long us) { m_frameTimeoutUs = us; }
    /// How long an SII (EEPROM) access may stay busy (SOEM: 20 ms).
    void setEepromTimeoutMs(int ms) { m_eepromTimeoutMs = ms; }
    long frameTimeoutUs() const { return m_frameTimeoutUs; }
    /// Timeout of one state transition (SOEM: 4 x 2 s for SAFEOP). Non-real-time.
    void setStateTimeoutMs(int ms) { m_stateTimeoutMs = ms; }
    /// SM watchdog time written to every slave by mapProcessData() (0x0400 divider = 2498,
    /// i.e. 100 us ticks at 25 MHz; 0x0420 = ms x 10). 0 keeps the terminals' default
    /// (100 ms). Valid: 0..6553 ms. Non-real-time.
    void setSmWatchdogMs(int ms) { m_smWatchdogMs = ms; }

    dev::Result scan();
    const std::vector<EcSlave> &slaves() const { return m_slaves; }
    /// Refuses a missing, extra or different terminal with a message listing what was found
    /// against what was expected.
    dev::Result checkConfiguration(const std::vector<std::uint32_t> &expectedProducts) const;
    dev::Result configureMailboxes();
    /// In PREOP, for every slave with CoE: 0x1018 against the SII (a mismatch is refused),
    /// the names 0x1008-0x100A, and the PDO assignment 0x1C12/0x1C13 with the mapping
    /// objects, which replace the SII's PDO entries. Slaves without CoE keep the SII's.
    dev::Result readCoeConfiguration();
    /// CoE 0x1008 (device name), 0x1009 (hardware) and 0x100A (firmware) into the slave's
    /// coeName/coeHardware/coeSoftware; a missing one stays empty.
    void readCoeNames(EcSlave &slave);
    /// Replaces the slave at slave.position (e.g. with entries read over CoE).
    void replaceSlave(const EcSlave &slave)
    {
        m_slaves.at(static_cast<std::size_t>(slave.position - 1)) = slave;
    }
    /// The CoE client (SDOs, emergencies) over this master.
    EcCoe &coe() { return m_coe; }
    dev::Result mapProcessData();
    /// The process image's layout without touching the slaves: each slave's output and
    /// input offsets, outputSize(), inputSize() (outputs from logical 0, inputs after them,
    /// as mapProcessData() programs the FMMUs). Returns the LRW's expected WKC.
    int layOut();
    /// BWR 0x0120 = state, then poll until all slaves are in it or one reports an error.
    /// cyclic: keep exchanging process data while waiting (needed for OP).
    dev::Result requestState(std::uint8_t state, bool cyclic = false);
    dev::Result goOperational() { return requestState(kStateOp, true); }
    /// SAFEOP then INIT; outputs are zeroed first. Non-real-time.
    dev::Result stop();

    /// Per-slave AL status and code into slaves(); false when a slave did not answer.
    bool readAlStatus();
    /// Writes state|ACK to AL control of every slave whose error bit is set.
    bool acknowledgeErrors();
    /// BWR 0x0120 = state without waiting. False when not every slave received it.
    bool requestStateNoWait(std::uint8_t state);
    /// "EK1100 at position 1 (...): OP; EL4102 ...: SAFEOP+ERR, code 0x001B (...)".
    std::string describeStates() const;

    /// Process image (valid after mapProcessData()). outputs() is sent by exchange(),
    /// inputs() holds the last valid reply. Real-time safe.
    std::uint8_t *outputs() { return m_outputs.data(); }
    const std::uint8_t *inputs() const { return m_inputs.data(); }
    int outputSize() const { return m_outputSize; }
    int inputSize() const { return m_inputSize; }
    int expectedWkc() const { return m_expectedWkc; }

    /// One cyclic frame (see above). Real-time safe: no allocation, bounded wait.
    /// extra: one more datagram in the same frame (its data and wkc are set from the reply).
    EcCycleResult exchange(EcExtraDatagram *extra = nullptr);

    /// One acyclic datagram with retries on lost frames; data is sent (zeros instead for a
    /// read command: APRD, FPRD, BRD, LRD) and replaced by the reply. Returns the WKC, or -1 when
    /// no reply came. Non-real-time.
    int command(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data, std::uint16_t length);
    /// The same, sent once (a write that must not reach the slave twice, such as a mailbox:
    /// a resend after a late reply would deliver the request again). -1: no reply.
    int commandOnce(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data, std::uint16_t length,
                    long timeoutUs);

    /// The last kSilentAfterFrames frames went unanswered: the segment is gone (a frozen or
    /// killed simulator, a pulled cable). A command then tries once; any reply ends it.
    bool silent() const { return m_unanswered >= kSilentAfterFrames; }
    static constexpr int kSilentAfterFrames = 8;
    std::uint64_t framesSent() const { return m_framesSent; }
    std::uint64_t framesReceived() const { return m_framesReceived; }

private:
    /// Sends m_frame and waits for the reply whose first datagram has the same idx.
    /// Returns the number of datagram views, 0 on timeout, -1 on a send or parse error.
    int transact(long timeoutUs, int *lateReplies);
    int datagram(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data, std::uint16_t length,
                 int tries, long timeoutUs);
    bool readSiiChunk(std::uint16_t station, std::uint16_t word, std::uint8_t *out, int *bytes);
    bool readSii(std::uint16_t station, std::vector<std::uint16_t> &words, std::string *error);
    void parseSii(EcSlave &slave, const std::vector<std::uint16_t> &words);
    std::string describeProducts(const std::vector<std::uint32_t> &products) const;

    EcTransport &m_transport;
    EcCoe m_coe{*this};
    std::vector<EcSlave> m_slaves;
    EcFrame m_frame;
    std::array<std::uint8_t, kMaxPayload> m_rxBuffer{};
    std::array<EcDatagramView, EcFrame::kMaxDatagrams> m_views{};
    std::uint8_t m_idx = 0;
    long m_frameTimeoutUs = 2000;
    int m_unanswered = 0; ///< frames in a row without their reply (transact)
    int m_stateTimeoutMs = 2000;
    int m_eepromTimeoutMs = 20;
    int m_smWatchdogMs = 0;
    std::vector<std::uint8_t> m_outputs;
    std::vector<std::uint8_t> m_inputs;
    int m_outputSize = 0;
    int m_inputSize = 0;
    int m_expectedWkc = 0;
    bool m_mapped = false;
    std::uint64_t m_framesSent = 0;
    std::uint64_t m_framesReceived = 0;
};

} // namespace riasmc::ec
