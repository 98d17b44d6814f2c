#pragma once
// The one option parser of every program (riasmc-tuner's commands and GUI start-up through
// app/cli_options.h, riasmc-serial-sim and riasmc-ethercat-sim through
// devices/common/option_parser.h). Qt-free; arguments are bytes, passed on as they are.
//
// Conventions:
//   - long options only: "--name VALUE" or "--name=VALUE" (the next argument is the value
//     even when it starts with '-', so "--bias -0.1" works);
//   - a value is never empty: "--csv ''" and "--csv=" are refused (an empty value would
//     silently turn the option off);
//   - an option with a value is given once, a repeatable one keeps every value in order;
//   - a flag takes no value;
//   - --help, -h and --version are known to every command (helpAsked(), versionAsked());
//   - everything else is an argument (positional()); after "--" every argument is one.
// Errors name the command and the option and say what is wrong:
//   "identify: unknown option '--frob' (see --help)", "run: --csv needs a value",
//   "run: --csv has an empty value: give a value or leave the option out",
//   "compare: --plot is given twice", "identify: --rls takes no value".
//
// Threading: plain object.

#include <map>
#include <string>
#include <vector>

namespace riasmc::cli {

class OptionSet
{
public:
    enum class Kind
    {
        Single,
        Repeatable,
        Flag
    };

    /// command names the errors ("run", "riasmc-serial-sim"). Names with or without "--".
    explicit OptionSet(std::string command);

    OptionSet &single(const std::string &name);
    OptionSet &repeatable(const std::string &name);
    OptionSet &flag(const std::string &name);

    /// Parses args (without the program and command). "" when they are valid, otherwise
    /// the message (prefixed "COMMAND: "). The values are kept in the order given.
    std::string parse(const std::vector<std::string> &args);

    bool isSet(const std::string &name) const;
    /// The value of a single option (the last of a repeatable one), else fallback.
    std::string value(const std::string &name, const std::string &fallback = {}) const;
    std::vector<std::string> values(const std::string &name) const;
    std::vector<std::string> positional() const { return m_positional; }
    /// Every option given, in order, as (name without "--", value; "" for a flag).
    const std::vector<std::pair<std::string, std::string>> &given() const { return m_given; }

    bool helpAsked() const { return m_help; }
    bool versionAsked() const { return m_version; }
    const std::string &command() const { return m_command; }

    /// "--name" or "name": name.
    static std::string bare(const std::string &name);

private:
    std::string m_command;
    std::map<std::string, Kind> m_kinds;
    std::vector<std::pair<std::string, std::string>> m_given;
    std::vector<std::string> m_positional;
    bool m_help = false, m_version = false;
};

} // namespace riasmc::cli
