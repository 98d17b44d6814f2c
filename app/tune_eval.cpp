#include "app/tune_eval.h"

#include "app/engine/device_io.h"
#include "app/engine/safety_layer.h"
#include "app/run_session.h"
#include "app/runner.h"
#include "core/run_loop.h"
#include "core/sample.h"

#include <algorithm>
#include <cmath>

namespace riasmc::app {

namespace {

class MetricsSink final : public SampleSink
{
public:
    MetricsSink(double ts, double from) : metrics(ts, from) {}
    void consume(const Sample &s) override
    {
        metrics.add(s);
        const int n = std::clamp(s.nb + s.na, 0, kMaxTheta);
        if (samples > 0)
            for (int i = 0; i < n; ++i)
                thetaTravel += std::abs(s.theta[i] - previous[i]);
        for (int i = 0; i < n; ++i)
            previous[i] = s.theta[i];
        ++samples;
        updates += std::isfinite(s.lambda) && s.lambda > 0.0 ? 1 : 0;
    }
    MetricsAccumulator metrics;
    double previous[kMaxTheta] = {};
    double thetaTravel = 0.0;
    long samples = 0, updates = 0;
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
    // What `run` does (RunSession): the same period, cycles and safety layer.
    const double ts = loopSamplePeriod(config, info);
    const EngineConfig ec = engineConfigFor(config, info, ts, cycleCount(config, ts));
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
    SafetyHooks safety(safetyConfig(ec, io.safeOutput()));
    MetricsSink sink(ts, config.metricsFromS);
    ControlLoop loop(*controller, io, reference, sink, &safety);
    LoopOptions lo;
    lo.steps = ec.cycles;
    lo.samplePeriod = ts;
    const LoopOutcome outcome = loop.run(lo);
    device.deactivate();
    device.cleanup();
    ev.metrics = sink.metrics.result();
    ev.thetaTravel = sink.thetaTravel;
    ev.updateShare = sink.samples > 0 ? static_cast<double>(sink.updates) / sink.samples : 0.0;
    const double window = (static_cast<double>(lo.steps) - 1.0) * ts - config.metricsFromS;
    ev.durationS = std::max(ts, window);
    ev.ok = outcome.end == LoopOutcome::End::Completed;
    if (!ev.ok)
        ev.message = QString::fromStdString(outcome.message);
    return ev;
}

} // namespace riasmc::app
