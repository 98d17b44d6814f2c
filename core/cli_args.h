#pragma once
// Numbers on the command line of every program (riasmc-tuner, riasmc-serial-sim,
// riasmc-ethercat-sim; the options themselves: core/option_set.h) parse the same in every
// locale (a program with Qt runs under the user's LC_NUMERIC, where
// std::strtod would read "2,5" and refuse "2.5").
//
// Threading: plain functions, no state.

#include <charconv>
#include <cmath>
#include <optional>
#include <string>

namespace riasmc::cli {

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
