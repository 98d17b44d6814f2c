#pragma once
// The controller interface every scenario can run: RIASMC (online or fixed weights) and
// the baselines (FLC, PID).
//
// Threading: construction, setParams-like calls and reset() happen off the loop or at a
// cycle boundary on the control thread; step() and fillSample() are real-time safe (no
// allocation, no locks, no I/O).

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
};

} // namespace riasmc
