#include "devices/serial/host/serial_device.h"

#include "devices/serial/host/serial_link.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace riasmc::dev {

using namespace riasmc::serial;

namespace {

// MEASUREMENT on the wire: 3 header + 15 payload + 2 CRC = 20 bytes, +1 COBS, +2 delimiters.
constexpr int kMeasurementWireBytes = 23;
constexpr int kBitsPerByte8N1 = 10;

std::string versionText(std::uint16_t v)
{
    return std::to_string(protocolMajor(v)) + "." + std::to_string(protocolMinor(v));
}

/// "" when device.baud carries device.rate_hz measurement frames, else why not.
std::string rateFitsBaud(const Settings &settings)
{
    const long long baud = std::get<long long>(settings.at("baud"));
    const long long rate = std::get<long long>(settings.at("rate_hz"));
    const long long needed = rate * kMeasurementWireBytes * kBitsPerByte8N1;
    if (needed <= baud)
        return {};
    return "device.rate_hz = " + std::to_string(rate) + " needs at least " +
           std::to_string(needed) + " baud (" + std::to_string(kMeasurementWireBytes) +
           "-byte measurement frames, 8N1), but device.baud = " + std::to_string(baud) +
           " carries at most " + std::to_string(baud / (kMeasurementWireBytes * kBitsPerByte8N1)) +
           " Hz: raise device.baud to " + std::to_string(needed) +
           " or more, or lower device.rate_hz";
}

std::string number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

} // namespace

SerialDevice::SerialDevice() : m_link(std::make_unique<SerialLink>())
{
    m_link->setNoticeSink([this](const char *text) { postNotice(text); });
}

SerialDevice::~SerialDevice()
{
    cleanup();
}

DeviceInfo SerialDevice::describe()
{
    DeviceInfo info;
    info.name = "serial";
    info.displayName = "Serial device (RIASMC serial protocol)";
    info.version = "1.0 (protocol " + versionText(kProtocolVersion) + ")";
    info.yRange = {0.0, 1.0};
    info.uRange = {0.0, 1.0};
    // The board samples on its own clock and streams: the control loop runs on its samples.
    info.clocksLoop = true;
    // Per row: the device's echo of the applied output and its status, then the link's
    // running counts of lost, late and corrupt frames (atomics: real-time safe to read).
    info.extraColumns = {"device_u", "device_status", "serial_lost", "serial_late",
                         "serial_errors"};

    using T = SettingSpec::Type;
    info.settings = {
        withCheck(makeSetting("port", "Serial port", T::String, std::string("/dev/ttyACM0"), "",
                              "device path, e.g. /dev/ttyACM0, /dev/ttyUSB0 or the PTY "
                              "riasmc-serial-sim prints"),
                  [](const SettingValue &v) {
                      return std::get<std::string>(v).empty()
                                 ? std::string("expected a serial port path such as /dev/ttyACM0")
                                 : std::string();
                  }),
        makeSetting("baud", "Baud rate", T::Int, 115200LL, "bit/s",
                    "line speed, 8N1, no flow control; must carry rate_hz measurements", 1200,
                    4000000, true),
        makeSetting("timeout_ms", "Reply timeout", T::Int, 500LL, "ms",
                    "how long configure and activate wait for the device's replies", 10, 10000,
                    true),
        makeSetting("boot_ms", "Boot time", T::Int, 2500LL, "ms",
                    "how long the device may take to start answering after the port opens (an "
                    "Arduino resets when its port opens and runs its bootloader first): HELLO "
                    "is repeated until then, plus timeout_ms",
                    0, 30000, true),
        makeSetting("watchdog_ms", "Watchdog period", T::Int, 100LL, "ms",
                    "the device goes safe after this long without a frame from the host; the "
                    "host reports an error after this long without a frame from the device",
                    10, 5000, true),
        makeSetting("rate_hz", "Sample rate", T::Int, 200LL, "Hz",
                    "device sample rate; one of the rates the device lists in its INFO", 1, 1000,
                    true),
    };
    info.checkCombination = rateFitsBaud;
    return info;
}

