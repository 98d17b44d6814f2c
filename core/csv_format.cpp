#include "core/csv_format.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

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

std::vector<std::string> csvColumnNames(const CsvLayout &l)
{
    std::vector<std::string> names = {"k",      "t",         "y_ref",    "y",   "u", "e",
                                      "lambda", "sigma_hat", "zeta_hat", "chi", "s"};
    for (int i = 1; i <= l.nb; ++i)
        names.push_back("b" + std::to_string(i));
    for (int i = 1; i <= l.na; ++i)
        names.push_back("a" + std::to_string(i));
    for (int i = 0; i < l.np; ++i)
        names.push_back("p" + std::to_string(i));
    for (int i = 0; i < l.nq; ++i)
        names.push_back("q" + std::to_string(i));
    names.push_back("R");
    names.push_back("flags");
    names.insert(names.end(), l.extraNames.begin(), l.extraNames.end());
    if (l.timing) {
        names.push_back("wake_latency_us");
        names.push_back("compute_us");
    }
    return names;
}

std::string csvHeader(const CsvLayout &l)
{
    std::string h;
    for (const std::string &name : csvColumnNames(l))
        h += (h.empty() ? "" : ",") + name;
    return h + "\n";
}

void csvRowValues(const Sample &s, const CsvLayout &l, double *out)
{
    *out++ = static_cast<double>(s.k);
    for (double v : {s.t, s.yRef, s.y, s.u, s.e, s.lambda, s.sigmaHat, s.zetaHat, s.chi, s.s})
        *out++ = v;
    for (int i = 0; i < l.nb + l.na; ++i)
        *out++ = i < s.nb + s.na ? s.theta[i] : kNaN;
    for (int i = 0; i < l.np; ++i)
        *out++ = i < s.np ? s.p[i] : kNaN;
    for (int i = 0; i < l.nq; ++i)
        *out++ = i < s.nq ? s.q[i] : kNaN;
    *out++ = s.R;
    *out++ = static_cast<double>(s.flags);
    for (size_t i = 0; i < l.extraNames.size(); ++i)
        *out++ = static_cast<int>(i) < s.nExtra ? s.extra[i] : kNaN;
    if (l.timing) {
        *out++ = s.wakeLatencyUs;
        *out++ = s.computeUs;
    }
}

namespace {

/// The shortest round-trip text of v (as std::to_chars), with a short path for integral values
/// below 1e15: their digits, unless the exponent form is shorter (to_chars picks the shorter of
/// the fixed and exponent forms, the fixed one on a tie: 100000 is "1e+05", 10000 "10000").
char *shortestNumber(char *p, double v)
{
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
    if (v != 0.0 && std::abs(v) < 1e15 && v == std::trunc(v)) {
        const long long n = static_cast<long long>(v);
        char *const end = std::to_chars(p, p + 24, n).ptr;
        const int digits = static_cast<int>(end - p) - (n < 0 ? 1 : 0);
        int zeros = 0;
        for (const char *q = end - 1; *q == '0'; --q)
            ++zeros;
        const int mantissa = digits - zeros;
        // d.ddd e+XX: the exponent (digits - 1 <= 14) has two digits.
        const int exponentForm = mantissa + (mantissa > 1 ? 1 : 0) + 4;
        if (digits <= exponentForm)
            return end;
    }
    return std::to_chars(p, p + 32, v).ptr;
}

} // namespace

void appendNumber(std::string &out, double v)
{
    char buf[40];
    out.append(buf, shortestNumber(buf, v));
}

CsvRowWriter::CsvRowWriter(const CsvLayout &layout) : m_layout(layout)
{
    const std::size_t numbers =
        10 + static_cast<std::size_t>(layout.nb + layout.na + layout.np + layout.nq + 1) +
        layout.extraNames.size() + (layout.timing ? 2 : 0);
    std::size_t flags = 0;
    for (const FlagName &f : kFlagNames)
        flags += std::strlen(f.name) + 1;
    // k, then ",number" for each (kNumberRoom: 1 + 32 characters), ",flags", '\n'.
    m_maxRow = 24 + kNumberRoom * numbers + 1 + flags + 1;
    m_columns.resize(numbers);
}

char *CsvRowWriter::number(char *p, Column &c, double v, const Column *alt)
{
    *p++ = ',';
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    if (!c.valid || c.bits != bits) {
        // The same number as the one before it in the row (e.g. R = u when held), or as the
        // column given (zeta_hat = e while theta is held): its text is copied.
        const Column *same = m_previous && m_previous->bits == bits ? m_previous
                             : alt && alt->bits == bits             ? alt
                                                                    : nullptr;
        if (same) {
            std::memcpy(c.text, same->text, sizeof c.text);
            c.length = same->length;
        } else {
            c.length = static_cast<unsigned char>(shortestNumber(c.text, v) - c.text);
        }
        c.bits = bits;
        c.valid = true;
    }
    m_previous = &c;
    // A fixed-size copy (no call for a variable length): a number's text is at most 24
    // characters, and every number has kNumberRoom bytes of the row's room (maxRowLength).
    static_assert(kNumberCopy <= sizeof c.text && kNumberCopy + 1 <= kNumberRoom);
    std::memcpy(p, c.text, kNumberCopy);
    return p + c.length;
}

char *CsvRowWriter::write(char *out, const Sample &s)
{
    const CsvLayout &l = m_layout;
    Column *c = m_columns.data();
    m_previous = nullptr;
    char *p = std::to_chars(out, out + 24, s.k).ptr;
    p = number(p, *c++, s.t);
    p = number(p, *c++, s.yRef);
    p = number(p, *c++, s.y);
    p = number(p, *c++, s.u);
    const Column *e = c;
    p = number(p, *c++, s.e);
    p = number(p, *c++, s.lambda);
    p = number(p, *c++, s.sigmaHat);
    p = number(p, *c++, s.zetaHat, e);
    p = number(p, *c++, s.chi);
    p = number(p, *c++, s.s);
    for (int i = 0; i < l.nb + l.na; ++i)
        p = number(p, *c++, i < s.nb + s.na ? s.theta[i] : kNaN);
    for (int i = 0; i < l.np; ++i)
        p = number(p, *c++, i < s.np ? s.p[i] : kNaN);
    for (int i = 0; i < l.nq; ++i)
        p = number(p, *c++, i < s.nq ? s.q[i] : kNaN);
    p = number(p, *c++, s.R);
    *p++ = ',';
    bool firstFlag = true;
    if (s.flags)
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
        p = number(p, *c++, static_cast<int>(i) < s.nExtra ? s.extra[i] : kNaN);
    if (l.timing) {
        p = number(p, *c++, s.wakeLatencyUs);
        p = number(p, *c++, s.computeUs);
    }
    *p++ = '\n';
    return p;
}

} // namespace riasmc
