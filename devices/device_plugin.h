#pragma once
// The Qt plugin interface of a device backend. Plugins are used only as factories: the
// Device they create is Qt-free. The IID is versioned; a plugin built against another major
// version is refused by the loader.

#include "devices/device.h"

#include <QtPlugin>
#include <memory>

namespace riasmc::dev {

class DeviceFactory
{
public:
    virtual ~DeviceFactory() = default;
    /// The backend's description (same as create()->info()).
    virtual DeviceInfo describe() const = 0;
    /// A new, unconfigured device.
    virtual std::unique_ptr<Device> create() const = 0;
};

} // namespace riasmc::dev

#define RIASMC_DEVICE_FACTORY_IID "org.riasmc.tuner.DeviceFactory/2"
Q_DECLARE_INTERFACE(riasmc::dev::DeviceFactory, RIASMC_DEVICE_FACTORY_IID)
