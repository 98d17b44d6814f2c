// Benchmark of the core: ns per RiasmcController::step() in closed loop with the paper's
// Section V plant (the plant's own cost measured separately and subtracted), at (na, nb) =
// (2, 2) and (4, 4), online and fixed weights; and ns per Diophantine solve alone. Median of
// several repeats (the machine may be loaded). Prints; asserts nothing about time.
// Run: build/release/bin/bench_core   (RIASMC_BENCH_STEPS=N, default 2000000)
#include "core/diophantine.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

using namespace riasmc;

namespace {

using Clock = std::chrono::steady_clock;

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

RiasmcParams paramsFor(int order, bool fixed)
{
    RiasmcParams p; // Section V defaults at (2, 2)
    p.epsilon = 1.5;
    p.chiBar = 1.05;
    p.gamma = Poly{1.0, -0.8, 0.16};
    if (order == 2) {
        p.theta0 = Poly{0.2, 0.2, -1.5, 0.5};
    } else {
        p.na = order;
        p.nb = order;
        p.theta0.resize(2 * order);
        for (int i = 0; i < 2 * order; ++i)
            p.theta0.coef(i) = i < order ? 0.2 / (i + 1) : (i == order ? -1.5 : 0.1);
    }
    if (fixed) {
        p.fixedWeights = true;
        const int dq = p.nb > 2 ? p.nb - 2 : 0;
        p.pFixed.resize(p.na + 1);
        p.pFixed.coef(0) = 1.0;
        p.qFixed.resize(dq + 1);
        p.qFixed.coef(0) = 0.5;
    }
    return p;
}

/// Nanoseconds per closed-loop cycle (controller + plant), median of 5 repeats.
double loopNs(const RiasmcParams *params, long steps, double *checksum)
{
    std::vector<double> ns;
    for (int r = 0; r < 5; ++r) {
        Section5Plant plant(0.05, 1 + r);
        std::unique_ptr<RiasmcController> c;
        if (params)
            c = std::make_unique<RiasmcController>(*params);
        const auto t0 = Clock::now();
        for (long k = 0; k < steps; ++k) {
            const double ref = (k / 50) % 2 ? -1.0 : 1.0;
            const double u = c ? c->step(plant.output(), ref) : 0.1 * ref - 0.5 * plant.output();
            plant.advance(u);
        }
        const auto t1 = Clock::now();
        *checksum += plant.output();
        ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / steps);
    }
    return median(ns);
}

double solveNs(int order, long repeats, double *checksum)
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
    std::vector<double> ns;
    for (int r = 0; r < 5; ++r) {
        const auto t0 = Clock::now();
        for (long i = 0; i < repeats; ++i) {
            b.coef(0) = 0.25 + 1e-9 * static_cast<double>(i & 1023); // not hoisted
            const DiophantineSolution s = solveDiophantine(a, b, gamma);
            *checksum += s.p[0];
        }
        const auto t1 = Clock::now();
        ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / repeats);
    }
    return median(ns);
}

} // namespace

int main()
{
    const long steps = stepsFromEnv();
    double checksum = 0.0;
    std::printf("bench_core: %ld closed-loop steps per repeat (Section V plant), median of 5\n",
                steps);
    const double plantNs = loopNs(nullptr, steps, &checksum);
    std::printf("  plant alone (advance + output): %.1f ns per step (subtracted below)\n", plantNs);
    for (int order : {2, 4}) {
        for (bool fixed : {false, true}) {
            const RiasmcParams p = paramsFor(order, fixed);
            const double ns = loopNs(&p, steps, &checksum) - plantNs;
            std::printf("  step() (%d, %d) %-7s weights: %7.1f ns per step%s\n", order, order,
                        fixed ? "fixed" : "online", ns,
                        order == 2 && !fixed ? "   (target <= 200 ns)" : "");
        }
    }
    for (int order : {2, 4})
        std::printf("  Diophantine solve alone (%d, %d), n = %d: %7.1f ns\n", order, order,
                    sylvesterSize(order, order), solveNs(order, steps, &checksum));
    std::printf("  (checksum %.6g)\n", checksum);
    return 0;
}