DeviceInfo SerialDevice::info() const
{
    DeviceInfo info = describe();
    if (!m_haveDeviceInfo)
        return info;
    const InfoMessage &d = m_deviceInfo;
    info.displayName = m_deviceName + " (serial, " + printableText(m_port) + ")";
    info.yUnit = m_yUnit;
    info.uUnit = m_uUnit;
    info.yRange = {d.inputMin, d.inputMax};
    info.uRange = {d.outputMin, d.outputMax};
    info.safeOutput = d.safeOutput;
    info.samplePeriods.clear();
    for (std::uint8_t i = 0; i < d.rateCount; ++i)
        if (d.rates[i] > 0)
            info.samplePeriods.push_back(1.0 / d.rates[i]);
    info.samplePeriod = 1.0 / m_rateHz;
    return info;
}

DeviceStats SerialDevice::stats() const
{
    DeviceStats s = m_link->counters().snapshot();
    s.staleCycles = m_staleShared.load(std::memory_order_relaxed);
    s.skippedSamples = m_link->skippedSamples();
    return s;
}

Result SerialDevice::doConfigure(const Settings &settings)
{
    m_port = std::get<std::string>(settings.at("port"));
    m_baud = static_cast<int>(std::get<long long>(settings.at("baud")));
    m_timeoutMs = static_cast<int>(std::get<long long>(settings.at("timeout_ms")));
    m_bootMs = static_cast<int>(std::get<long long>(settings.at("boot_ms")));
    m_watchdogMs = static_cast<int>(std::get<long long>(settings.at("watchdog_ms")));
    m_rateHz = static_cast<int>(std::get<long long>(settings.at("rate_hz")));
    m_haveDeviceInfo = false;
    m_faultReported = false;
    m_staleCycles = 0;
    m_staleShared = 0;
    setError("");

    if (m_port.empty())
        return Result::failure("device.port = \"\" is invalid: expected a serial port path such "
                               "as /dev/ttyACM0");
    if (Result r = m_link->open(m_port, m_baud); !r)
        return r;
    return handshake();
}

