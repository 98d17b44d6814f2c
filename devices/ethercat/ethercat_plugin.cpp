// The Qt plugin of the EtherCAT backend: a thin factory over EthercatDevice
// (riasmc_ethercat static library). Loaded by the engine with QPluginLoader from
// bin/plugins (riasmc_device_ethercat.so).
//
// Threading: describe() and create() are non-real-time (GUI/CLI thread).
#include "devices/device_plugin.h"
#include "devices/ethercat/ethercat_device.h"

#include <QObject>

namespace riasmc::ec {

class EthercatDeviceFactory : public QObject, public dev::DeviceFactoryOf<EthercatDevice>
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "ethercat.json")
    Q_INTERFACES(riasmc::dev::DeviceFactory)
};

} // namespace riasmc::ec

#include "ethercat_plugin.moc"
