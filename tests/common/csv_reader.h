#pragma once
// A small, strict CSV reader for tests (RFC 4180 quoting; lines starting with '#' before
// the header are metadata, the layout of --csv-comments). Used to read back what the program
// wrote: a real parser, not a string comparison. readCsvFile() also reads the run's sidecar
// NAME.meta.json (or NAME.meta.json.part of a run that did not finish) into meta.
// Deliberately independent of the program's own reader (core/csv_reader.h): it checks what
// the writer (core/csv_format.h) wrote, so it must not share the code under test.

#include <QFile>
#include <QHash>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <QVector>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace riasmc::test {

struct CsvTable
{
    QStringList metadata; ///< '#' lines without the '# '
    QJsonObject meta;     ///< the sidecar NAME.meta.json (empty when there is none)
    QString metaPath;     ///< where meta was read from
    QStringList columns;
    QVector<QStringList> rows;
    QString error;                   ///< empty when the file parsed
    bool lastLineIncomplete = false; ///< the file did not end with '\n' (dropped)

    int column(const QString &name) const { return columns.indexOf(name); }
    /// Number in row r, column name; NaN for "nan"; fails the parse check when not a number.
    double number(int r, const QString &name, bool *ok = nullptr) const
    {
        const int c = column(name);
        if (c < 0 || r < 0 || r >= rows.size() || c >= rows[r].size()) {
            if (ok)
                *ok = false;
            return NAN;
        }
        const QByteArray text = rows[r][c].toUtf8();
        double v = NAN; // from_chars: the same in every locale, unlike strtod
        const auto res = std::from_chars(text.constData(), text.constData() + text.size(), v);
        if (ok)
            *ok = !text.isEmpty() && res.ec == std::errc() &&
                  res.ptr == text.constData() + text.size();
        return v;
    }
};

/// Splits one record; quotes may enclose commas and doubled quotes.
inline bool splitCsvRecord(const QString &line, QStringList &fields)
{
    fields.clear();
    QString current;
    bool quoted = false;
    for (int i = 0; i < line.size(); ++i) {
        const QChar ch = line[i];
        if (quoted) {
            if (ch == QLatin1Char('"')) {
                if (i + 1 < line.size() && line[i + 1] == QLatin1Char('"')) {
                    current += QLatin1Char('"');
                    ++i;
                } else {
                    quoted = false;
                }
            } else {
                current += ch;
            }
        } else if (ch == QLatin1Char('"')) {
            if (!current.isEmpty())
                return false;
            quoted = true;
        } else if (ch == QLatin1Char(',')) {
            fields << current;
            current.clear();
        } else {
            current += ch;
        }
    }
    fields << current;
    return !quoted;
}

inline CsvTable parseCsvText(const QString &text)
{
    CsvTable t;
    QStringList lines = text.split(QLatin1Char('\n'));
    if (!text.isEmpty() && !text.endsWith(QLatin1Char('\n'))) {
        t.lastLineIncomplete = true;
        lines.removeLast(); // a partial last line (crash) is dropped
    } else if (!lines.isEmpty()) {
        lines.removeLast(); // the empty string after the final '\n'
    }
    int i = 0;
    for (; i < lines.size() && lines[i].startsWith(QLatin1Char('#')); ++i)
        t.metadata << lines[i].mid(lines[i].startsWith(QLatin1String("# ")) ? 2 : 1);
    if (i >= lines.size()) {
        t.error = QStringLiteral("no header line");
        return t;
    }
    if (!splitCsvRecord(lines[i], t.columns)) {
        t.error = QStringLiteral("malformed header");
        return t;
    }
    for (++i; i < lines.size(); ++i) {
        QStringList fields;
        if (!splitCsvRecord(lines[i], fields)) {
            t.error = QStringLiteral("line %1: unbalanced quotes").arg(i + 1);
            return t;
        }
        if (fields.size() != t.columns.size()) {
            t.error = QStringLiteral("line %1: %2 fields, header has %3")
                          .arg(i + 1)
                          .arg(fields.size())
                          .arg(t.columns.size());
            return t;
        }
        t.rows << fields;
    }
    return t;
}

/// The sidecar of a run CSV: NAME.meta.json for NAME.csv (and NAME.csv.part).
inline QString metaPathFor(const QString &csvPath, bool part = false)
{
    QString base = csvPath;
    if (base.endsWith(QLatin1String(".part")))
        base.chop(5);
    if (base.endsWith(QLatin1String(".csv")))
        base.chop(4);
    return base + (part ? QStringLiteral(".meta.json.part") : QStringLiteral(".meta.json"));
}

inline CsvTable readCsvFile(const QString &path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) {
        CsvTable t;
        t.error = QStringLiteral("cannot open ") + path;
        return t;
    }
    CsvTable t = parseCsvText(QString::fromUtf8(f.readAll()));
    for (const bool part : {false, true}) {
        QFile m(metaPathFor(path, part));
        if (m.open(QIODevice::ReadOnly)) {
            t.meta = QJsonDocument::fromJson(m.readAll()).object();
            t.metaPath = m.fileName();
            break;
        }
    }
    return t;
}

} // namespace riasmc::test
