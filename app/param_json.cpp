#include "app/param_json.h"

#include "core/flc_controller.h"
#include "core/pid_controller.h"

#include <QJsonArray>
#include <cmath>
#include <limits>

namespace riasmc::app {

const ParamTable &paramTableFor(const QString &type)
{
    if (type == QLatin1String("pid"))
        return pidParamTable();
    if (type == QLatin1String("flc"))
        return flcParamTable();
    return riasmcParamTable();
}

QList<const ParamTable *> paramTables()
{
    QList<const ParamTable *> tables{&riasmcParamTable()};
    tables << &pidParamTable() << &flcParamTable();
    return tables;
}

ParamValues paramValuesFor(const RunConfig &config)
{
    if (config.controllerType == QLatin1String("pid"))
        return pidParamTable().values(config.pid);
    if (config.controllerType == QLatin1String("flc"))
        return flcParamTable().values(config.flc);
    return riasmcParamTable().values(config.riasmc);
}

namespace {

[[noreturn]] void refuse(const std::string &prefix, const ParamSpec &spec, const QJsonValue &v,
                         const QString &expected)
{
    throw ConfigError{QString::fromStdString(prefix + spec.key) + QStringLiteral(" = ") +
                      jsonText(v) + QStringLiteral(" is invalid: expected ") + expected};
}

double numberOf(const std::string &prefix, const ParamSpec &spec, const QJsonValue &v)
{
    if (v.isDouble())
        return v.toDouble();
    if (v.isString() && v.toString() == QLatin1String("inf"))
        return std::numeric_limits<double>::infinity();
    if (v.isString() && v.toString() == QLatin1String("-inf"))
        return -std::numeric_limits<double>::infinity();
    refuse(prefix, spec, v, QStringLiteral("a number"));
}

} // namespace

ParamValues readParams(const ParamTable &table, const QJsonObject &controller,
                       const ParamValues &base)
{
    ParamValues out;
    for (int i = 0; i < table.size(); ++i) {
        const ParamSpec &spec = table.spec(i);
        const QJsonValue v = valueAt(controller, QString::fromStdString(spec.key));
        if (v.isUndefined()) {
            out.append(i < base.rows ? base.at(i) : nullptr, i < base.rows ? base.length(i) : 0);
            continue;
        }
        switch (spec.kind) {
        case ParamKind::Int:
            if (!v.isDouble() || std::floor(v.toDouble()) != v.toDouble())
                refuse(table.prefix(), spec, v, QStringLiteral("an integer"));
            out.append(v.toDouble());
            break;
        case ParamKind::Number:
            out.append(numberOf(table.prefix(), spec, v));
            break;
        case ParamKind::List: {
            if (!v.isArray())
                refuse(table.prefix(), spec, v, QStringLiteral("an array of numbers"));
            std::vector<double> list;
            for (const QJsonValue &e : v.toArray()) {
                if (!e.isDouble())
                    refuse(table.prefix(), spec, v, QStringLiteral("an array of numbers"));
                list.push_back(e.toDouble());
            }
            if (static_cast<int>(list.size()) > spec.maxCount)
                refuse(table.prefix(), spec, v,
                       QStringLiteral("at most %1 numbers").arg(spec.maxCount));
            out.append(list.data(), static_cast<int>(list.size()));
            break;
        }
        case ParamKind::Choice: {
            int index = -1;
            for (std::size_t c = 0; c < spec.choices.size(); ++c)
                if (v.toString() == QString::fromStdString(spec.choices[c]))
                    index = static_cast<int>(c);
            if (!v.isString() || index < 0) {
                QStringList all;
                for (const std::string &c : spec.choices)
                    all << QString::fromStdString(c);
                refuse(table.prefix(), spec, v,
                       QStringLiteral("one of ") + all.join(QStringLiteral(", ")));
            }
            out.append(static_cast<double>(index));
            break;
        }
        }
    }
    return out;
}

QJsonValue paramJson(const ParamTable &table, const ParamValues &values, int row)
{
    const ParamSpec &spec = table.spec(row);
    switch (spec.kind) {
    case ParamKind::Int:
        return static_cast<int>(values.number(row));
    case ParamKind::Number: {
        const double x = values.number(row);
        if (std::isinf(x) && spec.allowInfinite)
            return QJsonValue(QJsonValue::Undefined);
        return x;
    }
    case ParamKind::List: {
        QJsonArray a;
        for (int i = 0; i < values.length(row); ++i)
            a.append(values.at(row)[i]);
        return a;
    }
    case ParamKind::Choice: {
        const int i = static_cast<int>(values.number(row));
        return i >= 0 && i < static_cast<int>(spec.choices.size())
                   ? QJsonValue(QString::fromStdString(spec.choices[i]))
                   : QJsonValue(QJsonValue::Undefined);
    }
    }
    return QJsonValue(QJsonValue::Undefined);
}

void writeParams(const ParamTable &table, const ParamValues &values, QJsonObject &controller)
{
    for (int i = 0; i < table.size() && i < values.rows; ++i) {
        const QString key = QString::fromStdString(table.spec(i).key);
        const QJsonValue v = paramJson(table, values, i);
        if (v.isUndefined())
            removeValueAt(controller, key);
        else
            setValueAt(controller, key, v);
    }
}

} // namespace riasmc::app
