// The control loop: sample alignment, pacing and fault handling.
#include "core/riasmc_controller.h"
#include "core/run_loop.h"
#include "core/section5_plant.h"

#include <QtTest>
#include <chrono>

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
    }
};

QTEST_GUILESS_MAIN(TestRunLoop)
#include "tst_run_loop.moc"
