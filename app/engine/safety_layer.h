#pragma once
// The safety layer between the controller and the device, once for every run path: the
// engine's control thread (`run`, the GUI) and the tuner's in-process evaluations
// (app/tune_eval.h) use it, so that a candidate's metrics are those `run` reports.
//
// Per cycle, in the loop's order (core/run_loop.h):
//   checkInput   the watchdog: a read with no fresh measurement for watchdogCycles cycles
//                in a row ends the run (fault text; the loop drives the safe output)
//   checkOutput  a non-finite u or controller state (θ, P, Q) ends the run (fault text)
//   filterOutput e-stop gating (the safe output while latched), else a non-finite u becomes
//                the safe output, u is clamped to [outputMin, outputMax], and the slew-rate
//                limit keeps |u(k) - u(k-1)| <= slewRate Ts
//
// Threading: the control thread only; allocates nothing.

#include "core/run_loop.h"
#include "core/sample.h"

namespace riasmc {

struct SafetyConfig
{
    double samplePeriod = 1.0;
    double outputMin = -1e300, outputMax = 1e300; ///< clamp
    double slewRate = 0.0;   ///< max |du/dt| in output units per second (0: off)
    int watchdogCycles = 50; ///< stale reads in a row that end the run (0: off)
    double safeOutput = 0.0;
};

class SafetyLayer
{
public:
    explicit SafetyLayer(const SafetyConfig &config) : m_config(config) {}
    const SafetyConfig &config() const { return m_config; }

    /// After the read of cycle k (status: LoopIo::Status): a fault text, or nullptr.
    const char *checkInput(int status, long k);
    /// After the controller step of cycle k: a fault text if u or the state is non-finite
    /// (flag non_finite set), or nullptr.
    const char *checkOutput(double u, Sample &sample, long k);
    /// The output to write; eStop: the operator's latch for this cycle (safe output, flags
    /// e_stop and safe_output).
    double filterOutput(double u, Sample &sample, bool eStop);

private:
    SafetyConfig m_config;
    int m_stale = 0;
    double m_prev = 0.0;
    bool m_havePrev = false;
    char m_fault[256] = {};
};

/// The safety layer as a run's hooks where no operator is present (no e-stop, no mailbox):
/// the tuner's evaluations.
class SafetyHooks final : public LoopHooks
{
public:
    explicit SafetyHooks(const SafetyConfig &config) : m_layer(config) {}
    void beginCycle(long k, double /*t*/) override { m_k = k; }
    const char *checkInput(int status, Sample & /*sample*/) override
    {
        return m_layer.checkInput(status, m_k);
    }
    const char *checkOutput(double u, Sample &sample) override
    {
        return m_layer.checkOutput(u, sample, m_k);
    }
    double filterOutput(double u, Sample &sample) override
    {
        return m_layer.filterOutput(u, sample, false);
    }

private:
    SafetyLayer m_layer;
    long m_k = 0;
};

} // namespace riasmc
