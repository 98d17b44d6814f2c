#include "devices/serial/sim/serial_simulator.h"

#include "devices/common/first_order_plant.h"
#include "devices/serial/codec/device_endpoint.h"
#include "devices/serial/sim/pseudo_terminal.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <iterator>
#include <poll.h>
#include <pthread.h>
#include <random>
#include <sched.h>
#include <time.h>
#include <unistd.h>

namespace riasmc::serial {

InfoMessage SimulatorOptions::defaultInfo()
{
    InfoMessage info; // the protocol's defaults: ranges 0..1, safe 0, 200 Hz, watchdog 100 ms
    const std::uint16_t rates[] = {50, 100, 200, 500, 1000};
    info.rateCount = static_cast<std::uint8_t>(std::size(rates));
    std::copy(std::begin(rates), std::end(rates), info.rates);
    std::snprintf(info.name, sizeof info.name, "%s", "riasmc-serial-sim (lag)");
    std::snprintf(info.inputUnit, sizeof info.inputUnit, "%s", "1");
    std::snprintf(info.outputUnit, sizeof info.outputUnit, "%s", "1");
    return info;
}

void describePlant(InfoMessage &info, const riasmc::Plant &plant)
{
    if (std::isfinite(plant.inputMin()))
        info.outputMin = static_cast<float>(plant.inputMin());
    if (std::isfinite(plant.inputMax()))
        info.outputMax = static_cast<float>(plant.inputMax());
    std::snprintf(info.inputUnit, sizeof info.inputUnit, "%s", plant.outputUnit());
    std::snprintf(info.outputUnit, sizeof info.outputUnit, "%s", plant.inputUnit());
}

double SerialSimulator::plantInput(float applied) const
{
    // The device compares in binary32 (docs/serial-protocol.md): at its announced limit (the
    // plant's, rounded to f32: 0.4 A is announced as 0.40000000596) the plant gets its own
    // limit, not a value beyond it.
    const InfoMessage &info = m_options.info;
    if (applied >= info.outputMax && std::isfinite(m_plant->inputMax()) &&
        static_cast<float>(m_plant->inputMax()) == info.outputMax)
        return m_plant->inputMax();
    if (applied <= info.outputMin && std::isfinite(m_plant->inputMin()) &&
        static_cast<float>(m_plant->inputMin()) == info.outputMin)
        return m_plant->inputMin();
    return applied;
}

std::int64_t SerialSimulator::monotonicUs()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

// The simulator's DeviceHardware: plant in, pty out, with the fault injection on the way.
class SerialSimulator::Hardware final : public DeviceHardware
{
public:
    Hardware(SerialSimulator &sim) : m_sim(sim), m_random(sim.m_options.seed) {}

    float readInput(bool *fault) override
    {
        *fault = false;
        return static_cast<float>(m_sim.m_plant->output());
    }

    void applyOutput(float value, OutputReason reason, std::uint16_t seq) override
    {
        m_sim.m_output.store(value);
        AppliedOutput record;
        record.time = static_cast<double>(monotonicUs() - m_startUs) * 1e-6;
        record.value = value;
        record.seq = seq;
        record.safe = reason == OutputReason::Safe;
        std::lock_guard<std::mutex> lock(m_sim.m_recordMutex);
        m_sim.m_applied.push_back(record);
    }

    void sendFrame(std::uint8_t type, const std::uint8_t *bytes, std::size_t length) override
    {
        const SimulatorOptions &o = m_sim.m_options;
        if (o.mute || silentNow() || !pty.isOpen())
            return;
        if (type == kMsgMeasurement) {
            m_sim.m_measurementsSent.fetch_add(1);
            if (o.dropProbability > 0 && chance(o.dropProbability)) {
                m_sim.m_dropped.fetch_add(1);
                return;
            }
            if (o.truncateProbability > 0 && chance(o.truncateProbability) && length > 3) {
                // Keep the leading delimiter and part of the body, lose the rest.
                std::uniform_int_distribution<std::size_t> cut(2, length - 2);
                writeRaw(bytes, cut(m_random));
                m_sim.m_truncated.fetch_add(1);
                return;
            }
            if (o.delayMs > 0 && chance(o.delayProbability)) {
                m_sim.m_delayedCount.fetch_add(1);
                Delayed d;
                d.releaseUs = monotonicUs() + static_cast<std::int64_t>(o.delayMs * 1000.0);
                d.bytes.assign(bytes, bytes + length);
                m_delayed.push_back(std::move(d));
                return;
            }
        }
        writeRaw(bytes, length);
    }

