#pragma once
// One evaluation of a scenario for the tuner: the configuration's controller, its simulated
// plant (the sim backend's device, in process) and its reference run in the control loop on
// the calling thread as fast as possible, with the engine's output limits; only the metrics
// are kept (no CSV, no samples, no engine thread), so that thousands of evaluations run in
// parallel threads. The metrics are those `run` reports for the same configuration.
//
// This is the tuner's one entry into the run logic: when the runner changes, only
// evaluateScenario() follows.
//
// Threading: any thread; evaluations on different threads share nothing.

#include "app/run_config.h"
#include "core/metrics.h"

#include <QString>

namespace riasmc::app {

struct Evaluation
{
    bool ok = false;
    QString message; ///< why not ok: a device fault, or the run did not complete
    Metrics metrics;
    double durationS = 0.0; ///< seconds of the metrics window (TV(u) per second uses it)
};

/// Runs a simulated-device configuration to its end. Invalid input (a hardware device, no
/// sim backend, a controller that cannot be built) is refused: ConfigError.
Evaluation evaluateScenario(const RunConfig &config);

} // namespace riasmc::app
