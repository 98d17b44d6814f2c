// A plugin for another interface version: the loader must refuse it by its IID.
#include <QObject>
#include <QtPlugin>

class OtherInterface
{
public:
    virtual ~OtherInterface() = default;
    virtual int answer() const = 0;
};
#define OTHER_IID "org.riasmc.tuner.DeviceFactory/0"
Q_DECLARE_INTERFACE(OtherInterface, OTHER_IID)

class WrongIidPlugin : public QObject, public OtherInterface
{
    Q_OBJECT
    Q_PLUGIN_METADATA(IID OTHER_IID)
    Q_INTERFACES(OtherInterface)
public:
    int answer() const override { return 42; }
};

#include "wrong_iid_plugin.moc"
