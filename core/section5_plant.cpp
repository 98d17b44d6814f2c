#include "core/section5_plant.h"

#include <cmath>

namespace riasmc {

Section5Plant::Section5Plant(double noiseStd, std::uint64_t seed, double samplePeriod)
    : m_noiseStd(noiseStd), m_samplePeriod(samplePeriod), m_seed(seed)
{
    reset();
}

void Section5Plant::reset()
{
    m_rng.seed(m_seed);
    m_normal.reset();
    m_k = 0;
    m_y = m_yPrev = m_uPrev = 0.0;
    m_lastZeta = m_lastW = 0.0;
}

void Section5Plant::advance(double u)
{
    const double w = m_noiseStd > 0.0 ? m_noiseStd * m_normal(m_rng) : 0.0;
    const double zeta = (0.1 * u + 0.05 * m_y) / std::sqrt(1.0 + u * u + m_y * m_y) + w;
    const double next = 2.0 * m_y - 0.8 * m_yPrev + 0.25 * u + 0.3 * m_uPrev + zeta;
    m_yPrev = m_y;
    m_y = next;
    m_uPrev = u;
    m_lastZeta = zeta;
    m_lastW = w;
    ++m_k;
}

const char *Section5Plant::extraName(int i) const
{
    return i == 0 ? "plant_zeta" : "plant_w";
}

double Section5Plant::extraValue(int i) const
{
    return i == 0 ? m_lastZeta : m_lastW;
}

} // namespace riasmc
