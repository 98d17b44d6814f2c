// The parts the device simulators share (devices/common): the first-order test plant and
// the option parser of the Qt-free device programs.
#include "devices/common/first_order_plant.h"
#include "devices/common/option_parser.h"

#include <QTest>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using riasmc::dev::FirstOrderPlant;
using riasmc::dev::OptionParser;

namespace {

/// parse() over a list of arguments; *err gets what went to standard error.
std::optional<int> parseArgs(OptionParser &p, std::vector<std::string> args)
{
    args.insert(args.begin(), "prog");
    std::vector<char *> argv;
    for (std::string &a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    return p.parse(static_cast<int>(args.size()), argv.data());
}

} // namespace

class TestDeviceCommon : public QObject
{
    Q_OBJECT
private slots:
    void plantSettlesAtGainTimesInputWithItsTimeConstant()
    {
        FirstOrderPlant plant(0.02, 0.5, 0.001, 0.0, "m", "A");
        QCOMPARE(std::string(plant.outputUnit()), std::string("m"));
        QCOMPARE(std::string(plant.inputUnit()), std::string("A"));
        for (int k = 0; k < 500; ++k) // one time constant
            plant.advance(0.4);
        QVERIFY(std::abs(plant.output() - 0.008 * (1.0 - std::exp(-1.0))) < 1e-12);
        QVERIFY(std::abs(plant.time() - 0.5) < 1e-12);
        for (int k = 0; k < 10000; ++k)
            plant.advance(0.4);
        QVERIFY(std::abs(plant.output() - 0.008) < 1e-9);
        plant.reset();
        QCOMPARE(plant.output(), 0.0);
        QCOMPARE(plant.time(), 0.0);
        // The same plant over another period: the same curve (exact discretisation).
        FirstOrderPlant coarse(0.02, 0.5, 0.005);
        for (int k = 0; k < 100; ++k)
            coarse.advance(0.4);
        QVERIFY(std::abs(coarse.output() - 0.008 * (1.0 - std::exp(-1.0))) < 1e-12);
    }
    void plantRefusesABadTimeConstantOrPeriod()
    {
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, FirstOrderPlant(1.0, 0.0, 0.005));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, FirstOrderPlant(1.0, 0.1, -1.0));
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, FirstOrderPlant(1.0, NAN, 0.005));
        try {
            FirstOrderPlant(1.0, -2.0, 0.005);
        } catch (const std::invalid_argument &e) {
            QVERIFY2(std::string(e.what()).find("tau = -2") != std::string::npos, e.what());
        }
    }
    void parserTakesValuesInBothForms()
    {
        double tau = 0.1;
        long long seed = 1;
        std::string plant = "lag";
        bool mute = false;
        OptionParser p("prog", "usage\n", "1.0");
        p.number("--tau", 1e-4, 1e4, &tau);
        p.integer("--seed", 0, 0xFFFF, [&](long long n) { seed = n; });
        p.choice("--plant", {"lag", "sma"}, &plant);
        p.flag("--mute", &mute);
        QVERIFY(!parseArgs(p, {"--tau=2.5", "--seed", "0x10", "--plant", "sma", "--mute"}));
        QCOMPARE(tau, 2.5);
        QCOMPARE(seed, 16LL);
        QCOMPARE(plant, std::string("sma"));
        QVERIFY(mute);
    }
    void parserRefusesBadInputWithStatusTwo()
    {
        double d = 0.0;
        std::string c;
        OptionParser p("prog", "usage\n", "1.0");
        p.number("--drop", 0, 1, &d);
        p.choice("--plant", {"lag", "sma", "x"}, &c);
        QCOMPARE(parseArgs(p, {"--drop", "1.5"}), std::optional<int>(2));
        QCOMPARE(parseArgs(p, {"--drop", "0,5"}), std::optional<int>(2)); // C locale only
        QCOMPARE(parseArgs(p, {"--drop"}), std::optional<int>(2));
        QCOMPARE(parseArgs(p, {"--plant", "steam"}), std::optional<int>(2));
        QCOMPARE(parseArgs(p, {"--frobnicate"}), std::optional<int>(2));
        QCOMPARE(parseArgs(p, {"stray"}), std::optional<int>(2));
        QCOMPARE(d, 0.0); // nothing taken from a refused value
        QCOMPARE(parseArgs(p, {"--help"}), std::optional<int>(0));
        QCOMPARE(parseArgs(p, {"--version"}), std::optional<int>(0));
    }
    void parserMessagesNameTheValueAndWhatIsValid()
    {
        double d = 0.0;
        QCOMPARE(OptionParser::checkNumber("2", 0, 1, &d),
                 std::string("expected a number in [0, 1]"));
        QCOMPARE(OptionParser::checkNumber("nan", 0, 1, &d),
                 std::string("expected a number in [0, 1]"));
        QVERIFY(OptionParser::checkNumber("1e-1", 0, 1, &d).empty());
        QCOMPARE(d, 0.1);
        long long n = 0;
        QCOMPARE(OptionParser::checkInteger("3", 1, 2, &n),
                 std::string("expected an integer in 1..2"));
        QCOMPARE(OptionParser::checkInteger("1.5", 1, 2, &n),
                 std::string("expected an integer in 1..2"));
        const std::string longValue(5000, '9');
        const std::string shown = OptionParser::quoted(longValue);
        QVERIFY(shown.size() < 120);
        QVERIFY(shown.find("5000 characters") != std::string::npos);
        QCOMPARE(OptionParser::quoted(""), std::string("''"));
    }
};

QTEST_GUILESS_MAIN(TestDeviceCommon)
#include "tst_device_common.moc"
