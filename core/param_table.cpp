#include "core/param_table.h"

#include <cmath>

namespace riasmc {

void ParamValues::append(const double *values, int n)
{
    if (rows >= kMaxRows || n < 0 || used + n > kMaxData) {
        overflow = true;
        if (rows < kMaxRows) { // keep the row (empty) so that later rows stay in place
            offset[rows] = static_cast<std::uint16_t>(used);
            count[rows] = 0;
            ++rows;
        }
        return;
    }
    offset[rows] = static_cast<std::uint16_t>(used);
    count[rows] = static_cast<std::uint16_t>(n);
    for (int i = 0; i < n; ++i)
        data[used + i] = values[i];
    used += n;
    ++rows;
}

std::vector<double> ParamValues::list(int row) const
{
    return std::vector<double>(at(row), at(row) + length(row));
}

void ParamValues::set(int row, const std::vector<double> &values)
{
    ParamValues out;
    out.overflow = overflow;
    for (int i = 0; i < rows; ++i) {
        if (i == row)
            out.append(values.data(), static_cast<int>(values.size()));
        else
            out.append(at(i), length(i));
    }
    *this = out;
}

bool ParamValues::sameRow(const ParamValues &other, int row) const
{
    if (row >= rows || row >= other.rows || length(row) != other.length(row))
        return false;
    for (int i = 0; i < length(row); ++i) {
        const double a = at(row)[i], b = other.at(row)[i];
        if (a != b && !(std::isnan(a) && std::isnan(b)))
            return false;
    }
    return true;
}

bool ParamValues::operator==(const ParamValues &other) const
{
    if (rows != other.rows || overflow != other.overflow)
        return false;
    for (int i = 0; i < rows; ++i)
        if (!sameRow(other, i))
            return false;
    return true;
}

ParamSpec &ParamSpec::range(double l, double h, bool lOpen, bool hOpen)
{
    lo = l;
    hi = h;
    loOpen = lOpen;
    hiOpen = hOpen;
    return *this;
}

std::string ParamSpec::shortName() const
{
    return symbol.empty() ? key.substr(key.rfind('.') + 1) : symbol;
}

ParamSpec &ParamSpec::symbolText(std::string text)
{
    symbol = std::move(text);
    return *this;
}

ParamSpec &ParamSpec::infinite()
{
    allowInfinite = true;
    return *this;
}

ParamSpec &ParamSpec::elements(int minN, int maxN)
{
    minCount = minN;
    maxCount = maxN;
    return *this;
}

ParamSpec &ParamSpec::inUnit(std::string u)
{
    unit = std::move(u);
    return *this;
}

ParamSpec &ParamSpec::helpText(std::string h)
{
    help = std::move(h);
    return *this;
}

ParamSpec &ParamSpec::validText(std::string v)
{
    valid = std::move(v);
    return *this;
}

ParamSpec &ParamSpec::usedIn(unsigned m, std::string whyNot)
{
    modes = m;
    unusedWhy = std::move(whyNot);
    return *this;
}

ParamSpec &ParamSpec::asPolynomial()
{
    polynomial = true;
    return *this;
}

ParamSpec &ParamSpec::choice(std::vector<std::string> c)
{
    choices = std::move(c);
    return *this;
}

ParamSpec &ParamSpec::labels(std::vector<std::string> l)
{
    choiceLabels = std::move(l);
    return *this;
}

ParamSpec &ParamSpec::formerly(std::string oldKey)
{
    formerKeys.push_back(std::move(oldKey));
    return *this;
}

std::string ParamSpec::text(const double *v, int n) const
{
    switch (kind) {
    case ParamKind::Int:
        return n > 0 ? formatNumber(v[0]) : std::string();
    case ParamKind::Number:
        return n > 0 ? formatNumber(v[0]) : std::string();
    case ParamKind::Choice: {
        const int i = n > 0 ? static_cast<int>(v[0]) : -1;
        return i >= 0 && i < static_cast<int>(choices.size()) ? choices[i]
                                                              : (n > 0 ? formatNumber(v[0]) : "");
    }
    case ParamKind::List:
        return formatPoly(Poly::fromArray(v, std::min(n, Poly::kCapacity)));
    }
    return {};
}

namespace {

std::string rangeText(const ParamSpec &s)
{
    const bool hasLo = s.lo > -1e307, hasHi = s.hi < 1e307;
    std::string what = s.kind == ParamKind::Int ? "an integer" : "a finite number";
    if (s.allowInfinite)
        what = "a number (or -inf / inf)";
    if (hasLo && hasHi && s.kind == ParamKind::Int)
        return "an integer in " + formatNumber(s.lo) + ".." + formatNumber(s.hi);
    if (hasLo && hasHi)
        return formatNumber(s.lo) + (s.loOpen ? " < " : " <= ") + s.key +
               (s.hiOpen ? " < " : " <= ") + formatNumber(s.hi);
    if (hasLo)
        return what + (s.loOpen ? " > " : " >= ") + formatNumber(s.lo);
    if (hasHi)
        return what + (s.hiOpen ? " < " : " <= ") + formatNumber(s.hi);
    return what;
}

bool inRange(const ParamSpec &s, double x)
{
    if (std::isnan(x))
        return false;
    if (std::isinf(x))
        return s.allowInfinite;
    if (s.loOpen ? !(x > s.lo) : !(x >= s.lo))
        return false;
    if (s.hiOpen ? !(x < s.hi) : !(x <= s.hi))
        return false;
    return true;
}

} // namespace

std::string ParamSpec::validRange() const
{
    return valid.empty() ? rangeText(*this) : valid;
}

std::optional<ParamError> ParamSpec::check(const double *v, int n) const
{
    const std::string validText = validRange();
    switch (kind) {
    case ParamKind::Int:
        if (n != 1 || std::floor(v[0]) != v[0] || !inRange(*this, v[0]))
            return ParamError{key, text(v, n), validText, {}};
        return std::nullopt;
    case ParamKind::Number:
        if (n != 1 || !inRange(*this, v[0]))
            return ParamError{key, text(v, n), validText, {}};
        return std::nullopt;
    case ParamKind::Choice: {
        std::string all;
        for (const std::string &c : choices)
            all += (all.empty() ? "one of " : ", ") + c;
        if (n != 1 || std::floor(v[0]) != v[0] || v[0] < 0 ||
            v[0] >= static_cast<double>(choices.size()))
            return ParamError{key, text(v, n), all, {}};
        return std::nullopt;
    }
    case ParamKind::List: {
        const std::string counts =
            minCount == maxCount ? std::to_string(minCount)
                                 : std::to_string(minCount) + " to " + std::to_string(maxCount);
        if (n < minCount || n > maxCount)
            return ParamError{key,
                              text(v, n),
                              counts + " values" + (valid.empty() ? "" : " (" + valid + ")"),
                              {}};
        for (int i = 0; i < n; ++i)
            if (!inRange(*this, v[i]))
                return ParamError{key, text(v, n),
                                  valid.empty() ? counts + " values, each " + rangeText(*this)
                                                : valid,
                                  "element " + std::to_string(i) + " is " + formatNumber(v[i])};
        return std::nullopt;
    }
    }
    return std::nullopt;
}

int ParamTable::find(const std::string &key) const
{
    for (int i = 0; i < size(); ++i)
        if (m_specs[i].key == key)
            return i;
    return -1;
}

unsigned ParamTable::mode(const ParamValues &values) const
{
    if (m_modeRow < 0 || m_modeRow >= values.rows)
        return kModeAll;
    const int i = static_cast<int>(values.number(m_modeRow));
    return i >= 0 && i < 32 ? 1u << i : kModeAll;
}

bool ParamTable::used(int row, const ParamValues &values) const
{
    return (m_specs[row].modes & mode(values)) != 0;
}

std::vector<std::vector<std::string>> ParamTable::diff(const ParamValues &before,
                                                       const ParamValues &after) const
{
    std::vector<std::vector<std::string>> out;
    for (int i = 0; i < size(); ++i) {
        const bool inA = i < before.rows, inB = i < after.rows;
        if (inA && inB && before.sameRow(after, i))
            continue;
        if (!inA && !inB)
            continue;
        out.push_back({m_prefix + m_specs[i].key, inA ? text(before, i) : std::string(),
                       inB ? text(after, i) : std::string()});
    }
    return out;
}

std::string ParamTable::text(const ParamValues &values, int row) const
{
    return m_specs[row].text(values.at(row), values.length(row));
}

std::optional<ParamError> ParamTable::checkRows(const ParamValues &values) const
{
    if (values.rows != size() || values.overflow)
        return ParamError{m_prefix.substr(0, m_prefix.size() - 1), m_name,
                          "a set of the " + std::to_string(size()) + " parameters of " + m_name,
                          values.overflow ? "a list is too long" : "the set has another layout"};
    for (int i = 0; i < size(); ++i)
        if (auto e = m_specs[i].check(values.at(i), values.length(i)))
            return e;
    return std::nullopt;
}

ParamSpec &ParamTable::addSpec(ParamSpec spec)
{
    m_specs.push_back(std::move(spec));
    return m_specs.back();
}

} // namespace riasmc
