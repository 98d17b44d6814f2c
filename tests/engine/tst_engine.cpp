// The engine's mailbox, rings and safety layer under real pacing.
#include "app/engine/engine.h"
#include "core/flc_controller.h"
#include "core/pid_controller.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"
#include "engine_test_util.h"

#include <QtTest>
#include <atomic>
#include <chrono>
#include <thread>

using namespace riasmc;
using namespace std::chrono_literals;

namespace {

EngineConfig paced1kHz(long cycles)
{
    EngineConfig ec;
    ec.samplePeriod = 0.001;
    ec.cycles = cycles;
    ec.pacing.mode = Pacing::Mode::RealTime;
    ec.requestRealtime = false; // the tests measure behaviour, not latency
    return ec;
}

} // namespace

class TestEngine : public QObject
{
    Q_OBJECT
private slots:
    void mailboxChangeAppliedOnceAtCycleBoundary()
    {
        // 1 kHz run; from another thread, u_max drops to 0.01 mid-run. The change must be
        // applied exactly once, logged with its old and new value, and from the logged
        // cycle on every u obeys it (and the cycle before did not).
        RiasmcController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        Engine engine(c, io, ref, paced1kHz(600));
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        std::thread other([&] {
            std::this_thread::sleep_for(250ms);
            RiasmcParams p = test::riasmcOf(engine.currentParams());
            p.uMax = 0.01;
            QVERIFY(!engine.submitParams(test::valuesOf(p)).has_value());
        });
        const std::vector<Sample> samples = test::drainUntilDone(engine, ring);
        other.join();
        QCOMPARE(int(samples.size()), 600);
        int applied = 0;
        long at = -1;
        for (const EngineEvent &e : test::allEvents(events)) {
            if (e.kind == EngineEvent::Kind::ParamsApplied) {
                ++applied;
                at = e.k;
                QVERIFY(std::isinf(test::riasmcOf(e.before).uMax));
                QCOMPARE(test::riasmcOf(e.after).uMax, 0.01);
            }
        }
        QCOMPARE(applied, 1);
        QVERIFY2(at > 100 && at < 590, qPrintable(QString::number(at)));
        for (long k = at; k < 600; ++k)
            QVERIFY2(samples[k].u <= 0.01,
                     qPrintable(QString("k=%1 u=%2").arg(k).arg(samples[k].u)));
        bool anyAboveBefore = false;
        for (long k = std::max(0L, at - 50); k < at; ++k)
            anyAboveBefore = anyAboveBefore || samples[k].u > 0.01;
        QVERIFY(anyAboveBefore);
        QCOMPARE(c.params().uMax, 0.01);
    }

    void invalidChangeRefusedLoggedAndUntouched()
    {
        RiasmcController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        Engine engine(c, io, ref, paced1kHz(200));
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        RiasmcParams bad = test::riasmcOf(engine.currentParams());
        bad.epsilon = 2.5;
        const auto error = engine.submitParams(test::valuesOf(bad));
        QVERIFY(error.has_value());
        QVERIFY(QString::fromStdString(error->message("controller."))
                    .contains("controller.epsilon = 2.5"));
        test::drainUntilDone(engine, ring);
        QCOMPARE(c.params().epsilon, 1.5);
        int refused = 0, applied = 0;
        for (const EngineEvent &e : test::allEvents(events)) {
            if (e.kind == EngineEvent::Kind::ParamsRefused) {
                ++refused;
                QVERIFY(QString(e.text).contains("0 < epsilon <= 2"));
                QCOMPARE(test::riasmcOf(e.after).epsilon, 2.5);
            }
            applied += e.kind == EngineEvent::Kind::ParamsApplied;
        }
        QCOMPARE(refused, 1);
        QCOMPARE(applied, 0);
    }

