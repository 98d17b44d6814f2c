#include "avr_board.h"

#include "devices/common/first_order_plant.h"
#include "devices/serial/sim/pseudo_terminal.h"

#include <avr_adc.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <sim_irq.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/inotify.h>
#include <time.h>
#include <unistd.h>

namespace serialtest {

namespace {

constexpr std::uint32_t kCpuHz = 16000000;
constexpr double kLineBytesPerSecond = 115200.0 / 10.0; // 8N1: 10 bits per byte
constexpr avr_cycle_count_t kSliceCycles = 1600;        // 100 us of board time
constexpr double kMaxCatchUp = 0.050;                   // s
constexpr std::uint16_t kOcr1aL = 0x88, kOcr1aH = 0x89; // ATmega328P data addresses

double monotonic()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

void noSleep(avr_t *, avr_cycle_count_t) {}

// simavr's messages: errors only, on standard error (no "Loaded N .text" per board).
void errorsOnly(avr_t *, const int level, const char *format, va_list ap)
{
    if (level <= LOG_ERROR)
        std::vfprintf(stderr, format, ap);
}

} // namespace

// Everything the harness thread owns (simavr is not thread-safe: only that thread touches it).
struct AvrBoard::Sim
{
    avr_t *avr = nullptr;
    elf_firmware_t firmware{}; // what elf_read_firmware allocated, freed with the board
    riasmc::serial::PseudoTerminal pty;
    int inotifyFd = -1;
    std::unique_ptr<riasmc::dev::FirstOrderPlant> plant;
    std::deque<std::uint8_t> toBoard; // from the host, waiting for the line
    std::vector<std::uint8_t> toHost; // from the UART, waiting for the pty
    bool uartReady = true;            // the UART's input FIFO has room (XON/XOFF)
    double rxCredit = 0.0;            // bytes the line may carry now
    avr_cycle_count_t bootCycle = 0;  // avr->cycle at the last reset
    double plantTime = 0.0;           // board time the plant has reached (this boot)
    avr_irq_t *uartInput = nullptr;
    avr_irq_t *adc0 = nullptr;

    ~Sim()
    {
        if (avr) {
            avr_terminate(avr);
            std::free(avr); // simavr 1.6 has no avr_free(): the instance is one malloc
        }
        std::free(firmware.flash);
        std::free(firmware.eeprom);
        std::free(firmware.fuse);
        std::free(firmware.lockbits);
        for (std::uint32_t i = 0; firmware.symbol && i < firmware.symbolcount; ++i)
            std::free(firmware.symbol[i]);
        std::free(firmware.symbol);
    }