Result SerialDevice::handshake()
{
    using Clock = std::chrono::steady_clock;
    std::uint8_t payload[kMaxPayload];
    const std::size_t helloLength = packU16(kProtocolVersion, payload);
    // The device may still be booting (an Arduino resets when its port opens): HELLO is
    // repeated until it answers or boot_ms + timeout_ms have passed. Each HELLO resets the
    // device, so the INFO used is the answer to the newest HELLO when that comes within one
    // more slice (an older answer is followed by the reset of the newer HELLO).
    const auto start = Clock::now();
    const auto deadline = start + std::chrono::milliseconds(m_bootMs + m_timeoutMs);
    const int slice = std::clamp(m_timeoutMs / 3, 10, 250);
    SerialReply reply;
    bool gotInfo = false;
    int hellos = 0;
    std::uint16_t newest = 0;
    while (!gotInfo && Clock::now() < deadline) {
        newest = m_link->sendCommand(kMsgHello, payload, helloLength);
        ++hellos;
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        const int wait =
            static_cast<int>(std::max<long long>(1, std::min<long long>(slice, left.count())));
        gotInfo = m_link->waitReply([](const SerialReply &r) { return r.type == kMsgInfo; }, wait,
                                    &reply);
        if (m_link->fault() != SerialLink::kNoFault)
            return Result::failure(m_link->faultMessage());
    }
    if (gotInfo && reply.seq != newest) {
        SerialReply newer;
        if (m_link->waitReply(
                [newest](const SerialReply &r) { return r.type == kMsgInfo && r.seq == newest; },
                slice, &newer))
            reply = std::move(newer);
        if (m_link->fault() != SerialLink::kNoFault)
            return Result::failure(m_link->faultMessage());
    }
    if (!gotInfo) {
        const std::uint64_t bytes = m_link->bytesReceived();
        std::string came = bytes == 0
                               ? "received nothing (is the device connected, powered and running "
                                 "the RIASMC firmware?)"
                               : "received " + std::to_string(bytes) +
                                     " bytes but no INFO frame (" + m_link->decoderSummary() +
                                     "; wrong baud rate, or not a "
                                     "RIASMC device?)";
        return Result::failure(
            "no reply from the device on " + m_port + ": expected INFO (RIASMC serial protocol " +
            std::to_string(protocolMajor(kProtocolVersion)) + ".x) within " +
            std::to_string(m_bootMs + m_timeoutMs) + " ms after the port opened (device.boot_ms " +
            std::to_string(m_bootMs) + " + device.timeout_ms " + std::to_string(m_timeoutMs) +
            "; HELLO sent " + std::to_string(hellos) + " times) at " + std::to_string(m_baud) +
            " baud; " + came);
    }
    InfoMessage info;
    if (!unpackInfo(reply.payload.data(), reply.payload.size(), &info))
        return Result::failure("the device on " + m_port + " sent a malformed INFO (" +
                               std::to_string(reply.payload.size()) + " bytes)");
    // Device-supplied text goes to files and terminals: control characters escaped.
    const std::string name = printableText(info.name);
    if (protocolMajor(info.protocolVersion) != protocolMajor(kProtocolVersion)) {
        return Result::failure("the device on " + m_port + " speaks RIASMC serial protocol " +
                               versionText(info.protocolVersion) + "; this host expects " +
                               std::to_string(protocolMajor(kProtocolVersion)) + ".x (" +
                               versionText(kProtocolVersion) + ")");
    }
    const bool finite = std::isfinite(info.inputMin) && std::isfinite(info.inputMax) &&
                        std::isfinite(info.outputMin) && std::isfinite(info.outputMax) &&
                        std::isfinite(info.safeOutput);
    if (!finite || !(info.inputMin < info.inputMax) || !(info.outputMin < info.outputMax) ||
        info.safeOutput < info.outputMin || info.safeOutput > info.outputMax) {
        return Result::failure("the device on " + m_port + " announced invalid ranges: input [" +
                               number(info.inputMin) + ", " + number(info.inputMax) +
                               "], output [" + number(info.outputMin) + ", " +
                               number(info.outputMax) + "], safe output " +
                               number(info.safeOutput) +
                               " (expected min < max and the safe output inside the output range)");
    }
    if (info.rateCount > 0) {
        bool supported = false;
        std::string list;
        for (std::uint8_t i = 0; i < info.rateCount; ++i) {
            supported = supported || info.rates[i] == m_rateHz;
            list += (i ? ", " : "") + std::to_string(info.rates[i]);
        }
        if (!supported)
            return Result::failure("device.rate_hz = " + std::to_string(m_rateHz) +
                                   " is not supported by the device '" + name + "' on " + m_port +
                                   ": expected one of " + list + " Hz");
    }
    if (m_watchdogMs < info.minWatchdogMs || m_watchdogMs > info.maxWatchdogMs)
        return Result::failure("device.watchdog_ms = " + std::to_string(m_watchdogMs) +
                               " is not supported by the device '" + name + "' on " + m_port +
                               ": expected " + std::to_string(info.minWatchdogMs) + ".." +
                               std::to_string(info.maxWatchdogMs) + " ms");

    std::uint8_t p[kMaxPayload];
    if (Result r = command(kMsgSetWatchdog, p, packU16(static_cast<std::uint16_t>(m_watchdogMs), p),
                           "SET_WATCHDOG");
        !r)
        return r;
    if (Result r =
            command(kMsgSetRate, p, packU16(static_cast<std::uint16_t>(m_rateHz), p), "SET_RATE");
        !r)
        return r;
    m_deviceInfo = info;
    m_deviceName = name;
    m_yUnit = printableText(info.inputUnit);
    m_uUnit = printableText(info.outputUnit);
    m_haveDeviceInfo = true;
    m_link->setOutputRange(info.outputMin, info.outputMax);
    m_link->setMonitoring(m_watchdogMs, m_rateHz);
    return Result::success();
}

