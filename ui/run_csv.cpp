#include "ui/run_csv.h"

#include "app/engine/recorder.h"
#include "core/csv_reader.h"
#include "ui/files_tab.h"

#include <QFile>
#include <QHash>
#include <cmath>
#include <limits>
#include <vector>

namespace riasmc::ui {

std::unique_ptr<SeriesStore> loadRunCsv(const QString &path, QString *error)
{
    auto fail = [&](const QString &why) -> std::unique_ptr<SeriesStore> {
        if (error)
            *error = path + QStringLiteral(": ") + why;
        return nullptr;
    };
    // The one CSV reader (core/csv_reader.h): bounded lines, '#' metadata skipped, quotes.
    CsvReader in;
    std::string openError;
    if (!in.open(QFile::encodeName(path).toStdString(), &openError)) {
        if (error)
            *error = QFile::decodeName(QByteArray::fromStdString(openError));
        return nullptr;
    }
    std::vector<std::string> fields;
    QStringList header;
    auto tooLong = [&] {
        return fail(QStringLiteral("line %1 is longer than %2 KiB (not a run CSV)")
                        .arg(in.lineNumber())
                        .arg(CsvReader::kMaxLineBytes / 1024));
    };
    switch (in.next(fields)) {
    case CsvReader::Next::TooLong:
        return tooLong();
    case CsvReader::Next::End:
        break;
    case CsvReader::Next::Record:
        for (const std::string &f : fields)
            header << QString::fromStdString(f);
        break;
    }
    if (header.isEmpty())
        return fail(QStringLiteral("no header line (not a run CSV)"));
    const long lineNo = in.lineNumber();
    QHash<QString, int> col;
    for (int i = 0; i < header.size(); ++i)
        col.insert(header[i].trimmed(), i);
    for (const char *required : {"t", "y", "u"})
        if (!col.contains(QLatin1String(required)))
            return fail(QStringLiteral("line %1: no column '%2' (not a run CSV)")
                            .arg(lineNo)
                            .arg(QLatin1String(required)));
    int nb = 0, na = 0;
    while (col.contains(QStringLiteral("b%1").arg(nb + 1)) && nb < kMaxOrder)
        ++nb;
    while (col.contains(QStringLiteral("a%1").arg(na + 1)) && na < kMaxOrder)
        ++na;
    using C = SeriesStore::Channel;
    std::vector<std::pair<int, int>> map; // channel, column
    auto link = [&](int channel, const char *name) {
        if (col.contains(QLatin1String(name)))
            map.emplace_back(channel, col.value(QLatin1String(name)));
    };
    link(C::YRef, "y_ref");
    link(C::Y, "y");
    link(C::U, "u");
    link(C::E, "e");
    link(C::SigmaHat, "sigma_hat");
    link(C::ZetaHat, "zeta_hat");
    link(C::Chi, "chi");
    link(C::Lambda, "lambda");
    link(C::SlidingS, "s");
    for (int i = 0; i < nb; ++i)
        map.emplace_back(C::Theta + i, col.value(QStringLiteral("b%1").arg(i + 1)));
    for (int i = 0; i < na; ++i)
        map.emplace_back(C::Theta + nb + i, col.value(QStringLiteral("a%1").arg(i + 1)));
    const int tCol = col.value(QStringLiteral("t"));
    const int eCol = col.value(QStringLiteral("e"), -1);

    struct Row
    {
        double t;
        std::vector<double> v;
    };
    std::vector<Row> rows;
    double lastT = -std::numeric_limits<double>::infinity();
    for (;;) {
        const CsvReader::Next next = in.next(fields);
        if (next == CsvReader::Next::End)
            break;
        if (next == CsvReader::Next::TooLong)
            return tooLong();
        if (fields.size() < static_cast<std::size_t>(header.size()))
            continue; // an incomplete last line of a crashed run
        auto number = [&](int c) {
            return csvNumber(fields[static_cast<std::size_t>(c)])
                .value_or(std::numeric_limits<double>::quiet_NaN());
        };
        Row r;
        r.t = number(tCol);
        if (!std::isfinite(r.t) || r.t < lastT)
            return fail(QStringLiteral("line %1: time '%2' is not a number or goes backwards")
                            .arg(in.lineNumber())
                            .arg(QString::fromStdString(fields[static_cast<std::size_t>(tCol)])));
        lastT = r.t;
        r.v.assign(SeriesStore::kChannelCount, std::numeric_limits<double>::quiet_NaN());
        for (const auto &[channel, c] : map)
            r.v[static_cast<std::size_t>(channel)] = number(c);
        if (eCol >= 0)
            r.v[C::AbsE] = std::abs(number(eCol));
        rows.push_back(std::move(r));
    }
    if (rows.empty())
        return fail(QStringLiteral("no samples"));
    auto store = std::make_unique<SeriesStore>(rows.size());
    store->setOrders(nb, na);
    // The moving averages of χ, λ, s over the same span as the live plots'.
    const double period =
        rows.size() > 1 ? (rows.back().t - rows.front().t) / double(rows.size() - 1) : 0.0;
    store->setAverageSamples(SeriesStore::averageSamplesFor(period));
    for (const Row &r : rows)
        store->appendRow(r.t, r.v.data());
    return store;
}

QList<PlotMarker> loadRunMarkers(const QString &path)
{
    QList<PlotMarker> markers;
    CsvReader in;
    const std::string events = Recorder::eventsPathFor(QFile::encodeName(path).toStdString());
    if (!in.open(events, nullptr))
        return markers;
    std::vector<std::string> f; // t,k,kind,key,old,new,message
    if (in.next(f) != CsvReader::Next::Record || f.size() < 7 || f[2] != "kind")
        return markers;
    long lastParamK = -1;
    while (in.next(f) == CsvReader::Next::Record) {
        if (f.size() < 7)
            continue;
        const std::optional<double> t = csvNumber(f[0]), k = csvNumber(f[1]);
        if (!t || !k || !std::isfinite(*t) || *k < 0)
            continue;                  // before the run (k = -1): no place on its time axis
        if (f[2] == "param_applied") { // one line per key: one marker per change
            const QString key = QString::fromStdString(f[3]).section(QLatin1Char('.'), -1);
            if (static_cast<long>(*k) == lastParamK && !markers.isEmpty()) {
                markers.last().label = QObject::tr("parameters applied");
                continue;
            }
            lastParamK = static_cast<long>(*k);
            markers.append({*t, QObject::tr("%1 applied").arg(key), QColor(27, 127, 55)});
            continue;
        }
        // The other kinds as the live plots mark them (describeEvent).
        for (int i = 0; i <= static_cast<int>(EngineEvent::Kind::Info); ++i) {
            const auto kind = static_cast<EngineEvent::Kind>(i);
            if (f[2] != Recorder::kindName(kind))
                continue;
            EngineEvent ev;
            ev.kind = kind;
            ev.t = *t;
            ev.k = static_cast<long>(*k);
            const EventView v = describeEvent(ev);
            if (!v.label.isEmpty())
                markers.append({*t, v.label, v.colour});
            break;
        }
    }
    return markers;
}

} // namespace riasmc::ui
