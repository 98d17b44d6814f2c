#pragma once
// Command-line conventions shared by every program (riasmc-tuner, riasmc-serial-sim,
// riasmc-ethercat-sim): "--opt=value" is the same as "--opt value", and numbers parse the
// same in every locale (a program with Qt runs under the user's LC_NUMERIC, where
// std::strtod would read "2,5" and refuse "2.5").
//
// Threading: plain functions, no state.

#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace riasmc::cli {

/// The arguments with every "--name=value" split into "--name", "value" (at the first '=').
/// Everything else (values, "-x", a lone "--") is kept as it is.
inline std::vector<std::string> splitAssignments(const std::vector<std::string> &args)
{
    std::vector<std::string> out;
    out.reserve(args.size() + 4);
    for (const std::string &a : args) {
        const std::size_t eq = a.find('=');
        if (a.size() > 2 && a[0] == '-' && a[1] == '-' && a[2] != '=' && eq != std::string::npos) {
            out.push_back(a.substr(0, eq));
            out.push_back(a.substr(eq + 1));
        } else {
            out.push_back(a);
        }
    }
    return out;
}

/// argv with "--name=value" split (see splitAssignments), for programs that walk argv:
///   riasmc::cli::Argv args(argc, argv); argc = args.argc(); argv = args.argv();
class Argv
{
public:
    Argv(int argc, char **argv)
    {
        std::vector<std::string> in;
        for (int i = 1; i < argc; ++i)
            in.emplace_back(argv[i]);
        m_args = splitAssignments(in);
        m_pointers.push_back(argc > 0 ? argv[0] : nullptr);
        for (std::string &a : m_args)
            m_pointers.push_back(a.data());
        m_pointers.push_back(nullptr);
    }
    Argv(const Argv &) = delete;
    Argv &operator=(const Argv &) = delete;
    int argc() const { return static_cast<int>(m_pointers.size()) - 1; }
    char **argv() { return m_pointers.data(); }

private:
    std::vector<std::string> m_args;
    std::vector<char *> m_pointers;
};

/// A number in the C locale's form ("2.5", "1e-3", "inf"), whatever the process locale;
/// nullopt unless the whole text is one number.
inline std::optional<double> parseNumber(const std::string &text)
{
    const char *begin = text.data(), *end = text.data() + text.size();
    if (begin != end && *begin == '+')
        ++begin; // from_chars refuses a leading '+', strtod accepted it
    double v = 0.0;
    const auto res = std::from_chars(begin, end, v);
    if (text.empty() || res.ec != std::errc() || res.ptr != end)
        return std::nullopt;
    return v;
}

/// An integer (decimal, or hexadecimal with 0x), whatever the locale; nullopt otherwise.
inline std::optional<long long> parseInteger(const std::string &text)
{
    const char *begin = text.data(), *end = text.data() + text.size();
    bool negative = false;
    if (begin != end && (*begin == '-' || *begin == '+'))
        negative = *begin++ == '-';
    int base = 10;
    if (end - begin > 2 && begin[0] == '0' && (begin[1] == 'x' || begin[1] == 'X')) {
        begin += 2;
        base = 16;
    }
    long long v = 0;
    const auto res = std::from_chars(begin, end, v, base);
    if (begin == end || res.ec != std::errc() || res.ptr != end)
        return std::nullopt;
    return negative ? -v : v;
}

} // namespace riasmc::cli
