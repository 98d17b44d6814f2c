// The simulated-plant backend as a Qt plugin (a factory only).
#include "devices/device_plugin.h"
#include "devices/sim/sim_device.h"

#include <QObject>

namespace riasmc::sim {

class SimPlugin : public QObject, public dev::DeviceFactoryOf<SimDevice>
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "sim.json")
    Q_INTERFACES(riasmc::dev::DeviceFactory)
};

} // namespace riasmc::sim

#include "sim_plugin.moc"
