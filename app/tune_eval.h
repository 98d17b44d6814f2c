#pragma once
// One evaluation of a scenario for the tuner: the configuration's controller, its simulated
// plant (the sim backend's device, in process) and its reference run in the control loop on
// the calling thread as fast as possible, with the engine's period, cycles and safety layer
// (app/engine/safety_layer.h: limits, slew rate, watchdog, non-finite state; no operator, so
// no e-stop); only the metrics are kept (no CSV, no samples, no engine thread), so that
// thousands of evaluations run in parallel threads. The metrics are those `run` reports for
// the same configuration, to the last digit (tests/app/tst_tune.cpp).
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
    /// How much the RIASMC's estimate moved (0 for a baseline): the sum over the run of
    /// |θ̂(k) - θ̂(k-1)| (1-norm), and the share of samples the dead zone let update (λ > 0).
    double thetaTravel = 0.0, updateShare = 0.0;
};

/// Runs a simulated-device configuration to its end. Invalid input (a hardware device, no
/// sim backend, a controller that cannot be built) is refused: ConfigError.
Evaluation evaluateScenario(const RunConfig &config);

} // namespace riasmc::app
