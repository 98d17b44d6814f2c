// Plugin discovery: a fake backend built as a module is found and instantiated; broken
// ones (wrong IID, missing symbol, not a library) are reported without a crash.
#include "devices/plugin_loader.h"

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc::dev;

class TestPluginLoader : public QObject
{
    Q_OBJECT
private slots:
    void fakePluginFoundAndInstantiated()
    {
        PluginRegistry registry;
        registry.scan({FAKE_PLUGIN_DIR});
        QCOMPARE(registry.backendNames(), QStringList{"fake"});
        DeviceFactory *factory = registry.factory("fake");
        QVERIFY(factory);
        QCOMPARE(QString::fromStdString(factory->describe().version), QString("0.9"));
        std::unique_ptr<Device> device = factory->create();
        QVERIFY(device);
        QCOMPARE(QString::fromStdString(device->info().name), QString("fake"));
        QCOMPARE(device->state(), DeviceState::Unconfigured);
    }

    void brokenPluginsReportedAndSkipped()
    {
        PluginRegistry registry;
        registry.scan({BROKEN_PLUGIN_DIR});
        QVERIFY(registry.backendNames().isEmpty());
        QCOMPARE(registry.records().size(), 3);
        QHash<QString, QString> errors;
        for (const PluginRecord &r : registry.records()) {
            QVERIFY(!r.loaded);
            QVERIFY(!r.error.isEmpty());
            errors[QFileInfo(r.path).fileName()] = r.error;
        }
        QVERIFY2(errors["riasmc_test_wrong_iid.so"].contains("wrong interface") &&
                     errors["riasmc_test_wrong_iid.so"].contains("DeviceFactory/0"),
                 qPrintable(errors["riasmc_test_wrong_iid.so"]));
        QVERIFY2(
            errors["riasmc_test_missing_symbol.so"].contains("riasmc_symbol_that_does_not_exist"),
            qPrintable(errors["riasmc_test_missing_symbol.so"]));
        QVERIFY(!errors["not_a_plugin.so"].isEmpty());
    }

    void duplicateBackendRefused()
    {
        QTemporaryDir dir;
        QVERIFY(QFile::copy(QStringLiteral(FAKE_PLUGIN_DIR "/riasmc_test_fake_plugin.so"),
                            dir.filePath("another_fake.so")));
        PluginRegistry registry;
        registry.scan({FAKE_PLUGIN_DIR, dir.path()});
        QCOMPARE(registry.backendNames(), QStringList{"fake"});
        bool refused = false;
        for (const PluginRecord &r : registry.records())
            refused = refused ||
                      (r.path.endsWith("another_fake.so") && r.error.contains("already provided"));
        QVERIFY(refused);
    }

    void searchPathHonoursEnvironment()
    {
        qputenv("RIASMC_PLUGIN_PATH", "/nonexistent/a:/nonexistent/b");
        const QStringList path = PluginRegistry::defaultSearchPath();
        QCOMPARE(path.value(0), QString("/nonexistent/a"));
        QCOMPARE(path.value(1), QString("/nonexistent/b"));
        QVERIFY(path.contains(QCoreApplication::applicationDirPath() + "/plugins"));
    }

    void devicesCommandListsFoundAndSkipped()
    {
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("RIASMC_PLUGIN_PATH", QStringLiteral(FAKE_PLUGIN_DIR ":" BROKEN_PLUGIN_DIR));
        p.setProcessEnvironment(env);
        p.start(QStringLiteral(RIASMC_BIN_DIR "/riasmc-tuner"), {"devices"});
        QVERIFY(p.waitForFinished(30000));
        QCOMPARE(p.exitCode(), 0);
        const QString out = QString::fromUtf8(p.readAllStandardOutput());
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(out.contains(
                     QRegularExpression("^fake\\t0\\.9\\t", QRegularExpression::MultilineOption)),
                 qPrintable(out));
        QVERIFY2(out.contains(QRegularExpression("^sim\\t", QRegularExpression::MultilineOption)),
                 qPrintable(out));
        QVERIFY2(err.contains("riasmc_test_wrong_iid.so") && err.contains("wrong interface"),
                 qPrintable(err));
    }
};

QTEST_GUILESS_MAIN(TestPluginLoader)
#include "tst_plugin_loader.moc"
