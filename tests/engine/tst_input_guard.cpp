// The one guard before the controller (core/device_io, core/engine): a device's non-finite or
// out-of-range measurement never reaches the estimator; a controller whose state goes
// non-finite drives the safe output and ends the run as a fault; an output the device held
// safe is recorded as the safe output.
#include "app/engine/device_io.h"
#include "app/engine/engine.h"
#include "core/riasmc_controller.h"
#include "devices/device.h"
#include "engine_test_util.h"

#include <QtTest>

#include <cmath>
#include <functional>
#include <limits>

using namespace riasmc;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// A device whose measurement k and write status k a test scripts.
class ScriptedDevice final : public dev::Device
{
public:
    std::function<double(long k)> value = [](long) { return 0.1; };
    std::function<dev::IoStatus(long k)> writeStatus = [](long) { return dev::IoStatus::Ok; };
    dev::DeviceInfo info() const override
    {
        dev::DeviceInfo i;
        i.name = "scripted";
        i.yRange = {-1.0, 1.0};
        i.uRange = {-5.0, 5.0};
        i.safeOutput = -0.5; // not 0: told apart from a zero output
        return i;
    }

protected:
    dev::Result doConfigure(const dev::Settings &) override { return dev::Result::success(); }
    dev::Result doActivate() override { return dev::Result::success(); }
    dev::Result doDeactivate() override { return dev::Result::success(); }
    void doCleanup() override {}
    dev::IoStatus doRead(double, dev::Measurement &m) override
    {
        m.y = value(m_reads++);
        return dev::IoStatus::Ok;
    }
    dev::IoStatus doWrite(double, double) override
    {
        if (m_writes == failAt) {
            setError(failText);
            ++m_writes;
            return dev::IoStatus::Error;
        }
        return writeStatus(m_writes++);
    }

public:
    long failAt = -1;     ///< the write that fails with failText
    std::string failText; ///< the device's error then

private:
    long m_reads = 0, m_writes = 0;
};

/// The RIASMC controller whose state (or output) goes NaN from step `from` on.
class PoisonedController final : public Controller
{
public:
    PoisonedController(long from, bool output) : m_from(from), m_output(output) {}
    const char *typeName() const override { return "poisoned"; }
    double step(double y, double yRefNext) override
    {
        const double u = m_inner.step(y, yRefNext);
        ++m_steps;
        return m_output && m_steps > m_from ? kNan : u;
    }
    void reset() override { m_inner.reset(); }
    void fillSample(Sample &s) const override
    {
        m_inner.fillSample(s);
        if (!m_output && m_steps > m_from)
            s.theta[0] = kNan;
    }
    void overrideLastInput(double applied) override { m_inner.overrideLastInput(applied); }

private:
    RiasmcController m_inner;
    long m_from;
    bool m_output;
    long m_steps = 0;
};

EngineConfig fast(long cycles)
{
    EngineConfig ec;
    ec.samplePeriod = 0.001;
    ec.cycles = cycles;
    ec.outputMin = -5.0;
    ec.outputMax = 5.0;
    return ec;
}

struct Run
{
    std::vector<Sample> samples;
    std::vector<EngineEvent> events;
    LoopOutcome outcome;
    std::uint64_t rejected = 0;
};

Run runWith(ScriptedDevice &device, Controller &controller, long cycles)
{
    device.configure({});
    device.activate();
    DeviceIo io(device);
    const Reference ref = Reference::constant(0.2);
    Engine engine(controller, io, ref, fast(cycles));
    SpscRing<Sample> &ring = engine.addSampleConsumer();
    Engine::EventChannel &events = engine.addEventConsumer();
    engine.start();
    Run r;
    r.samples = test::drainUntilDone(engine, ring);
    r.outcome = engine.wait();
    r.events = test::allEvents(events);
    r.rejected = engine.rejectedInputs();
    return r;
}

bool allFinite(const Sample &s)
{
    bool ok = std::isfinite(s.y) && std::isfinite(s.u);
    for (int i = 0; i < s.nb + s.na; ++i)
        ok = ok && std::isfinite(s.theta[i]);
    return ok;
}

} // namespace