    double boardTime() const
    {
        return static_cast<double>(avr->cycle - bootCycle) / static_cast<double>(kCpuHz);
    }
    std::uint16_t ocr1a() const
    {
        return static_cast<std::uint16_t>(avr->data[kOcr1aL] | (avr->data[kOcr1aH] << 8));
    }
};

namespace {

void onUartOutput(avr_irq_t *, uint32_t value, void *param)
{
    static_cast<std::vector<std::uint8_t> *>(param)->push_back(static_cast<std::uint8_t>(value));
}

void onUartXon(avr_irq_t *, uint32_t, void *param)
{
    *static_cast<bool *>(param) = true;
}

void onUartXoff(avr_irq_t *, uint32_t, void *param)
{
    *static_cast<bool *>(param) = false;
}

// The firmware started a conversion: answer with the potentiometer's voltage in mV.
void onAdcTrigger(avr_irq_t *, uint32_t, void *param)
{
    const auto *sim = static_cast<const AvrBoard::Sim *>(param);
    const double y = sim->plant->output();
    double mv = (y - AvrBoard::kInputMin) / (AvrBoard::kInputMax - AvrBoard::kInputMin) * 5000.0;
    mv = std::clamp(mv, 0.0, 5000.0);
    avr_raise_irq(sim->adc0, static_cast<uint32_t>(mv + 0.5));
}

// No console copy of the UART (simavr prints lines on stdout by default) and no sleeping
// while the firmware polls it: the harness paces the board.
void quietUart(avr_t *avr)
{
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
}

} // namespace

AvrBoard::AvrBoard(AvrBoardOptions options) : m_options(std::move(options)) {}

AvrBoard::~AvrBoard()
{
    stop();
}

bool AvrBoard::start(std::string *error)
{
    auto fail = [&](const std::string &what) {
        if (error)
            *error = "AVR board: " + what;
        m_sim.reset();
        return false;
    };
    stop();
    m_sim = std::make_unique<Sim>();
    Sim &s = *m_sim;
    avr_global_logger_set(errorsOnly);
    elf_firmware_t &firmware = s.firmware;
    std::vector<char> path(m_options.firmware.begin(), m_options.firmware.end());
    path.push_back('\0');
    if (elf_read_firmware(path.data(), &firmware) != 0)
        return fail("cannot read the firmware " + m_options.firmware);
    std::snprintf(firmware.mmcu, sizeof firmware.mmcu, "%s", "atmega328p");
    firmware.frequency = kCpuHz;
    s.avr = avr_make_mcu_by_name(firmware.mmcu);
    if (!s.avr)
        return fail("simavr has no atmega328p");
    avr_init(s.avr);
    avr_load_firmware(s.avr, &firmware);
    s.avr->frequency = kCpuHz;
    s.avr->vcc = s.avr->avcc = s.avr->aref = 5000; // mV
    s.avr->sleep = noSleep;                        // the harness paces the board itself
    s.plant = std::make_unique<riasmc::dev::FirstOrderPlant>(
        m_options.plantGain, m_options.plantTau, 0.001, 0.0, "m", "A");

    s.uartInput = avr_io_getirq(s.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            onUartOutput, &s.toHost);
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            onUartXon, &s.uartReady);
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            onUartXoff, &s.uartReady);
    s.adc0 = avr_io_getirq(s.avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0);
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER),
                            onAdcTrigger, &s);
    quietUart(s.avr);

    std::string ptyError;
    if (!s.pty.open(&ptyError))
        return fail(ptyError);
    m_portPath = s.pty.slavePath();
    s.inotifyFd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (s.inotifyFd < 0 ||
        inotify_add_watch(s.inotifyFd, m_portPath.c_str(), IN_OPEN | IN_CLOSE) < 0)
        return fail(std::string("inotify on ") + m_portPath + ": " + std::strerror(errno));

    m_stop = false;
    m_boot = 1;
    m_events.clear();
    m_outputs.clear();
    m_thread = std::thread([this] { run(); });
    return true;
}

void AvrBoard::stop()
{
    m_stop = true;
    if (m_thread.joinable())
        m_thread.join();
    if (m_sim) {
        if (m_sim->inotifyFd >= 0)
            ::close(m_sim->inotifyFd);
        m_sim->pty.close();
        m_sim.reset();
    }
}

std::vector<AvrBoard::Event> AvrBoard::events() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_events;
}

std::vector<AvrBoard::OutputChange> AvrBoard::outputChanges() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_outputs;
}

double AvrBoard::lastHostByteTime() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_lastHostByteTime;
}

int AvrBoard::lastHostByteBoot() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_lastHostByteBoot;
}

double AvrBoard::speed() const
{
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_wallRun > 0.0 ? m_boardRun / m_wallRun : 0.0;
}

