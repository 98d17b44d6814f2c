// The AVR firmware (devices/serial/firmware) running in simavr (AvrBoard, the project's own
// harness), its UART on a real pseudo-terminal, driven by the real serial backend loaded as
// its plugin: handshake, the rates INFO lists, outputs to OCR1A feeding the plant and back
// through the ADC, the device watchdog on host silence (within 110 ms of board time), a
// reconnect (the board resets on every open, as an Arduino Uno does), and a board whose
// bootloader holds it 1.5 s after the port opens.
#include "avr_board.h"
#include "board_clock_run.h"
#include "devices/device_plugin.h"

#include <QDir>
#include <QPluginLoader>
#include <QTest>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

using namespace riasmc::dev;
using serialtest::AvrBoard;
using serialtest::AvrBoardOptions;

namespace {

QString pluginFile()
{
    QString dir = qEnvironmentVariable("RIASMC_PLUGIN_PATH");
    if (dir.isEmpty())
        dir = QStringLiteral(RIASMC_BIN_DIR "/plugins");
    return QDir(dir).filePath(QStringLiteral("riasmc_device_serial.so"));
}

constexpr double kLsb = (AvrBoard::kInputMax - AvrBoard::kInputMin) / 1023.0; // m per count

std::uint16_t ocrFor(double amps)
{
    return static_cast<std::uint16_t>(
        static_cast<float>(amps / AvrBoard::kOutputMax) * AvrBoard::kPwmTop + 0.5f);
}

void sleepMs(int ms)
{
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

/// Whether the board applied OCR1A = ocr at some time in its current boot.
bool appliedInThisBoot(const AvrBoard &board, std::uint16_t ocr)
{
    for (const AvrBoard::OutputChange &c : board.outputChanges())
        if (c.boot == board.boots() && c.ocr1a == ocr)
            return true;
    return false;
}

/// Waits (polling) for the next fresh measurement; false after timeoutMs.
bool nextFresh(Device &device, Measurement &m, int timeoutMs)
{
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeoutMs);
    while (std::chrono::steady_clock::now() < end) {
        const IoStatus st = device.read(0.0, m);
        if (st == IoStatus::Ok)
            return true;
        if (st == IoStatus::Error)
            return false;
        sleepMs(1);
    }
    return false;
}

/// Writes u every 5 ms for `ms` milliseconds (the control loop's part). False on an error.
bool drive(Device &device, double u, int ms)
{
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) {
        if (device.write(0.0, u) != IoStatus::Ok)
            return false;
        sleepMs(5);
    }
    return true;
}

} // namespace

class TestSerialAvr : public QObject
{
    Q_OBJECT

    std::unique_ptr<QPluginLoader> m_loader;
    DeviceFactory *m_factory = nullptr;

    std::unique_ptr<AvrBoard> startBoard(double bootDelayMs = 0.0, double clockRatio = 1.0)
    {
        AvrBoardOptions o;
        o.firmware = RIASMC_AVR_FIRMWARE_ELF;
        o.bootDelayMs = bootDelayMs;
        o.clockRatio = clockRatio;
        auto board = std::make_unique<AvrBoard>(o);
        std::string error;
        if (!board->start(&error)) {
            qWarning("%s", error.c_str());
            return nullptr;
        }
        return board;
    }

private slots:
    void initTestCase()
    {
        QVERIFY2(QFile::exists(QStringLiteral(RIASMC_AVR_FIRMWARE_ELF)),
                 "the firmware ELF is built by the test serial_firmware_build (fixture)");
        m_loader = std::make_unique<QPluginLoader>(pluginFile());
        QVERIFY2(m_loader->load(), qPrintable(m_loader->errorString()));
        m_factory = qobject_cast<DeviceFactory *>(m_loader->instance());
        QVERIFY(m_factory);
    }

