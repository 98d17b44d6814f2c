#pragma once
// Declarative parameter tables: one per controller type (RIASMC, PID, FLC), one row per
// parameter. A row says everything the program needs to know about a parameter: its key in
// the preset (under "controller."), the member of the controller's parameter struct, its
// kind, its valid range, unit, help text and the weight modes that use it. Everything that
// handles parameters is driven by the rows, never by a list written out by hand:
//
//   validation      ParamTable::validate (each row's range, then the controller's own
//                   checks across rows), refusals naming the value and what is valid
//   JSON in / out   app/param_json.h (presets, --set, the GUI's "effective preset")
//   event-log diffs ParamTable::diff (NAME.events.csv, the GUI's event list)
//   the editor      ui/param_editor.h builds its form from the rows
//   live tuning     Controller::applyParams takes a ParamValues at a cycle boundary
//   the reference   docs/parameters.md is checked against the rows (tst_param_table)
//
// Adding a parameter to a controller is one row in its table (see tst_param_table, which
// does it as an exercise).
//
// ParamValues is trivially copyable and of fixed size, so a parameter set crosses to the
// control thread (and back in the event log) without allocation.
//
// Threading: tables are built once (first use) and read-only afterwards; ParamTable's
// methods are safe from any thread. ParamTableOf::apply and ParamTableOf::values are
// real-time safe; validate, diff and text formatting are not (they allocate).

#include "core/params.h"
#include "core/poly.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace riasmc {

/// The values of one parameter set, in table order: row i holds length(i) numbers
/// (an integer, a number, a choice index or a list's coefficients).
struct ParamValues
{
    static constexpr int kMaxRows = 64; ///< the SMA plant's table is the longest
    static constexpr int kMaxData = 128;

    int rows = 0;
    bool overflow = false; ///< a list did not fit (validate() refuses such a set)
    std::uint16_t offset[kMaxRows] = {};
    std::uint16_t count[kMaxRows] = {};
    double data[kMaxData] = {};
    int used = 0;

    /// Appends a row of n numbers (real-time safe; sets overflow when it does not fit).
    void append(const double *values, int n);
    void append(double value) { append(&value, 1); }
    const double *at(int row) const { return data + offset[row]; }
    int length(int row) const { return count[row]; }
    double number(int row) const { return count[row] > 0 ? data[offset[row]] : 0.0; }
    /// Replaces a row (not real-time safe: may move the rows after it).
    void set(int row, const std::vector<double> &values);
    void set(int row, double value) { set(row, std::vector<double>{value}); }
    std::vector<double> list(int row) const;
    bool sameRow(const ParamValues &other, int row) const;
    bool operator==(const ParamValues &other) const;
    bool operator!=(const ParamValues &other) const { return !(*this == other); }
};

enum class ParamKind
{
    Int,    ///< an integer (a spin box)
    Number, ///< a number; with allowInfinite, +-inf means "no limit"
    List,   ///< a list of numbers (polynomial coefficients, poles)
    Choice  ///< one of choices, stored as its index
};

/// Weight modes of the RIASMC (app/weights.h); a row's modes say which ones use it.
enum ParamMode : unsigned
{
    kModeOnline = 1u << 0,
    kModeFixed = 1u << 1,
    kModeAll = ~0u
};

struct ParamSpec
{
    std::string key;    ///< under "controller.": "epsilon", "pid.kp"
    std::string label;  ///< the editor's label: "ε (gain)"
    std::string symbol; ///< short name for the plots' markers: "ε" (empty: from the key)
    ParamKind kind = ParamKind::Number;
    /// The range of the number (of each element of a list): lo < / <= v < / <= hi.
    double lo = -1e308, hi = 1e308;
    bool loOpen = false, hiOpen = false;
    bool allowInfinite = false;            ///< Number: -inf / inf accepted (a missing limit)
    int minCount = 1, maxCount = 1;        ///< List: number of elements
    std::string unit;                      ///< "rad/s", "A", "" (dimensionless)
    std::string help;                      ///< one line (tooltip, documentation)
    std::string valid;                     ///< what is valid, for refusals ("0 < epsilon <= 2")
    std::vector<std::string> choices;      ///< Choice: the JSON strings, in index order
    std::vector<std::string> choiceLabels; ///< Choice: the editor's texts (default: choices)
    unsigned modes = kModeAll;             ///< the modes that use the row
    std::string unusedWhy;                 ///< why it is greyed in the other modes
    bool polynomial = false;               ///< List: also edited as its roots (poles)
    /// Old spellings of the key that still load (with a notice naming the new key).
    std::vector<std::string> formerKeys;