    void slowConsumerDropsButLoopNeverBlocks()
    {
        // 1 kHz for 10 s; one consumer reads a sample every 5 ms from a small ring, so it
        // must lose samples; the loop must still run every cycle on time.
        RiasmcController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        Engine engine(c, io, ref, paced1kHz(10000));
        SpscRing<Sample> &slow = engine.addSampleConsumer(256);
        SpscRing<Sample> &fast = engine.addSampleConsumer(1 << 15);
        const auto t0 = std::chrono::steady_clock::now();
        engine.start();
        std::atomic<bool> done{false};
        long slowGot = 0;
        std::thread slowReader([&] {
            Sample s;
            while (!done) {
                slowGot += slow.pop(s);
                std::this_thread::sleep_for(5ms);
            }
        });
        const std::vector<Sample> samples = test::drainUntilDone(engine, fast);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        done = true;
        slowReader.join();
        QCOMPARE(int(samples.size()), 10000);
        QCOMPARE(fast.drops(), std::uint64_t(0));
        QVERIFY(slow.drops() > 5000);
        QCOMPARE(slow.pushed() + slow.drops(), std::uint64_t(10000));
        // Never blocked: the run took its nominal 10 s (not the consumer's 50 s), and the
        // compute part of every cycle stayed far below the period.
        QVERIFY2(wall < 11.0, qPrintable(QString::number(wall)));
        double worstCompute = 0;
        int longCycles = 0;
        for (const Sample &s : samples) {
            worstCompute = std::max(worstCompute, s.computeUs);
            longCycles += s.computeUs >= 1000.0 ? 1 : 0;
        }
        qInfo("slow consumer: got %ld, dropped %llu; worst compute %.1f us; wall %.2f s; latency "
              "p99 %.1f us",
              slowGot, static_cast<unsigned long long>(slow.drops()), worstCompute, wall,
              engine.latency().p99Us);
        // A push that waited for the consumer (5 ms a sample) would make every cycle long; a
        // preempted cycle on a loaded machine (or under ASan) is the odd one.
        QVERIFY2(longCycles <= 100, qPrintable(QString("%1 cycles >= 1 ms").arg(longCycles)));
        QCOMPARE(engine.latency().count, std::uint64_t(10000));
    }

    void eStopHoldsSafeOutputUntilReleased()
    {
        RiasmcController c;
        Section5Plant plant(0.0, 3, 0.001);
        PlantIo io(plant, -0.25); // a non-zero safe value, to tell it apart from u = 0
        const Reference ref = Reference::constant(1.0);
        Engine engine(c, io, ref, paced1kHz(400));
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.eStop(); // latched before the start: no cycle may escape it
        engine.start();
        std::this_thread::sleep_for(150ms);
        QVERIFY(engine.eStopLatched());
        engine.releaseEStop();
        const std::vector<Sample> samples = test::drainUntilDone(engine, ring);
        long reset = -1;
        for (const EngineEvent &e : test::allEvents(events))
            if (e.kind == EngineEvent::Kind::Resumed)
                reset = e.k;
        QVERIFY(reset > 100);
        // By the sample's own k: a slow drain (ASan, a loaded machine) may drop some samples.
        long held = 0;
        bool live = false;
        for (const Sample &s : samples) {
            if (s.k < reset) {
                QCOMPARE(s.u, -0.25);
                QVERIFY(s.flags & kFlagEStop);
                ++held;
            } else {
                QVERIFY(!(s.flags & kFlagEStop));
                live = live || s.u != -0.25;
            }
        }
        QVERIFY(held > 50);
        QVERIFY(live);
    }

    void outputClampAndSlewLimit()
    {
        RiasmcController c;
        Section5Plant plant(0.0, 3);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        EngineConfig ec;
        ec.cycles = 200;
        ec.outputMin = -0.6;
        ec.outputMax = 0.6;
        ec.slewRate = 0.2; // per second; Ts = 1: at most 0.2 per sample
        Engine engine(c, io, ref, ec);
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        engine.start();
        const std::vector<Sample> s = test::drainUntilDone(engine, ring);
        bool limited = false;
        for (size_t k = 1; k < s.size(); ++k) {
            QVERIFY(s[k].u >= -0.6 && s[k].u <= 0.6);
            QVERIFY(std::abs(s[k].u - s[k - 1].u) <= 0.2 + 1e-12);
            limited = limited || (s[k].flags & kFlagRateLimited);
        }
        QVERIFY(limited);
        // The controller's history holds what was applied, not what it asked for.
        QCOMPARE(c.state().uHist[0], s.back().u);
    }

