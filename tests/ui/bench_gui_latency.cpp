// Benchmark: does the GUI disturb the control loop? Wake-up latency (p50, p99, max) of the
// engine running the SMA rig preset in real time, headless (a RunSession drained every 30 ms
// as the CLI does) and with the main window running it (offscreen, 1280 x 800, plots replotted
// at 33 fps). Target: GUI p99 within 20 % of the headless p99. Prints; asserts
// nothing. Run: build/gui/bin/bench_gui_latency   (RIASMC_BENCH_SECONDS=N, default 5;
// RIASMC_BENCH_REPEAT=N pairs of runs, default 3: the figure is the median p99)
#include "app/run_config.h"
#include "app/run_session.h"
#include "ui/main_window.h"

#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <algorithm>
#include <thread>
#include <vector>

using namespace riasmc;

namespace {

double seconds()
{
    const QByteArray env = qgetenv("RIASMC_BENCH_SECONDS");
    return env.isEmpty() ? 5.0 : env.toDouble();
}

void print(const char *name, const LatencySummary &l)
{
    std::printf("  %-40s %8llu %8.1f %8.1f %8.1f %9llu\n", name,
                static_cast<unsigned long long>(l.count), l.p50Us, l.p99Us, l.maxUs,
                static_cast<unsigned long long>(l.overruns));
}

} // namespace

class BenchGuiLatency : public QObject
{
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QStandardPaths::setTestModeEnabled(true);
        QCoreApplication::setOrganizationName(QStringLiteral("riasmc-test"));
    }

    void latency()
    {
        const double duration = seconds();
        const int repeats = qEnvironmentVariableIsEmpty("RIASMC_BENCH_REPEAT")
                                ? 3
                                : std::max(1, qEnvironmentVariableIntValue("RIASMC_BENCH_REPEAT"));
        QTemporaryDir runs;
        QJsonObject preset = app::loadPreset(QStringLiteral("sma-setpoint-500g"));
        app::setValueAt(preset, QStringLiteral("scenario.duration_s"), duration);
        const app::RunConfig config = app::buildRunConfig(preset);
        std::printf("\ncontrol-loop wake-up latency, SMA rig preset at 200 Hz, %.0f s per row, "
                    "headless and GUI alternating (microseconds)\n",
                    duration);
        std::printf("  %-40s %8s %8s %8s %8s %9s\n", "run", "cycles", "p50", "p99", "max",
                    "overruns");
        std::vector<double> headlessP99, guiP99;
        std::string rt;
        for (int r = 0; r < repeats; ++r) {
            // Headless: the session drained every 30 ms, recorded to CSV like the GUI's runs.
            app::SessionOptions options;
            options.pacing.mode = Pacing::Mode::RealTime;
            options.csvPath = runs.filePath(QStringLiteral("headless-%1.csv").arg(r));
            QString error;
            auto session = app::RunSession::create(config, options, &error);
            QVERIFY2(session, qPrintable(error));
            QVERIFY2(session->start(&error), qPrintable(error));
            while (session->running()) {
                session->poll([](const Sample &) {});
                std::this_thread::sleep_for(std::chrono::milliseconds(30));
            }
            const LatencySummary headless = session->engine().latency();
            rt = session->engine().realtimeStatus();
            session->finish(nullptr);
            session.reset();
            print("headless (RunSession, polled every 30 ms)", headless);
            headlessP99.push_back(headless.p99Us);

            // The same run in the main window.
            ui::MainWindow w;
            w.setRunsFolder(runs.path());
            QVERIFY(w.selectPreset(QStringLiteral("sma-setpoint-500g"), &error));
            w.setDuration(duration);
            w.setPace(ui::MainWindow::PaceChoice::RealTime);
            w.resize(1280, 800);
            w.show();
            QVERIFY(w.startRun());
            QTRY_VERIFY_WITH_TIMEOUT(w.state() == ui::MainWindow::RunState::Stopped,
                                     static_cast<int>(duration * 1000 + 10000));
            const LatencySummary gui = w.lastLatency();
            print("GUI (main window, 33 fps replot)", gui);
            guiP99.push_back(gui.p99Us);
        }
        std::sort(headlessP99.begin(), headlessP99.end());
        std::sort(guiP99.begin(), guiP99.end());
        const double h = headlessP99[headlessP99.size() / 2], g = guiP99[guiP99.size() / 2];
        std::printf("  median p99: headless %.1f us, GUI %.1f us; GUI / headless = %.2f (target "
                    "<= 1.20); scheduling: %s\n",
                    h, g, h > 0 ? g / h : 0.0, rt.c_str());
        std::fflush(stdout);
    }
};

QTEST_MAIN(BenchGuiLatency)
#include "bench_gui_latency.moc"
