#include "core/csv_format.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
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

constexpr char kPairs[] = "00010203040506070809101112131415161718192021222324"
                          "25262728293031323334353637383940414243444546474849"
                          "50515253545556575859606162636465666768697071727374"
                          "75767778798081828384858687888990919293949596979899";

/// Decimal digits of n > 0.
int digitCount(std::uint64_t n)
{
    static constexpr std::uint64_t kPow10[] = {1ull,
                                               10ull,
                                               100ull,
                                               1000ull,
                                               10000ull,
                                               100000ull,
                                               1000000ull,
                                               10000000ull,
                                               100000000ull,
                                               1000000000ull,
                                               10000000000ull,
                                               100000000000ull,
                                               1000000000000ull,
                                               10000000000000ull,
                                               100000000000000ull,
                                               1000000000000000ull,
                                               10000000000000000ull,
                                               100000000000000000ull,
                                               1000000000000000000ull,
                                               10000000000000000000ull};
    const int bits = 64 - __builtin_clzll(n | 1);
    const int guess = (bits * 1233) >> 12; // floor(log10(2^bits)), at most one too small
    return guess + (n >= kPow10[guess] ? 1 : 0);
}

/// The count digits of n at d[0..count), two at a time from the end.
void writeDigits(char *d, std::uint64_t n, int count)
{
    char *q = d + count;
    while (n >= 100) {
        const std::uint64_t rest = n / 100;
        q -= 2;
        std::memcpy(q, kPairs + 2 * (n - 100 * rest), 2);
        n = rest;
    }
    if (n >= 10) {
        q -= 2;
        std::memcpy(q, kPairs + 2 * n, 2);
    } else {
        *--q = static_cast<char>('0' + n);
    }
}

/// The shortest round-trip text of v, exactly as std::to_chars(first, last, v) writes it: the
/// shortest digits that read back to v (the nearest such on a tie), in the shorter of the fixed
/// and the exponent form (the fixed one when both are as long: 100000 is "1e+05", 10000
/// "10000"). The digits come from the Dragonbox algorithm of {fmt} (several times faster than
/// the library's to_chars); a fixed form without a fraction (an integral value from 1e15 on,
/// which to_chars prints exactly, not as its shortest digits) is left to to_chars. Integral
/// values below 1e15 take a short path of their own. p must have kTextRoom bytes of room (the
/// digits are moved in fixed-size blocks); the text is at most 24 characters.
constexpr std::size_t kTextRoom = 48;
char *shortestNumber(char *p, double v)
{
    if (!std::isfinite(v)) {
        if (std::isnan(v)) {
            std::memcpy(p, "nan", 3);
            return p + 3;
        }
        if (v < 0)
            *p++ = '-';
        std::memcpy(p, "inf", 3);
        return p + 3;
    }
    const double magnitude = std::abs(v);
    if (magnitude < 1e15 && static_cast<double>(static_cast<long long>(v)) == v) {
        const long long n = static_cast<long long>(v);
        if (n == 0) {
            if (std::signbit(v)) { // "-0"
                p[0] = '-';
                p[1] = '0';
                return p + 2;
            }
            *p = '0';
            return p + 1;
        }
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
    const auto decimal = fmt::detail::dragonbox::to_decimal(magnitude);
    std::uint64_t significand = decimal.significand;
    int exponent = decimal.exponent; // |v| = significand 10^exponent
    while (significand % 10 == 0) {  // (Dragonbox removes them already)
        significand /= 10;
        ++exponent;
    }
    const int n = digitCount(significand); // 1..17
    const int x = exponent + n - 1;        // the exponent form's exponent
    const int ax = x < 0 ? -x : x;
    const int exponentLength = n + (n > 1 ? 1 : 0) + 2 + (ax >= 100 ? 3 : 2);
    const int fixedLength = exponent >= 0 ? n + exponent : n + exponent > 0 ? n + 1 : 2 - exponent;
    if (fixedLength <= exponentLength && exponent >= 0)
        return std::to_chars(p, p + 32, v).ptr;
    char d[kTextRoom]; // the digits, then room for the fixed-size moves
    writeDigits(d, significand, n);
    if (std::signbit(v))
        *p++ = '-';
    if (fixedLength <= exponentLength) {
        const int whole = n + exponent; // digits before the point (exponent < 0)
        if (whole > 0) {                // ddd.ddd
            std::memcpy(p, d, 16);
            p[whole] = '.';
            std::memcpy(p + whole + 1, d + whole, 16);
            return p + n + 1;
        }
        std::memcpy(p, "0.000", 5); // 0.000ddd: at most 3 zeros (else the exponent form)
        std::memcpy(p + 2 - whole, d, 24);
        return p + 2 - whole + n;
    }
    p[0] = d[0];
    p[1] = '.';
    std::memcpy(p + 2, d + 1, 16);
    p += n > 1 ? n + 1 : 1;
    *p++ = 'e';
    *p++ = x < 0 ? '-' : '+';
    if (ax >= 100) {
        *p++ = static_cast<char>('0' + ax / 100);
        std::memcpy(p, kPairs + 2 * (ax % 100), 2);
    } else {
        std::memcpy(p, kPairs + 2 * ax, 2);
    }
    return p + 2;
}

} // namespace

void appendNumber(std::string &out, double v)
{
    char buf[kTextRoom];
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
            std::memcpy(c.text, same->text, kNumberCopy);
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
    static_assert(sizeof c.text >= kTextRoom);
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

std::string csvField(const std::string &text)
{
    const bool blanks =
        !text.empty() && (text.front() == ' ' || text.back() == ' ' || text.front() == '\t');
    if (text.find_first_of(",\"\n\r") == std::string::npos && !blanks)
        return text;
    std::string q = "\"";
    for (char c : text) {
        if (c == '"')
            q += '"';
        q += (c == '\n' || c == '\r') ? ' ' : c;
    }
    return q + "\"";
}

std::string csvLine(const std::vector<std::string> &fields)
{
    std::string line;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        if (i)
            line += ',';
        line += csvField(fields[i]);
    }
    return line;
}

} // namespace riasmc
