#pragma once
// OptionParser: the command line of the Qt-free device programs (riasmc-serial-sim,
// riasmc-ethercat-sim). The Qt programs use QCommandLineParser; these have no Qt, so they
// share this small parser instead of each walking argv by hand.
//
// Conventions (the same as the Qt programs, see core/cli_args.h): "--opt=value" is
// "--opt value"; numbers are read in the C locale's form whatever the process locale;
// integers may be hexadecimal (0x...). --help (-h) prints the usage and --version the
// version, both to standard output, exit 0. Invalid input is refused before anything runs:
//
//   PROGRAM: --drop 1.5 is invalid: expected a number in [0, 1]
//   (see --help)
//
// on standard error with exit status 2, naming the option, the value and what is valid.
// Values longer than 80 characters are cut in messages.
//
// Usage:
//   OptionParser p("riasmc-serial-sim", kUsage, RIASMC_VERSION);
//   p.number("--tau", 1e-4, 1e4, &tau);
//   p.choice("--plant", {"lag", "sma"}, &plant);
//   p.flag("--mute", &options.mute);
//   p.custom("--silent", [&](const std::string &v) { ...; return std::string(); });
//   if (const auto status = p.parse(argc, argv)) return *status;
//
// Threading: one thread; parse() writes the bound variables.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace riasmc::dev {

class OptionParser
{
public:
    /// Handler of an option's value: "" when it is valid (and taken), otherwise what is
    /// valid ("expected ..."), which the parser prints as "OPT VALUE is invalid: ...".
    using Handler = std::function<std::string(const std::string &value)>;

    OptionParser(std::string program, std::string usage, std::string version);

    /// A switch without a value.
    void flag(const std::string &name, bool *out);
    /// A real number in [lo, hi].
    void number(const std::string &name, double lo, double hi, double *out);
    /// An integer in lo..hi (decimal or 0x hexadecimal), handed to `take`.
    void integer(const std::string &name, long long lo, long long hi,
                 std::function<void(long long)> take);
    /// One of `choices`.
    void choice(const std::string &name, std::vector<std::string> choices, std::string *out);
    /// Any text (checked by the program later, if at all).
    void text(const std::string &name, std::string *out);
    /// A value with its own syntax (e.g. "START,DURATION").
    void custom(const std::string &name, Handler handler);

    /// Parses argv. nullopt: go on and run; otherwise the exit status (0 after --help or
    /// --version, 2 after an error, which has been printed).
    std::optional<int> parse(int argc, char **argv);

    /// Prints "PROGRAM: message\n(see --help)" to standard error; returns 2 (the status
    /// for invalid input), for checks the program makes after parse().
    int fail(const std::string &message) const;

    // Checks for custom handlers: "" when valid, else what is valid.
    static std::string checkNumber(const std::string &text, double lo, double hi, double *out);
    static std::string checkInteger(const std::string &text, long long lo, long long hi,
                                    long long *out);
    /// The text as it appears in a message (cut after 80 characters).
    static std::string quoted(const std::string &text);

private:
    struct Option
    {
        std::string name;
        bool takesValue = true;
        Handler handler;
        bool *flag = nullptr;
    };
    const Option *find(const std::string &name) const;

    std::string m_program;
    std::string m_usage;
    std::string m_version;
    std::vector<Option> m_options;
};

} // namespace riasmc::dev
