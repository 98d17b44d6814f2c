#include "devices/ethercat/sim/first_order_plant.h"

#include <cmath>

namespace riasmc::ec::sim {

FirstOrderPlant::FirstOrderPlant(double gain, double timeConstant, double samplePeriod)
    : m_gain(gain), m_timeConstant(timeConstant), m_samplePeriod(samplePeriod),
      m_a(std::exp(-samplePeriod / timeConstant))
{
}

void FirstOrderPlant::reset()
{
    m_y = 0.0;
    m_k = 0;
}

void FirstOrderPlant::advance(double u)
{
    m_y = m_a * m_y + (1.0 - m_a) * m_gain * u;
    ++m_k;
}

} // namespace riasmc::ec::sim
