// A plugin that needs a symbol nothing provides: loading it fails at dlopen().
#include "devices/device_plugin.h"

#include <QObject>

extern "C" int riasmc_symbol_that_does_not_exist(int);

class MissingSymbolPlugin : public QObject, public riasmc::dev::DeviceFactory
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID RIASMC_DEVICE_FACTORY_IID FILE "fake.json")
    Q_INTERFACES(riasmc::dev::DeviceFactory)
public:
    riasmc::dev::DeviceInfo describe() const override
    {
        riasmc::dev::DeviceInfo i;
        i.name = "missing";
        i.version = std::to_string(riasmc_symbol_that_does_not_exist(1));
        return i;
    }
    std::unique_ptr<riasmc::dev::Device> create() const override { return nullptr; }
};

#include "missing_symbol_plugin.moc"
