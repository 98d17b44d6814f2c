#include "devices/common/first_order_plant.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace riasmc::dev {

namespace {

void requirePositive(const char *what, double value)
{
    if (!(value > 0.0) || !std::isfinite(value))
        throw std::invalid_argument(std::string("first-order plant: ") + what + " = " +
                                    std::to_string(value) +
                                    " s is invalid: expected a finite value > 0");
}

} // namespace

FirstOrderPlant::FirstOrderPlant(double gain, double tau, double period, double y0,
                                 const char *outputUnit, const char *inputUnit)
    : m_gain(gain), m_tau(tau), m_period(period), m_y0(y0), m_a(0.0), m_y(y0),
      m_outputUnit(outputUnit), m_inputUnit(inputUnit)
{
    requirePositive("tau", tau);
    requirePositive("period", period);
    if (!std::isfinite(gain) || !std::isfinite(y0))
        throw std::invalid_argument("first-order plant: gain and y0 must be finite");
    m_a = std::exp(-m_period / m_tau);
}

void FirstOrderPlant::reset()
{
    m_y = m_y0;
    m_k = 0;
}

void FirstOrderPlant::advance(double u)
{
    m_y = m_a * m_y + (1.0 - m_a) * m_gain * u;
    ++m_k;
}

} // namespace riasmc::dev
