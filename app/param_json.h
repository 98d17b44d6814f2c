#pragma once
// A parameter table's values in and out of a preset's controller section, row by row
// (core/param_table.h): the only code that knows how a parameter looks in JSON.
//
//   Int     a JSON integer            Number  a JSON number; "inf" / "-inf" (strings) for a
//   List    an array of numbers               row that allows no limit; written: the key removed
//   Choice  one of the row's strings
//
// Threading: any thread (pure functions).

#include "app/run_config.h"
#include "core/param_table.h"

#include <QJsonObject>
#include <QString>

namespace riasmc::app {

/// The table of a controller.type ("riasmc", "riasmc-fixed(-placed|-model)", "pid", "flc").
const ParamTable &paramTableFor(const QString &controllerType);
/// Every table the preset knows (riasmc, pid, flc), for the preset schema and the docs.
QList<const ParamTable *> paramTables();
/// The values a configuration runs with for its controller type.
ParamValues paramValuesFor(const RunConfig &config);

/// base with the rows present in the controller section read in (keys missing: base's
/// value). Kinds only: the ranges are ParamTable::validate's.
/// @throws ConfigError "controller.KEY = VALUE is invalid: expected ..." for a wrong kind.
ParamValues readParams(const ParamTable &table, const QJsonObject &controller,
                       const ParamValues &base);
/// Writes every row into the controller section (a row at an infinite value that stands for
/// "no limit": the key removed).
void writeParams(const ParamTable &table, const ParamValues &values, QJsonObject &controller);
/// A row's value as JSON (undefined for "no limit").
QJsonValue paramJson(const ParamTable &table, const ParamValues &values, int row);

} // namespace riasmc::app
