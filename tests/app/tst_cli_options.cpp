// The one option parser of the Qt programs (app/cli_options.h), in-process: the conventions
// every command follows, and its messages naming the option.
#include "app/cli_options.h"
#include "app/config_error.h"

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
};

QTEST_GUILESS_MAIN(TestCliOptions)
#include "tst_cli_options.moc"