    void handshakeWithTheFirmware()
    {
        auto board = startBoard();
        QVERIFY(board);
        std::unique_ptr<Device> device = m_factory->create();
        // The defaults, but a wide watchdog: on a loaded machine the pty's kernel worker (normal
        // priority) can hold frames longer than 100 ms; the watchdog has its own test.
        const Result r = device->configure({{"port", board->portPath()}, {"watchdog_ms", 1000LL}});
        QVERIFY2(r.ok, r.message.c_str());
        const DeviceInfo info = device->info();
        QVERIFY2(info.displayName.find("riasmc-avr328p") == 0, info.displayName.c_str());
        QCOMPARE(info.yUnit, std::string("m"));
        QCOMPARE(info.uUnit, std::string("A"));
        QCOMPARE(static_cast<float>(info.yRange.min), -0.005f);
        QCOMPARE(static_cast<float>(info.yRange.max), 0.020f);
        QCOMPARE(static_cast<float>(info.uRange.max), 0.4f);
        QCOMPARE(info.safeOutput, 0.0);
        // The plant rests at y = 0: the ADC reads it within one count.
        Measurement m;
        for (int i = 0; i < 50; ++i) {
            QVERIFY2(nextFresh(*device, m, 1000), device->lastError().c_str());
            QVERIFY2(std::abs(m.y) <= kLsb, qPrintable(QString::number(m.y)));
        }
        const DeviceStats st = device->stats();
        QCOMPARE(st.errorFrames, 0u);
        QCOMPARE(st.lostFrames, 0u);
        qInfo("simavr runs the firmware %.1fx faster than real time here (SCHED_FIFO: %s)",
              board->speed(), board->realtime() ? "yes" : "no");
        device->cleanup();
    }

    void streamsAtEachRate_data()
    {
        QTest::addColumn<int>("rate");
        QTest::newRow("50 Hz") << 50;
        QTest::newRow("100 Hz") << 100;
        QTest::newRow("200 Hz") << 200;
    }
    void streamsAtEachRate()
    {
        QFETCH(int, rate);
        auto board = startBoard();
        QVERIFY(board);
        std::unique_ptr<Device> device = m_factory->create();
        const Result r = device->configure(
            {{"port", board->portPath()}, {"rate_hz", static_cast<long long>(rate)}});
        QVERIFY2(r.ok, r.message.c_str());
        QCOMPARE(device->info().samplePeriod, 1.0 / rate);
        // The sample after SET_RATE's ACK was scheduled at the old rate: skip a few.
        Measurement m;
        for (int i = 0; i < 3; ++i)
            QVERIFY(nextFresh(*device, m, 1000));
        const double first = m.deviceTime;
        const auto wallStart = std::chrono::steady_clock::now();
        const int n = 40;
        const double period = 1.0 / rate;
        double last = first;
        long periods = 0;
        for (int i = 0; i < n; ++i) {
            QVERIFY2(nextFresh(*device, m, 1000), device->lastError().c_str());
            // Whole sample periods of the device clock apart (its 4 us clock and the loop's
            // jitter); more than one when this thread missed one (the host did not: see
            // lostFrames below).
            const double dt = m.deviceTime - last;
            const long k = std::lround(dt / period);
            QVERIFY2(k >= 1 && std::abs(dt - k * period) < 0.5e-3, qPrintable(QString::number(dt)));
            periods += k;
            last = m.deviceTime;
        }
        const double mean = (last - first) / static_cast<double>(periods);
        QVERIFY2(std::abs(mean - period) < 1e-3 * period, qPrintable(QString::number(mean)));
        // The board never runs ahead of the wall clock. Unthrottled, simavr runs the
        // firmware several times faster than real time, so the wall time would be a
        // fraction of the board's. The clock starts when this thread has read sample 3; up
        // to a few samples may already have been queued then (a loaded machine delays this
        // thread, not the board), so allow four periods of backlog.
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
        QVERIFY2(wall > 0.95 * static_cast<double>(periods - 4) * period,
                 qPrintable(QStringLiteral("wall %1 s for %2 periods of %3 s")
                                .arg(wall)
                                .arg(periods)
                                .arg(period)));
        QCOMPARE(device->stats().errorFrames, 0u);
        QCOMPARE(device->stats().lostFrames, 0u);
        qInfo("%d Hz: mean period %.4f ms over %ld periods", rate, mean * 1e3, periods);
        device->cleanup();
    }

    void outputsDriveThePwmAndThePlant()
    {
        auto board = startBoard();
        QVERIFY(board);
        std::unique_ptr<Device> device = m_factory->create();
        // A wide watchdog: the test thread, not a real-time loop, feeds it here.
        Result r = device->configure({{"port", board->portPath()}, {"watchdog_ms", 1000LL}});
        QVERIFY2(r.ok, r.message.c_str());
        r = device->activate();
        QVERIFY2(r.ok, r.message.c_str());
        QCOMPARE(board->ocr1a(), 0); // armed, no output yet: the safe output stays
        for (double u : {0.1, 0.3}) {
            QVERIFY(drive(*device, u, 100));
            QTRY_COMPARE_WITH_TIMEOUT(board->ocr1a(), ocrFor(u), 2000);
        }
        QCOMPARE(ocrFor(0.1), std::uint16_t(500));
        QCOMPARE(ocrFor(0.3), std::uint16_t(1499));
        // 0.3 A for six time constants: y settles at K u = 6 mm; the ADC reads it back.
        QVERIFY2(drive(*device, 0.3, 1200), device->lastError().c_str());
        Measurement m;
        QVERIFY(nextFresh(*device, m, 1000));
        const double expected = 0.02 * 0.3 * (1.0 - std::exp(-6.0));
        QVERIFY2(std::abs(m.y - expected) < 2.0 * kLsb,
                 qPrintable(QString("y %1, expected %2").arg(m.y).arg(expected)));
        QVERIFY2(std::abs(m.y - board->plantOutput()) < 2.0 * kLsb,
                 qPrintable(QString("y %1, plant %2").arg(m.y).arg(board->plantOutput())));
        QCOMPARE(static_cast<float>(m.extra[0]), 0.3f); // device_u: what the firmware applies
        r = device->deactivate();
        QVERIFY2(r.ok, r.message.c_str());
        QTRY_COMPARE_WITH_TIMEOUT(board->ocr1a(), 0, 1000); // DISARM: the safe output
        QCOMPARE(device->stats().errorFrames, 0u);
        device->cleanup();
    }

