#pragma once
// The EtherCAT backend as a riasmc::dev::Device: a small master (EcMaster) on the UDP or the
// raw transport, an I/O thread doing the cyclic exchange, and the process-image mapping
// (EcProcessMapping: u in A -> EL4102 counts; EL3102 counts -> y in m).
//
// Lifecycle:
//  configure(): open the transport, scan, check the terminals against the expected list
//               (setting "terminals"), mailboxes, PREOP, map SM2/SM3 + FMMUs, SAFEOP; one
//               process-data round trip gives the first measurement. Outputs are not live.
//  activate():  OP (exchanging process data while waiting), then the I/O thread starts
//               cycling at cycle_period with absolute deadlines (clock_nanosleep).
//  deactivate(): outputs 0 on the wire, the I/O thread stops, the segment goes to SAFEOP.
//  cleanup():   INIT, transport closed.
//
// Every cycle the I/O thread sends one frame (LRW over the image + BRD 0x0130) and checks its
// reply: a lost frame, a WKC other than expected (2 x outputs + inputs = 3) or a malformed
// reply is an invalid cycle. After lost_frame_limit consecutive invalid cycles the device
// watchdog trips: read() returns IoStatus::Error and lastError() says what happened.
// Supervision: when the ORed AL status shows an error or a state other than OP, the outputs
// are driven to 0, the fault is counted and recorded (lastFault(), extra column
// ec_slave_faults) and recovery runs: acknowledge (state|0x10), re-request OP; while the
// fault lasts read() returns IoStatus::Stale (the actuation is not applied). If the segment
// is not back in OP within recovery_timeout, read() returns IoStatus::Error.
//
// Threading (see devices/device.h): configure/activate/deactivate/cleanup/info/lastFault are
// non-real-time. read()/write()/stats() are real-time safe: they exchange the newest values
// with the I/O thread through atomics and a wait-free latest-value slot (the measurement;
// devices/latest_value.h, as the serial backend), never block, never retry and never
// allocate. While a slave fault is being recovered write() returns IoStatus::Held (the
// outputs are 0 on the wire, and the run records 0); the fault and its recovery are posted
// as notices for the run's event log.
//
// CoE emergencies while cycling: the I/O thread reads one CoE slave's SM1 status every
// kEmergencyPollS (round robin) and, when it shows a mail, the mail, each with a datagram
// carried in the cycle's own frame (EcMailboxPoll): no extra frame, no extra wait. Each
// emergency is posted as a notice ("... CoE emergency 0x5530, error register 0x81, data ...").

#include "devices/device.h"
#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_process_mapping.h"
#include "devices/ethercat/ec_transport.h"
#include "devices/latest_value.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace riasmc::ec {

/// One start-up SDO (setting device.sdo): "SLAVE INDEX:SUB TYPE VALUE", SLAVE a position or
/// the first EL4102 / EL3102, TYPE bool, u8, u16, u32, i8, i16 or i32.
struct StartupSdo
{
    int position = 0;     ///< 1-based, 0: by name
    std::string terminal; ///< "EL3102" when given by name
    std::uint16_t index = 0;
    std::uint8_t subIndex = 0;
    int bytes = 1;
    bool isSigned = false;
    long long value = 0;
    std::string text; ///< as given
};
/// Parses device.sdo (entries separated by ';'); the message names the entry and what is valid.
dev::Result parseStartupSdos(const std::string &text, std::vector<StartupSdo> *out);

/// Counters beyond DeviceStats (atomically readable from any thread).
struct EthercatStats
{
    std::uint64_t cycles = 0;
    std::uint64_t wkcErrors = 0;
    std::uint64_t slaveFaults = 0; ///< times the segment left OP or raised an error
    std::uint64_t recoveries = 0;  ///< times it came back to OP
    std::uint64_t maxConsecutiveInvalid = 0;
    std::uint64_t overruns = 0;    ///< I/O cycles that ended after their deadline
    std::uint64_t emergencies = 0; ///< CoE emergencies received while cycling
    double maxRoundTripUs = 0.0;   ///< longest answered cyclic exchange
    bool watchdogTripped = false;
    bool faultActive = false;
};

class EthercatDevice : public dev::Device
{
public:
    EthercatDevice();
    ~EthercatDevice() override;

    /// Description and settings schema. Non-real-time.
    dev::DeviceInfo info() const override;
    /// Real-time safe.
    dev::DeviceStats stats() const override;
    /// Real-time safe.
    EthercatStats ethercatStats() const;
    /// Text of the last slave fault and recovery ("" if none). Non-real-time.
    std::string lastFault() const;
    std::string lastNotice() const override { return lastFault(); }
    /// The master's view of the slaves after configure() (non-real-time, not while cycling).
    const EcMaster *master() const { return m_master.get(); }

