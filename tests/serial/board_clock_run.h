#pragma once
// The engine's real-time loop on the AVR firmware in simavr (AvrBoard) with the board's clock
// off by a given ratio: what tst_serial_avr checks for a few seconds and bench_serial_clock
// measures for a minute. The controller holds a constant output: the loop's timing is under
// test, not a controller.
#include "app/engine/device_io.h"
#include "app/engine/engine.h"
#include "avr_board.h"
#include "core/sample.h"
#include "devices/device_plugin.h"

#include <chrono>
#include <memory>
#include <string>
#include <thread>

namespace serialtest {

class ConstantController final : public riasmc::Controller
{
public:
    explicit ConstantController(double u) : m_u(u) {}
    const char *typeName() const override { return "constant"; }
    double step(double, double) override { return m_u; }
    void reset() override {}
    void fillSample(riasmc::Sample &) const override {}
    void overrideLastInput(double) override {}

private:
    double m_u;
};

struct BoardClockRun
{
    std::string error; ///< empty: the run completed
    long cycles = 0, stale = 0;
    riasmc::dev::DeviceStats stats; ///< at the end
    std::uint64_t lateFrames = 0;   ///< during the run
    std::uint64_t framesReceived = 0;
    riasmc::LatencySummary latency;
};

/// Starts a board running `ratio` board seconds per wall second, connects the serial backend
/// of `factory` to it and runs the engine for `seconds` in real time.
inline BoardClockRun runOnBoardClock(riasmc::dev::DeviceFactory &factory, const std::string &elf,
                                     double ratio, double seconds)
{
    using namespace riasmc;
    BoardClockRun out;
    AvrBoardOptions o;
    o.firmware = elf;
    o.clockRatio = ratio;
    AvrBoard board(o);
    if (!board.start(&out.error))
        return out;
    std::unique_ptr<dev::Device> device = factory.create();
    dev::Result r = device->configure({{"port", board.portPath()}, {"watchdog_ms", 500LL}});
    if (r.ok)
        r = device->activate();
    if (!r.ok) {
        out.error = r.message;
        return out;
    }
    ConstantController controller(0.1);
    DeviceIo io(*device);
    const Reference reference = Reference::constant(0.0);
    EngineConfig config;
    config.samplePeriod = device->info().samplePeriod;
    config.cycles = static_cast<long>(seconds / config.samplePeriod + 0.5);
    config.pacing.mode = Pacing::Mode::RealTime;
    config.watchdogCycles = 50;
    config.outputMin = 0.0;
    config.outputMax = 0.4;
    Engine engine(controller, io, reference, config);
    SpscRing<Sample> &ring = engine.addSampleConsumer(1024);
    const dev::DeviceStats before = device->stats();
    engine.start();
    Sample sample;
    while (engine.running()) {
        while (ring.pop(sample)) {
            ++out.cycles;
            out.stale += (sample.flags & kFlagStaleInput) ? 1 : 0;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const LoopOutcome outcome = engine.wait();
    while (ring.pop(sample)) {
        ++out.cycles;
        out.stale += (sample.flags & kFlagStaleInput) ? 1 : 0;
    }
    out.stats = device->stats();
    out.lateFrames = out.stats.lateFrames - before.lateFrames;
    out.framesReceived = out.stats.framesReceived - before.framesReceived;
    out.stats.skippedSamples -= before.skippedSamples;
    out.latency = engine.latency();
    if (outcome.end != LoopOutcome::End::Completed)
        out.error =
            outcome.message.empty() ? std::string("the run did not complete") : outcome.message;
    device->deactivate();
    device->cleanup();
    return out;
}

} // namespace serialtest
