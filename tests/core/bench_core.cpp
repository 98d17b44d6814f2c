// Benchmark of the core: ns per RiasmcController::step() in closed loop with the paper's
// Section V plant (the plant's own cost measured separately and subtracted), at (na, nb) =
// (2, 2) and (4, 4), online and fixed weights; and ns per Diophantine solve alone. Median of
// several repeats, in CPU time of the benchmark's thread (CLOCK_THREAD_CPUTIME_ID), so that
// the figures stay meaningful on a loaded machine; wall time is printed too. Prints; asserts
// nothing about time.
// Run: build/release/bin/bench_core   (RIASMC_BENCH_STEPS=N, default 2000000)
#include "core/diophantine.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <vector>

using namespace riasmc;

namespace {

/// CPU time of this thread, in ns.
double threadNs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

struct Timer
{
    double cpu0 = threadNs();
    std::chrono::steady_clock::time_point wall0 = std::chrono::steady_clock::now();
    double cpuNs() const { return threadNs() - cpu0; }
    double wallNs() const
    {
        return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - wall0)
            .count();
    }
};

long stepsFromEnv()
{
    const char *s = std::getenv("RIASMC_BENCH_STEPS");
    const long n = s ? std::atol(s) : 0;
    return n > 0 ? n : 2000000;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// mode 0: online weights from the preset's theta0; 1: online, every step solving (theta0
/// the true plant, epsilon tiny, so theta moves by a hair each step and the loop stays
/// stable); 2: fixed weights (the true plant's solution, padded to the order).
RiasmcParams paramsFor(int order, int mode)
{
    RiasmcParams p; // Section V defaults at (2, 2)
    p.epsilon = 1.5;
    p.chiBar = 1.05;
    p.gamma = Poly{1.0, -0.8, 0.16};
    p.na = order;
    p.nb = order;
    p.theta0.resize(2 * order);
    // The Section V plant seen with extra orders: b = [0.2, 0.2, 0.02, 0.01],
    // a = [-1.5, 0.5, 0.05, -0.02] (no common factor; the estimates adapt from there).
    const double preset[] = {0.2, 0.2, 0.02, 0.01, -1.5, 0.5, 0.05, -0.02};
    const double truth[] = {0.25, 0.3, 0.0, 0.0, -2.0, 0.8, 0.0, 0.0};
    for (int i = 0; i < order; ++i) {
        p.theta0.coef(i) = (mode == 1 ? truth : preset)[i];
        p.theta0.coef(order + i) = (mode == 1 ? truth : preset)[4 + i];
    }
    if (mode == 1) {
        p.epsilon = 1e-6;
        if (order > 2) // keep B and A(1 - z^-1) coprime: tiny extra coefficients
            for (int i = 2; i < order; ++i) {
                p.theta0.coef(i) = 0.01 / i;
                p.theta0.coef(order + i) = -0.01 / i;
            }
    }
    if (mode == 2) {
        p.fixedWeights = true;
        const DiophantineSolution s =
            solveDiophantine(Poly{1.0, -2.0, 0.8}, Poly{0.25, 0.3}, Poly{1.0, -0.8, 0.16});
        const int dq = p.nb > 2 ? p.nb - 2 : 0;
        p.pFixed.resize(p.na + 1);
        for (int i = 0; i < 3; ++i)
            p.pFixed.coef(i) = s.p[i];
        p.qFixed.resize(dq + 1);
        p.qFixed.coef(0) = s.qPrime[0];
    }
    return p;
}

struct Figure
{
    double cpu = 0.0, wall = 0.0; ///< ns per step
};

Figure medianOf(std::vector<Figure> v)
{
    std::vector<double> c, w;
    for (const Figure &f : v) {
        c.push_back(f.cpu);
        w.push_back(f.wall);
    }
    return {median(c), median(w)};
}

/// Nanoseconds per closed-loop cycle (controller + plant), median of 5 repeats.
Figure loopNs(const RiasmcParams *params, long steps, double *checksum,
              double *solvedShare = nullptr, bool *finite = nullptr)
{
    std::vector<Figure> figures;
    for (int r = 0; r < 5; ++r) {
        Section5Plant plant(0.05, 1 + r);
        std::unique_ptr<RiasmcController> c;
        if (params)
            c = std::make_unique<RiasmcController>(*params);
        const Timer timer;
        for (long k = 0; k < steps; ++k) {
            const double ref = (k / 50) % 2 ? -1.0 : 1.0;
            const double u = c ? c->step(plant.output(), ref) : 0.1 * ref - 0.5 * plant.output();
            plant.advance(u);
        }
        figures.push_back({timer.cpuNs() / steps, timer.wallNs() / steps});
        *checksum += plant.output();
        if (c && r == 0 && solvedShare) {
            // Untimed replay: the share of steps whose theta moved (those solve step 9).
            Section5Plant again(0.05, 1);
            RiasmcController d(*params);
            long moved = 0;
            for (long k = 0; k < steps; ++k) {
                const Poly before = d.state().theta;
                const double u = d.step(again.output(), (k / 50) % 2 ? -1.0 : 1.0);
                again.advance(u);
                moved += Poly::maxAbsDifference(before, d.state().theta) != 0.0;
            }
            *solvedShare = double(moved) / double(steps);
            *finite = std::isfinite(again.output());
        }
    }
    return medianOf(figures);
}

Figure solveNs(int order, long repeats, double *checksum)
{
    const int na = order, nb = order;
    Poly a, b;
    a.resize(na + 1);
    a.coef(0) = 1.0;
    for (int j = 1; j <= na; ++j)
        a.coef(j) = j == 1 ? -1.5 : 0.1 / j;
    b.resize(nb);
    for (int i = 0; i < nb; ++i)
        b.coef(i) = 0.25 / (i + 1);
    const Poly gamma{1.0, -0.8, 0.16};
    std::vector<Figure> figures;
    for (int r = 0; r < 5; ++r) {
        const Timer timer;
        for (long i = 0; i < repeats; ++i) {
            b.coef(0) = 0.25 + 1e-9 * static_cast<double>(i & 1023); // not hoisted
            const DiophantineSolution s = solveDiophantine(a, b, gamma);
            *checksum += s.p[0];
        }
        figures.push_back({timer.cpuNs() / repeats, timer.wallNs() / repeats});
    }
    return medianOf(figures);
}

} // namespace

