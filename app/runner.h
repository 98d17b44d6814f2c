#pragma once
// The headless runner: builds the controller, the device (a plugin: the simulated plant or
// hardware) and the reference of a RunConfig, runs them in the control engine with the
// recorder, and streams the samples into the online metrics and (if asked) a bounded
// min/max plot history: a run's memory does not depend on its length (the CSV on disk
// holds every row). Collecting every sample is opt-in, for short runs that need them.
//
// Threading: CLI / GUI thread; the loop runs on the engine's control thread.

#include "app/run_config.h"
#include "core/controller.h"
#include "core/csv_format.h"
#include "core/engine.h"
#include "core/metrics.h"
#include "core/minmax_history.h"
#include "core/run_loop.h"
#include "devices/plugin_loader.h"

#include <QJsonObject>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

namespace riasmc::app {

/// The process-wide plugin registry, scanned on first use.
dev::PluginRegistry &pluginRegistry();

/// Settings for the backend: device.* keys, and for "sim" the plant section as plant_json.
dev::Settings deviceSettings(const RunConfig &config);

struct RunOptions
{
    Pacing pacing;
    QString csvPath;                   ///< empty: no recording
    bool collect = true; ///< keep every sample in RunResult::samples (memory grows with the run)
    bool plot = false;   ///< fill RunResult::plot (bounded: about 1.2 MB for any length)
    std::atomic<bool> *stop = nullptr; ///< set from outside (e.g. SIGINT) to end the run
    /// With stop: why the run was stopped, logged as an event ("interrupted by SIGTERM").
    std::function<std::string()> stopReason;
};

struct RunResult
{
    enum class Status
    {
        Ok,
        Invalid,
        Fault
    };
    Status status = Status::Ok;
    QString message; ///< what went wrong (Invalid: exit 2, Fault: exit 3)
    std::vector<Sample> samples; ///< every sample, only with RunOptions::collect
    SampleHistory plot{1024};    ///< min/max envelope of the run (about the plot's pixel width)
    long cycles = 0;             ///< samples received from the loop
    Metrics metrics;
    LoopOutcome outcome;
    CsvLayout layout;
    double samplePeriod = 1.0;
    QString outputUnit, inputUnit, timeUnit;
    LatencySummary latency;
    QString realtimeStatus;
    std::uint64_t droppedSamples = 0;
    std::uint64_t recordedRows = 0;
    std::uint64_t unrecordedSamples = 0; ///< lost to a failed write of the record
    QString recordPath; ///< the record kept: csvPath, or csvPath.part if it could not be completed
    QStringList warnings;
    dev::DeviceStats deviceStats; ///< the backend's frame counters at the end of the run
    QString deviceNotice;         ///< the last fault the backend recovered from, if any
};

/// Number of loop cycles: scenario.steps + 1 (k = 0..steps), or duration / Ts + 1.
long cycleCount(const RunConfig &config, double samplePeriod);

RunResult executeRun(const RunConfig &config, const RunOptions &options);

/// '#' metadata lines: tool version, date, preset, every parameter, the device.
QStringList csvMetadata(const RunConfig &config, const dev::DeviceInfo *device = nullptr);
QJsonObject metricsJson(const Metrics &metrics);

} // namespace riasmc::app
