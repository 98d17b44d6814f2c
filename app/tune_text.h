#pragma once
// The tuner's number and parameter texts, one place for evaluations.csv, the report and the
// plot (app/tune.cpp, app/tune_report.cpp).

#include <QJsonObject>
#include <QJsonValue>
#include <QString>

namespace riasmc::app {

/// 17 significant digits: reads back to the same double (evaluations.csv, plans).
QString g17(double v);
/// 4 significant digits for the report; "—" for a non-finite value.
QString g6(double v);
/// What counts over the variations, as the report and the plot name it: "worst case" or
/// "0.9 quantile".
QString statisticName(double quantile);
/// A parameter's value as evaluations.csv writes it ("0.5", "0.9@0.1 0.8@0" for poles).
QString paramText(const QJsonValue &v);
/// "`key = value`, ..." of a candidate's parameters.
QString paramsText(const QJsonObject &params);

} // namespace riasmc::app
