// The plugin loader path: riasmc_device_ethercat loads from RIASMC_PLUGIN_PATH with
// QPluginLoader, carries its metadata, implements the versioned factory interface, and its
// factory creates an unconfigured EtherCAT device whose schema validates settings.

#include "devices/device_plugin.h"

#include <QDir>
#include <QJsonObject>
#include <QPluginLoader>
#include <QtTest>

using namespace riasmc::dev;

class TestEthercatPlugin : public QObject
{
    Q_OBJECT

private slots:
    void loadsAndCreatesDevice();
};

void TestEthercatPlugin::loadsAndCreatesDevice()
{
    QString dir = qEnvironmentVariable("RIASMC_PLUGIN_PATH");
    if (dir.isEmpty())
        dir = QStringLiteral(RIASMC_BIN_DIR "/plugins");
    QPluginLoader loader(QDir(dir).absoluteFilePath("riasmc_device_ethercat.so"));
    QCOMPARE(loader.metaData().value("IID").toString(), QString(RIASMC_DEVICE_FACTORY_IID));
    const QJsonObject meta = loader.metaData().value("MetaData").toObject();
    QCOMPARE(meta.value("name").toString(), QString("ethercat"));
    QObject *instance = loader.instance();
    QVERIFY2(instance, qPrintable(loader.errorString()));
    auto *factory = qobject_cast<DeviceFactory *>(instance);
    QVERIFY(factory);
    const DeviceInfo info = factory->describe();
    QCOMPARE(info.name, std::string("ethercat"));
    QCOMPARE(info.yUnit, std::string("m"));
    QCOMPARE(info.uUnit, std::string("A"));
    QCOMPARE(info.safeOutput, 0.0);
    std::unique_ptr<Device> device = factory->create();
    QVERIFY(device);
    QCOMPARE(device->state(), DeviceState::Unconfigured);
    QCOMPARE(device->info().name, info.name);
    QCOMPARE(device->info().settings.size(), info.settings.size());
    // The schema: defaults filled in, bad values named with their valid range.
    Settings full;
    QVERIFY(Device::validateSettings(info, {}, &full));
    QCOMPARE(std::get<std::string>(full.at("transport")), std::string("udp"));
    QCOMPARE(std::get<long long>(full.at("port")), 34980LL);
    const Result bad = Device::validateSettings(info, {{"output_channel", 3LL}}, nullptr);
    QVERIFY(!bad.ok);
    QVERIFY2(QString::fromStdString(bad.message).contains("device.output_channel = 3") &&
                 QString::fromStdString(bad.message).contains("1..2"),
             bad.message.c_str());
    // write() before configure/activate never reaches hardware.
    QCOMPARE(device->write(0.0, 0.1), IoStatus::Refused);
}

QTEST_GUILESS_MAIN(TestEthercatPlugin)
#include "tst_ethercat_plugin.moc"
