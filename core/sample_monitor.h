#pragma once
// A watcher of the loop's samples that adds columns of its own to them (the twin's y_twin and
// residual, core/sma_twin.h): the engine calls observe() on the control thread with each
// sample before it reaches the recorder, the stream and the GUI, so the columns are in all
// three. A monitor only reads and annotates: it never touches the controller's input or
// output.
//
// Threading: construction off the loop; observe() and reset() real-time safe (no allocation,
// no locks, no I/O).

#include "core/sample.h"

namespace riasmc {

class SampleMonitor
{
public:
    virtual ~SampleMonitor() = default;
    /// The columns it appends (after the plant's or device's own).
    virtual int columnCount() const = 0;
    virtual const char *columnName(int i) const = 0;
    /// Appends its columns at sample.extra[sample.nExtra..] (as room allows) and returns the
    /// text of an event to log (a warning raised or cleared), or nullptr. Real-time safe.
    virtual const char *observe(Sample &sample) = 0;
};

} // namespace riasmc
