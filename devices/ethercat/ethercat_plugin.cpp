#include "devices/ethercat/ethercat_plugin.h"

#include "devices/ethercat/ethercat_device.h"

namespace riasmc::ec {

dev::DeviceInfo EthercatDeviceFactory::describe() const
{
    return EthercatDevice::describe();
}

std::unique_ptr<dev::Device> EthercatDeviceFactory::create() const
{
    return std::make_unique<EthercatDevice>();
}

} // namespace riasmc::ec
