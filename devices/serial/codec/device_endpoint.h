#pragma once
// The device side of the RIASMC serial protocol: the state machine shared by the AVR
// firmware and the pseudo-terminal simulator (docs/serial-protocol.md, "Device behaviour").
//
//  - Silent until the first HELLO; every HELLO resets the device (disarmed, safe output,
//    default rate and watchdog) and is answered by INFO (preceded by an ERROR if the host's
//    major version differs). After the first HELLO the device streams one MEASUREMENT per
//    sample period, armed or not.
//  - ARM makes outputs live: SET_OUTPUT values are clamped to the output range and applied,
//    provided their sequence number is newer (RFC 1982) than the last applied one; stale or
//    duplicate ones are ignored. Until the first SET_OUTPUT after ARM the safe output stays.
//  - DISARM applies the safe output. SET_WATCHDOG and SET_RATE are checked against INFO's
//    ranges and acknowledged (ACK) or refused (ERROR kErrOutOfRange, naming value and range).
//  - Watchdog: while armed, if no valid frame at all arrives for the watchdog period, the
//    device applies its safe output by itself, disarms, latches kStatusWatchdogTripped and
//    sends ERROR kErrWatchdogTripped. Only a new ARM resumes outputs.
//
// Times are the device clock in microseconds, a free-running u32 (wrap-safe arithmetic).
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: not thread-safe; one thread (or the firmware main loop) calls every method.
// No allocation; receive() is O(bytes), sample() and poll() are O(1).

#include <stddef.h>
#include <stdint.h>

#include "device_hardware.h"
#include "frame_decoder.h"
#include "messages.h"

namespace riasmc {
namespace serial {

class DeviceEndpoint
{
public:
    /// `info` is what the device announces (copied); `hardware` must outlive the endpoint.
    DeviceEndpoint(const InfoMessage &info, DeviceHardware &hardware);

    /// Bytes from the host.
    void receive(const uint8_t *data, size_t length, uint32_t nowUs);
    /// The watchdog; call at least once per millisecond or so.
    void poll(uint32_t nowUs);
    /// One sample: reads the input and sends MEASUREMENT (if streaming). Call once per
    /// samplePeriodUs(); the caller then advances its plant or waits for the next period.
    void sample(uint32_t nowUs);

    uint32_t samplePeriodUs() const { return 1000000UL / m_rateHz; }
    uint16_t rateHz() const { return m_rateHz; }
    uint16_t watchdogMs() const { return m_watchdogMs; }
    bool streaming() const { return m_streaming; }
    bool armed() const { return m_armed; }
    bool watchdogTripped() const { return m_tripped; }
    float appliedOutput() const { return m_output; }
    uint16_t lastOutputSeq() const { return m_lastOutputSeq; }
    const InfoMessage &info() const { return m_info; }
    const DecoderCounters &counters() const { return m_decoder.counters(); }
    /// Sends an ERROR frame of the device's own (a simulator's fault injection).
    void reportError(uint8_t code, const char *text) { sendError(code, 0, text); }

private:
    void handleFrame(const Frame &frame, uint32_t nowUs);
    void applySafe();
    void send(uint8_t type, uint16_t seq, const uint8_t *payload, size_t length);
    void sendAck(uint8_t type, uint16_t seq);
    void sendError(uint8_t code, uint16_t seq, const char *text);

    InfoMessage m_info;
    DeviceHardware &m_hw;
    FrameDecoder m_decoder;
    uint16_t m_rateHz;
    uint16_t m_watchdogMs;
    uint32_t m_lastRxUs = 0;
    uint16_t m_measurementSeq = 0;
    uint16_t m_lastOutputSeq = 0;
    float m_output;
    bool m_haveOutputSeq = false;
    bool m_streaming = false;
    bool m_armed = false;
    bool m_tripped = false;
    bool m_clamped = false;
    bool m_rxErrors = false;
    bool m_notArmedReported = false;
};

} // namespace serial
} // namespace riasmc
