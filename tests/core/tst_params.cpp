// Parameter validation: every refusal names the parameter, the value and the valid range,
// and a refused set leaves a running controller as it was.
#include "core/params.h"
#include "core/riasmc_controller.h"

#include <QtTest>

using namespace riasmc;

class TestParams : public QObject
{
    Q_OBJECT
private slots:
    void defaultsAreValid() { QVERIFY(!validate(RiasmcParams{}).has_value()); }

    void refusals_data()
    {
        QTest::addColumn<QString>("field");
        QTest::addColumn<QString>("name");
        QTest::addColumn<QString>("valueText");
        QTest::addColumn<QString>("validPart");
        QTest::newRow("epsilon 2.5") << "epsilon=2.5"
                                     << "epsilon"
                                     << "2.5"
                                     << "0 < epsilon <= 2";
        QTest::newRow("epsilon 0") << "epsilon=0"
                                   << "epsilon"
                                   << "0"
                                   << "0 < epsilon <= 2";
        QTest::newRow("chi_bar 0.9") << "chi_bar=0.9"
                                     << "chi_bar"
                                     << "0.9"
                                     << "> 1";
        QTest::newRow("chi_bar 1") << "chi_bar=1"
                                   << "chi_bar"
                                   << "1"
                                   << "> 1";
        QTest::newRow("gamma unstable") << "gamma=unstable"
                                        << "gamma"
                                        << "[1, -2.5]"
                                        << "stable";
        QTest::newRow("gamma too long") << "gamma=long"
                                        << "gamma"
                                        << "[1, 0, 0, 0, 0]"
                                        << "1 to 4 coefficients";
        QTest::newRow("gamma zero lead") << "gamma=zero"
                                         << "gamma"
                                         << "[0, 1]"
                                         << "gamma[0] != 0";
        QTest::newRow("theta0 length") << "theta0=short"
                                       << "theta0"
                                       << "[0.2, 0.2, -1.5]"
                                       << "4 finite values";
        QTest::newRow("sigma0 negative") << "sigma0=-1"
                                         << "sigma0"
                                         << "-1"
                                         << ">= 0";
        QTest::newRow("r0 zero") << "r0=0"
                                 << "r0"
                                 << "0"
                                 << "> 0";
        QTest::newRow("na 7") << "na=7"
                              << "na"
                              << "7"
                              << "1..6";
        QTest::newRow("nb 0") << "nb=0"
                              << "nb"
                              << "0"
                              << "1..6";
        QTest::newRow("limits") << "limits"
                                << "u_min"
                                << "1"
                                << "u_min < u_max";
    }
    void refusals()
    {
        QFETCH(QString, field);
        QFETCH(QString, name);
        QFETCH(QString, valueText);
        QFETCH(QString, validPart);
        RiasmcParams p;
        if (field == "epsilon=2.5")
            p.epsilon = 2.5;
        else if (field == "epsilon=0")
            p.epsilon = 0.0;
        else if (field == "chi_bar=0.9")
            p.chiBar = 0.9;
        else if (field == "chi_bar=1")
            p.chiBar = 1.0;
        else if (field == "gamma=unstable")
            p.gamma = Poly{1.0, -2.5};
        else if (field == "gamma=long")
            p.gamma = Poly{1.0, 0, 0, 0, 0};
        else if (field == "gamma=zero")
            p.gamma = Poly{0.0, 1.0};
        else if (field == "theta0=short")
            p.theta0 = Poly{0.2, 0.2, -1.5};
        else if (field == "sigma0=-1")
            p.sigma0 = -1.0;
        else if (field == "r0=0")
            p.r0 = 0.0;
        else if (field == "na=7")
            p.na = 7;
        else if (field == "nb=0")
            p.nb = 0;
        else if (field == "limits") {
            p.uMin = 1.0;
            p.uMax = 0.5;
        }
        const auto error = validate(p);
        QVERIFY(error.has_value());
        QCOMPARE(QString::fromStdString(error->name), name);
        QCOMPARE(QString::fromStdString(error->value), valueText);
        const QString message = QString::fromStdString(error->message("controller."));
        QVERIFY2(message.startsWith("controller." + name + " = " + valueText), qPrintable(message));
        QVERIFY2(message.contains(validPart), qPrintable(message));
    }

    void refusalKeepsRunningController()
    {
        RiasmcController c;
        for (int k = 0; k < 10; ++k)
            c.step(0.1 * k, 1.0);
        const RiasmcState before = c.state();
        const RiasmcParams paramsBefore = c.params();
        RiasmcParams bad = c.params();
        bad.epsilon = 2.5;
        const auto error = c.setParams(bad);
        QVERIFY(error.has_value());
        QCOMPARE(c.params().epsilon, paramsBefore.epsilon);
        QCOMPARE(c.state().k, before.k);
        QCOMPARE(c.state().sigmaHat, before.sigmaHat);
        QCOMPARE(Poly::maxAbsDifference(c.state().theta, before.theta), 0.0);
        // A valid change is applied live without a reset.
        RiasmcParams good = c.params();
        good.epsilon = 0.3;
        QVERIFY(!c.setParams(good).has_value());
        QCOMPARE(c.params().epsilon, 0.3);
        QCOMPARE(c.state().k, before.k);
    }

    void constructorRefusesInvalid()
    {
        RiasmcParams bad;
        bad.chiBar = 0.5;
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, RiasmcController{bad});
    }

    void numberFormatRoundTrips()
    {
        for (double v : {0.1, 1.0 / 3.0, -1e-300, 6.02214076e23, 0.0, -0.0, 1.035})
            QCOMPARE(std::strtod(formatNumber(v).c_str(), nullptr), v);
        QCOMPARE(QString::fromStdString(formatNumber(2.5)), QString("2.5"));
        QCOMPARE(QString::fromStdString(formatPoly(Poly{1.0, -0.97})), QString("[1, -0.97]"));
    }
};

QTEST_GUILESS_MAIN(TestParams)
#include "tst_params.moc"
