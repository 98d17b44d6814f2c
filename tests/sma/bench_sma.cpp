// Benchmark: a 60 s SMA scenario at 200 Hz with 5 RK4 substeps (the paper's load-variation run:
// +200 g at 10 s, removed at 30 s, a force pulse each way, lateral disturbance 40..50 s),
// driven by the PID baseline in closed loop. Prints the figures; asserts nothing about time
// (target: < 0.2 s per 60 s run).

#include "core/pid_controller.h"
#include "core/sma_plant.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

int main()
{
    using namespace riasmc;
    SmaParams p;
    p.substeps = 5;
    p.samplePeriod = 0.005;
    p.initialTemperature = smaSteadyTemperature(p, 0.3);
    p.loadEvents = {{10.0, 0.2}, {30.0, -0.2}};
    p.forcePulses = {{20.0, 0.1, 1.0, -1}, {35.0, 0.1, 1.0, 1}};
    p.lateral.enabled = true;
    p.lateral.start = 40.0;
    p.lateral.end = 50.0;
    PidParams q;
    q.bias = 0.3;

    const long steps = std::lround(60.0 / p.samplePeriod);
    const int repeats = 20;
    std::vector<double> seconds;
    double checksum = 0.0;
    for (int r = 0; r < repeats; ++r) {
        SmaPlant plant(p);
        PidController pid(q);
        const auto t0 = std::chrono::steady_clock::now();
        for (long k = 0; k < steps; ++k) {
            const double u = pid.step(plant.output(), 0.005);
            plant.advance(u);
        }
        const auto t1 = std::chrono::steady_clock::now();
        seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
        checksum += plant.output();
    }
    std::sort(seconds.begin(), seconds.end());
    const double median = seconds[seconds.size() / 2];
    std::printf("bench_sma: 60 s scenario, 200 Hz, %d RK4 substeps, PID closed loop\n", p.substeps);
    std::printf("  median %.4f s per run (min %.4f, max %.4f, %d runs), target < 0.2 s\n", median,
                seconds.front(), seconds.back(), repeats);
    std::printf("  %.3f us per sample, %.1fx faster than real time\n",
                median / static_cast<double>(steps) * 1e6, 60.0 / median);
    std::printf("  (checksum %.9f)\n", checksum);
    return 0;
}
