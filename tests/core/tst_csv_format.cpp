// The run CSV's row writer: every number in the shortest form that reads back to the same
// double (exactly std::to_chars's text), whatever path it takes (the integral short path,
// the copy of a column's unchanged value), and the columns in csvColumnNames() order.
#include "core/csv_format.h"
#include "core/csv_reader.h"

#include <QtTest>
#include <charconv>
#include <cmath>
#include <cstring>
#include <random>

using namespace riasmc;

namespace {

/// The reference: std::to_chars for every number, NaN as "nan".
std::string referenceNumber(double v)
{
    if (std::isnan(v))
        return "nan";
    if (std::isinf(v))
        return v > 0 ? "inf" : "-inf";
    char buf[64];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string referenceRow(const Sample &s, const CsvLayout &l)
{
    std::vector<double> values(csvColumnNames(l).size());
    csvRowValues(s, l, values.data());
    std::string row = std::to_string(s.k);
    const std::size_t flagsColumn = 11 + static_cast<std::size_t>(l.nb + l.na + l.np + l.nq) + 1;
    for (std::size_t i = 1; i < values.size(); ++i) {
        row += ',';
        row += i == flagsColumn ? flagsText(s.flags) : referenceNumber(values[i]);
    }
    return row + "\n";
}

std::string written(CsvRowWriter &w, const Sample &s)
{
    std::vector<char> buf(w.maxRowLength());
    char *end = w.write(buf.data(), s);
    return std::string(buf.data(), end);
}

} // namespace

class TestCsvFormat : public QObject
{
    Q_OBJECT
private slots:
    void numbersAreToCharsText()
    {
        // Integral values around the points where the exponent form becomes the shorter one.
        std::vector<double> values = {0.0,
                                      -0.0,
                                      1.0,
                                      -1.0,
                                      7.0,
                                      10.0,
                                      100.0,
                                      1e4,
                                      -1e4,
                                      1e5,
                                      -1e5,
                                      123456.0,
                                      1e6,
                                      1.2e6,
                                      1.23e6,
                                      4567000,
                                      1e14,
                                      1e15,
                                      1e16,
                                      -1e15,
                                      2e15,
                                      999999999999999.0,
                                      123.5,
                                      0.1,
                                      1e-300,
                                      5e-324,
                                      1.7976931348623157e308,
                                      kNaN,
                                      -kNaN,
                                      INFINITY,
                                      -INFINITY};
        for (long n = 1; n < 2000000; n = n * 3 + 1)
            for (long m : {n, n * 10, n * 100, n * 1000, -n * 1000})
                values.push_back(static_cast<double>(m));
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u(-1e6, 1e6);
        for (int i = 0; i < 2000; ++i) {
            values.push_back(u(rng));
            values.push_back(std::round(u(rng)));
        }
        for (double v : values) {
            std::string got;
            appendNumber(got, v);
            QCOMPARE(QString::fromStdString(got), QString::fromStdString(referenceNumber(v)));
        }
    }

    void numbersOfEveryMagnitudeAreToCharsText()
    {
        // The digits come from Dragonbox, not from to_chars: every magnitude and both forms
        // (random bit patterns cover every exponent, subnormals included), values with 1 to 17
        // significant digits, and the integral values from 1e15 on, which to_chars prints
        // exactly in the fixed form (2^53 + 2 is "9007199254740994", not its shortest digits).
        std::vector<double> values;
        std::mt19937_64 rng(11);
        for (int i = 0; i < 400000; ++i) {
            const std::uint64_t bits = rng();
            double v;
            std::memcpy(&v, &bits, sizeof v);
            values.push_back(v);
        }
        std::normal_distribution<double> normal;
        for (int e = -330; e <= 310; ++e)
            for (int i = 0; i < 40; ++i) {
                const double v = normal(rng) * std::pow(10.0, e);
                values.push_back(v);
                for (int digits : {1, 2, 5, 9, 15, 16})
                    values.push_back(QString::number(v, 'g', digits).toDouble());
            }
        for (double base = 1e15; base < 1e24; base *= 10)
            for (double m :
                 {1.0, 1.5, 2.0, 9.007199254740993, 1.2345678901234567, 9.999999999999999})
                for (double d : {-2.0, -1.0, 0.0, 1.0, 2.0, 4096.0}) {
                    values.push_back(m * base + d);
                    values.push_back(-(m * base + d));
                }
        for (int k = 0; k < 64; ++k)
            values.push_back(std::ldexp(1.0, 53 + k) + 2.0 * k);
        long checked = 0;
        for (double v : values) {
            std::string got;
            appendNumber(got, v);
            const std::string want = referenceNumber(v);
            if (got != want)
                QFAIL(qPrintable(
                    QStringLiteral("%1: got %2, to_chars %3")
                        .arg(v, 0, 'g', 17)
                        .arg(QString::fromStdString(got), QString::fromStdString(want))));
            ++checked;
        }
        QVERIFY(checked > 500000);
    }