    void estimatorResetAtBoundary()
    {
        RiasmcController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        Engine engine(c, io, ref, paced1kHz(300));
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        std::this_thread::sleep_for(150ms);
        engine.requestEstimatorReset();
        const std::vector<Sample> s = test::drainUntilDone(engine, ring);
        long at = -1;
        for (const EngineEvent &e : test::allEvents(events))
            if (e.kind == EngineEvent::Kind::EstimatorReset)
                at = e.k;
        QVERIFY(at > 0);
        // The step right after the reset starts from theta(0) with empty histories: e = y.
        QCOMPARE(s[at].e, s[at].y);
        QVERIFY(s[at - 1].e != s[at - 1].y);
    }

    // The engine tunes every controller through its table: a PID's gain changes live, is
    // logged with its key, and a refused one never reaches the loop.
    void pidTunedLive()
    {
        PidController c;
        Section5Plant plant(0.0, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::constant(0.1);
        Engine engine(c, io, ref, paced1kHz(600));
        QCOMPARE(engine.paramTable(), static_cast<const ParamTable *>(&pidParamTable()));
        SpscRing<Sample> &ring = engine.addSampleConsumer();
        Engine::EventChannel &events = engine.addEventConsumer();
        engine.start();
        std::this_thread::sleep_for(150ms);
        const int kp = pidParamTable().find("pid.kp");
        ParamValues v = engine.currentParams();
        v.set(kp, -1.0);
        const auto refused = engine.submitParams(v);
        QVERIFY(refused && refused->name == "pid.kp");
        v.set(kp, 4.0);
        QVERIFY(!engine.submitParams(v));
        test::drainUntilDone(engine, ring);
        QCOMPARE(c.params().kp, 4.0);
        int applied = 0, refusedLogged = 0;
        for (const EngineEvent &e : test::allEvents(events)) {
            if (e.kind == EngineEvent::Kind::ParamsApplied) {
                ++applied;
                const auto d = e.table->diff(e.before, e.after);
                QCOMPARE(int(d.size()), 1);
                QCOMPARE(QString::fromStdString(d[0][0]), QStringLiteral("controller.pid.kp"));
                QCOMPARE(QString::fromStdString(d[0][1] + " " + d[0][2]), QStringLiteral("15 4"));
            }
            refusedLogged += e.kind == EngineEvent::Kind::ParamsRefused;
        }
        QCOMPARE(applied, 1);
        QCOMPARE(refusedLogged, 1);
    }

    // The FLC too: its poles change live (the gains are recomputed at the boundary).
    void flcPolesCheckedAndApplied()
    {
        FlcController c;
        const int poles = flcParamTable().find("flc.poles");
        ParamValues v = c.paramValues();
        v.set(poles, std::vector<double>{1.0, -2.0, 2.0});
        const auto e = c.checkParams(v);
        QVERIFY(e && e->message().find("flc.poles = [1, -2, 2]") == 0);
        v.set(poles, std::vector<double>{2.0, 2.5, 3.0});
        QVERIFY(!c.checkParams(v));
        c.applyParams(v);
        QCOMPARE(c.params().poles[2], 3.0);
        // The same as a controller built with those poles: the gains follow.
        FlcParams fp;
        fp.poles[0] = 2.0;
        fp.poles[1] = 2.5;
        fp.poles[2] = 3.0;
        FlcController fresh(fp);
        for (int k = 0; k < 50; ++k)
            QCOMPARE(c.step(0.001 * k, 0.005), fresh.step(0.001 * k, 0.005));
    }

    // A full mailbox refuses an estimator reset, says so and logs it (it used to be dropped).
    void estimatorResetRefusedWhenTheMailboxIsFull()
    {
        RiasmcController c;
        Section5Plant plant(0.05, 3, 0.001);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        Engine engine(c, io, ref, paced1kHz(10));
        Engine::EventChannel &events = engine.addEventConsumer();
        // Not started: nothing drains the mailbox.
        int accepted = 0;
        std::optional<std::string> refused;
        for (int i = 0; i < 100 && !refused; ++i) {
            refused = engine.requestEstimatorReset();
            accepted += !refused;
        }
        QVERIFY(accepted > 0);
        QVERIFY(refused.has_value());
        QVERIFY2(refused->find("mailbox is full") != std::string::npos, refused->c_str());
        bool logged = false;
        for (const EngineEvent &e : test::allEvents(events))
            logged = logged || QString(e.text).contains("estimator reset refused");
        QVERIFY(logged);
    }
};

QTEST_GUILESS_MAIN(TestEngine)
#include "tst_engine.moc"
