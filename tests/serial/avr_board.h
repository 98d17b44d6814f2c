#pragma once
// AvrBoard: the project's own simavr harness. It runs the real AVR firmware
// (devices/serial/firmware, built by avr-g++ for the ATmega328P at 16 MHz) in simavr and
// wires the emulated board the way the rig is wired:
//
//   UART0  <-> the master side of a real pseudo-terminal (PseudoTerminal); the host opens
//              the slave path as its serial port (the real serial backend, QSerialPort), at
//              the line rate of 115 200 baud 8N1 (11 520 bytes/s each way, paced in board time)
//   ADC0   <-  a first-order plant (devices/common/first_order_plant.h) through the
//              potentiometer's scaling: y in [-5, 20] mm -> 0..5 V (AVcc = 5 V)
//   OC1A   ->  the plant input: u = OCR1A / 1999 x 0.4 A (PWM into the V/I converter)
//
// An Arduino Uno resets when its port opens (DTR) and its bootloader runs before the
// firmware: every open of the slave (seen with inotify IN_OPEN) resets the board, which is
// then held in reset for `bootDelayMs`; bytes the host sends meanwhile are lost, as they are
// to a bootloader that does not recognise them.
//
// Time: the board runs on its own clock (CPU cycles / 16 MHz, "board time", restarting at
// every reset), paced to follow CLOCK_MONOTONIC times clockRatio (a resonator that is off by
// that much): it never runs ahead of that;
// after a stall of the harness thread it catches up at most 50 ms (the rest is lost, as if
// the board had been slower). The harness thread asks for SCHED_FIFO (priority 50, as the
// serial simulator does) and runs with the normal policy when that is refused.
//
// Observations, for tests, in board time where the firmware's own timing matters (the
// watchdog), and in wall time for what the host sees (port opened, firmware started).
//
// Threading: start()/stop() from the owner thread; the accessors are thread-safe.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace serialtest {

struct AvrBoardOptions
{
    std::string firmware;     ///< the firmware ELF
    double bootDelayMs = 0.0; ///< held in reset this long after each open of the port
    double plantGain = 0.02;  ///< m/A (0.4 A -> 8 mm)
    double plantTau = 0.2;    ///< s
    /// Board seconds per wall second: 1.005 is a board whose 16 MHz resonator runs 0.5 %
    /// fast (an Uno's ceramic resonator is within +-0.5 %), 0.995 one 0.5 % slow.
    double clockRatio = 1.0;
};

class AvrBoard
{
public:
    /// Board constants (the firmware's calibration, devices/serial/firmware/main.cpp).
    static constexpr double kInputMin = -0.005, kInputMax = 0.020; // m at 0 V and 5 V
    static constexpr double kOutputMax = 0.4;                      // A at OCR1A = TOP
    static constexpr int kPwmTop = 1999;

    struct Event
    {
        enum class Kind
        {
            PortOpened,     ///< the host opened the port: the board resets
            PortClosed,     ///< the host closed it
            FirmwareStarted ///< out of reset: the firmware runs from its first instruction
        };
        Kind kind;
        double wall = 0.0; ///< s since start() (CLOCK_MONOTONIC)
        int boot = 0;      ///< boot number after the event
    };
    /// One change of OCR1A (the PWM compare value, i.e. the output the firmware applies).
    struct OutputChange
    {
        int boot = 0;
        double boardTime = 0.0; ///< s since that boot
        std::uint16_t ocr1a = 0;
        /// Board seconds since the last byte from the host entered the UART (or since the
        /// boot, when none has in this boot): the host silence the firmware saw.
        double hostSilence = 0.0;
    };

    explicit AvrBoard(AvrBoardOptions options);
    ~AvrBoard();
    AvrBoard(const AvrBoard &) = delete;
    AvrBoard &operator=(const AvrBoard &) = delete;

    /// Loads the firmware, opens the pty and starts the board. False with *error otherwise.
    bool start(std::string *error);
    void stop();
    std::string portPath() const { return m_portPath; }

    std::vector<Event> events() const;
    std::vector<OutputChange> outputChanges() const;
    std::uint16_t ocr1a() const { return m_ocr1a.load(); }
    /// The current the PWM commands, A.
    double appliedCurrent() const { return m_ocr1a.load() * kOutputMax / kPwmTop; }
    double plantOutput() const { return m_plantY.load(); }
    int boots() const { return m_boot.load(); }
    bool inReset() const { return m_inReset.load(); }
    /// Board time of the current boot, s.
    double boardTime() const { return m_boardTime.load(); }
    /// Board time at which the last byte from the host entered the UART (boot boardTime
    /// of lastHostByteBoot()); -1 before any.
    double lastHostByteTime() const;
    int lastHostByteBoot() const;
    std::uint64_t bytesFromHost() const { return m_bytesFromHost.load(); }
    std::uint64_t bytesToHost() const { return m_bytesToHost.load(); }
    std::uint64_t bytesLostInReset() const { return m_bytesLostInReset.load(); }
    /// Board seconds emulated per second the harness spent emulating them (not pacing):
    /// how many times faster than real time simavr runs the firmware on this machine.
    double speed() const;
    bool realtime() const { return m_realtime.load(); }

    struct Sim; // simavr's state, touched by the harness thread only

private:
    void run();

    AvrBoardOptions m_options;
    std::unique_ptr<Sim> m_sim;
    std::string m_portPath;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_realtime{false};
    std::atomic<bool> m_inReset{false};
    std::atomic<int> m_boot{0};
    std::atomic<std::uint16_t> m_ocr1a{0};
    std::atomic<double> m_plantY{0.0};
    std::atomic<double> m_boardTime{0.0};
    std::atomic<std::uint64_t> m_bytesFromHost{0}, m_bytesToHost{0}, m_bytesLostInReset{0};
    mutable std::mutex m_mutex; // guards what follows
    std::vector<Event> m_events;
    std::vector<OutputChange> m_outputs;
    double m_lastHostByteTime = -1.0;
    int m_lastHostByteBoot = 0;
    double m_wallRun = 0.0;  // s of wall time while running (not in reset)
    double m_boardRun = 0.0; // s of board time run in them
};

} // namespace serialtest
