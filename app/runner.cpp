#include "app/runner.h"

#include "app/version.h"
#include "core/device_io.h"
#include "core/recorder.h"
#include "core/riasmc_controller.h"

#include <QDateTime>
#include <QFile>
#include <QJsonDocument>
#include <chrono>
#include <cmath>
#include <thread>

namespace riasmc::app {

namespace {

QJsonValue jsonNumber(double v)
{
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue(QJsonValue::Null);
}

} // namespace

dev::PluginRegistry &pluginRegistry()
{
    static dev::PluginRegistry registry;
    static bool scanned = false;
    if (!scanned) {
        registry.scan();
        scanned = true;
    }
    return registry;
}

std::unique_ptr<Controller> makeController(const RunConfig &config)
{
    return std::make_unique<RiasmcController>(config.riasmc);
}

dev::Settings deviceSettings(const RunConfig &config)
{
    dev::Settings s = config.deviceSettings;
    if (config.deviceType == QLatin1String("sim"))
        s["plant_json"] =
            QJsonDocument(config.plantJson).toJson(QJsonDocument::Compact).toStdString();
    return s;
}

long cycleCount(const RunConfig &config, double samplePeriod)
{
    if (config.durationS > 0.0)
        return std::lround(config.durationS / samplePeriod) + 1;
    return config.steps + 1;
}

QStringList csvMetadata(const RunConfig &config, const dev::DeviceInfo *device)
{
    QStringList lines;
    lines << QStringLiteral("riasmc-tuner ") + QStringLiteral(RIASMC_VERSION);
    lines << QStringLiteral("date ") + QDateTime::currentDateTimeUtc().toString(Qt::ISODate);
    lines << QStringLiteral("preset ") + config.presetName;
    for (const QString &line : flattenedParameters(config.json))
        lines << QStringLiteral("param ") + line;
    if (device) {
        lines << QStringLiteral("device ") + QString::fromStdString(device->name) +
                     QLatin1Char(' ') + QString::fromStdString(device->version) +
                     QStringLiteral(": ") + QString::fromStdString(device->displayName);
        lines << QStringLiteral("device input ") + QString::fromStdString(device->inputName) +
                     QStringLiteral(" [") + QString::fromStdString(device->inputUnit) +
                     QStringLiteral("], output ") + QString::fromStdString(device->outputName) +
                     QStringLiteral(" [") + QString::fromStdString(device->outputUnit) +
                     QStringLiteral("], safe output ") + QString::number(device->safeOutput);
    }
    return lines;
}

RunResult executeRun(const RunConfig &config, const RunOptions &options)
{
    RunResult result;
    auto fail = [&](RunResult::Status status, const QString &message) {
        result.status = status;
        result.message = message;
        return std::move(result);
    };

    dev::PluginRegistry &registry = pluginRegistry();
    dev::DeviceFactory *factory = registry.factory(config.deviceType);
    if (!factory) {
        QString found = registry.backendNames().join(QStringLiteral(", "));
        QString errors;
        for (const dev::PluginRecord &r : registry.records())
            if (!r.loaded)
                errors += QStringLiteral("; ") + r.path + QStringLiteral(": ") + r.error;
        return fail(RunResult::Status::Invalid,
                    QStringLiteral("device.type = \"") + config.deviceType +
                        QStringLiteral("\": no such device backend (found: ") +
                        (found.isEmpty() ? QStringLiteral("none") : found) +
                        QStringLiteral("; searched ") +
                        dev::PluginRegistry::defaultSearchPath().join(QLatin1Char(':')) + errors +
                        QLatin1Char(')'));
    }
    std::unique_ptr<dev::Device> device = factory->create();
    {
        dev::Settings checked;
        const dev::Result v =
            dev::Device::validateSettings(device->info(), deviceSettings(config), &checked);
        if (!v)
            return fail(RunResult::Status::Invalid, QString::fromStdString(v.message));
    }
    if (const dev::Result r = device->configure(deviceSettings(config)); !r)
        return fail(RunResult::Status::Fault, QStringLiteral("device ") + config.deviceType +
                                                  QStringLiteral(": ") +
                                                  QString::fromStdString(r.message));
    const dev::DeviceInfo info = device->info();
    result.samplePeriod = info.samplePeriods.empty() ? 1.0 : info.samplePeriods.front();
    if (config.scenarioJson.contains(QStringLiteral("sample_period_s")))
        result.samplePeriod =
            config.scenarioJson.value(QStringLiteral("sample_period_s")).toDouble();
    result.outputUnit = QString::fromStdString(info.inputUnit);
    result.inputUnit = QString::fromStdString(info.outputUnit);
    result.timeUnit = config.plantType == QLatin1String("paper-section5") &&
                              result.samplePeriod == 1.0 &&
                              config.deviceType == QLatin1String("sim")
                          ? QStringLiteral("samples")
                          : QStringLiteral("s");

    std::unique_ptr<Controller> controller = makeController(config);
    const Reference reference =
        buildReference(config.referenceJson, QStringLiteral("scenario.reference"));
    DeviceIo io(*device);

    EngineConfig ec;
    ec.samplePeriod = result.samplePeriod;
    ec.cycles = cycleCount(config, result.samplePeriod);
    ec.pacing = options.pacing;
    ec.outputMin = info.outputRange.min;
    ec.outputMax = info.outputRange.max;
    Engine engine(*controller, io, reference, ec);
    SpscRing<Sample> &collector = engine.addSampleConsumer();

    Sample first;
    controller->fillSample(first);
    const bool paced = options.pacing.mode != Pacing::Mode::Fast;
    result.layout = layoutFor(first, info.extraColumns, paced);

    std::unique_ptr<Recorder> recorder;
    if (!options.csvPath.isEmpty()) {
        RecorderConfig rc;
        rc.path = options.csvPath.toStdString();
        for (const QString &line : csvMetadata(config, &info))
            rc.headerLines.push_back(line.toStdString());
        rc.layout = result.layout;
        recorder =
            std::make_unique<Recorder>(engine.addSampleConsumer(), &engine.addEventConsumer(), rc);
        std::string error;
        if (!recorder->open(&error))
            return fail(RunResult::Status::Invalid, QStringLiteral("--csv ") + options.csvPath +
                                                        QStringLiteral(": ") +
                                                        QString::fromStdString(error));
        recorder->start();
    }

    if (const dev::Result r = device->activate(); !r) {
        if (recorder)
            recorder->finish(nullptr); // an empty record (header only), not a stray .part
        return fail(RunResult::Status::Fault, QStringLiteral("device ") + config.deviceType +
                                                  QStringLiteral(": activate failed: ") +
                                                  QString::fromStdString(r.message));
    }

    MetricsAccumulator metrics(result.samplePeriod, config.metricsFromS);
    if (options.collect)
        result.samples.reserve(static_cast<size_t>(std::max(0L, ec.cycles)));
    engine.start();
    result.realtimeStatus = QString::fromStdString(engine.realtimeStatus());
    Sample s;
    auto drain = [&]() {
        bool any = false;
        while (collector.pop(s)) {
            metrics.add(s);
            if (options.collect)
                result.samples.push_back(s);
            any = true;
        }
        return any;
    };
    while (engine.running()) {
        if (options.stop && options.stop->load())
            engine.requestStop();
        if (!drain())
            std::this_thread::sleep_for(std::chrono::microseconds(paced ? 2000 : 50));
    }
    result.outcome = engine.wait();
    drain();
    device->deactivate();
    device->cleanup();
    result.metrics = metrics.result();
    result.latency = engine.latency();
    result.droppedSamples = collector.drops();
    if (recorder) {
        std::string error;
        if (!recorder->finish(&error))
            result.warnings << QString::fromStdString(error);
        result.recordedRows = recorder->rows();
    }
    if (result.outcome.end == LoopOutcome::End::Fault) {
        result.status = RunResult::Status::Fault;
        result.message = QString::fromStdString(result.outcome.message);
    }
    return result;
}

QJsonObject metricsJson(const Metrics &m)
{
    QJsonObject o;
    o.insert(QStringLiteral("samples"), static_cast<double>(m.samples));
    o.insert(QStringLiteral("rmse"), jsonNumber(m.rmse));
    o.insert(QStringLiteral("mad"), jsonNumber(m.mad));
    o.insert(QStringLiteral("iae"), jsonNumber(m.iae));
    o.insert(QStringLiteral("max_overshoot_pct"), jsonNumber(m.maxOvershootPct));
    o.insert(QStringLiteral("settling_time"), jsonNumber(m.settlingTime));
    o.insert(QStringLiteral("segments"), m.segments);
    o.insert(QStringLiteral("total_variation_u"), jsonNumber(m.totalVariationU));
    o.insert(QStringLiteral("u_min"), jsonNumber(m.uMin));
    o.insert(QStringLiteral("u_max"), jsonNumber(m.uMax));
    o.insert(QStringLiteral("non_finite"), static_cast<double>(m.nonFinite));
    return o;
}

} // namespace riasmc::app
