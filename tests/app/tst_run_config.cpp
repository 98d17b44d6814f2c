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
        QCOMPARE(c.noiseStd, 0.05);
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
};

QTEST_GUILESS_MAIN(TestRunConfig)
#include "tst_run_config.moc"
