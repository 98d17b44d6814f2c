// The device lifecycle and what the engine does when a device fails mid-run.
#include "app/engine/device_io.h"
#include "app/engine/engine.h"
#include "core/plant_factory.h"
#include "core/riasmc_controller.h"
#include "core/sma_plant.h"
#include "devices/sim/sim_device.h"
#include "fake_device.h"

#include <QJsonDocument>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

#include "../common/csv_reader.h"

using namespace riasmc;

class TestDeviceLifecycle : public QObject
{
    Q_OBJECT
private slots:
    void deviceTextIsMadePrintable()
    {
        using dev::printableText;
        QCOMPARE(printableText(std::string("EL3102 2Ch. Ana. Input")),
                 std::string("EL3102 2Ch. Ana. Input"));
        QCOMPARE(printableText(std::string("a\r\nb\x1b[2J\x07\x7f")),
                 std::string("a\\x0d\\x0ab\\x1b[2J\\x07\\x7f"));
        QCOMPARE(printableText(std::string("5 \xc2\xb5m")), std::string("5 \xc2\xb5m")); // µ kept
        QCOMPARE(printableText(std::string("\xc2\x9b")), std::string("\\xc2\\x9b"));     // C1 CSI
        QCOMPARE(printableText(std::string("\xff\xc0\x80")), std::string("\\xff\\xc0\\x80"));
        QCOMPARE(printableText(std::string(300, 'x'), 10), std::string(10, 'x') + "...");
    }

