#pragma once
// The controller interface every scenario can run: RIASMC (online or fixed weights) and
// the baselines (FLC, PID).
//
// Every controller is tunable through its parameter table (core/param_table.h): the engine
// knows controllers only through this interface, whatever their type.
//
// Threading: construction, checkParams() and reset() happen off the loop (checkParams from
// any thread, while the loop runs); applyParams() at a cycle boundary on the control thread;
// step(), fillSample(), paramValues() and applyParams() are real-time safe (no allocation,
// no locks, no I/O).

#include "core/param_table.h"

#include <optional>

namespace riasmc {

struct Sample;

class Controller
{
public:
    virtual ~Controller() = default;

    /// Preset name of the controller ("riasmc", "riasmc-fixed", "flc", "pid").
    virtual const char *typeName() const = 0;
    /// One control step: measured y(k) and the reference one step ahead y*(k+1) in,
    /// the applied input u(k) (after the controller's own limits) out.
    virtual double step(double y, double yRefNext) = 0;
    /// Back to the initial state (estimates, histories).
    virtual void reset() = 0;
    /// Fill the controller's monitoring fields of the sample of the last step.
    virtual void fillSample(Sample &sample) const = 0;
    /// Tell the controller which input was really applied at the last step (after the
    /// engine's safety layer), so that its histories hold what the plant received.
    virtual void overrideLastInput(double applied) = 0;

    /// The table of the parameters that can be changed while running; nullptr: none.
    virtual const ParamTable *paramTable() const { return nullptr; }
    /// The parameters in use, as the table's values (real-time safe; the loop's thread, or
    /// before the loop runs).
    virtual ParamValues paramValues() const { return {}; }
    /// Whether values may be applied: every row's range and the controller's own checks,
    /// on top of the parameters it was built with (not real-time safe; any thread: it reads
    /// nothing the loop changes).
    virtual std::optional<ParamError> checkParams(const ParamValues &values) const
    {
        if (const ParamTable *t = paramTable())
            return t->validate(values);
        return ParamError{"controller", typeName(), "a controller with live parameters",
                          "this controller has no parameters to change while running"};
    }
    /// Applies values that checkParams() accepted (real-time safe, at a cycle boundary).
    virtual void applyParams(const ParamValues &values) { (void)values; }
};

/// A controller whose live parameters are the rows of the table of its parameter struct P
/// (the FLC, the PID): the parameters in use, the ones it was built with, and the table's
/// plumbing of the interface above.
template <class P> class TabledController : public Controller
{
public:
    const P &params() const { return m_params; }
    const ParamTable *paramTable() const override { return &m_table; }
    ParamValues paramValues() const override { return m_table.values(m_params); }
    /// The values on top of the parameters as constructed (the members no row covers).
    std::optional<ParamError> checkParams(const ParamValues &values) const override
    {
        return m_table.validate(values, m_base);
    }
    /// Real-time safe: the rows written into the parameters in use, then paramsApplied().
    void applyParams(const ParamValues &values) override
    {
        m_table.apply(values, m_params);
        paramsApplied();
    }

protected:
    TabledController(const ParamTableOf<P> &table, const P &params)
        : m_params(params), m_base(params), m_table(table)
    {
    }
    /// What follows from new values, after applyParams() wrote them in (real-time safe).
    virtual void paramsApplied() {}

    P m_params;
    const P m_base; ///< as constructed: what checkParams() builds on (any thread)

private:
    const ParamTableOf<P> &m_table;
};

} // namespace riasmc
