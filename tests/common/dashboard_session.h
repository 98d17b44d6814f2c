#pragma once
// The GUI benchmarks' session driver (tests/ui bench_*): the real dashboard as the GUI shows
// an SMA run at 1 kHz (displacement in m, current in 0..0.4 A), 1280 x 800, shown offscreen,
// fed with synthetic samples of such a run (set-point steps every 15 s, noise, adapting
// estimates); and the figures the benchmarks print (percentiles, the process's memory).
#include "ui/dashboard.h"

#include <QFile>
#include <QtTest>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace riasmc::test {

/// Sample k of the synthetic SMA-like run (1 kHz); rng draws its noise.
inline Sample syntheticSmaSample(long k, std::mt19937 &rng)
{
    std::normal_distribution<double> noise(0.0, 1e-5);
    const double t = k * 0.001;
    Sample s;
    s.k = k;
    s.t = t;
    s.yRef = (static_cast<long>(t / 15.0) % 2 ? 0.005 : 0.002);
    s.y = s.yRef * (1.0 - std::exp(-std::fmod(t, 15.0))) + noise(rng);
    s.u = std::clamp(0.2 + 0.2 * std::sin(t), 0.0, 0.4);
    s.e = noise(rng) * 10;
    s.sigmaHat = 1e-5 * (1 - std::exp(-t));
    s.zetaHat = s.e * 0.9;
    s.chi = std::abs(s.e) < 1e-4 ? 1 : 0;
    s.lambda = s.chi ? 0 : 0.5;
    s.s = noise(rng);
    s.nb = 2;
    s.na = 2;
    s.theta[0] = -6e-6 + 1e-7 * std::sin(t);
    s.theta[1] = 2.4e-5;
    s.theta[2] = -0.5027 + 1e-4 * std::cos(t);
    s.theta[3] = -0.4969;
    return s;
}

/// The p-quantile (0..1) of v, nearest rank below; 0 for none.
inline double percentile(std::vector<double> v, double p)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

/// A kB figure of /proc/self/status (field "VmRSS:", "VmHWM:"), -1 if unreadable.
inline long procStatusKb(const char *field)
{
    QFile f(QStringLiteral("/proc/self/status"));
    if (!f.open(QIODevice::ReadOnly))
        return -1;
    for (const QByteArray &line : f.readAll().split('\n'))
        if (line.startsWith(field))
            return line.mid(int(std::strlen(field))).trimmed().split(' ').first().toLong();
    return -1;
}

/// The benchmark's length in hours: RIASMC_BENCH_HOURS, else 8.
inline double benchHours()
{
    return qEnvironmentVariableIsSet("RIASMC_BENCH_HOURS")
               ? qEnvironmentVariable("RIASMC_BENCH_HOURS").toDouble()
               : 8.0;
}

/// The dashboard of a 1 kHz SMA run, shown, and the synthetic run that feeds it.
class DashboardSession
{
public:
    explicit DashboardSession(ui::Dashboard::Window window)
    {
        ui::PlotSetup setup;
        setup.yName = QStringLiteral("displacement");
        setup.yUnit = QStringLiteral("m");
        setup.uName = QStringLiteral("current");
        setup.uUnit = QStringLiteral("A");
        setup.uMin = 0.0;
        setup.uMax = 0.4;
        setup.samplePeriod = 0.001;
        dashboard.configure(setup);
        dashboard.setWindow(window);
        dashboard.resize(1280, 800);
        dashboard.show();
    }

    /// The next count samples of the run into the dashboard.
    void append(long count)
    {
        for (long i = 0; i < count; ++i, ++m_k)
            dashboard.append(syntheticSmaSample(m_k, m_rng));
    }
    /// Samples appended so far.
    long samples() const { return m_k; }

    ui::Dashboard dashboard;

private:
    std::mt19937 m_rng{1};
    long m_k = 0;
};

} // namespace riasmc::test