    void writeBeforeActivateIsRefused()
    {
        test::FakeDevice d;
        QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Refused);
        QVERIFY(d.configure({}).ok);
        QCOMPARE(d.state(), dev::DeviceState::Inactive);
        QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Refused);
        QVERIFY(d.hardwareWrites.empty()); // nothing reached the hardware
        QVERIFY(d.activate().ok);
        QCOMPARE(d.write(0.0, 0.3), dev::IoStatus::Ok);
        QCOMPARE(d.hardwareWrites.back(), 0.3);
        QVERIFY(d.configure({}).ok == false); // no reconfiguring an active device
    }

    void deactivateDrivesSafeValue()
    {
        test::FakeDevice d;
        QVERIFY(d.configure({}).ok && d.activate().ok);
        d.write(0.0, 0.35);
        QVERIFY(d.deactivate().ok);
        QCOMPARE(d.hardwareWrites.back(), 0.0);
        QCOMPARE(d.state(), dev::DeviceState::Inactive);
        QCOMPARE(d.write(0.0, 0.2), dev::IoStatus::Refused);
        d.cleanup();
        QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    }

    void settingsValidatedAgainstSchema()
    {
        test::FakeDevice d;
        dev::Result r = d.configure({{"fail_after", 3LL}});
        QVERIFY(!r.ok);
        QVERIFY2(QString::fromStdString(r.message).contains("device.fail_after") &&
                     QString::fromStdString(r.message).contains("fail_at"),
                 r.message.c_str());
        r = d.configure({{"fail_at", -5LL}});
        QVERIFY(!r.ok);
        QVERIFY2(QString::fromStdString(r.message).contains("device.fail_at = -5") &&
                     QString::fromStdString(r.message).contains("-1.."),
                 r.message.c_str());
        r = d.configure({{"fail_at", std::string("soon")}});
        QVERIFY(!r.ok);
        QCOMPARE(d.state(), dev::DeviceState::Unconfigured);
    }

    void simDeviceMatchesPlant()
    {
        sim::SimDevice d;
        riasmc::PlantConfig plant; // the Section V plant, typed
        plant.section5.noiseStd = 0.0;
        QVERIFY(d.configure({}, plant).ok);
        QVERIFY(d.activate().ok);
        QCOMPARE(d.info().samplePeriods.front(), 1.0);
        dev::Measurement m;
        QCOMPARE(d.read(0, m), dev::IoStatus::Ok);
        QCOMPARE(m.y, 0.0);
        d.write(0, 1.0); // y(1) = 0.25 u(0) + zeta(0) = 0.25 + 0.1/sqrt(2)
        d.read(1, m);
        QVERIFY(std::abs(m.y - (0.25 + 0.1 / std::sqrt(2.0))) < 1e-15);
        riasmc::PlantConfig bad;
        bad.section5.samplePeriod = -1.0;
        const dev::Result refused = sim::SimDevice().configure({}, bad);
        QVERIFY(!refused.ok);
        QVERIFY2(QString::fromStdString(refused.message).contains("plant.sample_period_s = -1"),
                 refused.message.c_str());
        // Without a plant: the default PlantConfig (Section V, its noise).
        sim::SimDevice plain;
        QVERIFY(plain.configure({}).ok);
        QCOMPARE(plain.info().displayName, std::string("Simulated plant: paper-section5"));
        QVERIFY(sim::SimDevice::describe().simulatesPlant);
        QVERIFY(sim::SimDevice::describe().settings.empty()); // the plant is no setting
    }

    // The plant reaches the sim backend typed: no JSON text crosses the plugin
    // seam; its range, units, sample period and dynamics are those of the PlantConfig given.
    void simDeviceTakesTypedPlant()
    {
        riasmc::PlantConfig plant;
        plant.type = riasmc::PlantConfig::Type::Sma;
        plant.sma.driverMaxCurrent = 0.25;
        plant.sma.loadKg = 0.8;
        plant.sma.noiseStd = 0.0;
        plant.sma.samplePeriod = 0.01;
        sim::SimDevice d;
        QVERIFY(d.configure({}, plant).ok);
        const dev::DeviceInfo info = d.info();
        QCOMPARE(info.uRange.min, 0.0);
        QCOMPARE(info.uRange.max, 0.25);
        QCOMPARE(info.samplePeriods, std::vector<double>{0.01});
        QCOMPARE(info.uUnit, std::string("A"));
        // The dynamics: step for step those of the plant core's factory builds from it, and
        // not those of the default rig.
        const std::unique_ptr<riasmc::Plant> same = riasmc::makePlant(plant);
        riasmc::PlantConfig defaults;
        defaults.type = riasmc::PlantConfig::Type::Sma;
        defaults.sma.noiseStd = 0.0;
        const std::unique_ptr<riasmc::Plant> other = riasmc::makePlant(defaults);
        QVERIFY(d.activate().ok);
        dev::Measurement m;
        double maxDiffDefault = 0.0;
        for (int k = 0; k < 1500; ++k) { // 15 s at 0.4 A: the wire heats and contracts
            QCOMPARE(d.read(k * 0.01, m), dev::IoStatus::Ok);
            QCOMPARE(m.y, same->output());
            maxDiffDefault = std::max(maxDiffDefault, std::abs(m.y - other->output()));
            d.write(k * 0.01, 0.4);
            same->advance(0.4);
            other->advance(0.4);
        }
        QVERIFY2(maxDiffDefault > 1e-4, qPrintable(QString::number(maxDiffDefault)));
        // A backend that simulates no plant refuses one, and nothing is configured.
        test::FakeDevice hw;
        const dev::Result r = hw.configure({}, plant);
        QVERIFY(!r.ok);
        QVERIFY2(QString::fromStdString(r.message).contains("simulates no plant"),
                 r.message.c_str());
        QCOMPARE(hw.state(), dev::DeviceState::Unconfigured);
    }

    // The device's output range and names are the plant's: the SMA rig's current
    // driver, 0..0.4 A, from core/sma_plant.h, not written into the backend.
    void simDeviceRangeFromThePlant()
    {
        sim::SimDevice d;
        riasmc::PlantConfig sma;
        sma.type = riasmc::PlantConfig::Type::Sma;
        QVERIFY(d.configure({}, sma).ok);
        dev::DeviceInfo info = d.info();
        QCOMPARE(info.uRange.min, 0.0);
        QCOMPARE(info.uRange.max, 0.4);
        QCOMPARE(info.uName, std::string("current"));
        QCOMPARE(info.yName, std::string("displacement"));
        QCOMPARE(info.uUnit, std::string("A"));
        QVERIFY(d.configure({}, riasmc::PlantConfig{}).ok);
        info = d.info();
        QCOMPARE(info.uRange.max, 1e300); // unbounded: the description's
        QCOMPARE(info.uName, std::string("u"));
        QCOMPARE(info.yName, std::string("y"));
        riasmc::SmaParams narrow;
        narrow.driverMaxCurrent = 0.25;
        QCOMPARE(riasmc::SmaPlant(narrow).inputMax(), 0.25);
        narrow.driverMaxCurrent = 3.0; // above the model's clamp (max_current = 2 A)
        QVERIFY(riasmc::validateSmaParams(narrow, nullptr).has_value());
    }

    void failingDeviceSendsEngineSafeAndKeepsRecord()
    {
        test::FakeDevice d;
        QVERIFY(d.configure({{"fail_at", 50LL}}).ok && d.activate().ok);
        DeviceIo io(d);
        RiasmcController c;
        const Reference ref = Reference::constant(0.2);
        EngineConfig ec;
        ec.samplePeriod = 0.001;
        ec.cycles = 1000;
        Engine engine(c, io, ref, ec);
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        const LoopOutcome out = engine.wait();
        QCOMPARE(out.end, LoopOutcome::End::Fault);
        QVERIFY(QString::fromStdString(out.message).contains("link lost at cycle 50"));
        QCOMPARE(d.hardwareWrites.back(), 0.0); // the safe value was the last thing written
        QCOMPARE(d.state(), dev::DeviceState::Inactive);
        int n = 0;
        Sample s, last;
        while (ring.pop(s)) {
            last = s;
            ++n;
        }
        QCOMPARE(n, 51);
        QVERIFY(last.flags & kFlagDeviceError);
        EngineEvent ev;
        bool faultLogged = false;
        while (events.pop(ev))
            faultLogged = faultLogged || ev.kind == EngineEvent::Kind::Fault;
        QVERIFY(faultLogged);
    }

    void runExitsThreeAndKeepsTheRecord()
    {
        QTemporaryDir dir;
        const QString csv = dir.filePath("fault.csv");
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("RIASMC_PLUGIN_PATH", FAKE_PLUGIN_DIR);
        p.setProcessEnvironment(env);
        p.start(RIASMC_BIN_DIR "/riasmc-tuner",
                {"run", "--set", "device.type=fake", "--set", "device.fail_at=120", "--set",
                 "controller.u_min=0", "--set", "controller.u_max=0.4", "--pace", "fast", "--csv",
                 csv});
        QVERIFY(p.waitForFinished(30000));
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QCOMPARE(p.exitCode(), 3);
        QVERIFY2(err.contains("link lost at cycle 120") && err.contains("record so far is kept"),
                 qPrintable(err));
        QVERIFY(!QFile::exists(csv + ".part"));
        const test::CsvTable t = test::readCsvFile(csv);
        QVERIFY2(t.error.isEmpty(), qPrintable(t.error));
        QCOMPARE(t.rows.size(), 121);
        QVERIFY(t.rows.last()[t.column("flags")].contains("device_error"));
        QVERIFY(t.column("fake_state") > t.column("flags")); // device columns after the spec's
        QCOMPARE(t.meta.value("device").toObject().value("type").toString(), QString("fake"));
        QCOMPARE(t.meta.value("device").toObject().value("version").toString(), QString("0.9"));
    }

    void stalledDeviceTripsWatchdog()
    {
        test::FakeDevice d;
        QVERIFY(d.configure({{"stall_at", 30LL}}).ok && d.activate().ok);
        DeviceIo io(d);
        RiasmcController c;
        const Reference ref = Reference::constant(0.2);
        EngineConfig ec;
        ec.samplePeriod = 0.001;
        ec.cycles = 1000;
        ec.watchdogCycles = 10;
        Engine engine(c, io, ref, ec);
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        engine.start();
        const LoopOutcome out = engine.wait();
        QCOMPARE(out.end, LoopOutcome::End::Fault);
        QVERIFY2(QString::fromStdString(out.message).contains("watchdog"), out.message.c_str());
        QCOMPARE(out.cycles, 40L); // 30 fresh, then the 10th stale read trips it
        QCOMPARE(d.hardwareWrites.back(), 0.0);
        Sample s;
        long n = 0;
        while (ring.pop(s))
            ++n;
        QCOMPARE(n, 40L);
    }
};

QTEST_GUILESS_MAIN(TestDeviceLifecycle)
#include "tst_device_lifecycle.moc"
