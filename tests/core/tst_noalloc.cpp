// step() never touches the heap: the global allocation functions are replaced by counting
// ones, and every controller step (online and fixed weights, every order, held weights,
// clamping) runs between two readings of the counter.
#include "core/adaptation_health.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"

#include <QtTest>

#include "../common/counting_allocator.h"

using namespace riasmc;

class TestNoAlloc : public QObject
{
    Q_OBJECT
private slots:
    void initTestCase() { g_counting = true; } // every thread, for the whole run
    void counterWorks()
    {
        const long before = g_allocations.load();
        // A direct call of the replaceable function cannot be elided like a new-expression.
        void *p = ::operator new(64);
        ::operator delete(p);
        std::vector<double> v(1000, 1.0);
        QVERIFY(v.back() == 1.0);
        QVERIFY(g_allocations.load() >= before + 2); // the replacement is really in use
    }
    void stepDoesNotAllocate()
    {
        for (bool fixed : {false, true}) {
            for (int na = 1; na <= 6; ++na) {
                for (int nb = 1; nb <= 6; ++nb) {
                    RiasmcParams p;
                    p.na = na;
                    p.nb = nb;
                    p.fixedWeights = fixed;
                    p.theta0.resize(na + nb);
                    for (int i = 0; i < na + nb; ++i)
                        p.theta0.coef(i) = i < nb ? 0.3 / (i + 1) : (i == nb ? -0.5 : 0.05);
                    p.gamma = Poly{1.0, -0.5};
                    p.uMin = -2.0;
                    p.uMax = 2.0;
                    RiasmcController c(p);
                    Section5Plant plant(0.05, 7);
                    Sample s;
                    const long before = g_allocations.load();
                    for (int k = 0; k < 300; ++k) {
                        const double u = c.step(plant.output(), (k / 50) % 2 ? 1.0 : -1.0);
                        c.fillSample(s);
                        plant.advance(u);
                    }
                    const long after = g_allocations.load();
                    QVERIFY2(after == before,
                             qPrintable(QString("na=%1 nb=%2 fixed=%3: %4 allocations")
                                            .arg(na)
                                            .arg(nb)
                                            .arg(fixed)
                                            .arg(after - before)));
                }
            }
        }
    }
    void heldWeightsPathDoesNotAllocate()
    {
        RiasmcParams p;
        p.theta0 = Poly{0.2, -0.2, -1.5, 0.5}; // B(1) = 0: the solve is refused
        RiasmcController c(p);
        const long before = g_allocations.load();
        for (int k = 0; k < 50; ++k)
            c.step(0.0, 1.0);
        QCOMPARE(g_allocations.load(), before);
    }
    void healthObserveDoesNotAllocate()
    {
        // The health monitor beside the loop: windows closing, warnings raised and cleared,
        // an order change (its reset), all without the heap.
        AdaptationHealth h;
        RiasmcController c;
        Section5Plant plant(0.0, 7); // noise-free: the constant half starves the estimator
        Sample s;
        int texts = 0;
        const long before = g_allocations.load();
        for (int k = 0; k < 6000; ++k) {
            s = Sample{};
            s.t = k * 0.005;
            s.y = plant.output();
            const double u = c.step(s.y, k < 3000 ? 1.0 : ((k / 40) % 2 ? 1.0 : -1.0));
            c.fillSample(s);
            if (k > 5000)
                s.na = 1; // new orders
            texts += h.observe(s) != nullptr;
            plant.advance(u);
        }
        QCOMPARE(g_allocations.load(), before);
        QVERIFY(texts > 0); // the warning paths ran
    }
};

QTEST_GUILESS_MAIN(TestNoAlloc)
#include "tst_noalloc.moc"
