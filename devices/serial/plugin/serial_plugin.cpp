// The Qt plugin of the serial backend: a thin factory over SerialDevice (all logic lives in
// the riasmc_serial_host and riasmc_serial_codec static libraries, which the tests link).
//
// Threading: describe() and create() are non-real-time; call them from the owner thread.
#include "devices/device_plugin.h"
#include "devices/serial/host/serial_device.h"

#include <QObject>

namespace riasmc::dev {

class SerialDeviceFactory : public QObject, public DeviceFactoryOf<SerialDevice>
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "serial.json")
    Q_INTERFACES(riasmc::dev::DeviceFactory)
};

} // namespace riasmc::dev

#include "serial_plugin.moc"