    void writeRaw(const std::uint8_t *bytes, std::size_t length)
    {
        if (!pty.isOpen())
            return;
        std::size_t done = 0;
        while (done < length) {
            const ssize_t n = ::write(pty.masterFd(), bytes + done, length - done);
            if (n > 0) {
                done += static_cast<std::size_t>(n);
                continue;
            }
            if (n < 0 && errno == EINTR)
                continue;
            return; // EAGAIN: the host is not reading; drop the rest like a full UART FIFO
        }
    }

    void flushDelayed(std::int64_t nowUs)
    {
        while (!m_delayed.empty() && m_delayed.front().releaseUs <= nowUs) {
            if (!m_sim.m_options.mute && !silentNow())
                writeRaw(m_delayed.front().bytes.data(), m_delayed.front().bytes.size());
            m_delayed.pop_front();
        }
    }
    std::int64_t nextDelayedUs() const
    {
        return m_delayed.empty() ? INT64_MAX : m_delayed.front().releaseUs;
    }

    void sendGarbage()
    {
        std::uniform_int_distribution<int> length(
            1, std::max(1, m_sim.m_options.garbageBurstMaxBytes));
        std::uniform_int_distribution<int> byte(0, 255);
        std::uint8_t burst[256];
        const int n = std::min(256, length(m_random));
        for (int i = 0; i < n; ++i)
            burst[i] = static_cast<std::uint8_t>(byte(m_random));
        if (!m_sim.m_options.mute && !silentNow()) {
            writeRaw(burst, static_cast<std::size_t>(n));
            m_sim.m_garbageBytes.fetch_add(static_cast<std::uint32_t>(n));
        }
    }

    void corrupt(std::uint8_t *bytes, std::size_t n)
    {
        const double p = m_sim.m_options.rxCorruptProbability;
        if (p <= 0)
            return;
        std::uniform_int_distribution<int> bit(0, 7);
        for (std::size_t i = 0; i < n; ++i)
            if (chance(p))
                bytes[i] = static_cast<std::uint8_t>(bytes[i] ^ (1u << bit(m_random)));
    }

    double exponential(double rate)
    {
        std::exponential_distribution<double> d(rate);
        return d(m_random);
    }

    bool silentNow() const
    {
        const SimulatorOptions &o = m_sim.m_options;
        if (o.silentStart < 0)
            return false;
        const double t = static_cast<double>(monotonicUs() - m_startUs) * 1e-6;
        return t >= o.silentStart && t < o.silentStart + o.silentDuration;
    }

    bool chance(double p)
    {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        return u(m_random) < p;
    }

    PseudoTerminal pty;
    std::int64_t m_startUs = 0;

private:
    struct Delayed
    {
        std::int64_t releaseUs = 0;
        std::vector<std::uint8_t> bytes;
    };
    SerialSimulator &m_sim;
    std::mt19937 m_random;
    std::deque<Delayed> m_delayed;
};

SerialSimulator::SerialSimulator(SimulatorOptions options, std::unique_ptr<riasmc::Plant> plant)
    : m_options(std::move(options)), m_plant(std::move(plant))
{
    if (!m_plant)
        m_plant = std::make_unique<riasmc::dev::FirstOrderPlant>(1.0, 0.1, 0.005);
    else
        describePlant(m_options.info, *m_plant);
    m_output.store(m_options.info.safeOutput);
}

SerialSimulator::~SerialSimulator()
{
    stop();
}

bool SerialSimulator::start(std::string *error)
{
    stop();
    m_hardware = std::make_unique<Hardware>(*this);
    if (!m_hardware->pty.open(error))
        return false;
    m_slavePath = m_hardware->pty.slavePath();
    m_stop = false;
    m_hungUp = false;
    m_hangupRequested = false;
    m_hangupUs = 0;
    m_hardware->m_startUs = monotonicUs();
    m_thread = std::thread([this] { run(); });
    return true;
}

void SerialSimulator::stop()
{
    m_stop = true;
    if (m_thread.joinable())
        m_thread.join();
    if (m_hardware)
        m_hardware->pty.close();
}

std::vector<AppliedOutput> SerialSimulator::appliedOutputs() const
{
    std::lock_guard<std::mutex> lock(m_recordMutex);
    return m_applied;
}

void SerialSimulator::run()
{
    // A device keeps its own time: ask for SCHED_FIFO (ignored without the privilege).
    sched_param param{};
    param.sched_priority = kThreadPriority;
    m_realtime.store(pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0);

    Hardware &hw = *m_hardware;
    DeviceEndpoint endpoint(m_options.info, hw);
    const std::int64_t startUs = hw.m_startUs;
    const std::int64_t plantPeriodUs =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(m_plant->samplePeriod() * 1e6));
    std::int64_t nextSampleUs = startUs;
    std::int64_t nextPlantUs = startUs + plantPeriodUs;
    const double garbageRate = m_options.garbageBurstsPerSecond;
    std::int64_t nextGarbageUs =
        garbageRate > 0 ? startUs + static_cast<std::int64_t>(hw.exponential(garbageRate) * 1e6)
                        : INT64_MAX;
    std::uint32_t lastDecoderErrors = 0;
    std::uint8_t buffer[512];
    std::int64_t bootStartUs = -1;
    const auto bootDelayUs = static_cast<std::int64_t>(m_options.bootDelayMs * 1000.0);
    std::int64_t errorAt =
        m_options.errorAt >= 0 ? static_cast<std::int64_t>(m_options.errorAt * 1e6) : -1;

