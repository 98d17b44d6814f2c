// The control loop: sample alignment, pacing and fault handling.
#include "core/riasmc_controller.h"
#include "core/run_loop.h"
#include "core/section5_plant.h"
#include "core/timing_stats.h"

#include <QtTest>
#include <chrono>
#include <cmath>
#include <thread>

using namespace riasmc;

namespace {

class VectorSink : public SampleSink
{
public:
    std::vector<Sample> samples;
    void consume(const Sample &s) override { samples.push_back(s); }
};

class FailingIo : public LoopIo
{
public:
    int failAt = 5;
    int reads = 0;
    bool wentSafe = false;
    Status read(double, double &y, Sample &) override
    {
        y = 0.0;
        return ++reads > failAt ? Status::Error : Status::Ok;
    }
    Status write(double, double) override { return Status::Ok; }
    double safeOutput() const override { return -1.0; }
    void goSafe() override { wentSafe = true; }
    std::string errorText() const override { return "link lost"; }
};

} // namespace

class TestRunLoop : public QObject
{
    Q_OBJECT
private slots:
    void samplesAreAligned()
    {
        RiasmcController c;
        Section5Plant plant(0.0, 1);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        LoopOptions o;
        o.steps = 60;
        const LoopOutcome out = loop.run(o);
        QCOMPARE(out.end, LoopOutcome::End::Completed);
        QCOMPARE(int(sink.samples.size()), 60);
        // y(k+1) of the record is the plant's response to u(k), u(k-1) (eq. 53, w = 0).
        for (int k = 1; k + 1 < 60; ++k) {
            const Sample &prev = sink.samples[k - 1], &now = sink.samples[k],
                         &next = sink.samples[k + 1];
            const double zeta =
                (0.1 * now.u + 0.05 * now.y) / std::sqrt(1 + now.u * now.u + now.y * now.y);
            const double y1 = 2 * now.y - 0.8 * prev.y + 0.25 * now.u + 0.3 * prev.u + zeta;
            QVERIFY(std::abs(next.y - y1) < 1e-12);
            QCOMPARE(now.yRef, ref.at(k, k));
            QCOMPARE(now.k, long(k));
        }
    }
    void faultDrivesSafeAndKeepsRecord()
    {
        RiasmcController c;
        FailingIo io;
        const Reference ref = Reference::constant(1.0);
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        LoopOptions o;
        o.steps = 100;
        const LoopOutcome out = loop.run(o);
        QCOMPARE(out.end, LoopOutcome::End::Fault);
        QVERIFY(io.wentSafe);
        QCOMPARE(int(sink.samples.size()), 6); // 5 good cycles and the faulted one
        QVERIFY(sink.samples.back().flags & kFlagDeviceError);
        QCOMPARE(sink.samples.back().u, -1.0);
        QVERIFY(QString::fromStdString(out.message).contains("link lost"));
    }
    void pacingScalesWallTime()
    {
        // 100 cycles of 10 ms at 10x real time take about 100 ms of wall time; fast is
        // much quicker. Generous bounds: this checks that pacing paces, not its precision.
        RiasmcController c;
        Section5Plant plant(0.0, 1);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        LoopOptions o;
        o.steps = 100;
        o.samplePeriod = 0.01;
        o.pacing = *Pacing::parse("10");
        const auto t0 = std::chrono::steady_clock::now();
        loop.run(o);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        QVERIFY2(ms >= 95.0, qPrintable(QString::number(ms)));
        QVERIFY(sink.samples.back().wakeLatencyUs >= 0.0);
    }
    void pacingParse()
    {
        QCOMPARE(int(Pacing::parse("fast")->mode), int(Pacing::Mode::Fast));
        QCOMPARE(int(Pacing::parse("realtime")->mode), int(Pacing::Mode::RealTime));
        QCOMPARE(Pacing::parse("2.5")->factor, 2.5);
        QVERIFY(!Pacing::parse("-1"));
        QVERIFY(!Pacing::parse("slow"));
        QVERIFY(!Pacing::parse(""));
        // Bounded: tiny factors overflowed the period (llround) and crashed the loop.
        QCOMPARE(Pacing::parse("1e-3")->factor, 1e-3);
        QCOMPARE(Pacing::parse("1e6")->factor, 1e6);
        for (const char *bad :
             {"1e-13", "1e-300", "5e-324", "0.0009", "1.1e6", "1e300", "inf", "nan", "0"})
            QVERIFY2(!Pacing::parse(bad), bad);
    }
    void stopEndsALongPacedWait()
    {
        // 1000 s per cycle (Ts = 1 s at a thousandth of real time): a stop requested 200 ms
        // in ends the run within the stop poll, not after the sleep. Wide bound for load.
        RiasmcController c;
        Section5Plant plant(0.0, 1);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        LoopOptions o;
        o.steps = 10;
        o.samplePeriod = 1.0;
        o.pacing = *Pacing::parse("1e-3");
        std::thread stopper([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
            loop.requestStop("interrupted by a test");
        });
        const auto t0 = std::chrono::steady_clock::now();
        const LoopOutcome out = loop.run(o);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        stopper.join();
        QCOMPARE(int(out.end), int(LoopOutcome::End::Stopped));
        QCOMPARE(QString::fromStdString(out.message), QString("interrupted by a test"));
        QCOMPARE(int(sink.samples.size()), 1); // cycle 0 ran at once, cycle 1 never came
        QVERIFY2(s < 30.0, qPrintable(QString::number(s)));
    }
    void extremePeriodsDoNotOverflow()
    {
        // A huge period (slowest pace on a long sample) and a tiny one must neither crash
        // nor wait forever for cycle 0.
        RiasmcController c;
        Section5Plant plant(0.0, 1);
        PlantIo io(plant);
        const Reference ref = Reference::paperSquare();
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        LoopOptions o;
        o.steps = 3;
        o.samplePeriod = 1e12; // 1e15 s per cycle at 1e-3
        o.pacing = *Pacing::parse("1e-3");
        std::thread stopper([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            loop.requestStop();
        });
        const LoopOutcome out = loop.run(o);
        stopper.join();
        QCOMPARE(int(out.end), int(LoopOutcome::End::Stopped));
        QCOMPARE(int(sink.samples.size()), 1);
    }
    void requestedFaultDrivesSafeOutput()
    {
        RiasmcController c;
        FailingIo io;
        io.failAt = 1000;
        const Reference ref = Reference::paperSquare();
        VectorSink sink;
        ControlLoop loop(c, io, ref, sink);
        loop.requestFault("cannot write the record: No space left on device");
        loop.requestStop("a later stop does not replace the fault");
        LoopOptions o;
        o.steps = 10;
        const LoopOutcome out = loop.run(o);
        QCOMPARE(int(out.end), int(LoopOutcome::End::Fault));
        QVERIFY(io.wentSafe);
        QVERIFY(QString::fromStdString(out.message).contains("No space left on device"));
    }
    void latencyHistogramTakesAnyValue()
    {
        // NaN, infinities and values beyond int's range gave a negative or huge bin index.
        LatencyHistogram h;
        const double inputs[] = {std::nan(""), INFINITY, -INFINITY, -1e300,  1e300, 3e9, 2.5e9,
                                 -0.5,         7.2,      49999.9,   50000.0, 1e17,  1e19};
        for (double v : inputs)
            h.add(v, false);
        const LatencySummary s = h.summary();
        QCOMPARE(s.count, std::uint64_t(std::size(inputs)));
        QVERIFY(s.p50Us >= 0.0 && s.p50Us <= 50000.5);
        QVERIFY(s.p99Us >= 0.0 && s.p99Us <= 50000.5);
        QVERIFY(std::isfinite(s.meanUs) && s.meanUs >= 0.0);
        QCOMPARE(s.maxUs, double(INFINITY));
    }
};

QTEST_GUILESS_MAIN(TestRunLoop)
#include "tst_run_loop.moc"
