#include "app/tune_eval.h"

#include "app/engine/device_io.h"
#include "app/run_session.h"
#include "app/runner.h"
#include "core/run_loop.h"
#include "core/sample.h"

#include <algorithm>
#include <cmath>

namespace riasmc::app {

namespace {

/// The engine's output layer without an operator: a non-finite u drives the safe output, u
/// is clamped to the device's range (app/engine/engine.cpp).
class OutputLimits final : public LoopHooks
{
public:
    OutputLimits(double lo, double hi, double safe) : m_lo(lo), m_hi(hi), m_safe(safe) {}
    double filterOutput(double u, Sample &sample) override
    {
        if (!std::isfinite(u)) {
            u = m_safe;
            sample.flags |= kFlagSafeOutput;
        }
        if (u < m_lo || u > m_hi) {
            u = std::clamp(u, m_lo, m_hi);
            sample.flags |= kFlagClamped;
        }
        return u;
    }

private:
    double m_lo, m_hi, m_safe;
};

class MetricsSink final : public SampleSink
{
public:
    MetricsSink(double ts, double from) : metrics(ts, from) {}
    void consume(const Sample &s) override { metrics.add(s); }
    MetricsAccumulator metrics;
};

} // namespace

Evaluation evaluateScenario(const RunConfig &config)
{
    Evaluation ev;
    if (config.deviceType != QLatin1String("sim"))
        throw ConfigError{QStringLiteral("device.type = \"") + config.deviceType +
                          QStringLiteral("\": the tuner evaluates simulated plants only (sim)")};
    // The sim backend, as a run gets it (the plugin), in this thread.
    dev::DeviceFactory *factory = pluginRegistry().factory(config.deviceType);
    if (!factory)
        throw ConfigError{QStringLiteral("device.type = \"sim\": the sim backend plugin was not "
                                         "found (searched ") +
                          dev::PluginRegistry::defaultSearchPath().join(QLatin1Char(':')) +
                          QLatin1Char(')')};
    const std::unique_ptr<dev::Device> owned = factory->create();
    dev::Device &device = *owned;
    if (const dev::Result v =
            dev::Device::validateSettings(device.info(), config.deviceSettings, nullptr);
        !v)
        throw ConfigError{QString::fromStdString(v.message)};
    if (const dev::Result r = configureDevice(device, config); !r) {
        ev.message = QString::fromStdString(r.message);
        return ev;
    }
    const dev::DeviceInfo info = device.info();
    double ts = info.samplePeriods.empty() ? 0.005 : info.samplePeriods.front();
    if (config.scenarioJson.contains(QStringLiteral("sample_period_s")))
        ts = config.scenarioJson.value(QStringLiteral("sample_period_s")).toDouble();
    std::unique_ptr<Controller> controller;
    try {
        controller = makeController(config);
    } catch (const std::exception &e) {
        throw ConfigError{QString::fromUtf8(e.what())};
    }
    const Reference reference =
        buildReference(config.referenceJson, QStringLiteral("scenario.reference"));
    if (const dev::Result r = device.activate(); !r) {
        ev.message = QString::fromStdString(r.message);
        return ev;
    }
    DeviceIo io(device);
    OutputLimits limits(info.uRange.min, info.uRange.max, info.safeOutput);
    MetricsSink sink(ts, config.metricsFromS);
    ControlLoop loop(*controller, io, reference, sink, &limits);
    LoopOptions lo;
    lo.steps = cycleCount(config, ts);
    lo.samplePeriod = ts;
    const LoopOutcome outcome = loop.run(lo);
    device.deactivate();
    device.cleanup();
    ev.metrics = sink.metrics.result();
    const double window = (static_cast<double>(lo.steps) - 1.0) * ts - config.metricsFromS;
    ev.durationS = std::max(ts, window);
    ev.ok = outcome.end == LoopOutcome::End::Completed;
    if (!ev.ok)
        ev.message = QString::fromStdString(outcome.message);
    return ev;
}

} // namespace riasmc::app
