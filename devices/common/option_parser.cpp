#include "devices/common/option_parser.h"

#include "core/cli_args.h"
#include "core/option_set.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace riasmc::dev {

namespace {

std::string formatNumber(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

} // namespace

OptionParser::OptionParser(std::string program, std::string usage, std::string version)
    : m_program(std::move(program)), m_usage(std::move(usage)), m_version(std::move(version))
{
}

std::string OptionParser::quoted(const std::string &text)
{
    constexpr std::size_t kMax = 80;
    if (text.empty())
        return "''";
    if (text.size() <= kMax)
        return text;
    return text.substr(0, kMax) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string OptionParser::checkNumber(const std::string &text, double lo, double hi, double *out)
{
    const std::optional<double> v = cli::parseNumber(text);
    if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
        return "expected a number in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
    *out = *v;
    return {};
}

std::string OptionParser::checkInteger(const std::string &text, long long lo, long long hi,
                                       long long *out)
{
    const std::optional<long long> v = cli::parseInteger(text);
    if (!v || *v < lo || *v > hi)
        return "expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi);
    *out = *v;
    return {};
}

void OptionParser::flag(const std::string &name, bool *out)
{
    m_options.push_back({name, false, nullptr, out});
}

void OptionParser::number(const std::string &name, double lo, double hi, double *out)
{
    custom(name, [lo, hi, out](const std::string &v) { return checkNumber(v, lo, hi, out); });
}

void OptionParser::integer(const std::string &name, long long lo, long long hi,
                           std::function<void(long long)> take)
{
    custom(name, [lo, hi, take = std::move(take)](const std::string &v) {
        long long n = 0;
        std::string error = checkInteger(v, lo, hi, &n);
        if (error.empty())
            take(n);
        return error;
    });
}

void OptionParser::choice(const std::string &name, std::vector<std::string> choices,
                          std::string *out)
{
    custom(name, [choices = std::move(choices), out](const std::string &v) {
        for (const std::string &c : choices)
            if (v == c) {
                *out = v;
                return std::string();
            }
        std::string list;
        for (std::size_t i = 0; i < choices.size(); ++i)
            list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
        return "expected " + list;
    });
}

void OptionParser::text(const std::string &name, std::string *out)
{
    custom(name, [out](const std::string &v) {
        *out = v;
        return std::string();
    });
}

void OptionParser::custom(const std::string &name, Handler handler)
{
    m_options.push_back({name, true, std::move(handler), nullptr});
}

const OptionParser::Option *OptionParser::find(const std::string &name) const
{
    for (const Option &o : m_options)
        if (o.name == name)
            return &o;
    return nullptr;
}

int OptionParser::fail(const std::string &message) const
{
    std::fprintf(stderr, "%s: %s\n(see --help)\n", m_program.c_str(), message.c_str());
    return 2;
}

std::optional<int> OptionParser::parse(int argc, char **argv)
{
    std::vector<std::string> args;
    for (int i = 1; i < argc; ++i)
        args.emplace_back(argv[i]);
    cli::OptionSet set(m_program);
    for (const Option &o : m_options) {
        if (o.takesValue)
            set.single(o.name);
        else
            set.flag(o.name);
    }
    const std::string error = set.parse(args);
    if (!error.empty()) {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 2;
    }
    if (set.helpAsked()) {
        std::fputs(m_usage.c_str(), stdout);
        return 0;
    }
    if (set.versionAsked()) {
        std::printf("%s %s\n", m_program.c_str(), m_version.c_str());
        return 0;
    }
    if (!set.positional().empty())
        return fail("unexpected argument " + quoted(set.positional().front()));
    for (const auto &[name, value] : set.given()) {
        const Option *o = find("--" + name);
        if (!o->takesValue) {
            *o->flag = true;
            continue;
        }
        const std::string problem = o->handler(value);
        if (!problem.empty())
            return fail("--" + name + " " + quoted(value) + " is invalid: " + problem);
    }
    return std::nullopt;
}

} // namespace riasmc::dev
