#include "devices/serial/host/serial_link.h"

#include "devices/serial/codec/frame_encoder.h"
#include "devices/serial/codec/messages.h"

#include <QObject>
#include <QSerialPort>
#include <QSocketNotifier>
#include <QThread>
#include <QTimer>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

namespace riasmc::dev {

using namespace riasmc::serial;

SerialLink::SerialLink() = default;

SerialLink::~SerialLink()
{
    close();
}

std::int64_t SerialLink::nowUs() const
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

Result SerialLink::open(const std::string &port, int baud)
{
    close();
    m_portName = port;
    m_fault.store(kNoFault, std::memory_order_release);
    m_faultText[0] = '\0';
    m_expectArmed = false;
    m_safeRequested = false;
    m_watchdogMs = 0;
    m_outputSeq = 0;
    m_samples.clear(true);
    m_samples.resetSkipped();
    Output discard;
    m_outputs.take(discard);
    clearReplies();
    m_bytesReceived = 0;
    m_counters.reset();
    m_crcErrors = m_cobsErrors = m_otherDecodeErrors = 0;

    m_wakeFd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (m_wakeFd < 0)
        return Result::failure(std::string("serial backend: eventfd() failed: ") +
                               std::strerror(errno));
    m_thread = new QThread;
    m_thread->setObjectName(QStringLiteral("serial-io"));
    m_context = new QObject;
    m_context->moveToThread(m_thread);
    m_thread->start();

    Result result;
    QMetaObject::invokeMethod(
        m_context, [&] { setupInThread(port, baud, &result); }, Qt::BlockingQueuedConnection);
    if (!result) {
        close();
        return result;
    }
    return Result::success();
}

void SerialLink::setupInThread(const std::string &port, int baud, Result *result)
{
    // The link is latency-critical but light: ask for SCHED_FIFO below the control thread's
    // usual priority (80); carry on with the normal policy when refused (no privileges).
    sched_param param{};
    param.sched_priority = kIoThreadPriority;
    m_realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;

    m_decoder.resetStream();
    m_decoder.resetCounters();
    m_haveMeasurement = false;
    m_skew.reset();
    m_clockNoticed = false;
    m_lastValidRxUs = nowUs();
    m_sentOutputSeq = 0;
    m_lastTxUs = 0;

    m_port = new QSerialPort;
    m_port->setPortName(QString::fromStdString(port));
    if (!m_port->open(QIODevice::ReadWrite)) {
        *result = Result::failure("cannot open serial port " + port + ": " +
                                  m_port->errorString().toStdString());
        delete m_port;
        m_port = nullptr;
        return;
    }
    const bool configured = m_port->setBaudRate(baud) && m_port->setDataBits(QSerialPort::Data8) &&
                            m_port->setParity(QSerialPort::NoParity) &&
                            m_port->setStopBits(QSerialPort::OneStop) &&
                            m_port->setFlowControl(QSerialPort::NoFlowControl);
    if (!configured) {
        *result = Result::failure("cannot set serial port " + port + " to " + std::to_string(baud) +
                                  " baud 8N1: " + m_port->errorString().toStdString());
        m_port->close();
        delete m_port;
        m_port = nullptr;
        return;
    }
    m_port->clear(); // stale bytes from before we opened
    QObject::connect(m_port, &QSerialPort::readyRead, m_context, [this] { onReadyRead(); });
    QObject::connect(m_port, &QSerialPort::errorOccurred, m_context,
                     [this](QSerialPort::SerialPortError e) { onPortError(static_cast<int>(e)); });

    m_wakeNotifier = new QSocketNotifier(m_wakeFd, QSocketNotifier::Read);
    QObject::connect(m_wakeNotifier, &QSocketNotifier::activated, m_context, [this] { onWake(); });

    m_monitorTimer = new QTimer;
    m_monitorTimer->setTimerType(Qt::PreciseTimer);
    QObject::connect(m_monitorTimer, &QTimer::timeout, m_context, [this] { onMonitorTick(); });
    m_monitorTimer->start(5);
    *result = Result::success();
}

void SerialLink::teardownInThread()
{
    delete m_monitorTimer;
    m_monitorTimer = nullptr;
    delete m_wakeNotifier;
    m_wakeNotifier = nullptr;
    if (m_port) {
        if (m_port->isOpen()) {
            m_port->flush();
            m_port->close();
        }
        delete m_port;
        m_port = nullptr;
    }
}

void SerialLink::close()
{
    if (m_thread) {
        QMetaObject::invokeMethod(
            m_context, [this] { teardownInThread(); }, Qt::BlockingQueuedConnection);
        m_thread->quit();
        m_thread->wait();
        delete m_context;
        m_context = nullptr;
        delete m_thread;
        m_thread = nullptr;
    }
    if (m_wakeFd >= 0) {
        ::close(m_wakeFd);
        m_wakeFd = -1;
    }
}

std::uint16_t SerialLink::sendCommand(std::uint8_t type, const std::uint8_t *payload,
                                      std::size_t length)
{
    const std::uint16_t seq = static_cast<std::uint16_t>(m_commandSeq.fetch_add(1) + 1);
    if (!m_context)
        return seq;
    std::vector<std::uint8_t> bytes(payload, payload + length);
    QMetaObject::invokeMethod(
        m_context, [this, type, seq, bytes] { writeFrame(type, seq, bytes.data(), bytes.size()); },
        Qt::QueuedConnection);
    return seq;
}

bool SerialLink::waitReply(const std::function<bool(const SerialReply &)> &match, int timeoutMs,
                           SerialReply *out)
{
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    std::unique_lock<std::mutex> lock(m_replyMutex);
    for (;;) {
        for (auto it = m_replies.begin(); it != m_replies.end(); ++it) {
            if (match(*it)) {
                if (out)
                    *out = std::move(*it);
                m_replies.erase(it);
                return true;
            }
        }
        if (fault() != kNoFault)
            return false;
        if (m_replyCondition.wait_until(lock, deadline) == std::cv_status::timeout) {
            // One last look: a reply may have arrived with the timeout.
            for (auto it = m_replies.begin(); it != m_replies.end(); ++it) {
                if (match(*it)) {
                    if (out)
                        *out = std::move(*it);
                    m_replies.erase(it);
                    return true;
                }
            }
            return false;
        }
    }
}

void SerialLink::clearReplies()
{
    std::lock_guard<std::mutex> lock(m_replyMutex);
    m_replies.clear();
}

void SerialLink::setMonitoring(int watchdogMs, int rateHz)
{
    m_rateHz.store(rateHz > 0 ? rateHz : 1);
    m_watchdogMs.store(watchdogMs);
    if (m_context)
        QMetaObject::invokeMethod(
            m_context, [this] { m_lastValidRxUs = nowUs(); }, Qt::BlockingQueuedConnection);
}

void SerialLink::setExpectArmed(bool armed)
{
    if (armed) {
        m_armFirstOutput.store(static_cast<std::uint16_t>(m_outputSeq + 1),
                               std::memory_order_relaxed);
        m_armedAtUs.store(nowUs(), std::memory_order_relaxed);
        m_armEpoch.fetch_add(1, std::memory_order_release);
    }
    m_expectArmed.store(armed, std::memory_order_release);
}

std::string SerialLink::decoderSummary() const
{
    return "CRC errors " + std::to_string(m_crcErrors.load()) + ", COBS errors " +
           std::to_string(m_cobsErrors.load()) + ", short/oversize frames " +
           std::to_string(m_otherDecodeErrors.load());
}

std::string SerialLink::faultMessage() const
{
    if (fault() == kNoFault)
        return {};
    return m_faultText;
}

void SerialLink::sendOutput(double value)
{
    m_outputs.publish(Output{value, ++m_outputSeq});
    if (m_wakeFd >= 0) {
        const std::uint64_t one = 1;
        [[maybe_unused]] const ssize_t n = ::write(m_wakeFd, &one, sizeof one);
    }
}

bool SerialLink::waitSample(std::int64_t untilNs, std::int64_t *arrivalNs)
{
    // A fault ends the wait within a millisecond: read() then reports it.
    for (;;) {
        if (fault() != kNoFault)
            return true;
        timespec now{};
        clock_gettime(CLOCK_MONOTONIC, &now);
        const std::int64_t nowNs = static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
        const std::int64_t slice = std::min(untilNs, nowNs + 1000000);
        if (m_samples.wait(slice)) {
            if (arrivalNs)
                *arrivalNs = m_samples.nextArrivalNs();
            return true;
        }
        if (slice >= untilNs)
            return false;
    }
}

void SerialLink::requestSafeOutput()
{
    m_safeRequested.store(true, std::memory_order_release);
    if (m_wakeFd >= 0) {
        const std::uint64_t one = 1;
        [[maybe_unused]] const ssize_t n = ::write(m_wakeFd, &one, sizeof one);
    }
}

// ----------------------------------------------------------------- I/O thread

void ClockSkew::reset()
{
    *this = ClockSkew();
}

double ClockSkew::add(std::int64_t hostUs, std::int64_t deviceUs)
{
    const Point p{hostUs, deviceUs};
    if (m_haveBest && std::abs(delayOf(p) - delayOf(m_best)) > 2e6) {
        reset(); // the device clock jumped (a reset board): start again
    }
    if (!m_haveBest) {
        m_best = p;
        m_haveBest = true;
        m_windowEndUs = deviceUs + kWindowUs;
    } else if (delayOf(p) < delayOf(m_best)) {
        m_best = p;
    }
    // The previous window's best only once the ratio is known: before, the skew between
    // them (up to a second at 0.5 % = 5 ms) would count a slow device's frames late.
    double best = delayOf(m_best);
    if (m_count > 0 && m_span > 0.0)
        best = std::min(best, delayOf(m_points[(m_head + kPoints - 1) % kPoints]));
    const double late = delayOf(p) - best;
    if (deviceUs >= m_windowEndUs) {
        m_points[m_head] = m_best;
        m_head = (m_head + 1) % kPoints;
        m_count = std::min(m_count + 1, kPoints);
        m_haveBest = false;
        // The slope through the windows' best points, as the median of the slopes of every
        // pair at least a second apart (Theil-Sen): a stretch of windows whose frames were all
        // held back (a stalled link) does not tilt it.
        int n = 0;
        for (int a = 0; a < m_count; ++a) {
            const Point &pa = m_points[(m_head + kPoints - m_count + a) % kPoints];
            for (int b = a + 1; b < m_count; ++b) {
                const Point &pb = m_points[(m_head + kPoints - m_count + b) % kPoints];
                const double dd = static_cast<double>(pb.deviceUs - pa.deviceUs);
                const double dh = static_cast<double>(pb.hostUs - pa.hostUs);
                if (dd >= 1e6 && dh > 0.0)
                    m_slopes[n++] = dh / dd;
            }
        }
        if (n > 0) {
            std::nth_element(m_slopes, m_slopes + n / 2, m_slopes + n);
            m_hostPerDevice = m_slopes[n / 2];
            m_ratio = 1.0 / m_hostPerDevice;
            const Point &oldest = m_points[(m_head + kPoints - m_count) % kPoints];
            m_span = static_cast<double>(deviceUs - oldest.deviceUs) * 1e-6;
        }
    }
    return late;
}

void SerialLink::raiseFault(Fault kind, const std::string &text)
{
    if (m_fault.load(std::memory_order_relaxed) != kNoFault)
        return;
    std::snprintf(m_faultText, sizeof m_faultText, "%s", text.c_str());
    m_fault.store(kind, std::memory_order_release);
    {
        std::lock_guard<std::mutex> lock(m_replyMutex);
    } // no lost wake-up in waitReply()
    m_replyCondition.notify_all();
}

void SerialLink::writeFrame(std::uint8_t type, std::uint16_t seq, const std::uint8_t *payload,
                            std::size_t length)
{
    if (!m_port || !m_port->isOpen())
        return;
    std::uint8_t wire[kMaxWireFrame];
    const std::size_t n = encodeFrame(type, seq, payload, length, wire, sizeof wire);
    if (n == 0)
        return;
    if (m_port->write(reinterpret_cast<const char *>(wire), static_cast<qint64>(n)) ==
        static_cast<qint64>(n)) {
        DeviceCounters::add(m_counters.framesSent);
        m_lastTxUs = nowUs();
        if (type == kMsgSetOutput)
            m_sentOutputSeq = seq;
    }
}

void SerialLink::onWake()
{
    std::uint64_t count = 0;
    [[maybe_unused]] const ssize_t n = ::read(m_wakeFd, &count, sizeof count);
    std::uint8_t payload[kMaxPayload];
    if (m_safeRequested.exchange(false, std::memory_order_acq_rel)) {
        m_expectArmed.store(false, std::memory_order_release);
        Output discard;
        m_outputs.take(discard);
        // DISARM makes the device apply its own safe output; should it be lost, the host
        // sends nothing more and the device's watchdog does the same.
        writeFrame(kMsgDisarm, static_cast<std::uint16_t>(m_commandSeq.fetch_add(1) + 1), nullptr,
                   0);
        return;
    }
    Output out;
    if (m_outputs.take(out)) {
        // In the wire's binary32, inside the range the device compares against in binary32.
        float value = static_cast<float>(out.value);
        clampToRange(value, m_outputMin.load(std::memory_order_relaxed),
                     m_outputMax.load(std::memory_order_relaxed));
        const std::size_t len = packF32(value, payload);
        writeFrame(kMsgSetOutput, out.seq, payload, len);
    }
}

void SerialLink::onReadyRead()
{
    const QByteArray data = m_port->readAll();
    m_bytesReceived.fetch_add(static_cast<std::uint64_t>(data.size()), std::memory_order_relaxed);
    for (const char c : data) {
        switch (m_decoder.push(static_cast<std::uint8_t>(c))) {
        case FrameDecoder::Result::FrameReady:
            DeviceCounters::add(m_counters.framesReceived);
            handleFrame(m_decoder.frame());
            break;
        case FrameDecoder::Result::Error:
            DeviceCounters::add(m_counters.errorFrames);
            break;
        case FrameDecoder::Result::NeedMore:
            break;
        }
    }
    const DecoderCounters &c = m_decoder.counters();
    m_crcErrors = c.crcErrors;
    m_cobsErrors = c.cobsErrors;
    m_otherDecodeErrors = c.shortFrames + c.oversize;
}

void SerialLink::handleFrame(const Frame &frame)
{
    m_lastValidRxUs = nowUs();
    switch (frame.type) {
    case kMsgMeasurement:
        handleMeasurement(frame);
        return;
    case kMsgError: {
        ErrorMessage error;
        const bool unpacked = unpackError(frame.payload, frame.length, &error);
        if (unpacked && error.code == kErrWatchdogTripped &&
            m_expectArmed.load(std::memory_order_acquire))
            raiseFault(kFaultDeviceDisarmed,
                       "the device on " + m_portName +
                           " reports its watchdog tripped: " + printableText(error.text));
        else if (unpacked && m_expectArmed.load(std::memory_order_acquire)) {
            // An error the device reports while running: counted and logged as an event (a
            // reply to a command, e.g. SET_RATE, is also seen by the command that waits).
            DeviceCounters::add(m_counters.deviceErrors);
            if (m_noticeSink) {
                const std::string text = "device ERROR " + std::to_string(error.code) + " (" +
                                         errorCodeName(error.code) +
                                         "): " + printableText(error.text);
                m_noticeSink(text.c_str());
            }
        }
        [[fallthrough]];
    }
    case kMsgInfo:
    case kMsgAck: {
        SerialReply reply;
        reply.type = frame.type;
        reply.seq = frame.seq;
        reply.payload.assign(frame.payload, frame.payload + frame.length);
        {
            std::lock_guard<std::mutex> lock(m_replyMutex);
            m_replies.push_back(std::move(reply));
            while (m_replies.size() > 64)
                m_replies.pop_front();
        }
        m_replyCondition.notify_all();
        return;
    }
    default:
        DeviceCounters::add(m_counters.errorFrames); // not a device-to-host type
        return;
    }
}

void SerialLink::handleMeasurement(const Frame &frame)
{
    MeasurementMessage m;
    if (!unpackMeasurement(frame.payload, frame.length, &m)) {
        DeviceCounters::add(m_counters.errorFrames);
        return;
    }
    const std::int64_t arrivalUs = nowUs();
    if (m_haveMeasurement) {
        const std::uint16_t gap = static_cast<std::uint16_t>(frame.seq - m_lastMeasurementSeq);
        if (gap == 0)
            return; // duplicate
        if (gap > 0x8000) {
            // Older than one already used: it was counted lost when its successor came.
            if (DeviceCounters::value(m_counters.lostFrames) > 0)
                m_counters.lostFrames.fetch_sub(1, std::memory_order_relaxed);
            DeviceCounters::add(m_counters.lateFrames);
            return;
        }
        // What the device clock says passed since the previous measurement, in periods.
        const std::uint32_t dtUs = m.deviceTimeUs - m_lastDeviceTimeUs;
        const std::int64_t periodUs =
            1000000 / std::max(1, m_rateHz.load(std::memory_order_relaxed));
        const std::int64_t byClock = (static_cast<std::int64_t>(dtUs) + periodUs / 2) / periodUs;
        if (gap > byClock + 2 && gap > 2) {
            // A sequence jump the clock does not explain: not thousands of lost frames.
            DeviceCounters::add(m_counters.errorFrames);
            const std::int64_t cap = 5LL * m_rateHz.load(std::memory_order_relaxed);
            DeviceCounters::add(
                m_counters.lostFrames,
                static_cast<std::uint64_t>(std::clamp<std::int64_t>(byClock - 1, 0, cap)));
        } else {
            DeviceCounters::add(m_counters.lostFrames, gap - 1u);
        }
        m_deviceTimeUs += dtUs;
    } else {
        m_deviceTimeUs = 0;
        m_haveMeasurement = true;
    }
    m_lastMeasurementSeq = frame.seq;
    m_lastDeviceTimeUs = m.deviceTimeUs;

    // Transport delay relative to the best seen recently, the clocks' skew removed.
    const double late = m_skew.add(arrivalUs, m_deviceTimeUs);
    const std::int64_t periodUs = 1000000 / std::max(1, m_rateHz.load(std::memory_order_relaxed));
    if (late > static_cast<double>(periodUs))
        DeviceCounters::add(m_counters.lateFrames);
    m_counters.clockRatio.store(m_skew.ratio(), std::memory_order_relaxed);
    if (!m_clockNoticed && m_skew.span() >= 10.0 && m_noticeSink) {
        m_clockNoticed = true;
        char text[200];
        const double r = m_skew.ratio();
        std::snprintf(text, sizeof text,
                      "device clock measured: %.6f x the host's (%+.0f ppm) over %.0f s of its "
                      "samples; the control loop runs on the device's samples",
                      r, (r - 1.0) * 1e6, m_skew.span());
        m_noticeSink(text);
    }

    SerialSample s;
    s.value = m.value;
    s.deviceTime = static_cast<double>(m_deviceTimeUs) * 1e-6;
    s.appliedOutput = m.appliedOutput;
    s.status = m.status;
    s.lastOutputSeq = m.lastOutputSeq;
    s.seq = frame.seq;
    m_samples.publish(s, arrivalUs * 1000);

    checkArmed(m.status, m.lastOutputSeq);
}

void SerialLink::checkArmed(std::uint8_t status, std::uint16_t lastOutputSeq)
{
    if (!m_expectArmed.load(std::memory_order_acquire) || m_watchdogMs.load() <= 0)
        return;
    const std::uint32_t epoch = m_armEpoch.load(std::memory_order_acquire);
    if (epoch != m_seenEpoch) {
        m_seenEpoch = epoch;
        m_epochConfirmed = false;
    }
    if (status & kStatusArmed) {
        m_epochConfirmed = true;
        return;
    }
    // Not armed: a measurement from before ARM (ignored), or the device disarmed itself. It is
    // of this epoch if ARMED was seen already, or if it echoes an output sent in this epoch
    // (serial-number arithmetic: lastOutputSeq - first >= 0).
    const std::uint16_t first = m_armFirstOutput.load(std::memory_order_relaxed);
    const bool echoesThisEpoch =
        lastOutputSeq != 0 && static_cast<std::int16_t>(lastOutputSeq - first) >= 0;
    if (!m_epochConfirmed && !echoesThisEpoch)
        return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "status 0x%02x%s", status,
                  (status & kStatusWatchdogTripped) ? ": its watchdog tripped" : "");
    raiseFault(kFaultDeviceDisarmed, "the device on " + m_portName +
                                         " disarmed itself and applied its safe output (" + buf +
                                         ")");
}

