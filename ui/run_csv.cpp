#include "ui/run_csv.h"

#include "core/csv_reader.h"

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

} // namespace riasmc::ui
