#include "core/csv_format.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace riasmc {

namespace {

struct FlagName
{
    std::uint32_t bit;
    const char *name;
};

constexpr FlagName kFlagNames[] = {
    {kFlagWeightsHeld, "weights_held"},
    {kFlagClamped, "clamped"},
    {kFlagInputHeld, "input_held"},
    {kFlagSafeOutput, "safe_output"},
    {kFlagEStop, "estop"},
    {kFlagStaleInput, "stale_input"},
    {kFlagDeviceError, "device_error"},
    {kFlagOverrun, "overrun"},
    {kFlagRateLimited, "rate_limited"},
    {kFlagRejectedInput, "rejected_input"},
    {kFlagNonFinite, "non_finite"},
};

} // namespace

void appendNumber(std::string &out, double v)
{
    if (std::isnan(v)) {
        out += "nan";
        return;
    }
    if (std::isinf(v)) {
        out += v > 0 ? "inf" : "-inf";
        return;
    }
    char buf[40];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

std::string flagsText(std::uint32_t flags)
{
    std::string s;
    for (const FlagName &f : kFlagNames)
        if (flags & f.bit) {
            if (!s.empty())
                s += '|';
            s += f.name;
        }
    return s;
}

std::uint32_t parseFlags(const std::string &text)
{
    std::uint32_t flags = 0;
    size_t start = 0;
    while (start <= text.size()) {
        size_t end = text.find('|', start);
        if (end == std::string::npos)
            end = text.size();
        const std::string token = text.substr(start, end - start);
        for (const FlagName &f : kFlagNames)
            if (token == f.name)
                flags |= f.bit;
        start = end + 1;
    }
    return flags;
}

CsvLayout layoutFor(const Sample &first, std::vector<std::string> extraNames, bool timing)
{
    CsvLayout l;
    l.nb = first.nb;
    l.na = first.na;
    l.np = first.np;
    l.nq = first.nq;
    l.extraNames = std::move(extraNames);
    l.timing = timing;
    return l;
}

std::string csvHeader(const CsvLayout &l)
{
    std::string h = "k,t,y_ref,y,u,e,lambda,sigma_hat,zeta_hat,chi,s";
    for (int i = 1; i <= l.nb; ++i)
        h += ",b" + std::to_string(i);
    for (int i = 1; i <= l.na; ++i)
        h += ",a" + std::to_string(i);
    for (int i = 0; i < l.np; ++i)
        h += ",p" + std::to_string(i);
    for (int i = 0; i < l.nq; ++i)
        h += ",q" + std::to_string(i);
    h += ",R,flags";
    for (const std::string &name : l.extraNames)
        h += "," + name;
    if (l.timing)
        h += ",wake_latency_us,compute_us";
    return h + "\n";
}

namespace {

/// Writes ",v" at p (at most 1 + 32 characters: the shortest round-trip form of any double,
/// or nan / inf / -inf); returns the end.
char *putNumber(char *p, double v)
{
    *p++ = ',';
    if (std::isnan(v)) {
        std::memcpy(p, "nan", 3);
        return p + 3;
    }
    if (std::isinf(v)) {
        if (v < 0)
            *p++ = '-';
        std::memcpy(p, "inf", 3);
        return p + 3;
    }
    return std::to_chars(p, p + 32, v).ptr;
}

} // namespace

void appendCsvRow(std::string &out, const Sample &s, const CsvLayout &l)
{
    // Formatted straight into the string's storage, sized once for the longest row (every
    // number at its longest, every flag named), then cut to what was written.
    const std::size_t numbers = 10 + static_cast<std::size_t>(l.nb + l.na + l.np + l.nq + 1) +
                                l.extraNames.size() + (l.timing ? 2 : 0);
    const std::size_t start = out.size();
    out.resize(start + 24 + 33 * numbers + 160);
    char *const begin = &out[start];
    char *p = std::to_chars(begin, begin + 24, s.k).ptr;
    const double head[] = {s.t, s.yRef, s.y, s.u, s.e, s.lambda, s.sigmaHat, s.zetaHat, s.chi, s.s};
    for (double v : head)
        p = putNumber(p, v);
    for (int i = 0; i < l.nb + l.na; ++i)
        p = putNumber(p, i < s.nb + s.na ? s.theta[i] : kNaN);
    for (int i = 0; i < l.np; ++i)
        p = putNumber(p, i < s.np ? s.p[i] : kNaN);
    for (int i = 0; i < l.nq; ++i)
        p = putNumber(p, i < s.nq ? s.q[i] : kNaN);
    p = putNumber(p, s.R);
    *p++ = ',';
    bool firstFlag = true;
    for (const FlagName &f : kFlagNames)
        if (s.flags & f.bit) {
            if (!firstFlag)
                *p++ = '|';
            firstFlag = false;
            const std::size_t n = std::strlen(f.name);
            std::memcpy(p, f.name, n);
            p += n;
        }
    for (size_t i = 0; i < l.extraNames.size(); ++i)
        p = putNumber(p, static_cast<int>(i) < s.nExtra ? s.extra[i] : kNaN);
    if (l.timing) {
        p = putNumber(p, s.wakeLatencyUs);
        p = putNumber(p, s.computeUs);
    }
    *p++ = '\n';
    out.resize(start + static_cast<std::size_t>(p - begin));
}

} // namespace riasmc
