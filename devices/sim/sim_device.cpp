#include "devices/sim/sim_device.h"

#include <cmath>
#include <stdexcept>

namespace riasmc::sim {

dev::DeviceInfo SimDevice::describe()
{
    dev::DeviceInfo info;
    info.name = "sim";
    info.displayName = "Simulated plant";
    info.version = "1.0";
    info.yRange = {-1e300, 1e300};
    info.uRange = {-1e300, 1e300};
    info.simulatesPlant = true;
    return info;
}

SimDevice::SimDevice() = default;
SimDevice::~SimDevice()
{
    cleanup();
}

dev::DeviceInfo SimDevice::info() const
{
    dev::DeviceInfo info = describe();
    if (!m_plant)
        return info;
    info.displayName = std::string("Simulated plant: ") + m_plant->typeName();
    info.yUnit = m_plant->outputUnit();
    info.uUnit = m_plant->inputUnit();
    info.samplePeriods = {m_plant->samplePeriod()};
    // The device's input is the plant's output and its output the plant's input (range and
    // all: the SMA rig's current driver, 0..0.4 A); an unbounded end stays the default's.
    info.yName = m_plant->outputName();
    info.uName = m_plant->inputName();
    if (std::isfinite(m_plant->inputMin()))
        info.uRange.min = m_plant->inputMin();
    if (std::isfinite(m_plant->inputMax()))
        info.uRange.max = m_plant->inputMax();
    for (int i = 0; i < m_plant->extraCount() && i < dev::kMaxDeviceExtra; ++i)
        info.extraColumns.emplace_back(m_plant->extraName(i));
    return info;
}

dev::DeviceStats SimDevice::stats() const
{
    dev::DeviceStats s;
    s.framesReceived = m_reads;
    s.framesSent = m_writes;
    return s;
}

dev::Result SimDevice::doConfigure(const dev::Settings &settings)
{
    return doConfigurePlant(settings, PlantConfig{});
}

dev::Result SimDevice::doConfigurePlant(const dev::Settings &, const PlantConfig &plant)
{
    try {
        m_plant = makePlant(plant);
    } catch (const std::invalid_argument &e) {
        return dev::Result::failure(e.what());
    }
    return dev::Result::success();
}

dev::Result SimDevice::doActivate()
{
    return dev::Result::success();
}

dev::Result SimDevice::doDeactivate()
{
    return dev::Result::success();
}

void SimDevice::doCleanup()
{
    m_plant.reset();
}

dev::IoStatus SimDevice::doRead(double, dev::Measurement &out)
{
    out.y = m_plant->output();
    out.deviceTime = m_plant->time();
    const int n =
        m_plant->extraCount() < dev::kMaxDeviceExtra ? m_plant->extraCount() : dev::kMaxDeviceExtra;
    out.nExtra = n;
    for (int i = 0; i < n; ++i)
        out.extra[i] = m_plant->extraValue(i);
    ++m_reads;
    return dev::IoStatus::Ok;
}

dev::IoStatus SimDevice::doWrite(double, double u)
{
    m_plant->advance(u);
    ++m_writes;
    return dev::IoStatus::Ok;
}

} // namespace riasmc::sim
