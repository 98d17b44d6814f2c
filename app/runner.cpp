#include "app/runner.h"

#include "app/run_session.h"
#include "app/version.h"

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
    SessionOptions so;
    so.pacing = options.pacing;
    so.csvPath = options.csvPath;
    so.ringCapacity = 0; // sized by the session from the rate: not 39 MB per ring
    QString error;
    RunSession::Failure failure = RunSession::Failure::None;
    std::unique_ptr<RunSession> session = RunSession::create(config, so, &error, &failure);
    if (!session) {
        result.status = failure == RunSession::Failure::Invalid ? RunResult::Status::Invalid
                                                                : RunResult::Status::Fault;
        result.message = error;
        return result;
    }
    const dev::DeviceInfo &info = session->deviceInfo();
    result.samplePeriod = session->samplePeriod();
    result.layout = session->layout();
    result.outputUnit = QString::fromStdString(info.inputUnit);
    result.inputUnit = QString::fromStdString(info.outputUnit);
    result.timeUnit = config.plantType == QLatin1String("paper-section5") &&
                              result.samplePeriod == 1.0 &&
                              config.deviceType == QLatin1String("sim")
                          ? QStringLiteral("samples")
                          : QStringLiteral("s");
    MetricsAccumulator metrics(result.samplePeriod, config.metricsFromS);
    auto take = [&](const Sample &s) {
        metrics.add(s);
        ++result.cycles;
        if (options.plot)
            result.plot.append(s);
        if (options.collect)
            result.samples.push_back(s); // grows as needed: nothing reserved (or locked) up front
    };
    if (!session->start(&error)) {
        result.status = RunResult::Status::Fault;
        result.message = error;
        return result;
    }
    result.realtimeStatus = QString::fromStdString(session->engine().realtimeStatus());
    const bool paced = options.pacing.mode != Pacing::Mode::Fast;
    while (session->running()) {
        if (options.stop && options.stop->load())
            session->requestStop(options.stopReason ? options.stopReason() : std::string());
        if (session->poll(take) == 0)
            std::this_thread::sleep_for(std::chrono::microseconds(paced ? 2000 : 50));
    }
    session->poll(take);
    result.outcome = session->finish(&result.warnings);
    result.metrics = metrics.result();
    result.latency = session->engine().latency();
    result.droppedSamples = session->droppedSamples();
    result.recordedRows = session->recordedRows();
    result.unrecordedSamples = session->unrecordedSamples();
    result.recordPath = session->recordPath();
    result.deviceStats = session->device().stats();
    result.deviceNotice = QString::fromStdString(session->device().lastNotice());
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
