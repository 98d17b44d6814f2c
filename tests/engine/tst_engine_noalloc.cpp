// No heap allocation in the control thread after start: the global allocation functions
// count the calls made from the control thread (identified by the controller on its first
// step), while the run exercises the mailbox, the e-stop, the event log and the rings.
#include "app/engine/engine.h"
#include "core/adaptation_health.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"
#include "engine_test_util.h"

#include <QtTest>
#include <thread>

#include "../common/counting_allocator.h"

using namespace riasmc;

/// Marks the thread that runs step() as the one to watch.
class WatchedController final : public Controller
{
public:
    RiasmcController inner;
    const char *typeName() const override { return inner.typeName(); }
    double step(double y, double r) override
    {
        if (!g_counting.load(std::memory_order_relaxed)) {
            g_countedThread = std::this_thread::get_id();
            g_oneThread = true;
            g_counting.store(true, std::memory_order_release);
        }
        return inner.step(y, r);
    }
    void reset() override { inner.reset(); }
    void fillSample(Sample &s) const override { inner.fillSample(s); }
    void overrideLastInput(double u) override { inner.overrideLastInput(u); }
    const ParamTable *paramTable() const override { return inner.paramTable(); }
    ParamValues paramValues() const override { return inner.paramValues(); }
    std::optional<ParamError> checkParams(const ParamValues &v) const override
    {
        return inner.checkParams(v);
    }
    void applyParams(const ParamValues &v) override { inner.applyParams(v); }
};

class TestEngineNoAlloc : public QObject
{
    Q_OBJECT
private slots:
    void controlThreadDoesNotAllocate()
    {
        WatchedController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        EngineConfig ec;
        ec.samplePeriod = 0.001;
        ec.cycles = 800;
        ec.pacing.mode = Pacing::Mode::RealTime;
        ec.requestRealtime = false;
        ec.slewRate = 50.0;
        Engine engine(c, io, ref, ec);
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        SpscRing<Sample> &small = engine.addSampleConsumer(16); // overflows: the drop path too
        Engine::EventChannel &events = engine.addEventConsumer();
        // The health monitor on the control thread (run --health, the GUI): windows of 0.1 s
        // close and are judged during the run.
        HealthSettings hs;
        hs.samplePeriod = 0.001;
        hs.windowSeconds = 0.1;
        hs.starveSeconds = 0.2;
        AdaptationHealth health(hs);
        engine.addMonitor(&health);
        engine.start();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        RiasmcParams p = c.inner.params();
        p.epsilon = 0.7;
        p.gamma = Poly{1.0, -0.5};
        const auto error = engine.submitParams(test::valuesOf(p));
        QVERIFY2(!error, error ? error->message().c_str() : "");
        engine.requestEstimatorReset();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        engine.eStop();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        engine.releaseEStop();
        const auto samples = test::drainUntilDone(engine, ring);
        (void)small;
        QCOMPARE(int(samples.size()), 800);
        QCOMPARE(samples.back().nExtra, plant.extraCount() + AdaptationHealth::kColumns);
        QVERIFY(health.summary().windows > 0); // the windows were judged on the loop
        QVERIFY(g_counting.load());
        QVERIFY(test::allEvents(events).size() >= 4);
        QCOMPARE(g_allocations.load(), 0L);
    }
};

QTEST_GUILESS_MAIN(TestEngineNoAlloc)
#include "tst_engine_noalloc.moc"
