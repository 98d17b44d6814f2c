// The one CSV reader (core/csv_reader.h): what the run CSV and identify's files need of it.
#include "core/csv_reader.h"

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>
#include <clocale>
#include <fstream>
#include <sys/stat.h>

using namespace riasmc;

class TestCsvReader : public QObject
{
    Q_OBJECT

    static std::string write(const QTemporaryDir &dir, const char *name, const std::string &text)
    {
        const std::string path = dir.filePath(QLatin1String(name)).toStdString();
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }

private slots:
    void recordsSkipCommentsAndBlankLinesWithLineNumbers()
    {
        QTemporaryDir dir;
        const std::string path =
            write(dir, "a.csv", "# unit: s\n\nk,t,\"a, b\"\r\n  \n0,0.5,\"say \"\"hi\"\"\"\r\n1,1");
        CsvReader in;
        std::string error;
        QVERIFY2(in.open(path, &error), error.c_str());
        std::vector<std::string> f;
        QCOMPARE(in.next(f), CsvReader::Next::Record);
        QCOMPARE(in.lineNumber(), 3L);
        QCOMPARE(f, (std::vector<std::string>{"k", "t", "a, b"})); // '\r' dropped
        QCOMPARE(in.next(f), CsvReader::Next::Record);
        QCOMPARE(in.lineNumber(), 5L);
        QCOMPARE(f, (std::vector<std::string>{"0", "0.5", "say \"hi\""}));
        QCOMPARE(in.next(f), CsvReader::Next::Record); // the last line without '\n'
        QCOMPARE(f, (std::vector<std::string>{"1", "1"}));
        QCOMPARE(in.next(f), CsvReader::Next::End);
    }
    void unreadableFilesAndLongLinesRefused()
    {
        QTemporaryDir dir;
        CsvReader in;
        std::string error;
        QVERIFY(!in.open(dir.path().toStdString(), &error));
        QVERIFY2(error.find("is a directory") != std::string::npos, error.c_str());
        QVERIFY(!in.open(dir.filePath("none.csv").toStdString(), &error));
        QVERIFY2(error.find("none.csv: cannot open") != std::string::npos, error.c_str());
        // /dev/zero (never ends) and a FIFO (blocks the open with no writer): not regular files.
        CsvReader zero;
        QVERIFY(!zero.open("/dev/zero", &error));
        QVERIFY2(error.find("not a regular file") != std::string::npos, error.c_str());
        const QString fifo = dir.filePath("fifo.csv");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        QVERIFY(!zero.open(fifo.toStdString(), &error));
        QVERIFY2(error.find("not a regular file") != std::string::npos, error.c_str());
        // One line longer than the bound: refused there instead of filling memory.
        const QString longLine = dir.filePath("long.csv");
        QFile f(longLine);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(QByteArray(CsvReader::kMaxLineBytes + 10, '1'));
        f.close();
        CsvReader in2;
        QVERIFY(in2.open(longLine.toStdString(), &error));
        std::vector<std::string> fields;
        QCOMPARE(in2.next(fields), CsvReader::Next::TooLong);
        QCOMPARE(in2.lineNumber(), 1L);
    }
    void numbersInTheCLocaleWhateverTheProcessLocale()
    {
        const char *old = std::setlocale(LC_NUMERIC, nullptr);
        const std::string saved = old ? old : "C";
        std::setlocale(LC_NUMERIC, "de_DE.UTF-8"); // where available: "2,5" would be 2.5
        QCOMPARE(csvNumber(" 2.5 ").value_or(0), 2.5);
        QCOMPARE(csvNumber("+1e-3").value_or(0), 1e-3);
        QVERIFY(std::isnan(csvNumber("nan").value_or(0)));
        QVERIFY(!csvNumber("2,5"));
        QVERIFY(!csvNumber("1e"));
        QVERIFY(!csvNumber(""));
        std::setlocale(LC_NUMERIC, saved.c_str());
    }
};

QTEST_GUILESS_MAIN(TestCsvReader)
#include "tst_csv_reader.moc"