    void watchdogTripsWithin110msOfHostSilence()
    {
        auto board = startBoard();
        QVERIFY(board);
        std::unique_ptr<Device> device = m_factory->create();
        Result r = device->configure({{"port", board->portPath()}, {"watchdog_ms", 100LL}});
        QVERIFY2(r.ok, r.message.c_str());
        QVERIFY(device->activate().ok);
        // (On a loaded machine the test thread may pause longer than the watchdog while it
        // drives: then the trip comes earlier, and is measured the same way.)
        drive(*device, 0.2, 300);
        // Silence: the host writes nothing more. The firmware applies its safe output.
        QTRY_COMPARE_WITH_TIMEOUT(board->ocr1a(), 0, 3000);
        const auto changes = board->outputChanges();
        const AvrBoard::OutputChange *trip = nullptr;
        bool driven = false;
        for (const auto &c : changes) {
            if (c.boot != board->boots())
                continue;
            driven = driven || c.ocr1a == ocrFor(0.2);
            if (driven && c.ocr1a == 0 && !trip)
                trip = &c;
        }
        QVERIFY2(trip, "the output went from 0.2 A to the safe output");
        qInfo("safe output %.2f ms of board time after the last byte from the host",
              trip->hostSilence * 1e3);
        QVERIFY2(trip->hostSilence >= 0.100 && trip->hostSilence <= 0.110,
                 qPrintable(QString::number(trip->hostSilence * 1e3)));
        // The host hears of it: ERROR (watchdog tripped) makes read() fail.
        Measurement m;
        QTRY_COMPARE_WITH_TIMEOUT(device->read(0.0, m), IoStatus::Error, 2000);
        QVERIFY2(device->lastError().find("watchdog") != std::string::npos,
                 device->lastError().c_str());
        device->cleanup();
    }

    void reconnectResetsTheBoardAndWorksAgain()
    {
        auto board = startBoard();
        QVERIFY(board);
        const int powerOn = board->boots();
        std::unique_ptr<Device> device = m_factory->create();
        for (int session = 0; session < 3; ++session) {
            Result r = device->configure({{"port", board->portPath()}, {"watchdog_ms", 1000LL}});
            QVERIFY2(r.ok, r.message.c_str());
            QCOMPARE(board->boots(), powerOn + session + 1); // every open resets the board
            QVERIFY(device->activate().ok);
            const double u = 0.1 * (session + 1);
            drive(*device, u, 100);
            QTRY_VERIFY_WITH_TIMEOUT(appliedInThisBoot(*board, ocrFor(u)), 2000);
            if (session == 1) {
                // The host goes silent: the watchdog trips, the host sees the fault; the
                // next session starts from there.
                QTRY_COMPARE_WITH_TIMEOUT(board->ocr1a(), 0, 3000);
                Measurement m;
                QTRY_COMPARE_WITH_TIMEOUT(device->read(0.0, m), IoStatus::Error, 3000);
            } else {
                QVERIFY(device->deactivate().ok);
            }
            device->cleanup(); // closes the port
            QTRY_VERIFY_WITH_TIMEOUT(
                board->events().back().kind == AvrBoard::Event::Kind::PortClosed, 2000);
        }
        QCOMPARE(device->stats().errorFrames, 0u);
    }

