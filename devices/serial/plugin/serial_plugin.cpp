#include "devices/serial/plugin/serial_plugin.h"

#include "devices/serial/host/serial_device.h"

namespace riasmc::dev {

DeviceInfo SerialDeviceFactory::describe() const
{
    return SerialDevice::describe();
}

std::unique_ptr<Device> SerialDeviceFactory::create() const
{
    return std::make_unique<SerialDevice>();
}

} // namespace riasmc::dev
