// The Qt plugin riasmc_device_serial: loads through QPluginLoader with the versioned IID,
// describes the backend, and creates working devices (end to end against the simulator).
#include "devices/device_plugin.h"
#include "devices/serial/sim/serial_simulator.h"

#include <QDir>
#include <QJsonObject>
#include <QPluginLoader>
#include <QTest>

using namespace riasmc::dev;

namespace {
QString pluginFile()
{
    QString dir = qEnvironmentVariable("RIASMC_PLUGIN_PATH");
    if (dir.isEmpty())
        dir = QStringLiteral(RIASMC_BIN_DIR "/plugins");
    return QDir(dir).filePath(QStringLiteral("riasmc_device_serial.so"));
}
} // namespace

class TestSerialPlugin : public QObject
{
    Q_OBJECT
private slots:
    void loadsWithTheVersionedIid()
    {
        QPluginLoader loader(pluginFile());
        QCOMPARE(loader.metaData().value("IID").toString(),
                 QStringLiteral(RIASMC_DEVICE_FACTORY_IID));
        QCOMPARE(loader.metaData().value("MetaData").toObject().value("name").toString(),
                 QStringLiteral("serial"));
        QVERIFY2(loader.load(), qPrintable(loader.errorString()));
        auto *factory = qobject_cast<DeviceFactory *>(loader.instance());
        QVERIFY(factory);
        const DeviceInfo info = factory->describe();
        QCOMPARE(info.name, std::string("serial"));
        std::vector<std::string> keys;
        for (const SettingSpec &s : info.settings)
            keys.push_back(s.key);
        QCOMPARE(keys, (std::vector<std::string>{"port", "baud", "timeout_ms", "boot_ms",
                                                 "watchdog_ms", "rate_hz"}));
        // Every default is valid under its own schema.
        Settings defaults;
        QVERIFY(Device::validateSettings(info, {}, &defaults).ok);
        QCOMPARE(defaults.size(), info.settings.size());
    }
    void createdDeviceTalksToTheSimulator()
    {
        QPluginLoader loader(pluginFile());
        QVERIFY2(loader.load(), qPrintable(loader.errorString()));
        auto *factory = qobject_cast<DeviceFactory *>(loader.instance());
        QVERIFY(factory);
        riasmc::serial::SerialSimulator sim;
        QVERIFY(sim.start());
        std::unique_ptr<Device> device = factory->create();
        QCOMPARE(device->state(), DeviceState::Unconfigured);
        const Result r = device->configure({{"port", sim.slavePath()}});
        QVERIFY2(r.ok, r.message.c_str());
        QVERIFY(device->activate().ok);
        QTRY_VERIFY_WITH_TIMEOUT(sim.armed(), 500);
        // An armed device must be fed within its watchdog (100 ms): write every 10 ms.
        int fresh = 0;
        for (int i = 0; i < 30; ++i) {
            QCOMPARE(device->write(0, 0.5), IoStatus::Ok);
            QTest::qWait(10);
            Measurement m;
            const IoStatus st = device->read(0, m);
            QVERIFY(st == IoStatus::Ok || st == IoStatus::Stale);
            fresh += st == IoStatus::Ok;
        }
        QVERIFY(fresh > 10);
        QCOMPARE(sim.currentOutput(), 0.5f);
        QVERIFY(device->deactivate().ok);
        QTRY_COMPARE_WITH_TIMEOUT(sim.currentOutput(),
                                  riasmc::serial::SimulatorOptions::defaultInfo().safeOutput, 500);
        device.reset(); // the device must go before its plugin's code
    }
};

QTEST_GUILESS_MAIN(TestSerialPlugin)
#include "tst_serial_plugin.moc"