class TestInputGuard : public QObject
{
    Q_OBJECT
private slots:
    void nonFiniteAndOutOfRangeMeasurementsNeverReachTheEstimator()
    {
        ScriptedDevice device;
        device.value = [](long k) {
            if (k == 20 || k == 21)
                return kNan;
            if (k == 30)
                return std::numeric_limits<double>::infinity();
            if (k == 40)
                return 7.0; // outside the declared [-1, 1]
            return 0.1 + 0.001 * static_cast<double>(k % 7);
        };
        RiasmcController c;
        const Run r = runWith(device, c, 200);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Completed);
        QCOMPARE(int(r.samples.size()), 200);
        QCOMPARE(r.rejected, std::uint64_t(4));
        for (const Sample &s : r.samples)
            QVERIFY2(allFinite(s), qPrintable(QString("k=%1").arg(s.k)));
        for (long k : {20L, 21L, 30L, 40L}) {
            QVERIFY(r.samples[k].flags & kFlagRejectedInput);
            QVERIFY(r.samples[k].flags & kFlagStaleInput);
            QCOMPARE(r.samples[k].y, r.samples[k - 1].y); // the last valid one, held
        }
        QVERIFY(!(r.samples[22].flags & kFlagRejectedInput));
        // The controller kept adapting: no input held for the rest of the run.
        QVERIFY(!(r.samples.back().flags & kFlagInputHeld));
        bool logged = false, total = false;
        for (const EngineEvent &e : r.events) {
            const QString text = QString::fromUtf8(e.text);
            if (text.startsWith("measurement rejected at k = 20")) {
                logged = true;
                QVERIFY2(text.contains("not finite") && text.contains("[-1, 1]"), e.text);
            }
            total = total || text.contains("4 measurement(s) rejected");
        }
        QVERIFY(logged);
        QVERIFY(total);
    }

    void aFloodOfInvalidMeasurementsTripsTheWatchdog()
    {
        ScriptedDevice device;
        device.value = [](long k) { return k < 10 ? 0.1 : kNan; };
        RiasmcController c;
        const Run r = runWith(device, c, 500);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Fault);
        QVERIFY2(QString::fromStdString(r.outcome.message).contains("watchdog"),
                 r.outcome.message.c_str());
        const Sample &last = r.samples.back();
        QVERIFY(last.flags & kFlagSafeOutput);
        QCOMPARE(last.u, -0.5);
        for (const Sample &s : r.samples)
            QVERIFY(allFinite(s));
    }

    void anInvalidFirstMeasurementIsAFault()
    {
        ScriptedDevice device;
        device.value = [](long) { return kNan; };
        RiasmcController c;
        const Run r = runWith(device, c, 100);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Fault);
        QCOMPARE(int(r.samples.size()), 1);
        QVERIFY2(QString::fromStdString(r.outcome.message).contains("first measurement"),
                 r.outcome.message.c_str());
        QCOMPARE(r.samples[0].u, -0.5);
    }

    void nonFiniteControllerStateDrivesSafeOutputAndEndsTheRun()
    {
        ScriptedDevice device;
        device.value = [](long k) { return 0.1 + 0.01 * static_cast<double>(k % 5); };
        // The estimator blows up at k = 15 (theta NaN) while u stays finite (held), as
        // theta0 = [1e308, ...] did on the SMA rig.
        PoisonedController c(15, false);
        const Run r = runWith(device, c, 400);
        QCOMPARE(int(r.samples.size()), 16);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Fault);
        QVERIFY2(QString::fromStdString(r.outcome.message).contains("non-finite"),
                 r.outcome.message.c_str());
        QVERIFY(int(r.samples.size()) < 400);
        const Sample &last = r.samples.back();
        QVERIFY(last.flags & kFlagNonFinite);
        QVERIFY(last.flags & kFlagSafeOutput);
        QCOMPARE(last.u, -0.5);
        for (std::size_t i = 0; i + 1 < r.samples.size(); ++i)
            QVERIFY(!(r.samples[i].flags & kFlagNonFinite));
        bool fault = false;
        for (const EngineEvent &e : r.events)
            fault = fault || (e.kind == EngineEvent::Kind::Fault &&
                              QString::fromUtf8(e.text).contains("non-finite"));
        QVERIFY(fault);
    }

    void theEventLogKeepsADevicesWholeError()
    {
        // A device's error may take Device::kMaxErrorText (480) characters, as an EtherCAT
        // watchdog's does; the fault event carried only its first 200 - 30 or so.
        ScriptedDevice device;
        device.failAt = 20;
        device.failText = std::string(dev::Device::kMaxErrorText - 10, 'x') + " END";
        PoisonedController c(100000, false);
        const Run r = runWith(device, c, 400);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Fault);
        bool whole = false;
        for (const EngineEvent &e : r.events)
            whole = whole || (e.kind == EngineEvent::Kind::Fault &&
                              QString::fromUtf8(e.text).endsWith(QLatin1String("xx END")));
        QVERIFY2(whole, r.outcome.message.c_str());
    }

    void aNonFiniteOutputEndsTheRunToo()
    {
        ScriptedDevice device;
        PoisonedController c(30, true);
        const Run r = runWith(device, c, 400);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Fault);
        QCOMPARE(int(r.samples.size()), 31);
        QVERIFY(r.samples.back().flags & kFlagNonFinite);
        QCOMPARE(r.samples.back().u, -0.5);
    }

    void anOutputTheDeviceHeldSafeIsRecordedAsTheSafeOutput()
    {
        ScriptedDevice device;
        device.value = [](long) { return 0.1; };
        device.writeStatus = [](long k) {
            return k >= 50 && k < 53 ? dev::IoStatus::Held : dev::IoStatus::Ok;
        };
        RiasmcController c;
        const Run r = runWith(device, c, 100);
        QCOMPARE(r.outcome.end, LoopOutcome::End::Completed);
        for (long k = 50; k < 53; ++k) {
            QCOMPARE(r.samples[k].u, -0.5);
            QVERIFY(r.samples[k].flags & kFlagSafeOutput);
        }
        QVERIFY(!(r.samples[49].flags & kFlagSafeOutput));
        QVERIFY(!(r.samples[53].flags & kFlagSafeOutput));
    }
};

QTEST_GUILESS_MAIN(TestInputGuard)
#include "tst_input_guard.moc"
