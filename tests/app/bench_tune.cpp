// Tuner benchmark (label bench; prints figures, asserts nothing): the time of one in-process
// evaluation of a 45 s SMA scenario (9001 steps at 200 Hz) per controller, and the wall time
// of 2000 scenario runs on 2 threads, as the tuner runs them.
#include "app/run_config.h"
#include "app/tune_eval.h"

#include <QElapsedTimer>
#include <QtTest>
#include <atomic>
#include <ctime>
#include <thread>

using namespace riasmc::app;

namespace {

/// CPU time of the calling thread / of the process, in seconds (the figures an idle machine
/// would give as wall time; the wall time is printed too).
double threadCpu()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

double processCpu()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

RunConfig config(const QStringList &sets)
{
    QJsonObject p = loadPreset(QStringLiteral("sma-load-200g"));
    for (const QString &s : sets)
        applyOverride(p, s);
    return buildRunConfig(p);
}

} // namespace

class BenchTune : public QObject
{
    Q_OBJECT

private slots:
    void oneEvaluation()
    {
        const std::vector<std::pair<QString, QStringList>> cases = {
            {"riasmc, online weights", {"controller.type=riasmc"}},
            {"riasmc, placed weights", {"controller.type=riasmc-fixed-model"}},
            {"riasmc, fixed weights", {"controller.type=riasmc-fixed"}},
            {"flc", {"controller.type=flc"}},
            {"pid", {"controller.type=pid"}},
        };
        for (const auto &c : cases) {
            const RunConfig cfg = config(c.second);
            evaluateScenario(cfg); // warm
            const int n = 10;
            QElapsedTimer t;
            t.start();
            const double cpu0 = threadCpu();
            for (int i = 0; i < n; ++i)
                QVERIFY(evaluateScenario(cfg).ok);
            qInfo("one evaluation of sma-load-200g (45 s, 9001 steps), %s: %.2f ms CPU (%.2f ms "
                  "wall)",
                  qPrintable(c.first), (threadCpu() - cpu0) * 1e3 / n, t.nsecsElapsed() / 1e6 / n);
        }
    }

    void runsOnTwoCores()
    {
        // The tuner's mix: half online, half placed weights.
        const RunConfig online = config({"controller.type=riasmc"});
        const RunConfig placed = config({"controller.type=riasmc-fixed-model"});
        const int total = 2000;
        std::atomic<int> next{0};
        QElapsedTimer t;
        t.start();
        const double cpu0 = processCpu();
        auto worker = [&] {
            for (int i; (i = next.fetch_add(1)) < total;)
                evaluateScenario(i % 2 ? online : placed);
        };
        std::thread a(worker), b(worker);
        a.join();
        b.join();
        const double cpu = processCpu() - cpu0;
        qInfo("%d runs of sma-load-200g (45 s each), half online half placed weights, 2 threads: "
              "%.1f s wall, %.1f s CPU (%.1f s on 2 free cores)",
              total, t.nsecsElapsed() / 1e9, cpu, cpu / 2);
    }
};

QTEST_GUILESS_MAIN(BenchTune)
#include "bench_tune.moc"
