#pragma once
// The one JSON document reader of app/ (presets, tuning plans and spaces, --set values,
// identify's preset rewrite) and the one reader of input files: every error names the line
// and the column.
//   - parseJson(): Qt's parser for the syntax, then a scan that refuses a key given twice in
//     one object ("duplicate key 'controller' at line 12, column 3 (first at line 2, column
//     3)"): QJsonDocument keeps the last silently, and a second section would replace the
//     first.
//   - readInputFile(): a file a command reads must be a regular file (a FIFO with no writer
//     would block forever, /dev/zero never ends) and at most maxBytes long; it is opened
//     without blocking and read up to the limit, by its bytes (app/file_names.h).
// Refusals are ConfigErrors (exit 2) naming what was read ("--preset x.json: ...").
//
// Threading: plain functions.

#include <QByteArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>

namespace riasmc::app {

/// The largest input file a command reads by default (a preset, a plan, a space): 16 MiB.
constexpr qint64 kMaxInputFileBytes = 16 * 1024 * 1024;

/// The document, or in *error (and a null document) "malformed JSON at line L, column C:
/// WHAT" or "duplicate key 'K' at line L, column C (first at ...): give each key once".
QJsonDocument parseJson(const QByteArray &text, QString *error);

/// The 1-based line and column of a byte offset in text ("line L, column C").
QString textPosition(const QByteArray &text, qsizetype offset);

/// The bytes of the regular file at path. @throws ConfigError "WHAT: ..." when it is not a
/// regular file, cannot be opened, or is longer than maxBytes.
QByteArray readInputFile(const QString &path, const QString &what,
                         qint64 maxBytes = kMaxInputFileBytes);

/// readInputFile() + parseJson(), the top level an object. @throws ConfigError
/// "WHAT: malformed JSON at line L, column C: ..." or "...: the top level must be a JSON object".
QJsonObject readJsonObjectFile(const QString &path, const QString &what,
                               qint64 maxBytes = kMaxInputFileBytes);

} // namespace riasmc::app