void AvrBoard::run()
{
    sched_param sp{};
    sp.sched_priority = 50;
    m_realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    Sim &s = *m_sim;
    const double origin = monotonic();
    double base = origin;     // wall time at which the current boot's board time was 0
    double resetUntil = -1.0; // >= 0: held in reset until then (wall, s since origin)
    std::uint16_t lastOcr = s.ocr1a();
    std::uint8_t buffer[512];

    auto record = [&](Event::Kind kind, double wall) {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_events.push_back({kind, wall, m_boot.load()});
    };
    auto boot = [&](double now) {
        avr_reset(s.avr);
        quietUart(s.avr);
        s.bootCycle = s.avr->cycle;
        s.plantTime = 0.0;
        s.toBoard.clear();
        s.uartReady = true;
        s.rxCredit = 0.0;
        base = now;
        lastOcr = s.ocr1a();
        m_ocr1a = lastOcr;
        m_inReset = false;
        ++m_boot;
        record(Event::Kind::FirmwareStarted, now - origin);
    };

    while (!m_stop.load()) {
        const double now = monotonic();
        // The host opening or closing its port.
        for (;;) {
            alignas(inotify_event) char ev[sizeof(inotify_event) + 256];
            const ssize_t n = ::read(s.inotifyFd, ev, sizeof ev);
            if (n <= 0)
                break;
            for (ssize_t off = 0; off < n;) {
                const auto *e = reinterpret_cast<const inotify_event *>(ev + off);
                if (e->mask & IN_OPEN) {
                    record(Event::Kind::PortOpened, now - origin);
                    m_inReset = true;
                    resetUntil = now - origin + m_options.bootDelayMs / 1000.0;
                } else if (e->mask & (IN_CLOSE_WRITE | IN_CLOSE_NOWRITE)) {
                    record(Event::Kind::PortClosed, now - origin);
                }
                off += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
            }
        }
        // Bytes from the host.
        for (;;) {
            const ssize_t n = ::read(s.pty.masterFd(), buffer, sizeof buffer);
            if (n <= 0)
                break;
            if (m_inReset.load())
                m_bytesLostInReset += static_cast<std::uint64_t>(n);
            else
                s.toBoard.insert(s.toBoard.end(), buffer, buffer + n);
        }
        if (m_inReset.load()) {
            if (now - origin >= resetUntil) {
                boot(now);
                resetUntil = -1.0;
            } else {
                pollfd p{s.pty.masterFd(), POLLIN, 0};
                ::poll(&p, 1, 1);
                continue;
            }
        }

        const double ratio = m_options.clockRatio;
        double target = (now - base) * ratio;
        if (target - s.boardTime() > kMaxCatchUp) {
            // A stall: give up the lag beyond kMaxCatchUp (the board was slower meanwhile).
            base = now - (s.boardTime() + kMaxCatchUp) / ratio;
            target = (now - base) * ratio;
        }
        if (s.boardTime() >= target) {
            const timespec pause{0, 200000};
            clock_nanosleep(CLOCK_MONOTONIC, 0, &pause, nullptr);
            continue;
        }
        const double runStart = s.boardTime();
        const double wallStart = monotonic();
        // At most 1 ms of board time per round, in 100 us slices.
        const avr_cycle_count_t end = std::min<avr_cycle_count_t>(
            s.bootCycle + static_cast<avr_cycle_count_t>(target * kCpuHz), s.avr->cycle + 16000);
        while (s.avr->cycle < end) {
            // The line: 11 520 bytes/s at most, and only while the UART FIFO has room.
            s.rxCredit = std::min(s.rxCredit + kSliceCycles * kLineBytesPerSecond / kCpuHz, 4.0);
            while (!s.toBoard.empty() && s.uartReady && s.rxCredit >= 1.0) {
                avr_raise_irq(s.uartInput, s.toBoard.front());
                s.toBoard.pop_front();
                s.rxCredit -= 1.0;
                ++m_bytesFromHost;
                std::lock_guard<std::mutex> lock(m_mutex);
                m_lastHostByteTime = s.boardTime();
                m_lastHostByteBoot = m_boot.load();
            }
            const avr_cycle_count_t sliceEnd = std::min(end, s.avr->cycle + kSliceCycles);
            while (s.avr->cycle < sliceEnd) {
                const int state = avr_run(s.avr);
                if (state == cpu_Done || state == cpu_Crashed) {
                    // A crashed firmware is a test failure: the board stays silent.
                    m_stop = true;
                    break;
                }
            }
            const std::uint16_t ocr = s.ocr1a();
            if (ocr != lastOcr) {
                lastOcr = ocr;
                m_ocr1a = ocr;
                std::lock_guard<std::mutex> lock(m_mutex);
                const double t = s.boardTime();
                const double silence =
                    m_lastHostByteBoot == m_boot.load() ? t - m_lastHostByteTime : t;
                m_outputs.push_back({m_boot.load(), t, ocr, silence});
            }
            // The plant follows board time with the current the PWM commands.
            const double u = lastOcr * kOutputMax / kPwmTop;
            while (s.plantTime + s.plant->samplePeriod() <= s.boardTime()) {
                s.plant->advance(u);
                s.plantTime += s.plant->samplePeriod();
            }
            m_plantY = s.plant->output();
        }
        m_boardTime = s.boardTime();
        if (!s.toHost.empty()) {
            const ssize_t n = ::write(s.pty.masterFd(), s.toHost.data(), s.toHost.size());
            if (n > 0) {
                m_bytesToHost += static_cast<std::uint64_t>(n);
                s.toHost.erase(s.toHost.begin(), s.toHost.begin() + n);
            } else if (s.toHost.size() > 65536) {
                s.toHost.clear(); // nobody reads: the bytes are gone, as on a real line
            }
        }
        std::lock_guard<std::mutex> lock(m_mutex);
        m_boardRun += s.boardTime() - runStart;
        m_wallRun += monotonic() - wallStart;
    }
}

} // namespace serialtest
