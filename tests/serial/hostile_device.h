#pragma once
// A hostile serial device for tests: speaks the framing and the messages of the RIASMC serial
// protocol on a REAL pseudo-terminal, but sends whatever the test scripts: non-finite or
// out-of-range measurements, control characters in its INFO name and ERROR texts, sequence
// jumps, ACKs of the wrong type. It is independent of DeviceEndpoint (the firmware's code), so
// that it can break every rule the firmware keeps.
//
// Threading: configure the public members before start(); then they are read by the device
// thread only. Counters are atomics.

#include "devices/serial/codec/frame_decoder.h"
#include "devices/serial/codec/frame_encoder.h"
#include "devices/serial/codec/messages.h"
#include "devices/serial/sim/pseudo_terminal.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <poll.h>
#include <string>
#include <thread>
#include <time.h>
#include <unistd.h>

namespace serialtest {

class HostileDevice
{
public:
    riasmc::serial::InfoMessage info = defaultInfo();
    int rateHz = 200;
    /// The value of the measurement n samples after ARM (n = 0 while not armed).
    std::function<float(std::uint32_t n)> value = [](std::uint32_t) { return 0.001f; };
    /// The sequence number of measurement n (default n + 1).
    std::function<std::uint16_t(std::uint32_t n)> seq = [](std::uint32_t n) {
        return static_cast<std::uint16_t>(n + 1);
    };
    /// The ackedType put in the ACK of each command type (default: the command's own type).
    std::function<std::uint8_t(std::uint8_t type)> ackedType = [](std::uint8_t t) { return t; };
    /// Commands of this type (e.g. kMsgArm) are answered ERROR (code 2) with refuseText.
    std::uint8_t refuseType = 0;
    std::string refuseText;

    static riasmc::serial::InfoMessage defaultInfo()
    {
        riasmc::serial::InfoMessage i;
        i.inputMin = 0.0f;
        i.inputMax = 1.0f;
        i.outputMin = 0.0f;
        i.outputMax = 1.0f;
        i.safeOutput = 0.0f;
        i.rateCount = 1;
        i.rates[0] = 200;
        std::snprintf(i.name, sizeof i.name, "%s", "hostile");
        std::snprintf(i.inputUnit, sizeof i.inputUnit, "%s", "V");
        std::snprintf(i.outputUnit, sizeof i.outputUnit, "%s", "A");
        return i;
    }

    ~HostileDevice() { stop(); }

    bool start(std::string *error)
    {
        if (!m_pty.open(error))
            return false;
        m_stop = false;
        m_thread = std::thread([this] { run(); });
        return true;
    }
    void stop()
    {
        m_stop = true;
        if (m_thread.joinable())
            m_thread.join();
        m_pty.close();
    }
    std::string slavePath() const { return m_pty.slavePath(); }
    std::uint32_t measurementsSent() const { return m_sent.load(); }
    bool armed() const { return m_armed.load(); }
    std::uint32_t outputsReceived() const { return m_outputs.load(); }
    /// A strict device: SET_OUTPUT values compared with INFO's output range in binary32, as
    /// the protocol says. Values outside it (it would clamp them; its status says CLAMPED),
    /// and values exactly at the upper limit.
    std::uint32_t outputsOutOfRange() const { return m_outOfRange.load(); }
    std::uint32_t outputsAtMax() const { return m_atMax.load(); }

private:
    static std::int64_t nowUs()
    {
        timespec ts{};
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
    }

    void send(std::uint8_t type, std::uint16_t s, const std::uint8_t *payload, std::size_t n)
    {
        std::uint8_t wire[riasmc::serial::kMaxWireFrame];
        const std::size_t len = riasmc::serial::encodeFrame(type, s, payload, n, wire, sizeof wire);
        std::size_t done = 0;
        while (done < len) {
            const ssize_t w = ::write(m_pty.masterFd(), wire + done, len - done);
            if (w <= 0) {
                if (m_stop)
                    return;
                ::usleep(200);
                continue;
            }
            done += static_cast<std::size_t>(w);
        }
    }

    void handle(const riasmc::serial::Frame &f)
    {
        using namespace riasmc::serial;
        std::uint8_t p[kMaxPayload];
        if (refuseType != 0 && f.type == refuseType) {
            send(kMsgError, f.seq, p, packError(2, refuseText.c_str(), p));
            return;
        }
        switch (f.type) {
        case kMsgHello: {
            send(kMsgInfo, f.seq, p, packInfo(info, p));
            m_streaming = true;
            m_armed = false;
            return;
        }
        case kMsgSetOutput: {
            m_lastOutputSeq = f.seq;
            ++m_outputs;
            float v = 0.0f;
            if (!unpackF32(f.payload, f.length, &v) ||
                !(v >= info.outputMin && v <= info.outputMax)) {
                ++m_outOfRange;
                m_clamped = true;
            } else {
                m_clamped = false;
                m_atMax += v == info.outputMax ? 1 : 0;
            }
            return;
        }
        case kMsgArm:
            m_armed = true;
            m_sinceArm = 0;
            break;
        case kMsgDisarm:
            m_armed = false;
            break;
        default:
            break;
        }
        send(kMsgAck, f.seq, p, packAck(ackedType(f.type), p));
    }

    void run()
    {
        using namespace riasmc::serial;
        FrameDecoder decoder;
        const std::int64_t period = 1000000 / rateHz;
        std::int64_t next = nowUs() + period;
        const std::int64_t t0 = nowUs();
        std::uint32_t n = 0;
        while (!m_stop) {
            pollfd pfd{m_pty.masterFd(), POLLIN, 0};
            const std::int64_t wait = std::max<std::int64_t>(0, next - nowUs());
            ::poll(&pfd, 1, static_cast<int>(wait / 1000));
            if (pfd.revents & POLLIN) {
                std::uint8_t buf[256];
                const ssize_t r = ::read(m_pty.masterFd(), buf, sizeof buf);
                for (ssize_t i = 0; i < r; ++i)
                    if (decoder.push(buf[i]) == FrameDecoder::Result::FrameReady)
                        handle(decoder.frame());
            }
            if (nowUs() >= next) {
                next += period;
                if (!m_streaming)
                    continue;
                MeasurementMessage m;
                m.deviceTimeUs = static_cast<std::uint32_t>(nowUs() - t0);
                m.value = value(m_armed ? m_sinceArm++ : 0);
                m.lastOutputSeq = m_lastOutputSeq;
                m.status = static_cast<std::uint8_t>((m_armed ? kStatusArmed : 0) |
                                                     (m_clamped ? kStatusClamped : 0));
                std::uint8_t p[kMaxPayload];
                send(kMsgMeasurement, seq(n), p, packMeasurement(m, p));
                ++n;
                m_sent = n;
            }
        }
    }

    riasmc::serial::PseudoTerminal m_pty;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_armed{false};
    bool m_streaming = false;
    bool m_clamped = false;
    std::uint16_t m_lastOutputSeq = 0;
    std::uint32_t m_sinceArm = 0;
    std::atomic<std::uint32_t> m_sent{0}, m_outputs{0}, m_outOfRange{0}, m_atMax{0};
};

} // namespace serialtest
