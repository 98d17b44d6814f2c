#include "devices/ethercat/ec_process_mapping.h"

#include "devices/ethercat/ec_protocol.h"

#include <cmath>
#include <sstream>

namespace riasmc::ec {

namespace {
std::string num(double v)
{
    std::ostringstream os;
    os << v;
    return os.str();
}
} // namespace

dev::Result EcProcessMapping::configure(const EcMappingSettings &s)
{
    if (s.outputChannel < 1 || s.outputChannel > kEl4102Channels)
        return dev::Result::failure("EL4102 output channel " + std::to_string(s.outputChannel) +
                                    " is invalid (valid: 1..2)");
    if (s.inputChannel < 1 || s.inputChannel > kEl3102Channels)
        return dev::Result::failure("EL3102 input channel " + std::to_string(s.inputChannel) +
                                    " is invalid (valid: 1..2)");
    if (!(s.viGain > 0.0) || !std::isfinite(s.viGain))
        return dev::Result::failure("V/I converter gain " + num(s.viGain) +
                                    " A/V is invalid (valid: a finite number > 0)");
    if (!(s.potGain != 0.0) || !std::isfinite(s.potGain))
        return dev::Result::failure("potentiometer gain " + num(s.potGain) +
                                    " m/V is invalid (valid: a finite number other than 0)");
    if (!(s.outputFullScaleVolts > 0.0) || !(s.inputFullScaleVolts > 0.0))
        return dev::Result::failure("full-scale voltages must be > 0 (got output " +
                                    num(s.outputFullScaleVolts) + " V, input " +
                                    num(s.inputFullScaleVolts) + " V)");
    if (!std::isfinite(s.potZeroVolts))
        return dev::Result::failure("potentiometer zero " + num(s.potZeroVolts) +
                                    " V is invalid (valid: a finite number)");
    m_settings = s;
    return dev::Result::success();
}

double EcProcessMapping::minDisplacement() const
{
    const double a =
        m_settings.potGain * (-m_settings.inputFullScaleVolts - m_settings.potZeroVolts);
    const double b =
        m_settings.potGain * (m_settings.inputFullScaleVolts - m_settings.potZeroVolts);
    return a < b ? a : b;
}

double EcProcessMapping::maxDisplacement() const
{
    const double a =
        m_settings.potGain * (-m_settings.inputFullScaleVolts - m_settings.potZeroVolts);
    const double b =
        m_settings.potGain * (m_settings.inputFullScaleVolts - m_settings.potZeroVolts);
    return a < b ? b : a;
}

std::int16_t EcProcessMapping::currentToCounts(double amps) const
{
    if (!std::isfinite(amps))
        return 0;
    const double volts = amps / m_settings.viGain;
    double c = std::round(volts / m_settings.outputFullScaleVolts * kAnalogFullScaleCounts);
    if (c < 0.0)
        c = 0.0;
    if (c > kAnalogFullScaleCounts)
        c = kAnalogFullScaleCounts;
    return static_cast<std::int16_t>(c);
}

double EcProcessMapping::countsToCurrent(std::int16_t counts) const
{
    return counts * m_settings.outputFullScaleVolts / kAnalogFullScaleCounts * m_settings.viGain;
}

double EcProcessMapping::countsToDisplacement(std::int16_t counts) const
{
    const double volts = counts * m_settings.inputFullScaleVolts / kAnalogFullScaleCounts;
    return m_settings.potGain * (volts - m_settings.potZeroVolts);
}

std::int16_t EcProcessMapping::displacementToCounts(double metres) const
{
    const double volts = metres / m_settings.potGain + m_settings.potZeroVolts;
    double c = std::round(volts / m_settings.inputFullScaleVolts * kAnalogFullScaleCounts);
    if (c < -32768.0)
        c = -32768.0;
    if (c > 32767.0)
        c = 32767.0;
    return static_cast<std::int16_t>(c);
}

void EcProcessMapping::writeOutput(std::uint8_t *el4102Outputs, double amps) const
{
    putI16(el4102Outputs + kEl4102BytesPerChannel * (m_settings.outputChannel - 1),
           currentToCounts(amps));
}

double EcProcessMapping::readInput(const std::uint8_t *el3102Inputs, std::uint8_t *status) const
{
    const std::uint8_t *ch = el3102Inputs + kEl3102BytesPerChannel * (m_settings.inputChannel - 1);
    if (status)
        *status = ch[0];
    return countsToDisplacement(getI16(ch + 1));
}

} // namespace riasmc::ec
