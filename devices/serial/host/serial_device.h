#pragma once
// SerialDevice: the "serial" backend. A riasmc::dev::Device that talks the RIASMC serial
// protocol (docs/serial-protocol.md) to a microcontroller board or to riasmc-serial-sim over
// QSerialPort, from its own I/O thread (SerialLink).
//
// Settings (validated by Device::validateSettings before doConfigure):
//   port        string  serial port path (e.g. /dev/ttyACM0, or the PTY riasmc-serial-sim prints)
//   baud        int     1200..4000000 (default 115200); the rate must fit in it
//   timeout_ms  int     10..10000 (default 500): how long configure/activate wait for replies
//   boot_ms     int     0..30000 (default 2500): how long the device may take to boot after the
//                       port opens (an Arduino resets then); HELLO is repeated until
//                       boot_ms + timeout_ms
//   watchdog_ms int     10..5000 (default 100): the device applies its safe output after this
//                       long without a frame from the host; the host raises Error after this
//                       long without a valid frame from the device
//   rate_hz     int     1..1000 (default 200): device sample rate, one of the rates INFO lists
//
// Lifecycle: configure() opens the port, sends HELLO, checks INFO (protocol major version,
// rate, watchdog range), sends SET_WATCHDOG and SET_RATE and waits for their ACKs; the
// device then streams measurements (read() works while Inactive). activate() sends ARM;
// deactivate() sends the safe output and DISARM. After a fault (hang-up, silence, device
// watchdog), read() and write() return IoStatus::Error and lastError() says what happened;
// a new configure() (possibly with another port) reconnects without restarting the process.
//
// Clock: the device samples on its own clock (info().clocksLoop): a paced control loop waits
// for each measurement (waitMeasurement) and runs one cycle per sample; read() hands the
// measurements over in order. stats().clockRatio is the device clock over the host's.
//
// Measurement: y = the device's value (INFO input unit); deviceTime = device clock in seconds
// since the first sample; extra = {device_u: output the device applies, device_status:
// MEASUREMENT status bits}.
//
// Threading: as riasmc::dev::Device. read()/write()/stats() are real-time safe: they touch
// only lock-free slots and atomics; write() costs one eventfd write(2) to wake the I/O thread.

#include "devices/device.h"
#include "devices/serial/codec/messages.h"

#include <memory>
#include <string>

namespace riasmc::dev {

class SerialLink;

class SerialDevice final : public Device
{
public:
    SerialDevice();
    ~SerialDevice() override;

    /// The backend's static description (before any device answered).
    static DeviceInfo describe();
    /// describe(), refined by the device's INFO (name, units, ranges, rates) once configured.
    DeviceInfo info() const override;
    /// Real-time safe.
    DeviceStats stats() const override;
    /// The device's INFO from the last successful configure() (non-real-time; raw texts:
    /// info() has them sanitised).
    const serial::InfoMessage &deviceInfo() const { return m_deviceInfo; }

protected:
    Result doConfigure(const Settings &settings) override;
    Result doActivate() override;
    Result doDeactivate() override;
    void doCleanup() override;
    IoStatus doRead(double t, Measurement &out) override;
    IoStatus doWrite(double t, double u) override;
    bool doWaitMeasurement(std::int64_t untilNs, std::int64_t *arrivalNs) override;
    void doSafeOutput() override;

private:
    Result handshake();
    Result command(std::uint8_t type, const std::uint8_t *payload, std::size_t length,
                   const char *what);
    IoStatus reportFault();

    std::unique_ptr<SerialLink> m_link;
    serial::InfoMessage m_deviceInfo;
    bool m_haveDeviceInfo = false;
    std::string m_deviceName, m_yUnit, m_uUnit; ///< INFO's texts, sanitised
    std::string m_port;
    int m_baud = 115200;
    int m_timeoutMs = 500;
    int m_bootMs = 2500;
    int m_watchdogMs = 100;
    int m_rateHz = 200;
    bool m_faultReported = false;    // control thread
    std::uint64_t m_staleCycles = 0; // control thread
    std::atomic<std::uint64_t> m_staleShared{0};
};

} // namespace riasmc::dev