    // Builder, for readable table definitions.
    ParamSpec &range(double lo, double hi, bool loOpen = false, bool hiOpen = false);
    ParamSpec &infinite();
    ParamSpec &elements(int minCount, int maxCount);
    ParamSpec &inUnit(std::string unit);
    ParamSpec &symbolText(std::string symbol);
    ParamSpec &helpText(std::string help);
    ParamSpec &validText(std::string valid);
    ParamSpec &usedIn(unsigned modes, std::string whyNot);
    ParamSpec &asPolynomial();
    ParamSpec &choice(std::vector<std::string> choices);
    ParamSpec &labels(std::vector<std::string> choiceLabels);
    ParamSpec &formerly(std::string oldKey);

    /// This row's refusal of the value(s), or nullopt.
    std::optional<ParamError> check(const double *values, int n) const;
    /// The value as text: "1.5", "[1, -0.8]", "fixed", "-inf".
    std::string text(const double *values, int n) const;
    /// What is valid, as the refusals say it: valid, or the range ("0 < epsilon <= 2").
    std::string validRange() const;
    /// The short name: symbol, or the key's last part ("pid.kp": "kp") when it has none.
    std::string shortName() const;
};

/// One controller type's table, as every generic consumer sees it.
class ParamTable
{
public:
    virtual ~ParamTable() = default;

    /// "riasmc", "pid", "flc": the controller.type the table belongs to ("sma",
    /// "paper-section5": the plant.type of a plant's table, core/plant_table.h).
    const std::string &name() const { return m_name; }
    /// The preset section of the keys, with its dot: "controller." or "plant.".
    const std::string &prefix() const { return m_prefix; }
    int size() const { return static_cast<int>(m_specs.size()); }
    const ParamSpec &spec(int row) const { return m_specs[row]; }
    const std::vector<ParamSpec> &specs() const { return m_specs; }
    /// Row of key, or -1.
    int find(const std::string &key) const;
    /// The row that selects the mode (a Choice whose index i is mode bit i), or -1.
    int modeRow() const { return m_modeRow; }
    /// The mode bit of a set (kModeAll when the table has no mode row).
    unsigned mode(const ParamValues &values) const;
    /// Whether the set's mode uses the row.
    bool used(int row, const ParamValues &values) const;

    /// The controller's default parameters.
    virtual ParamValues defaults() const = 0;
    /// The values as the controller would hold them (a row's setter may ignore a value,
    /// e.g. the FLC's infinite limits).
    virtual ParamValues normalised(const ParamValues &values) const = 0;
    /// Every row's range, then the controller's own checks across rows. Not real-time safe.
    virtual std::optional<ParamError> validate(const ParamValues &values) const = 0;

    /// {key, old, new} of every row that differs (keys prefixed: "controller.epsilon").
    std::vector<std::vector<std::string>> diff(const ParamValues &before,
                                               const ParamValues &after) const;
    /// The value of a row as text.
    std::string text(const ParamValues &values, int row) const;

protected:
    explicit ParamTable(std::string name, std::string prefix = "controller.")
        : m_name(std::move(name)), m_prefix(std::move(prefix))
    {
    }
    /// Each row's own check (kind, count, range).
    std::optional<ParamError> checkRows(const ParamValues &values) const;
    ParamSpec &addSpec(ParamSpec spec);
    void setModeRow(int row) { m_modeRow = row; }

private:
    std::string m_name;
    std::string m_prefix;
    std::vector<ParamSpec> m_specs;
    int m_modeRow = -1;
};

