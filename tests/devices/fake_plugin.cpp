// The fake device as a real Qt plugin module, to test discovery and a device failing in a
// real `riasmc-tuner run`.
#include "devices/device_plugin.h"
#include "fake_device.h"

#include <QObject>

class FakePlugin : public QObject, public riasmc::dev::DeviceFactory
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "fake.json")
    Q_INTERFACES(riasmc::dev::DeviceFactory)
public:
    riasmc::dev::DeviceInfo describe() const override { return riasmc::test::FakeDevice().info(); }
    std::unique_ptr<riasmc::dev::Device> create() const override
    {
        return std::make_unique<riasmc::test::FakeDevice>();
    }
};

#include "fake_plugin.moc"
