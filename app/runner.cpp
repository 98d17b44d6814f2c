#include "app/runner.h"

#include "app/version.h"
#include "core/riasmc_controller.h"
#include "core/section5_plant.h"

#include <QDateTime>
#include <QFile>
#include <QSaveFile>
#include <cmath>

namespace riasmc::app {

namespace {

class VectorSink final : public SampleSink
{
public:
    explicit VectorSink(std::vector<Sample> &out) : m_out(out) {}
    void consume(const Sample &s) override { m_out.push_back(s); }

private:
    std::vector<Sample> &m_out;
};

QJsonValue jsonNumber(double v)
{
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue(QJsonValue::Null);
}

} // namespace

std::unique_ptr<Controller> makeController(const RunConfig &config)
{
    return std::make_unique<RiasmcController>(config.riasmc);
}

std::unique_ptr<Plant> makePlant(const RunConfig &config)
{
    return std::make_unique<Section5Plant>(config.noiseStd, config.seed);
}

long cycleCount(const RunConfig &config, double samplePeriod)
{
    if (config.durationS > 0.0)
        return std::lround(config.durationS / samplePeriod) + 1;
    return config.steps + 1;
}

RunResult executeRun(const RunConfig &config, const Pacing &pacing)
{
    RunResult result;
    auto controller = makeController(config);
    auto plant = makePlant(config);
    const Reference reference =
        buildReference(config.referenceJson, QStringLiteral("scenario.reference"));
    result.samplePeriod = plant->samplePeriod();
    result.outputUnit = QString::fromUtf8(plant->outputUnit());
    result.inputUnit = QString::fromUtf8(plant->inputUnit());
    result.timeUnit = config.plantType == QLatin1String("paper-section5")
                          ? QStringLiteral("samples")
                          : QStringLiteral("s");
    LoopOptions options;
    options.steps = cycleCount(config, result.samplePeriod);
    options.samplePeriod = result.samplePeriod;
    options.pacing = pacing;
    result.samples.reserve(static_cast<size_t>(options.steps));

    PlantIo io(*plant);
    VectorSink sink(result.samples);
    ControlLoop loop(*controller, io, reference, sink);
    result.outcome = loop.run(options);

    MetricsAccumulator metrics(result.samplePeriod, config.metricsFromS);
    for (const Sample &s : result.samples)
        metrics.add(s);
    result.metrics = metrics.result();

    std::vector<std::string> extra;
    for (int i = 0; i < plant->extraCount(); ++i)
        extra.emplace_back(plant->extraName(i));
    result.layout =
        layoutFor(result.samples.empty() ? Sample{} : result.samples.front(), extra, false);
    return result;
}

QStringList csvMetadata(const RunConfig &config)
{
    QStringList lines;
    lines << QStringLiteral("riasmc-tuner ") + QStringLiteral(RIASMC_VERSION);
    lines << QStringLiteral("date ") + QDateTime::currentDateTimeUtc().toString(Qt::ISODate);
    lines << QStringLiteral("preset ") + config.presetName;
    for (const QString &line : flattenedParameters(config.json))
        lines << QStringLiteral("param ") + line;
    return lines;
}

bool writeCsv(const QString &path, const RunResult &result, const RunConfig &config, QString *error)
{
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly)) {
        if (error)
            *error = QStringLiteral("--csv ") + path + QStringLiteral(": ") + file.errorString();
        return false;
    }
    std::string text;
    for (const QString &line : csvMetadata(config))
        text += "# " + line.toStdString() + "\n";
    text += csvHeader(result.layout);
    text.reserve(text.size() + result.samples.size() * 400);
    for (const Sample &s : result.samples)
        appendCsvRow(text, s, result.layout);
    file.write(text.data(), static_cast<qint64>(text.size()));
    if (!file.commit()) {
        if (error)
            *error = QStringLiteral("--csv ") + path + QStringLiteral(": ") + file.errorString();
        return false;
    }
    return true;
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
