#include "app/plant_json.h"

#include "app/config_error.h"
#include "app/param_json.h"
#include "app/run_config.h"
#include "core/plant_table.h"

#include <QJsonArray>
#include <cmath>

namespace riasmc::app {

namespace {

QString bad(const QString &key, const QJsonValue &v, const QString &valid)
{
    return QStringLiteral("plant.") + key + QStringLiteral(" = ") + jsonText(v) +
           QStringLiteral(" is invalid: valid is ") + valid;
}

QString readLoadEvents(const QJsonValue &events, SmaParams &p)
{
    const QString valid = QStringLiteral("an array of [time_s >= 0, delta_kg] pairs");
    if (!events.isArray())
        return bad(QStringLiteral("load_events"), events, valid);
    for (const QJsonValue &ev : events.toArray()) {
        const QJsonArray a = ev.toArray();
        if (a.size() != 2 || !a[0].isDouble() || !a[1].isDouble() || a[0].toDouble() < 0)
            return bad(QStringLiteral("load_events"), events, valid);
        p.loadEvents.push_back({a[0].toDouble(), a[1].toDouble()});
    }
    return {};
}

QString readForcePulses(const QJsonValue &pulses, SmaParams &p)
{
    const QString valid =
        QStringLiteral("an array of [time_s >= 0, duration_s > 0, force_N >= 0, sign +1|-1]");
    if (!pulses.isArray())
        return bad(QStringLiteral("force_pulses"), pulses, valid);
    for (const QJsonValue &ev : pulses.toArray()) {
        const QJsonArray a = ev.toArray();
        if (a.size() != 4 || a[0].toDouble(-1) < 0 || !(a[1].toDouble(-1) > 0) ||
            a[2].toDouble(-1) < 0 || (a[3].toDouble() != 1.0 && a[3].toDouble() != -1.0))
            return bad(QStringLiteral("force_pulses"), pulses, valid);
        p.forcePulses.push_back(
            {a[0].toDouble(), a[1].toDouble(), a[2].toDouble(), static_cast<int>(a[3].toDouble())});
    }
    return {};
}

QString readLateral(const QJsonValue &lateral, SmaParams &p)
{
    if (!lateral.isObject())
        return bad(QStringLiteral("lateral"), lateral,
                   QStringLiteral("an object {start, end, std_m, ...}"));
    const QJsonObject l = lateral.toObject();
    SmaLateralDisturbance &d = p.lateral;
    const std::pair<const char *, double *> fields[] = {{"start", &d.start},
                                                        {"end", &d.end},
                                                        {"std_m", &d.filteredStd},
                                                        {"filter_s", &d.filterTau},
                                                        {"impulse_rate", &d.impulseRate},
                                                        {"impulse_m", &d.impulseScale},
                                                        {"impulse_s", &d.impulseTau}};
    QStringList names;
    for (const auto &f : fields)
        names << QLatin1String(f.first);
    for (auto it = l.begin(); it != l.end(); ++it) {
        if (!names.contains(it.key()))
            return QStringLiteral("plant.lateral.") + it.key() +
                   QStringLiteral(": unknown key (known: ") + names.join(QStringLiteral(", ")) +
                   QLatin1Char(')');
        // Every value a number: a string is refused, not replaced by the default.
        if (!it.value().isDouble())
            return bad(QStringLiteral("lateral.") + it.key(), it.value(),
                       QStringLiteral("a number"));
    }
    d.enabled = true;
    for (const auto &f : fields)
        *f.second = l.value(QLatin1String(f.first)).toDouble(*f.second);
    if (!(d.end > d.start))
        return bad(QStringLiteral("lateral"), lateral, QStringLiteral("end > start"));
    return {};
}

QString readSchedules(const QJsonObject &o, SmaParams &p)
{
    QString e;
    if (o.contains(QStringLiteral("load_events")))
        e = readLoadEvents(o.value(QStringLiteral("load_events")), p);
    if (e.isEmpty() && o.contains(QStringLiteral("force_pulses")))
        e = readForcePulses(o.value(QStringLiteral("force_pulses")), p);
    if (e.isEmpty() && o.contains(QStringLiteral("lateral")))
        e = readLateral(o.value(QStringLiteral("lateral")), p);
    return e;
}

/// The keys the section may hold: type, the rows (and their former spellings), the schedules.
QStringList knownKeys(const ParamTable &table, PlantConfig::Type type, bool withFormer)
{
    QStringList known{QStringLiteral("type")};
    for (const ParamSpec &row : table.specs()) {
        known << QString::fromStdString(row.key);
        if (withFormer)
            for (const std::string &old : row.formerKeys)
                known << QString::fromStdString(old);
    }
    for (const std::string &k : plantScheduleKeys(type))
        known << QString::fromStdString(k);
    return known;
}

} // namespace

ParamValues readPlantRows(const ParamTable &table, const QJsonObject &plant,
                          const ParamValues &base, QStringList *notices)
{
    QJsonObject o = plant;
    for (const ParamSpec &row : table.specs()) {
        const QString key = QString::fromStdString(row.key);
        for (const std::string &former : row.formerKeys) {
            const QString old = QString::fromStdString(former);
            if (!o.contains(old))
                continue;
            if (o.contains(key))
                throw ConfigError{
                    QStringLiteral("plant.") + old + QStringLiteral(" and plant.") + key +
                    QStringLiteral(" are the same parameter: give only plant.") + key};
            o.insert(key, o.take(old));
            if (notices)
                *notices << QStringLiteral("plant.") + old +
                                QStringLiteral(" is an old spelling of plant.") + key +
                                QStringLiteral(": read as plant.") + key +
                                QStringLiteral(" (write that in the preset)");
        }
    }
    return readParams(table, o, base);
}

std::optional<PlantConfig> readPlantSection(const QJsonObject &o, QString *error,
                                            QStringList *notices)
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
    const ParamTable &table = plantParamTable(*type);
    const QStringList known = knownKeys(table, *type, true);
    for (auto it = o.begin(); it != o.end(); ++it)
        if (!known.contains(it.key()))
            return fail(QStringLiteral("plant.") + it.key() +
                        QStringLiteral(": unknown key for plant.type \"") + typeName +
                        QStringLiteral("\" (known: ") +
                        knownKeys(table, *type, false).join(QStringLiteral(", ")) +
                        QLatin1Char(')'));
    PlantConfig config;
    config.type = *type;
    QStringList read;
    ParamValues values;
    try {
        values = readPlantRows(table, o, plantValues(config), &read);
    } catch (const ConfigError &e) {
        return fail(e.message);
    }
    // Each row's range before its value is used (a setter may not take what it refuses).
    for (int i = 0; i < table.size(); ++i)
        if (auto e = table.spec(i).check(values.at(i), values.length(i)))
            return fail(QString::fromStdString(e->message(table.prefix())));
    config = withPlantValues(config, values);
    if (*type == PlantConfig::Type::Sma)
        if (const QString e = readSchedules(o, config.sma); !e.isEmpty())
            return fail(e);
    std::string warning;
    if (auto e = validatePlantConfig(config, &warning))
        return fail(QString::fromStdString(*e));
    if (notices) {
        *notices << read;
        if (!warning.empty())
            *notices << QString::fromStdString(warning);
    }
    return config;
}

} // namespace riasmc::app
