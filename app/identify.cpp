#include "app/identify.h"

#include "app/engine/recorder.h"
#include "app/json_reader.h"
#include "core/csv_format.h"

#include "app/output_paths.h"
#include "app/plant_json.h"
#include "app/run_config.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QRegularExpression>
#include <cmath>

namespace riasmc::app {

namespace {

QJsonValue finiteOrNull(double v)
{
    return std::isfinite(v) ? QJsonValue(v) : QJsonValue(QJsonValue::Null);
}

QJsonArray numbers(const std::vector<double> &values)
{
    QJsonArray a;
    for (double v : values)
        a.append(finiteOrNull(v));
    return a;
}

QJsonArray roots(const std::vector<std::complex<double>> &values)
{
    QJsonArray a;
    for (const std::complex<double> &z : values)
        a.append(QJsonObject{{QStringLiteral("re"), finiteOrNull(z.real())},
                             {QStringLiteral("im"), finiteOrNull(z.imag())},
                             {QStringLiteral("abs"), finiteOrNull(std::abs(z))}});
    return a;
}

QJsonObject fitJson(const ArxFit &fit)
{
    // Static gain B(1)/A(1) of the identified model (y units per u unit); null at A(1) = 0.
    double b1 = 0.0, a1 = 1.0;
    for (int i = 0; i < fit.nb; ++i)
        b1 += fit.theta[static_cast<std::size_t>(i)];
    for (int i = 0; i < fit.na; ++i)
        a1 += fit.theta[static_cast<std::size_t>(fit.nb + i)];
    return {{QStringLiteral("theta"), numbers(fit.theta)},
            {QStringLiteral("one_step_rmse"), finiteOrNull(fit.predictionRmse)},
            {QStringLiteral("simulation_rmse"), finiteOrNull(fit.simulationRmse)},
            {QStringLiteral("poles"), roots(fit.poles)},
            {QStringLiteral("zeros"), roots(fit.zeros)},
            {QStringLiteral("static_gain"), a1 != 0.0 ? finiteOrNull(b1 / a1) : QJsonValue()},
            {QStringLiteral("samples_used"), fit.samplesUsed}};
}

QString number(double v)
{
    return QString::number(v, 'g', 6);
}

} // namespace

SmaParams identificationPlant(const QJsonObject &preset)
{
    const QJsonObject plant = preset.value(QStringLiteral("plant")).toObject();
    if (plant.value(QStringLiteral("type")).toString() != QLatin1String("sma"))
        throw ConfigError{
            QStringLiteral("plant.type = ") + jsonText(plant.value(QStringLiteral("type"))) +
            QStringLiteral(" cannot be excited by identify --generate: valid is \"sma\"")};
    QString error;
    const std::optional<PlantConfig> config = readPlantSection(plant, &error);
    if (!config)
        throw ConfigError{error};
    SmaParams p = config->sma;
    p.loadEvents.clear();
    p.forcePulses.clear();
    p.lateral = SmaLateralDisturbance{};
    return p;
}

QJsonObject identificationJson(const IdentificationResult &result, IdentifyMethod method,
                               int samples)
{
    const ArxFit &chosen = method == IdentifyMethod::Rls ? result.rls : result.batch;
    QJsonObject fit = fitJson(chosen);
    fit.remove(QStringLiteral("theta"));
    return {
        {QStringLiteral("na"), chosen.na},
        {QStringLiteral("nb"), chosen.nb},
        {QStringLiteral("method"),
         method == IdentifyMethod::Rls ? QStringLiteral("rls") : QStringLiteral("ls")},
        {QStringLiteral("theta0"), numbers(chosen.theta)},
        {QStringLiteral("fit"), fit},
        {QStringLiteral("samples"), samples},
        {QStringLiteral("operating_point"),
         QJsonObject{{QStringLiteral("means_removed"), chosen.meansRemoved},
                     {QStringLiteral("u_mean"), chosen.uMean},
                     {QStringLiteral("y_mean"), chosen.yMean}}},
        {QStringLiteral("estimators"), QJsonObject{{QStringLiteral("rls"), fitJson(result.rls)},
                                                   {QStringLiteral("ls"), fitJson(result.batch)}}},
    };
}

QJsonObject excitationJson(const SmaExcitation &e)
{
    return {{QStringLiteral("signal"), QStringLiteral("prbs")},
            {QStringLiteral("bias_a"), e.bias},
            {QStringLiteral("amplitude_a"), e.amplitude},
            {QStringLiteral("warm_up_s"), e.warmUp},
            {QStringLiteral("duration_s"), e.duration},
            {QStringLiteral("switching_period_s"), e.switchingPeriod},
            {QStringLiteral("seed"), static_cast<double>(e.seed)}};
}

QString uyMetadataPath(const QString &csvPath)
{
    return QString::fromStdString(Recorder::sidecarPath(csvPath.toStdString(), ".meta.json"));
}

bool writeUyCsv(const QString &path, const std::vector<double> &u, const std::vector<double> &y,
                double samplePeriod, const QJsonObject &metadata, QString *error)
{
    std::string text = csvLine({"k", "t", "u", "y"}) + '\n';
    for (std::size_t k = 0; k < u.size() && k < y.size(); ++k) {
        text += std::to_string(k);
        text += ',';
        appendNumber(text, static_cast<double>(k) * samplePeriod);
        text += ',';
        appendNumber(text, u[k]);
        text += ',';
        appendNumber(text, y[k]);
        text += '\n';
    }
    QJsonObject meta = metadata;
    meta.insert(QStringLiteral("units"), QJsonObject{{QStringLiteral("k"), QString()},
                                                     {QStringLiteral("t"), QStringLiteral("s")},
                                                     {QStringLiteral("u"), QStringLiteral("A")},
                                                     {QStringLiteral("y"), QStringLiteral("m")}});
    return writeOutputFile(uyMetadataPath(path),
                           QJsonDocument(meta).toJson(QJsonDocument::Indented), error) &&
           writeOutputFile(path, QByteArray::fromStdString(text), error);
}

bool replacePresetTheta0(QString &text, const std::vector<double> &theta, QString *error)
{
    auto failed = [&](const QString &message) {
        if (error)
            *error = message;
        return false;
    };
    static const QRegularExpression key(QStringLiteral("\"theta0\"\\s*:\\s*\\["));
    QRegularExpressionMatchIterator it = key.globalMatch(text);
    if (!it.hasNext())
        return failed(QStringLiteral("no \"theta0\" array to rewrite"));
    const QRegularExpressionMatch match = it.next();
    if (it.hasNext())
        return failed(QStringLiteral("several \"theta0\" keys: expected one (controller.theta0)"));
    const int open = match.capturedEnd() - 1;
    const int close = text.indexOf(QLatin1Char(']'), open);
    if (close < 0)
        return failed(QStringLiteral("the \"theta0\" array is not closed"));
    // Indentation of the line holding the key: the values go one level deeper.
    const int lineStart = text.lastIndexOf(QLatin1Char('\n'), match.capturedStart()) + 1;
    QString indent;
    for (int i = lineStart; i < match.capturedStart() && text[i].isSpace(); ++i)
        indent += text[i];
    const QString step =
        indent.contains(QLatin1Char('\t')) ? QStringLiteral("\t") : QStringLiteral("  ");
    const bool multiline = text.mid(open, close - open).contains(QLatin1Char('\n'));
    QStringList values;
    for (double v : theta)
        values << number(v);
    const QString array =
        multiline ? QStringLiteral("[\n") + indent + step +
                        values.join(QStringLiteral(",\n") + indent + step) + QLatin1Char('\n') +
                        indent + QLatin1Char(']')
                  : QLatin1Char('[') + values.join(QStringLiteral(", ")) + QLatin1Char(']');
    QString updated = text.left(open) + array + text.mid(close + 1);

    // The result must be the same document with the new theta0.
    QString pe;
    const QJsonDocument before = parseJson(text.toUtf8(), &pe);
    if (!before.isObject())
        return failed(QStringLiteral("not a JSON object: ") + pe);
    const QJsonDocument after = parseJson(updated.toUtf8(), &pe);
    if (!after.isObject())
        return failed(QStringLiteral("the rewrite broke the JSON: ") + pe);
    QJsonObject expected = before.object();
    QJsonArray newTheta;
    for (const QString &v : values)
        newTheta.append(v.toDouble());
    if (!valueAt(expected, QStringLiteral("controller.theta0")).isArray())
        return failed(QStringLiteral("\"theta0\" is not controller.theta0"));
    setValueAt(expected, QStringLiteral("controller.theta0"), newTheta);
    if (after.object() != expected)
        return failed(QStringLiteral("the rewrite changed more than controller.theta0"));
    text = updated;
    return true;
}

} // namespace riasmc::app
