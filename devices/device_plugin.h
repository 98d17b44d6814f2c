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

/// The factory of a backend's Device class D (D::describe(): its description before
/// configuration). A backend's plugin class adds only its Qt plugin metadata:
///   class MyPlugin : public QObject, public dev::DeviceFactoryOf<MyDevice>
///   { Q_OBJECT Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "my.json")
///     Q_INTERFACES(riasmc::dev::DeviceFactory) };
template <class D> class DeviceFactoryOf : public DeviceFactory
{
public:
    DeviceInfo describe() const override { return D::describe(); }
    std::unique_ptr<Device> create() const override { return std::make_unique<D>(); }
};

} // namespace riasmc::dev

#define RIASMC_DEVICE_FACTORY_IID "org.riasmc.tuner.DeviceFactory/2"
Q_DECLARE_INTERFACE(riasmc::dev::DeviceFactory, RIASMC_DEVICE_FACTORY_IID)
