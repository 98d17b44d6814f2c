// The serial board on its own clock, for a minute: the engine's real-time loop on the AVR
// firmware in simavr whose resonator runs 0.5 % fast, then 0.5 % slow. Prints the stale
// cycles, the skipped and lost samples, the late frames and the measured clock ratio
// (target: <= 0.1 % stale cycles and no skipped sample). Asserts nothing.
#include "board_clock_run.h"

#include <QDir>
#include <QPluginLoader>
#include <QTest>

#include <cstdio>

class BenchSerialClock : public QObject
{
    Q_OBJECT

private slots:
    void aMinuteOnADriftingBoard()
    {
        QString dir = qEnvironmentVariable("RIASMC_PLUGIN_PATH");
        if (dir.isEmpty())
            dir = QStringLiteral(RIASMC_BIN_DIR "/plugins");
        QPluginLoader loader(QDir(dir).filePath(QStringLiteral("riasmc_device_serial.so")));
        QVERIFY2(loader.load(), qPrintable(loader.errorString()));
        auto *factory = qobject_cast<riasmc::dev::DeviceFactory *>(loader.instance());
        QVERIFY(factory);
        const double seconds = qEnvironmentVariableIntValue("RIASMC_BENCH_SECONDS") > 0
                                   ? qEnvironmentVariableIntValue("RIASMC_BENCH_SECONDS")
                                   : 60.0;
        for (const double ratio : {1.005, 0.995}) {
            const serialtest::BoardClockRun run =
                serialtest::runOnBoardClock(*factory, RIASMC_AVR_FIRMWARE_ELF, ratio, seconds);
            QVERIFY2(run.error.empty(), run.error.c_str());
            const riasmc::dev::DeviceStats &st = run.stats;
            std::printf(
                "bench_serial_clock: board clock x%.3f, %.0f s at 200 Hz: %ld of %ld cycles "
                "stale (%.3f %%), %llu skipped, %llu lost, %llu of %llu frames late; "
                "measured clock ratio %.6f (%+.0f ppm); wake-up after arrival p50 %.0f us, "
                "p99 %.0f us, max %.0f us\n",
                ratio, seconds, run.stale, run.cycles,
                100.0 * static_cast<double>(run.stale) / static_cast<double>(run.cycles),
                static_cast<unsigned long long>(st.skippedSamples),
                static_cast<unsigned long long>(st.lostFrames),
                static_cast<unsigned long long>(run.lateFrames),
                static_cast<unsigned long long>(run.framesReceived), st.clockRatio,
                (st.clockRatio - 1.0) * 1e6, run.latency.p50Us, run.latency.p99Us,
                run.latency.maxUs);
        }
        loader.unload();
    }
};

QTEST_GUILESS_MAIN(BenchSerialClock)
#include "bench_serial_clock.moc"
