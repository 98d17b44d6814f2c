#pragma once
// The paper's Section V benchmark (eq. 53): an open-loop unstable, non-minimum-phase plant
//
//   y(k+1) = 2 y(k) - 0.8 y(k-1) + 0.25 u(k) + 0.3 u(k-1) + zeta(k)
//   zeta(k) = (0.1 u(k) + 0.05 y(k)) / sqrt(1 + u(k)^2 + y(k)^2) + w(k),  w ~ N(0, noiseStd^2)
//
// A = 1 - 2 z^-1 + 0.8 z^-2 (pole at 1.447), B = 0.25 + 0.3 z^-1 (zero at -1.2). Zero
// initial state; the sample period is one unit. The noise is seeded: the same seed gives
// the same run.
//
// Threading: output()/advance() are real-time safe.

#include "core/plant.h"

#include <cstdint>
#include <random>

namespace riasmc {

class Section5Plant final : public Plant
{
public:
    /// samplePeriod only scales time (for pacing); the dynamics are per sample.
    explicit Section5Plant(double noiseStd = 0.05, std::uint64_t seed = 1,
                           double samplePeriod = 1.0);

    const char *typeName() const override { return "paper-section5"; }
    double samplePeriod() const override { return m_samplePeriod; }
    void reset() override;
    double output() const override { return m_y; }
    void advance(double u) override;
    double time() const override { return static_cast<double>(m_k) * m_samplePeriod; }

    int extraCount() const override { return 2; }
    const char *extraName(int i) const override;
    double extraValue(int i) const override;

private:
    double m_noiseStd;
    double m_samplePeriod;
    std::uint64_t m_seed;
    std::mt19937_64 m_rng;
    std::normal_distribution<double> m_normal{0.0, 1.0};
    long m_k = 0;
    double m_y = 0.0, m_yPrev = 0.0, m_uPrev = 0.0;
    double m_lastZeta = 0.0, m_lastW = 0.0;
};

} // namespace riasmc