    void rowsAreTheReferenceWhateverRepeats()
    {
        Sample s;
        s.nb = 2;
        s.na = 2;
        s.np = 3;
        s.nq = 2;
        s.nExtra = 2;
        CsvLayout l = layoutFor(s, {"plant_zeta", "plant_w"}, true);
        CsvRowWriter w(l);
        std::mt19937_64 rng(11);
        std::uniform_real_distribution<double> u(-2.0, 2.0);
        std::uniform_int_distribution<int> coin(0, 3);
        for (long k = 0; k < 3000; ++k) {
            s.k = k;
            s.t = static_cast<double>(k);
            // Values held for a while (as the estimates are), changed now and then, NaN,
            // -0 and 0 after each other (equal, but not the same text).
            auto maybe = [&](double &v) {
                switch (coin(rng)) {
                case 0:
                    v = u(rng);
                    break;
                case 1:
                    v = k % 2 ? 0.0 : -0.0;
                    break;
                case 2:
                    if (k % 97 == 0)
                        v = kNaN;
                    break;
                default:
                    break;
                }
            };
            for (double *v : {&s.yRef, &s.y, &s.u, &s.e, &s.lambda, &s.sigmaHat, &s.zetaHat, &s.chi,
                              &s.s, &s.R, &s.wakeLatencyUs, &s.computeUs})
                maybe(*v);
            for (int i = 0; i < 4; ++i)
                maybe(s.theta[i]);
            for (int i = 0; i < 3; ++i)
                maybe(s.p[i]);
            for (int i = 0; i < 2; ++i)
                maybe(s.q[i]);
            maybe(s.extra[0]);
            maybe(s.extra[1]);
            if (k % 5 == 0)
                s.zetaHat = s.e; // a neighbour's value (the copy from the number before)
            s.flags = static_cast<std::uint32_t>(coin(rng) == 0 ? rng() & 0x7ff : 0);
            const std::string row = written(w, s);
            QCOMPARE(QString::fromStdString(row), QString::fromStdString(referenceRow(s, l)));
            QVERIFY(row.size() <= w.maxRowLength());
        }
    }

    void longestRowFits()
    {
        Sample s;
        s.k = -9223372036854775807L;
        s.nb = s.na = kMaxOrder;
        s.np = s.nq = kMaxWeights;
        s.nExtra = kMaxExtra;
        std::vector<std::string> names;
        for (int i = 0; i < kMaxExtra; ++i)
            names.push_back("x" + std::to_string(i));
        const CsvLayout l = layoutFor(s, names, true);
        const double longest = -2.2250738585072014e-308; // 23 characters
        for (double *v : {&s.t, &s.yRef, &s.y, &s.u, &s.e, &s.lambda, &s.sigmaHat, &s.zetaHat,
                          &s.chi, &s.s, &s.R, &s.wakeLatencyUs, &s.computeUs})
            *v = longest;
        for (double &v : s.theta)
            v = longest;
        for (double &v : s.p)
            v = longest;
        for (double &v : s.q)
            v = longest;
        for (double &v : s.extra)
            v = longest;
        s.flags = 0xffffffffu;
        CsvRowWriter w(l);
        const std::string row = written(w, s);
        QVERIFY(row.size() <= w.maxRowLength());
        QCOMPARE(QString::fromStdString(row), QString::fromStdString(referenceRow(s, l)));
    }

    void oneQuotingRuleReadsBack()
    {
        // The one CSV writer's quoting (csvField, csvLine) and the one reader's split.
        const std::vector<std::string> fields{
            "plain",    "a, b",  "say \"hi\"", "", "sma-x: a set-point not settled, 2 %",
            " padded ", "1e-300"};
        const std::string line = csvLine(fields);
        QCOMPARE(line, std::string("plain,\"a, b\",\"say \"\"hi\"\"\",,\"sma-x: a set-point not "
                                   "settled, 2 %\",\" padded \",1e-300"));
        QCOMPARE(splitCsvLine(line), fields);
        QCOMPARE(csvField("two\nlines"), std::string("\"two lines\""));
    }
};

QTEST_APPLESS_MAIN(TestCsvFormat)
#include "tst_csv_format.moc"
