// Preset loading and --set overrides, in-process.
#include "app/run_config.h"

#include <QtTest>

using namespace riasmc::app;

class TestRunConfig : public QObject
{
    Q_OBJECT
private slots:
    void builtinPresetLoads()
    {
        const RunConfig c = buildRunConfig(loadPreset("paper-section5"));
        QCOMPARE(c.riasmc.epsilon, 1.5);
        QCOMPARE(c.riasmc.chiBar, 1.05);
        QCOMPARE(c.plant.section5.noiseStd, 0.05);
        QCOMPARE(c.steps, 200L);
        QCOMPARE(c.riasmc.theta0.size(), 4);
    }
    void overridesParseJsonOrBareString()
    {
        QJsonObject p = loadPreset("paper-section5");
        applyOverride(p, "controller.gamma=[1,-0.97]");
        applyOverride(p, "controller.type=riasmc-fixed"); // bare string
        applyOverride(p, "controller.epsilon=0.3");
        const RunConfig c = buildRunConfig(p);
        QCOMPARE(c.riasmc.gamma.size(), 2);
        QCOMPARE(c.riasmc.gamma[1], -0.97);
        QVERIFY(c.riasmc.fixedWeights);
        QCOMPARE(c.riasmc.epsilon, 0.3);
    }
    void malformedAssignment()
    {
        QJsonObject p = loadPreset("paper-section5");
        QVERIFY_THROWS_EXCEPTION(ConfigError, applyOverride(p, "controller.epsilon"));
        QVERIFY_THROWS_EXCEPTION(ConfigError, applyOverride(p, "=3"));
        QVERIFY_THROWS_EXCEPTION(ConfigError, applyOverride(p, "epsilon=3"));
    }
    void infiniteLimitsAsStrings()
    {
        QJsonObject p = loadPreset("paper-section5");
        applyOverride(p, "controller.u_min=\"-inf\"");
        applyOverride(p, "controller.u_max=0.4");
        const RunConfig c = buildRunConfig(p);
        QVERIFY(std::isinf(c.riasmc.uMin) && c.riasmc.uMin < 0);
        QCOMPARE(c.riasmc.uMax, 0.4);
    }
    // The plant section is read once into the typed configuration; the baselines'
    // nominal model comes from it (no plant built to be cast).
    void plantSectionIsTyped()
    {
        QJsonObject p = loadPreset("sma-load-200g");
        applyOverride(p, "plant.convection=50");
        applyOverride(p, "controller.type=flc");
        const RunConfig c = buildRunConfig(p);
        QVERIFY(c.plant.type == riasmc::PlantConfig::Type::Sma);
        QCOMPARE(c.plant.sma.convection, 50.0);
        QCOMPARE(c.flc.nominal.convection, 50.0);
        QCOMPARE(c.flc.nominal.loadKg, 0.5); // nominal 500 g, whatever the scenario's load
        QVERIFY(c.flc.nominal.loadEvents.empty());
        QCOMPARE(c.pid.samplePeriod, c.plant.sma.samplePeriod);
        const RunConfig s5 = buildRunConfig(loadPreset("paper-section5"));
        QVERIFY(s5.plant.type == riasmc::PlantConfig::Type::Section5);
        QCOMPARE(s5.plant.section5.samplePeriod, 1.0);
    }
    // Values that were silently replaced (a string in plant.lateral took the default) or cut
    // (2.5 substeps ran as 2) are refused, naming the key.
    void plantValuesOfTheWrongKindRefused_data()
    {
        QTest::addColumn<QString>("assignment");
        QTest::addColumn<QString>("named");
        QTest::newRow("lateral string") << "plant.lateral={\"start\":\"soon\",\"end\":20}"
                                        << "plant.lateral.start = \"soon\" is invalid";
        QTest::newRow("substeps") << "plant.substeps=2.5"
                                  << "plant.substeps = 2.5 is invalid";
        QTest::newRow("quant bits") << "plant.quant_bits=10.5"
                                    << "plant.quant_bits = 10.5";
    }
    void plantValuesOfTheWrongKindRefused()
    {
        QFETCH(QString, assignment);
        QFETCH(QString, named);
        QJsonObject p = loadPreset("sma-setpoint-500g");
        applyOverride(p, assignment);
        try {
            buildRunConfig(p);
            QFAIL("accepted");
        } catch (const ConfigError &e) {
            QVERIFY2(e.message.contains(named), qPrintable(e.message));
        }
    }
    // A hardware run reads the plant section for the baselines' nominal model only: an
    // unreadable one is said (a warning), not silently replaced by the defaults.
    void hardwarePlantSectionUnreadableIsSaid()
    {
        QJsonObject p = loadPreset("sma-setpoint-500g");
        applyOverride(p, "device.type=serial");
        applyOverride(p, "device.port=/dev/null");
        applyOverride(p, "plant.load_kg=-1");
        const RunConfig c = buildRunConfig(p);
        QVERIFY2(c.warnings.join(' ').contains("plant.load_kg"), qPrintable(c.warnings.join(' ')));
        QCOMPARE(c.flc.nominal.loadKg, 0.5);
    }
};

QTEST_GUILESS_MAIN(TestRunConfig)
#include "tst_run_config.moc"