Result SerialDevice::command(std::uint8_t type, const std::uint8_t *payload, std::size_t length,
                             const char *what)
{
    // Commands are idempotent: on line noise the command (or its ACK) is lost, so it is sent
    // again, up to three times within timeout_ms.
    constexpr int kAttempts = 3;
    const int slice = std::max(5, m_timeoutMs / kAttempts);
    SerialReply reply;
    bool got = false;
    for (int attempt = 0; attempt < kAttempts && !got; ++attempt) {
        const std::uint16_t seq = m_link->sendCommand(type, payload, length);
        got = m_link->waitReply(
            [seq](const SerialReply &r) {
                return r.seq == seq && (r.type == kMsgAck || r.type == kMsgError);
            },
            slice, &reply);
        if (m_link->fault() != SerialLink::kNoFault)
            return Result::failure(m_link->faultMessage());
    }
    if (!got)
        return Result::failure(std::string("no reply to ") + what + " from the device on " +
                               m_port + " within " + std::to_string(m_timeoutMs) +
                               " ms (device.timeout_ms; sent " + std::to_string(kAttempts) +
                               " times)");
    if (reply.type == kMsgError) {
        ErrorMessage error;
        unpackError(reply.payload.data(), reply.payload.size(), &error);
        return Result::failure(std::string("the device on ") + m_port + " refused " + what + ": " +
                               printableText(error.text) + " (error code " +
                               std::to_string(error.code) + ")");
    }
    std::uint8_t acked = 0;
    if (!unpackAck(reply.payload.data(), reply.payload.size(), &acked) || acked != type)
        return Result::failure(
            std::string("the device on ") + m_port + " answered " + what + " with an ACK of " +
            (reply.payload.empty()
                 ? std::string("no type")
                 : std::string(messageTypeName(acked)) + " (type " + std::to_string(acked) + ")") +
            " (protocol violation: refused)");
    return Result::success();
}

Result SerialDevice::doActivate()
{
    if (m_link->fault() != SerialLink::kNoFault)
        return Result::failure(m_link->faultMessage());
    m_link->clearReplies();
    if (Result r = command(kMsgArm, nullptr, 0, "ARM"); !r)
        return r;
    m_link->setExpectArmed(true);
    // The loop starts with the newest measurement: those that came before the run are not
    // skipped samples.
    m_link->restartSamples();
    return Result::success();
}

Result SerialDevice::doDeactivate()
{
    m_link->setExpectArmed(false);
    if (!m_link->isOpen() || m_link->fault() != SerialLink::kNoFault)
        return Result::success(); // nothing to talk to; the device's watchdog goes safe
    return command(kMsgDisarm, nullptr, 0, "DISARM");
}

void SerialDevice::doCleanup()
{
    m_link->setExpectArmed(false);
    m_link->close();
}

IoStatus SerialDevice::reportFault()
{
    if (!m_faultReported) {
        setError(m_link->faultText()); // a fixed buffer: no allocation
        m_faultReported = true;
    }
    return IoStatus::Error;
}

IoStatus SerialDevice::doRead(double /*t*/, Measurement &out)
{
    if (m_link->fault() != SerialLink::kNoFault)
        return reportFault();
    SerialSample s;
    const bool fresh = m_link->takeSample(s);
    out.y = s.value;
    out.deviceTime = s.deviceTime;
    out.nExtra = 5;
    out.extra[0] = s.appliedOutput;
    out.extra[1] = static_cast<double>(s.status);
    const DeviceCounters &c = m_link->counters();
    out.extra[2] = static_cast<double>(DeviceCounters::value(c.lostFrames));
    out.extra[3] = static_cast<double>(DeviceCounters::value(c.lateFrames));
    out.extra[4] = static_cast<double>(DeviceCounters::value(c.errorFrames));
    if (!fresh) {
        m_staleShared.store(++m_staleCycles, std::memory_order_relaxed);
        return IoStatus::Stale;
    }
    return IoStatus::Ok;
}

bool SerialDevice::doWaitMeasurement(std::int64_t untilNs, std::int64_t *arrivalNs)
{
    return m_link->waitSample(untilNs, arrivalNs);
}

IoStatus SerialDevice::doWrite(double /*t*/, double u)
{
    if (m_link->fault() != SerialLink::kNoFault)
        return reportFault();
    m_link->sendOutput(std::isfinite(u) ? u : m_deviceInfo.safeOutput);
    return IoStatus::Ok;
}

void SerialDevice::doSafeOutput()
{
    if (m_link->isOpen())
        m_link->requestSafeOutput();
}

} // namespace riasmc::dev
