// Benchmark of whole riasmc-tuner processes on the paper's Section V preset (as fast as
// possible): steps per second without a CSV, rows per second with one, and the peak RSS of
// runs of 10^5, 10^6 and 10^7 steps (flat: the runner streams). Wall time from start to
// exit (start-up included) and the process's CPU time. Prints; asserts nothing about time.
// On a loaded machine the wall time includes the time other processes had the CPUs; the CPU
// time of the process (all its threads) is printed beside it.
// Run: build/release/bin/bench_run   (RIASMC_BENCH_SCALE=0.1 for shorter runs)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

struct Figures
{
    double wallS = 0.0, cpuS = 0.0;
    long maxRssKb = 0;
    int status = -1;
};

Figures runTuner(long steps, const std::string &csv)
{
    std::vector<std::string> args{
        RIASMC_BIN_DIR "/riasmc-tuner",           "run", "--preset", "paper-section5", "--set",
        "scenario.steps=" + std::to_string(steps)};
    if (!csv.empty()) {
        args.push_back("--csv");
        args.push_back(csv);
    }
    std::vector<char *> argv;
    for (std::string &a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    Figures f;
    std::fflush(stdout); // or the child's freopen writes our buffer again
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (!std::freopen("/dev/null", "w", stdout))
            ::_exit(126);
        ::execv(argv[0], argv.data());
        ::_exit(127);
    }
    int status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    f.wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    f.cpuS = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
             1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    f.maxRssKb = usage.ru_maxrss;
    f.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return f;
}

} // namespace

int main()
{
    const char *scaleText = std::getenv("RIASMC_BENCH_SCALE");
    const double scale = scaleText ? std::atof(scaleText) : 1.0;
    auto n = [scale](double v) { return static_cast<long>(v * (scale > 0 ? scale : 1.0)); };
    char dirTemplate[] = "/tmp/bench_run_XXXXXX";
    const std::string dir = ::mkdtemp(dirTemplate) ? dirTemplate : "/tmp";

    std::printf("bench_run: riasmc-tuner run --preset paper-section5 (as fast as possible)\n");
    const long fastSteps = n(4e6);
    const Figures fast = runTuner(fastSteps, "");
    std::printf("  no CSV, %ld steps: %.2f s wall, %.2f s CPU: %.2f M steps/s (CPU-bound %.2f M/s)"
                "   target >= 4 M steps/s (exit %d)\n",
                fastSteps, fast.wallS, fast.cpuS, fastSteps / fast.wallS / 1e6,
                fastSteps / fast.cpuS / 1e6, fast.status);
    const long csvSteps = n(2e6);
    const std::string csv = dir + "/bench.csv";
    const Figures rec = runTuner(csvSteps, csv);
    std::printf("  with CSV, %ld rows: %.2f s wall, %.2f s CPU: %.2f M rows/s (%.2f M rows per CPU "
                "second, all threads)   target >= 1 M rows/s (exit %d)\n",
                csvSteps, rec.wallS, rec.cpuS, csvSteps / rec.wallS / 1e6,
                csvSteps / rec.cpuS / 1e6, rec.status);
    std::remove(csv.c_str());
    std::remove((dir + "/bench.events.csv").c_str());
    for (double steps : {1e5, 1e6, 1e7}) {
        const Figures f = runTuner(n(steps), "");
        std::printf("  peak RSS, %ld steps, no CSV: %.1f MB (%.2f s)%s\n", n(steps),
                    f.maxRssKb / 1024.0, f.wallS, steps == 1e7 ? "   target <= 64 MB" : "");
    }
    const Figures big = runTuner(n(1e6), csv);
    std::printf("  peak RSS, %ld steps with CSV: %.1f MB\n", n(1e6), big.maxRssKb / 1024.0);
    std::remove(csv.c_str());
    std::remove((dir + "/bench.events.csv").c_str());
    ::rmdir(dir.c_str());
    return 0;
}