void SerialLink::onPortError(int error)
{
    const auto e = static_cast<QSerialPort::SerialPortError>(error);
    if (e == QSerialPort::NoError || e == QSerialPort::TimeoutError)
        return;
    const std::string reason = m_port ? m_port->errorString().toStdString() : "unknown error";
    const char *kind = "error";
    switch (e) {
    case QSerialPort::ResourceError:
    case QSerialPort::ReadError: // a pty or USB adapter that goes away fails reads with EIO
        kind = "the device hung up or was unplugged";
        break;
    case QSerialPort::WriteError:
        kind = "write error";
        break;
    case QSerialPort::PermissionError:
        kind = "permission denied";
        break;
    default:
        break;
    }
    raiseFault(kFaultPort, "serial port " + m_portName + " failed: " + kind +
                               " (QSerialPort error " + std::to_string(error) + ": " + reason +
                               ")");
    if (m_port && m_port->isOpen())
        m_port->close(); // stop the notifier from firing on a dead descriptor
}

void SerialLink::onMonitorTick()
{
    const int watchdogMs = m_watchdogMs.load();
    if (watchdogMs <= 0 || fault() != kNoFault)
        return;
    if (m_expectArmed.load(std::memory_order_acquire)) {
        // Armed, no output of this epoch sent yet (the control loop is still starting): the
        // device holds its safe output; keep its watchdog fed.
        const std::uint16_t first = m_armFirstOutput.load(std::memory_order_relaxed);
        const bool noOutputYet = static_cast<std::int16_t>(m_sentOutputSeq - first) < 0;
        if (noOutputYet &&
            nowUs() - m_lastTxUs > static_cast<std::int64_t>(watchdogMs) * 1000 / 3) {
            std::uint8_t payload[kMaxPayload];
            writeFrame(kMsgSetWatchdog, static_cast<std::uint16_t>(m_commandSeq.fetch_add(1) + 1),
                       payload, packU16(static_cast<std::uint16_t>(watchdogMs), payload));
        }
    }
    if (m_expectArmed.load(std::memory_order_acquire) && !m_epochConfirmed &&
        m_armEpoch.load(std::memory_order_acquire) == m_seenEpoch) {
        const std::int64_t sinceArmUs = nowUs() - m_armedAtUs.load(std::memory_order_relaxed);
        const std::int64_t limitUs = std::max<std::int64_t>(2LL * watchdogMs * 1000, 500000);
        if (sinceArmUs > limitUs) {
            raiseFault(kFaultDeviceDisarmed, "the device on " + m_portName +
                                                 " acknowledged ARM but reported itself "
                                                 "armed in no measurement for " +
                                                 std::to_string(sinceArmUs / 1000) + " ms");
            return;
        }
    }
    std::int64_t silentUs = nowUs() - m_lastValidRxUs;
    if (silentUs > static_cast<std::int64_t>(watchdogMs) * 1000 && m_port && m_port->isOpen()) {
        // On a loaded machine this thread may wake with the timer before it handled the
        // bytes that arrived meanwhile: read what the kernel holds before calling it silence.
        // Bytes in the port's buffer are handled now; bytes still in the kernel's are handled
        // by the next readyRead: not silence yet (for up to one more watchdog period, so that
        // a babbling device is still caught).
        if (m_port->bytesAvailable() > 0)
            onReadyRead();
        silentUs = nowUs() - m_lastValidRxUs;
        int pending = 0;
        if (silentUs <= 2LL * watchdogMs * 1000 &&
            ::ioctl(static_cast<int>(m_port->handle()), FIONREAD, &pending) == 0 && pending > 0)
            return;
    }
    if (fault() != kNoFault)
        return;
    if (silentUs > static_cast<std::int64_t>(watchdogMs) * 1000) {
        raiseFault(kFaultSilent, "no valid frame from the device on " + m_portName + " for " +
                                     std::to_string(silentUs / 1000) +
                                     " ms (device.watchdog_ms = " + std::to_string(watchdogMs) +
                                     "; " + std::to_string(bytesReceived()) +
                                     " bytes received in all, " + decoderSummary() + ")");
    }
}

} // namespace riasmc::dev
