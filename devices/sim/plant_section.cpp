#include "devices/sim/plant_section.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <cmath>

namespace riasmc::sim {

namespace {

QString text(const QJsonValue &v)
{
    QJsonArray wrapper;
    wrapper.append(v);
    const QByteArray json = QJsonDocument(wrapper).toJson(QJsonDocument::Compact);
    return QString::fromUtf8(json.mid(1, json.size() - 2));
}

QString bad(const QString &key, const QJsonValue &v, const QString &valid)
{
    return QStringLiteral("plant.") + key + QStringLiteral(" = ") + text(v) +
           QStringLiteral(" is invalid: valid is ") + valid;
}

/// A number check; empty when fine.
QString number(const QJsonObject &o, const QString &key, double lo, double hi, bool loOpen,
               double *out)
{
    if (!o.contains(key))
        return {};
    const QJsonValue v = o.value(key);
    const double d = v.toDouble(NAN);
    const bool ok = v.isDouble() && std::isfinite(d) && (loOpen ? d > lo : d >= lo) && d <= hi;
    if (!ok)
        return bad(key, v,
                   QStringLiteral("a number %1 %2%3")
                       .arg(loOpen ? QStringLiteral(">") : QStringLiteral(">="))
                       .arg(lo)
                       .arg(std::isfinite(hi) ? QStringLiteral(" and <= %1").arg(hi) : QString()));
    if (out)
        *out = d;
    return {};
}

QStringList commonKeys()
{
    return {QStringLiteral("type"), QStringLiteral("noise_std"), QStringLiteral("seed"),
            QStringLiteral("sample_period_s")};
}

QStringList smaKeys()
{
    return {QStringLiteral("load_kg"),     QStringLiteral("convection"),
            QStringLiteral("ambient_c"),   QStringLiteral("diameter_m"),
            QStringLiteral("length_m"),    QStringLiteral("substeps"),
            QStringLiteral("quant_bits"),  QStringLiteral("initial_temperature_c"),
            QStringLiteral("load_events"), QStringLiteral("force_pulses"),
            QStringLiteral("lateral"),     QStringLiteral("sensor_filter_s")};
}

QString buildSma(const QJsonObject &o, SmaParams &p, QString *warning)
{
    QString e;
    double d = 0;
    auto num = [&](const char *key, double lo, double hi, bool open, double &field) {
        if (!e.isEmpty())
            return;
        d = field;
        e = number(o, QLatin1String(key), lo, hi, open, &d);
        field = d;
    };
    num("noise_std", 0.0, 1.0, false, p.noiseStd);
    num("sample_period_s", 0.0, 1.0, true, p.samplePeriod);
    num("load_kg", 0.0, 20.0, false, p.loadKg);
    num("convection", 0.0, 1e4, true, p.convection);
    num("ambient_c", -50.0, 60.0, false, p.ambientTemperature);
    num("diameter_m", 0.0, 0.01, true, p.diameter);
    num("length_m", 0.0, 10.0, true, p.length);
    num("initial_temperature_c", -50.0, 300.0, false, p.initialTemperature);
    num("sensor_filter_s", 0.0, 10.0, false, p.sensorFilterTau);
    double substeps = p.substeps, bits = p.quantBits;
    num("substeps", 1.0, 100.0, false, substeps);
    num("quant_bits", 0.0, 24.0, false, bits);
    if (!e.isEmpty())
        return e;
    // Counts are whole numbers: 2.5 substeps is refused, not cut to 2.
    for (const auto &[key, v] :
         {std::pair<const char *, double>{"substeps", substeps}, {"quant_bits", bits}})
        if (std::floor(v) != v)
            return bad(QLatin1String(key), o.value(QLatin1String(key)),
                       QStringLiteral("a whole number"));
    p.substeps = static_cast<int>(substeps);
    p.quantBits = static_cast<int>(bits);
    if (o.contains(QStringLiteral("seed")))
        p.seed = static_cast<std::uint64_t>(o.value(QStringLiteral("seed")).toDouble());
    const QJsonValue events = o.value(QStringLiteral("load_events"));
    if (!events.isUndefined()) {
        for (const QJsonValue &ev : events.toArray()) {
            const QJsonArray a = ev.toArray();
            if (a.size() != 2 || !a[0].isDouble() || !a[1].isDouble() || a[0].toDouble() < 0)
                return bad(QStringLiteral("load_events"), events,
                           QStringLiteral("an array of [time_s >= 0, delta_kg] pairs"));
            p.loadEvents.push_back({a[0].toDouble(), a[1].toDouble()});
        }
        if (!events.isArray())
            return bad(QStringLiteral("load_events"), events,
                       QStringLiteral("an array of [time_s >= 0, delta_kg] pairs"));
    }
    const QJsonValue pulses = o.value(QStringLiteral("force_pulses"));
    if (!pulses.isUndefined()) {
        const QString valid =
            QStringLiteral("an array of [time_s >= 0, duration_s > 0, force_N >= 0, sign +1|-1]");
        if (!pulses.isArray())
            return bad(QStringLiteral("force_pulses"), pulses, valid);
        for (const QJsonValue &ev : pulses.toArray()) {
            const QJsonArray a = ev.toArray();
            if (a.size() != 4 || a[0].toDouble(-1) < 0 || !(a[1].toDouble(-1) > 0) ||
                a[2].toDouble(-1) < 0 || (a[3].toDouble() != 1.0 && a[3].toDouble() != -1.0))
                return bad(QStringLiteral("force_pulses"), pulses, valid);
            p.forcePulses.push_back({a[0].toDouble(), a[1].toDouble(), a[2].toDouble(),
                                     static_cast<int>(a[3].toDouble())});
        }
    }
    const QJsonValue lateral = o.value(QStringLiteral("lateral"));
    if (!lateral.isUndefined()) {
        const QJsonObject l = lateral.toObject();
        if (!lateral.isObject())
            return bad(QStringLiteral("lateral"), lateral,
                       QStringLiteral("an object {start, end, std_m, ...}"));
        for (auto it = l.begin(); it != l.end(); ++it)
            if (!QStringList{"start", "end", "std_m", "filter_s", "impulse_rate", "impulse_m",
                             "impulse_s"}
                     .contains(it.key()))
                return QStringLiteral("plant.lateral.") + it.key() +
                       QStringLiteral(": unknown key (known: start, end, std_m, filter_s, "
                                      "impulse_rate, impulse_m, impulse_s)");
        // Every value a number: a string is refused, not replaced by the default.
        for (auto it = l.begin(); it != l.end(); ++it)
            if (!it.value().isDouble())
                return bad(QStringLiteral("lateral.") + it.key(), it.value(),
                           QStringLiteral("a number"));
        p.lateral.enabled = true;
        p.lateral.start = l.value(QStringLiteral("start")).toDouble(p.lateral.start);
        p.lateral.end = l.value(QStringLiteral("end")).toDouble(p.lateral.end);
        p.lateral.filteredStd = l.value(QStringLiteral("std_m")).toDouble(p.lateral.filteredStd);
        p.lateral.filterTau = l.value(QStringLiteral("filter_s")).toDouble(p.lateral.filterTau);
        p.lateral.impulseRate =
            l.value(QStringLiteral("impulse_rate")).toDouble(p.lateral.impulseRate);
        p.lateral.impulseScale =
            l.value(QStringLiteral("impulse_m")).toDouble(p.lateral.impulseScale);
        p.lateral.impulseTau = l.value(QStringLiteral("impulse_s")).toDouble(p.lateral.impulseTau);
        if (!(p.lateral.end > p.lateral.start))
            return bad(QStringLiteral("lateral"), lateral, QStringLiteral("end > start"));
    }
    std::string w;
    if (auto err = validateSmaParams(p, &w))
        return QStringLiteral("plant: ") + QString::fromStdString(*err);
    if (warning && !w.empty())
        *warning = QString::fromStdString(w);
    return {};
}

} // namespace

std::optional<PlantConfig> readPlantSection(const QJsonObject &o, QString *error, QString *warning)
{
    auto fail = [&](const QString &message) -> std::optional<PlantConfig> {
        if (error)
            *error = message;
        return std::nullopt;
    };
    const QJsonValue typeValue = o.value(QStringLiteral("type"));
    const QString typeName =
        typeValue.isUndefined() ? QStringLiteral("paper-section5") : typeValue.toString();
    const std::optional<PlantConfig::Type> type = plantTypeFromName(typeName.toStdString());
    QStringList types;
    for (const std::string &t : plantTypeNames())
        types << QString::fromStdString(t);
    if (!type)
        return fail(bad(QStringLiteral("type"), typeValue,
                        QStringLiteral("one of ") + types.join(QStringLiteral(", "))));
    QStringList known = commonKeys();
    if (*type == PlantConfig::Type::Sma)
        known += smaKeys();
    for (auto it = o.begin(); it != o.end(); ++it)
        if (!known.contains(it.key()))
            return fail(QStringLiteral("plant.") + it.key() +
                        QStringLiteral(": unknown key for plant.type \"") + typeName +
                        QStringLiteral("\" (known: ") + known.join(QStringLiteral(", ")) +
                        QLatin1Char(')'));
    if (o.contains(QStringLiteral("seed"))) {
        const QJsonValue v = o.value(QStringLiteral("seed"));
        const double d = v.toDouble(-1);
        if (!v.isDouble() || d < 0 || std::floor(d) != d || d > 9e15)
            return fail(bad(QStringLiteral("seed"), v, QStringLiteral("an integer >= 0")));
    }
    PlantConfig config;
    config.type = *type;
    if (*type == PlantConfig::Type::Section5) {
        Section5Params &p = config.section5;
        QString e = number(o, QStringLiteral("noise_std"), 0.0, 1e6, false, &p.noiseStd);
        if (e.isEmpty())
            e = number(o, QStringLiteral("sample_period_s"), 0.0, 3600.0, true, &p.samplePeriod);
        if (!e.isEmpty())
            return fail(e);
        p.seed = static_cast<std::uint64_t>(o.value(QStringLiteral("seed")).toDouble(1));
        return config;
    }
    if (const QString e = buildSma(o, config.sma, warning); !e.isEmpty())
        return fail(e);
    return config;
}

} // namespace riasmc::sim