int main()
{
    const long steps = stepsFromEnv();
    double checksum = 0.0;
    std::printf("bench_core: %ld closed-loop steps per repeat (Section V plant), median of 5;\n"
                "  ns per step in CPU time of the thread (wall time in brackets)\n",
                steps);
    const Figure plant = loopNs(nullptr, steps, &checksum);
    std::printf("  plant alone (advance + output): %.1f ns (%.1f) per step, subtracted below\n",
                plant.cpu, plant.wall);
    const char *modes[] = {"online", "online, solving every step", "fixed"};
    for (int order : {2, 4}) {
        for (int mode : {0, 1, 2}) {
            const RiasmcParams p = paramsFor(order, mode);
            double share = 0.0;
            bool finite = true;
            const Figure f = loopNs(&p, steps, &checksum, &share, &finite);
            std::printf("  step() (%d, %d) %s weights: %.1f ns (%.1f) per step%s\n", order, order,
                        modes[mode], f.cpu - plant.cpu, f.wall - plant.wall,
                        order == 2 && mode == 0 ? "   target <= 200 ns" : "");
            std::printf("      theta moved (step 9 solved) in %.1f %% of the steps%s\n",
                        mode == 2 ? 0.0 : 100.0 * share,
                        finite ? "" : "; the loop did NOT stay finite");
        }
    }
    for (int order : {2, 4}) {
        const Figure f = solveNs(order, steps, &checksum);
        std::printf("  Diophantine solve alone (%d, %d), n = %2d: %7.1f ns (%7.1f)\n", order, order,
                    sylvesterSize(order, order), f.cpu, f.wall);
    }
    std::printf("  (checksum %.6g)\n", checksum);
    return 0;
}