    void boardThatBootsOneAndAHalfSecondsAfterTheOpen()
    {
        auto board = startBoard(1500.0);
        QVERIFY(board);
        std::unique_ptr<Device> device = m_factory->create();
        // Without a boot allowance the host gives up before the board is up.
        Result r = device->configure({{"port", board->portPath()}, {"boot_ms", 0LL}});
        QVERIFY(!r.ok);
        QVERIFY2(r.message.find("no reply") != std::string::npos, r.message.c_str());
        device->cleanup();
        // The defaults (boot_ms 2500, timeout_ms 500) wait for it: HELLO is repeated until it
        // answers. (A wide watchdog for the output check that follows, as above.)
        const auto before = board->events().size();
        r = device->configure({{"port", board->portPath()}, {"watchdog_ms", 1000LL}});
        QVERIFY2(r.ok, r.message.c_str());
        const auto events = board->events();
        double opened = -1.0, started = -1.0;
        for (std::size_t i = before; i < events.size(); ++i) {
            if (events[i].kind == AvrBoard::Event::Kind::PortOpened && opened < 0)
                opened = events[i].wall;
            if (events[i].kind == AvrBoard::Event::Kind::FirmwareStarted && opened >= 0)
                started = events[i].wall;
        }
        QVERIFY(opened >= 0 && started >= 0);
        QVERIFY2(started - opened >= 1.5, qPrintable(QString::number(started - opened)));
        QVERIFY2(board->bytesLostInReset() > 0, "HELLOs sent while the board was in reset");
        qInfo("firmware up %.3f s after the open; %llu bytes from the host lost in reset",
              started - opened, static_cast<unsigned long long>(board->bytesLostInReset()));
        QVERIFY(device->activate().ok);
        QVERIFY(drive(*device, 0.2, 100));
        QTRY_COMPARE_WITH_TIMEOUT(board->ocr1a(), ocrFor(0.2), 2000);
        QVERIFY(device->deactivate().ok);
        device->cleanup();
    }

    // The engine's real-time loop on a board whose clock is not the host's: the loop runs
    // on the board's samples, so it neither reads a sample twice (stale) nor misses one
    // (skipped), and the link measures the clock ratio. With a fixed host period a board
    // 0.5 % off slides through the sample instants once every 200 cycles at 200 Hz (3 s:
    // 118 of 600 cycles stale, 442 of 670 frames counted late).
    void loopRunsOnTheBoardsClock_data()
    {
        QTest::addColumn<double>("ratio");
        QTest::newRow("board 0.5 % fast") << 1.005;
        QTest::newRow("board 0.5 % slow") << 0.995;
    }
    void loopRunsOnTheBoardsClock()
    {
        QFETCH(double, ratio);
        const serialtest::BoardClockRun run =
            serialtest::runOnBoardClock(*m_factory, RIASMC_AVR_FIRMWARE_ELF, ratio, 4.0);
        QVERIFY2(run.error.empty(), run.error.c_str());
        const DeviceStats &st = run.stats;
        qInfo("board clock x%.4f: %ld of %ld cycles stale, %llu skipped, %llu lost, %llu of %llu "
              "frames late; measured clock ratio %.6f; wake-up after arrival p50 %.0f us, p99 %.0f "
              "us",
              ratio, run.stale, run.cycles, static_cast<unsigned long long>(st.skippedSamples),
              static_cast<unsigned long long>(st.lostFrames),
              static_cast<unsigned long long>(run.lateFrames),
              static_cast<unsigned long long>(run.framesReceived), st.clockRatio, run.latency.p50Us,
              run.latency.p99Us);
        QCOMPARE(run.cycles, 800L);
        // A stale cycle is one whose measurement the link held back for more than a period
        // (a late frame: the pseudo-terminal's kernel worker runs at normal priority, so a
        // loaded machine delays some); the board's clock itself makes none (the target,
        // <= 0.1 % stale over a minute, is measured by bench_serial_clock).
        QVERIFY2(
            run.stale <= static_cast<long>(run.lateFrames) + 1,
            qPrintable(QStringLiteral("%1 stale, %2 late").arg(run.stale).arg(run.lateFrames)));
        QCOMPARE(st.skippedSamples, 0u);
        QCOMPARE(st.lostFrames, 0u);
        // The link's estimate of the board's clock: within 0.05 % (the harness gives up
        // board time after a stall of its thread, which makes the board slower).
        QVERIFY2(std::abs(st.clockRatio - ratio) < 5e-4,
                 qPrintable(QString::number(st.clockRatio)));
        // Late frames are measured with the skew removed: a few in a hundred on a loaded
        // machine (the old measure, without the skew, called 442 of 670 late).
        QVERIFY2(
            run.lateFrames * 10 < run.framesReceived,
            qPrintable(QStringLiteral("%1 of %2").arg(run.lateFrames).arg(run.framesReceived)));
    }

    void cleanupTestCase()
    {
        if (m_loader)
            m_loader->unload();
    }
};

QTEST_GUILESS_MAIN(TestSerialAvr)
#include "tst_serial_avr.moc"