/// A table of the parameter struct P: each row reads and writes its member.
template <class P> class ParamTableOf : public ParamTable
{
public:
    using Get = std::function<void(const P &, ParamValues &)>;
    using Set = std::function<void(P &, const double *, int)>;
    using Check = std::function<std::optional<ParamError>(const P &)>;

    /// base: the defaults and the members no row covers; check: the checks across rows;
    /// prefix: the preset section of the keys ("controller.", "plant.").
    ParamTableOf(std::string name, P base, Check check, std::string prefix = "controller.")
        : ParamTable(std::move(name), std::move(prefix)), m_base(std::move(base)),
          m_check(std::move(check))
    {
    }

    ParamSpec &row(std::string key, std::string label, ParamKind kind, Get get, Set set)
    {
        m_get.push_back(std::move(get));
        m_set.push_back(std::move(set));
        ParamSpec s;
        s.key = std::move(key);
        s.label = std::move(label);
        s.kind = kind;
        return addSpec(std::move(s));
    }
    ParamSpec &number(std::string key, std::string label, double P::*m)
    {
        return row(
            std::move(key), std::move(label), ParamKind::Number,
            [m](const P &p, ParamValues &v) { v.append(p.*m); },
            [m](P &p, const double *x, int n) {
                if (n > 0)
                    p.*m = x[0];
            });
    }
    /// A number whose non-finite values leave the member as it is (a limit row shared with
    /// a table where +-inf means "no limit": here it means "the default").
    ParamSpec &finiteOrDefault(std::string key, std::string label, double P::*m)
    {
        return row(
            std::move(key), std::move(label), ParamKind::Number,
            [m](const P &p, ParamValues &v) { v.append(p.*m); },
            [m](P &p, const double *x, int n) {
                if (n > 0 && std::isfinite(x[0]))
                    p.*m = x[0];
            });
    }
    ParamSpec &integer(std::string key, std::string label, int P::*m)
    {
        return row(
            std::move(key), std::move(label), ParamKind::Int,
            [m](const P &p, ParamValues &v) { v.append(static_cast<double>(p.*m)); },
            [m](P &p, const double *x, int n) {
                if (n > 0)
                    p.*m = x[0] > 1e6 ? 1000000 : (x[0] < -1e6 ? -1000000 : static_cast<int>(x[0]));
            });
    }
    ParamSpec &polynomial(std::string key, std::string label, Poly P::*m)
    {
        return row(
                   std::move(key), std::move(label), ParamKind::List,
                   [m](const P &p, ParamValues &v) { v.append((p.*m).data(), (p.*m).size()); },
                   [m](P &p, const double *x, int n) { p.*m = Poly::fromArray(x, n); })
            .elements(1, Poly::kCapacity);
    }
    template <int N> ParamSpec &array(std::string key, std::string label, double (P::*m)[N])
    {
        return row(
                   std::move(key), std::move(label), ParamKind::List,
                   [m](const P &p, ParamValues &v) { v.append(p.*m, N); },
                   [m](P &p, const double *x, int n) {
                       for (int i = 0; i < N && i < n; ++i)
                           (p.*m)[i] = x[i];
                   })
            .elements(N, N);
    }
    ParamSpec &choice(std::string key, std::string label, bool P::*m,
                      std::vector<std::string> choices, bool modeSelector)
    {
        if (modeSelector)
            setModeRow(size());
        return row(
                   std::move(key), std::move(label), ParamKind::Choice,
                   [m](const P &p, ParamValues &v) { v.append((p.*m) ? 1.0 : 0.0); },
                   [m](P &p, const double *x, int n) {
                       if (n > 0)
                           p.*m = x[0] != 0.0;
                   })
            .choice(std::move(choices));
    }

    /// The rows' values of p (real-time safe).
    ParamValues values(const P &p) const
    {
        ParamValues v;
        for (const Get &g : m_get)
            g(p, v);
        return v;
    }
    /// Writes the rows' values into p; other members stay (real-time safe).
    void apply(const ParamValues &v, P &p) const
    {
        for (int i = 0; i < size() && i < v.rows; ++i)
            m_set[i](p, v.at(i), v.length(i));
    }
    /// base with the values written in.
    P toParams(const ParamValues &v, P base) const
    {
        apply(v, base);
        return base;
    }
    P toParams(const ParamValues &v) const { return toParams(v, m_base); }
    const P &base() const { return m_base; }

    ParamValues defaults() const override { return values(m_base); }
    ParamValues normalised(const ParamValues &v) const override { return values(toParams(v)); }
    std::optional<ParamError> validate(const ParamValues &v) const override
    {
        return validate(v, m_base);
    }
    /// The values on top of base (for the members no row covers, e.g. the FLC's model).
    std::optional<ParamError> validate(const ParamValues &v, const P &base) const
    {
        if (auto e = checkRows(v))
            return e;
        return m_check ? m_check(toParams(v, base)) : std::nullopt;
    }
    /// A whole struct: its rows, then the checks across rows.
    std::optional<ParamError> validateParams(const P &p) const { return validate(values(p), p); }

private:
    P m_base;
    Check m_check;
    std::vector<Get> m_get;
    std::vector<Set> m_set;
};

/// The RIASMC's table (docs/parameters.md, "controller.type = riasmc").
const ParamTableOf<RiasmcParams> &riasmcParamTable();

} // namespace riasmc
