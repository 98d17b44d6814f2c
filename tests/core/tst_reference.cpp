#include "core/reference.h"

#include <QtTest>

using riasmc::Reference;

class TestReference : public QObject
{
    Q_OBJECT
private slots:
    void paperSquareMatchesSectionV()
    {
        const Reference r = Reference::paperSquare();
        for (long k = 0; k <= 200; ++k) {
            const double expected = ((k > 0 && k <= 50) || (k > 100 && k <= 150)) ? 1.0 : -1.0;
            QCOMPARE(r.at(k, double(k)), expected);
        }
    }
    void stepsSchedule()
    {
        const Reference r = Reference::steps({{10.0, 0.005}, {0.0, 0.002}, {20.0, 0.003}});
        QCOMPARE(r.at(0, 0.0), 0.002);
        QCOMPARE(r.at(0, 9.995), 0.002);
        QCOMPARE(r.at(0, 2000 * 0.005), 0.005); // 10.000000000000002 or 9.99999.. both count as 10
        QCOMPARE(r.at(0, 25.0), 0.003);
    }
};

QTEST_GUILESS_MAIN(TestReference)
#include "tst_reference.moc"