    static dev::DeviceInfo describe();
    /// How often one CoE slave's mailbox status is read while cycling, seconds.
    static constexpr double kEmergencyPollS = 0.01;

protected:
    dev::Result doConfigure(const dev::Settings &settings) override;
    dev::Result doActivate() override;
    dev::Result doDeactivate() override;
    void doCleanup() override;
    dev::IoStatus doRead(double t, dev::Measurement &out) override;
    dev::IoStatus doWrite(double t, double u) override;
    void doSafeOutput() override;

private:
    enum class RecoveryPhase
    {
        Acknowledge,
        RequestOp,
        WaitOp
    };

    void ioLoop();
    void publish(double y, double deviceTime, int wkc, int al);
    void superviseAndRecover(const EcCycleResult &r, double now);
    void trip(const std::string &message);
    void stopIoThread();
    void setFault(const std::string &text);
    /// Writes device.sdo in PREOP and reads each back; a refusal or another value read back
    /// is refused naming the entry, the message starting "device.sdo entry N": the CLI
    /// treats that as a configuration error (exit 2).
    dev::Result writeStartupSdos();
    /// CoE emergencies received so far become the device's notice (the run's event log).
    void postEmergencies();

    // Settings
    std::string m_transportKind = "udp";
    std::string m_host = "127.0.0.1";
    int m_port = 34980;
    std::string m_interface;
    double m_period = 0.005;
    long m_frameTimeoutUs = 0;
    /// Reply timeout of start-up and shutdown (acyclic) frames: SOEM's 2 ms on a wire; 10 ms
    /// over UDP, where the segment is a program the OS may not schedule for milliseconds.
    long acyclicTimeoutUs() const
    {
        return std::max(m_frameTimeoutUs, m_transportKind == "raw" ? 2000L : 10000L);
    }
    int m_lostFrameLimit = 10;
    /// The terminals' SM watchdog (device.sm_watchdog_ms, 0: their 100 ms). No reply for
    /// longer than this: they have put their outputs to 0 and wait in SAFEOP+ERR, so the
    /// I/O thread writes 0 too until a reply shows the segment's state (m_silentHold).
    double m_smWatchdogS = 0.1;
    double m_recoveryTimeout = 2.0;
    int m_ioPriority = 0;
    std::vector<std::uint32_t> m_expected;
    std::vector<StartupSdo> m_startupSdos;
    EcProcessMapping m_mapping;

    std::unique_ptr<EcTransport> m_transport;
    std::unique_ptr<EcMaster> m_master;
    int m_outOffset = 0; ///< EL4102 outputs in the output image
    int m_inOffset = 0;  ///< EL3102 inputs in the input image

    std::thread m_io;
    std::atomic<bool> m_stopIo{false};
    std::atomic<double> m_command{0.0};
    std::atomic<bool> m_failed{false};
    std::atomic<bool> m_faultActive{false};
    std::atomic<bool> m_silentHold{false}; ///< no reply for over m_smWatchdogS: 0 on the wire
    double m_epoch = 0.0;

    // Newest measurement: I/O thread (or the owner at start-up) -> control thread.
    struct Published
    {
        double y = 0.0;
        double deviceTime = 0.0;
        double mono = -1.0; ///< monotonic time of the reply; < 0: none yet
        int wkc = 0;
        int al = 0;
    };
    dev::LatestValue<Published> m_latest;
    Published m_lastRead; ///< control thread: the newest value taken

    // Counters.
    mutable dev::DeviceCounters m_counters; ///< (read(), const, counts the stale cycles)
    std::atomic<std::uint64_t> m_cycles{0};
    std::atomic<std::uint64_t> m_wkcErrors{0};
    std::atomic<std::uint64_t> m_slaveFaults{0};
    std::atomic<std::uint64_t> m_recoveries{0};
    std::atomic<std::uint64_t> m_maxInvalid{0};
    std::atomic<std::uint64_t> m_overruns{0};
    std::atomic<std::uint64_t> m_emergencies{0};
    EcMailboxPoll m_mailboxPoll; ///< I/O thread only (prepared by activate())
    std::atomic<double> m_maxRoundTripUs{0.0};

    // I/O-thread-only recovery state.
    RecoveryPhase m_phase = RecoveryPhase::Acknowledge;
    double m_faultStart = 0.0;
    double m_phaseStart = 0.0;
    int m_consecutiveInvalid = 0;

    mutable std::mutex m_faultMutex; ///< guards m_lastFault (never taken on the control thread)
    std::string m_lastFault;
};

} // namespace riasmc::ec
