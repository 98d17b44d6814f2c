#include "devices/serial/sim/lag_plant.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace riasmc::serial {

LagPlant::LagPlant(double tau, double gain, double period, double y0)
    : m_tau(tau), m_gain(gain), m_period(period), m_y0(y0), m_y(y0)
{
    if (!(tau > 0.0) || !std::isfinite(tau))
        throw std::invalid_argument("lag plant: tau = " + std::to_string(tau) +
                                    " s is invalid: expected a finite value > 0");
    if (!(period > 0.0) || !std::isfinite(period))
        throw std::invalid_argument("lag plant: period = " + std::to_string(period) +
                                    " s is invalid: expected a finite value > 0");
    m_a = std::exp(-m_period / m_tau);
}

void LagPlant::reset()
{
    m_y = m_y0;
    m_k = 0;
}

void LagPlant::advance(double u)
{
    m_y = m_a * m_y + (1.0 - m_a) * m_gain * u;
    ++m_k;
}

} // namespace riasmc::serial
