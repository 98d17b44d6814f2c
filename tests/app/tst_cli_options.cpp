// The one option parser (core/option_set.h, app/cli_options.h) and the one JSON reader
// (app/json_reader.h), in-process: the conventions every command follows, and messages naming
// the option, or the line and column.
#include "app/cli_options.h"
#include "app/config_error.h"
#include "app/file_names.h"
#include "app/json_reader.h"

#include <sys/stat.h>

#include <QTemporaryDir>
#include <QtTest>

using namespace riasmc::app;

class TestCliOptions : public QObject
{
    Q_OBJECT

    static CommandOptions options()
    {
        return CommandOptions(QStringLiteral("identify"), {"--bias", "--csv"}, {"--set"},
                              {"--generate"});
    }

private slots:
    void valuesFlagsAndArguments()
    {
        CommandOptions o = options();
        o.parse({"--bias=0.2", "--set", "a.b=1", "run.csv", "--set=c.d=[1,2]", "--generate"});
        QCOMPARE(o.value("--bias"), QString("0.2"));
        QCOMPARE(o.values("--set"), (QStringList{"a.b=1", "c.d=[1,2]"}));
        QVERIFY(o.isSet("--generate"));
        QVERIFY(!o.isSet("--csv"));
        QCOMPARE(o.value("--csv", "none"), QString("none"));
        QCOMPARE(o.positional(), QStringList{"run.csv"});
    }
    void aValueMayStartWithADash()
    {
        CommandOptions o = options();
        o.parse({"--bias", "-0.1", "--", "--generate"});
        QCOMPARE(o.value("bias"), QString("-0.1"));
        QCOMPARE(o.positional(), QStringList{"--generate"}); // after "--": an argument
        QVERIFY(!o.isSet("--generate"));
    }
    void errorsNameTheOption_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("message");
        QTest::newRow("unknown") << QStringList{"--bias", "1", "--frob=2"}
                                 << "identify: unknown option '--frob=2' (see --help)";
        QTest::newRow("single dash")
            << QStringList{"-x"} << "identify: unknown option '-x' (see --help)";
        QTest::newRow("no value") << QStringList{"--csv"} << "identify: --csv needs a value";
        QTest::newRow("twice") << QStringList{"--bias", "1", "--bias=2"}
                               << "identify: --bias is given twice";
        QTest::newRow("flag value")
            << QStringList{"--generate=yes"} << "identify: --generate takes no value";
        QTest::newRow("empty")
            << (QStringList() << "--csv"
                              << "")
            << "identify: --csv has an empty value: give a value or leave the option out";
        QTest::newRow("empty assigned")
            << QStringList{"--csv="}
            << "identify: --csv has an empty value: give a value or leave the option out";
    }
    void errorsNameTheOption()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, message);
        CommandOptions o = options();
        try {
            o.parse(args);
            QFAIL("accepted");
        } catch (const ConfigError &e) {
            QCOMPARE(e.message, message);
        }
    }
    void helpAndVersionAreKnownToEveryCommand()
    {
        try {
            CommandOptions o = options();
            o.parse({"--bias", "1", "--version"});
            QVERIFY(o.versionAsked() && !o.helpAsked());
            CommandOptions h = options();
            h.parse({"-h"});
            QVERIFY(h.helpAsked());
            CommandOptions after = options();
            after.parse(QStringList() << "--"
                                      << "--help"); // after "--": an argument
            QVERIFY(!after.helpAsked());
            QCOMPARE(after.positional(), QStringList{"--help"});
            // A command with --help as its own flag takes -h as it.
            CommandOptions own(QStringLiteral("tune"), {}, {}, {"help"});
            own.parse({"-h"});
            QVERIFY(own.isSet("help"));
        } catch (const ConfigError &e) {
            QFAIL(qPrintable(e.message));
        }
    }

    void bytesThatAreNotUtf8SurviveTheParser()
    {
        const QByteArray name("r\xff\xfe.csv");
        const QString arg = argumentString(name);
        QVERIFY(!arg.contains(QChar(0xFFFD)));
        CommandOptions o = options();
        o.parse({"--csv", arg});
        QCOMPARE(argumentBytes(o.value("--csv")), name);
        QCOMPARE(argumentBytes(argumentString("caf\xc3\xa9 \xf0\x9f\x98\x80")),
                 QByteArray("caf\xc3\xa9 \xf0\x9f\x98\x80"));
        QCOMPARE(printableName(arg), QStringLiteral("r\\xff\\xfe.csv"));
        QCOMPARE(printableName(QStringLiteral("a\x1b[2J")), QStringLiteral("a\\u001b[2J"));
    }

    void jsonErrorsNameLineAndColumn()
    {
        QString error;
        QVERIFY(parseJson("{\n  \"a\": 1,\n  \"b\": [1, 2,]\n}", &error).isNull());
        QVERIFY2(error.startsWith("malformed JSON at line 3, column"), qPrintable(error));
        QVERIFY(parseJson("{\"a\": {\"x\": 1},\n \"b\": 2,\n \"a\": 3}", &error).isNull());
        QCOMPARE(error, QStringLiteral("duplicate key 'a' at line 3, column 2 (first at line 1, "
                                       "column 2): give each key once"));
        // The same key in two objects, and a key spelled with an escape, as they are.
        QVERIFY(
            !parseJson("{\"a\": {\"k\": 1}, \"b\": {\"k\": 2}, \"s\": \"k\"}", &error).isNull());
        QVERIFY(parseJson("{\"k\": 1, \"\\u006b\": 2}", &error).isNull());
        QVERIFY2(error.startsWith("duplicate key 'k'"), qPrintable(error));
        // Arrays of objects: each object has its own keys.
        QVERIFY(!parseJson("[{\"t\": 1}, {\"t\": 2}]", &error).isNull());
    }

    void inputFilesMustBeRegularAndBounded()
    {
        const auto refusal = [](const QString &path, qint64 max) {
            try {
                readInputFile(path, QStringLiteral("--x"), max);
            } catch (const ConfigError &e) {
                return e.message;
            }
            return QString();
        };
        QVERIFY(refusal("/dev/zero", 100).contains("not a regular file"));
        QTemporaryDir dir;
        const QString fifo = dir.filePath("f");
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        QVERIFY(refusal(fifo, 100).contains("not a regular file")); // does not block
        QVERIFY(refusal(dir.path(), 100).contains("not a regular file"));
        const QString file = dir.filePath("x.json");
        QFile f(file);
        QVERIFY(f.open(QIODevice::WriteOnly) && f.write("{\"a\": 1}") == 8);
        f.close();
        QVERIFY(refusal(file, 7).contains("is 8 bytes, larger than the limit of 7"));
        QVERIFY(refusal(file, 8).isEmpty());
        QCOMPARE(readJsonObjectFile(file, "--x").value("a").toInt(), 1);
    }
};

QTEST_GUILESS_MAIN(TestCliOptions)
#include "tst_cli_options.moc"