    while (!m_stop.load()) {
        std::int64_t now = monotonicUs();
        const auto deviceTime = static_cast<std::uint32_t>(now - startUs);

        const bool hangupDue = m_options.hangupAt >= 0 &&
                               now - startUs >= static_cast<std::int64_t>(m_options.hangupAt * 1e6);
        if (!m_hungUp.load() && (m_hangupRequested.load() || hangupDue)) {
            hw.pty.close();
            m_hangupUs.store(now);
            m_hungUp.store(true);
        }

        if (hw.pty.isOpen()) {
            for (;;) {
                const ssize_t n = ::read(hw.pty.masterFd(), buffer, sizeof buffer);
                if (n <= 0)
                    break; // EAGAIN (nothing more), or EIO while no host has the slave open
                if (bootStartUs < 0)
                    bootStartUs = now;
                if (now - bootStartUs < bootDelayUs)
                    continue; // still booting: the bytes are lost
                hw.corrupt(buffer, static_cast<std::size_t>(n));
                endpoint.receive(buffer, static_cast<std::size_t>(n), deviceTime);
            }
        }
        endpoint.poll(deviceTime);
        if (errorAt >= 0 && now - startUs >= errorAt && hw.pty.isOpen()) {
            endpoint.reportError(kErrBadValue, "injected by riasmc-serial-sim --error-at");
            errorAt = -1;
        }

        while (now >= nextPlantUs) {
            m_plant->advance(plantInput(endpoint.appliedOutput()));
            nextPlantUs += plantPeriodUs;
        }
        if (now >= nextSampleUs) {
            endpoint.sample(deviceTime);
            const std::int64_t period = endpoint.samplePeriodUs();
            nextSampleUs += period;
            while (nextSampleUs <= now)
                nextSampleUs += period; // overrun: skip samples, do not burst; keep the grid
        }
        if (now >= nextGarbageUs) {
            hw.sendGarbage();
            nextGarbageUs = now + static_cast<std::int64_t>(hw.exponential(garbageRate) * 1e6);
        }
        hw.flushDelayed(now);

        const DecoderCounters &c = endpoint.counters();
        m_rxFrames.store(c.frames);
        if (c.errors() != lastDecoderErrors) {
            lastDecoderErrors = c.errors();
            m_rxErrors.store(lastDecoderErrors);
        }
        m_armed.store(endpoint.armed());
        m_tripped.store(endpoint.watchdogTripped());
        m_rateHz.store(endpoint.rateHz());

        // Sleep until the next deadline or input, at most 1 ms (watchdog resolution).
        now = monotonicUs();
        std::int64_t wake =
            std::min({nextSampleUs, nextPlantUs, nextGarbageUs, hw.nextDelayedUs(), now + 1000});
        const std::int64_t waitUs = std::max<std::int64_t>(0, wake - now);
        timespec timeout{static_cast<time_t>(waitUs / 1000000),
                         static_cast<long>((waitUs % 1000000) * 1000)};
        pollfd pfd{hw.pty.isOpen() ? hw.pty.masterFd() : -1, POLLIN, 0};
        ::ppoll(&pfd, 1, &timeout, nullptr);
    }
}

} // namespace riasmc::serial
