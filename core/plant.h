#pragma once
// A simulated plant: what the control loop drives when no hardware is attached.
//
// Discrete-time view: at sample k the plant shows a measured output y(k); advance(u) holds
// the input u(k) over one sample period and moves the plant to sample k+1.
//
// Threading: configured off the loop; output()/advance()/extra*() are called by the control
// thread only and must not allocate, lock or block.

#include <limits>
#include <string>

namespace riasmc {

class Plant
{
public:
    virtual ~Plant() = default;

    /// Short type name as used in presets ("paper-section5", "sma").
    virtual const char *typeName() const = 0;
    /// Sample period in seconds.
    virtual double samplePeriod() const = 0;
    /// Back to the initial state; the noise generator restarts from its seed.
    virtual void reset() = 0;
    /// Measured output y(k) at the current sample (noise, quantisation included).
    virtual double output() const = 0;
    /// Apply u over one sample period (held constant), advancing to the next sample.
    virtual void advance(double u) = 0;
    /// Time of the current sample in seconds.
    virtual double time() const = 0;

    /// Units of the output and the input, for plots and CSV headers.
    virtual const char *outputUnit() const { return ""; }
    virtual const char *inputUnit() const { return ""; }
    /// Names of the output and the input as a device reports them ("y", "u" by default).
    virtual const char *outputName() const { return "y"; }
    virtual const char *inputName() const { return "u"; }
    /// The range of the input the plant's actuator takes (a device's output range: the
    /// engine clamps u to it); unbounded by default.
    virtual double inputMin() const { return -std::numeric_limits<double>::infinity(); }
    virtual double inputMax() const { return std::numeric_limits<double>::infinity(); }

    /// Extra plant columns recorded after the controller's CSV columns (e.g. temperature).
    virtual int extraCount() const { return 0; }
    virtual const char *extraName(int /*i*/) const { return ""; }
    virtual double extraValue(int /*i*/) const { return 0.0; }
};

} // namespace riasmc
