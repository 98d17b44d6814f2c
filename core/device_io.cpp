#include "core/device_io.h"

#include <algorithm>

namespace riasmc {

DeviceIo::DeviceIo(dev::Device &device) : m_device(device), m_safe(device.info().safeOutput) {}

LoopIo::Status DeviceIo::read(double t, double &y, Sample &sample)
{
    dev::Measurement m;
    const dev::IoStatus st = m_device.read(t, m);
    y = m.y;
    const int n = std::min(m.nExtra, kMaxExtra);
    sample.nExtra = n;
    for (int i = 0; i < n; ++i)
        sample.extra[i] = m.extra[i];
    switch (st) {
    case dev::IoStatus::Ok:
        return Status::Ok;
    case dev::IoStatus::Stale:
        return Status::Stale;
    case dev::IoStatus::Refused:
    case dev::IoStatus::Error:
        break;
    }
    return Status::Error;
}

LoopIo::Status DeviceIo::write(double t, double u)
{
    const dev::IoStatus st = m_device.write(t, u);
    return (st == dev::IoStatus::Ok || st == dev::IoStatus::Stale) ? Status::Ok : Status::Error;
}

void DeviceIo::goSafe()
{
    m_device.deactivate();
}

std::string DeviceIo::errorText() const
{
    const std::string e = m_device.lastError();
    if (!e.empty())
        return e;
    return std::string("device is ") + dev::toString(m_device.state());
}

} // namespace riasmc
