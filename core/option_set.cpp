#include "core/option_set.h"

#include <algorithm>
#include <utility>

namespace riasmc::cli {

OptionSet::OptionSet(std::string command) : m_command(std::move(command)) {}

std::string OptionSet::bare(const std::string &name)
{
    return name.rfind("--", 0) == 0 ? name.substr(2) : name;
}

OptionSet &OptionSet::single(const std::string &name)
{
    m_kinds[bare(name)] = Kind::Single;
    return *this;
}

OptionSet &OptionSet::repeatable(const std::string &name)
{
    m_kinds[bare(name)] = Kind::Repeatable;
    return *this;
}

OptionSet &OptionSet::flag(const std::string &name)
{
    m_kinds[bare(name)] = Kind::Flag;
    return *this;
}

namespace {

/// The argument as a message quotes it: at most 120 bytes.
std::string shown(const std::string &arg)
{
    constexpr std::size_t kMax = 120;
    if (arg.size() <= kMax)
        return arg;
    return arg.substr(0, kMax) + "... (" + std::to_string(arg.size()) + " bytes)";
}

} // namespace

std::string OptionSet::parse(const std::vector<std::string> &args)
{
    const std::string prefix = m_command + ": ";
    m_given.clear();
    m_positional.clear();
    m_help = m_version = false;
    bool onlyArguments = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        std::string arg = args[i];
        if (onlyArguments) {
            m_positional.push_back(arg);
            continue;
        }
        if (arg == "--") {
            onlyArguments = true;
            continue;
        }
        if (arg == "-" || arg.empty() || arg[0] != '-') {
            m_positional.push_back(arg);
            continue;
        }
        if (arg == "-h" && m_kinds.count("help"))
            arg = "--help"; // -h is --help, for a command that takes --help as its own flag
        const bool isLong = arg.size() > 2 && arg[1] == '-';
        const std::size_t eq = isLong ? arg.find('=') : std::string::npos;
        const std::string name =
            isLong ? arg.substr(2, eq == std::string::npos ? eq : eq - 2) : std::string();
        const auto kind = m_kinds.find(name);
        if (kind == m_kinds.end()) {
            if ((arg == "--help" || arg == "-h") && !m_kinds.count("help")) {
                m_help = true;
                continue;
            }
            if (arg == "--version" && !m_kinds.count("version")) {
                m_version = true;
                continue;
            }
            return prefix + "unknown option '" + shown(arg) + "' (see --help)";
        }
        if (kind->second == Kind::Flag) {
            if (eq != std::string::npos)
                return prefix + "--" + name + " takes no value";
            m_given.emplace_back(name, std::string());
            continue;
        }
        std::string value;
        if (eq != std::string::npos) {
            value = arg.substr(eq + 1);
        } else {
            if (i + 1 >= args.size())
                return prefix + "--" + name + " needs a value";
            value = args[++i];
        }
        if (value.empty())
            return prefix + "--" + name +
                   " has an empty value: give a value or leave the option out";
        if (kind->second == Kind::Single && isSet(name))
            return prefix + "--" + name + " is given twice";
        m_given.emplace_back(name, std::move(value));
    }
    return {};
}

bool OptionSet::isSet(const std::string &name) const
{
    const std::string n = bare(name);
    return std::any_of(m_given.begin(), m_given.end(), [&](const auto &g) { return g.first == n; });
}

std::string OptionSet::value(const std::string &name, const std::string &fallback) const
{
    const std::vector<std::string> v = values(name);
    return v.empty() ? fallback : v.back();
}

std::vector<std::string> OptionSet::values(const std::string &name) const
{
    const std::string n = bare(name);
    std::vector<std::string> v;
    for (const auto &[gn, gv] : m_given)
        if (gn == n)
            v.push_back(gv);
    return v;
}

} // namespace riasmc::cli
