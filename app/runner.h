#pragma once
// The headless runner: builds the controller, the device (a plugin: the simulated plant or
// hardware) and the reference of a RunConfig, runs them in the control engine with the
// recorder, and streams the samples into the online metrics and (if asked) a bounded
// min/max plot history: a run's memory does not depend on its length (the CSV on disk
// holds every row). Collecting every sample is opt-in, for short runs that need them.
//
// Threading: CLI / GUI thread; the loop runs on the engine's control thread.

#include "app/engine/engine.h"
#include "app/run_config.h"
#include "core/adaptation_health.h"
#include "core/controller.h"
#include "core/csv_format.h"
#include "core/metrics.h"
#include "core/minmax_history.h"
#include "core/run_loop.h"
#include "core/sma_twin.h"
#include "devices/plugin_loader.h"

#include <QDateTime>
#include <QJsonObject>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace riasmc::app {

/// The process-wide plugin registry, scanned on first use.
dev::PluginRegistry &pluginRegistry();

/// Configures the backend with the run's device.* settings and, when it simulates a plant
/// (DeviceInfo::simulatesPlant), with the run's typed plant (RunConfig::plant): no text
/// crosses the plugin seam.
dev::Result configureDevice(dev::Device &device, const RunConfig &config);

struct RunOptions
{
    Pacing pacing;
    QString csvPath;            ///< empty: no recording
    bool csvComments = false;   ///< metadata as '#' lines before the CSV header too
    QDateTime startUtc;         ///< the run's start time in its metadata (invalid: now)
    QString streamUrl;          ///< udp://HOST:PORT live stream (empty: none)
    double streamRateHz = 50.0; ///< stream rate in samples per second of run time
    bool collect = true; ///< keep every sample in RunResult::samples (memory grows with the run)
    bool plot = false;   ///< fill RunResult::plot (bounded: about 1.2 MB for any length)
    std::atomic<bool> *stop = nullptr; ///< set from outside (e.g. SIGINT) to end the run
    /// With stop: why the run was stopped, logged as an event ("interrupted by SIGTERM").
    std::function<std::string()> stopReason;
    /// The adaptation's health beside the run (SessionOptions::health, `run --health`).
    bool health = false;
    std::optional<SmaTwinSettings> twin; ///< a twin beside the run (SessionOptions::twin)
};

struct RunResult
{
    enum class Status
    {
        Ok,
        Fault
    };
    Status status = Status::Ok;
    QString message;             ///< what went wrong (Fault: exit 3)
    std::vector<Sample> samples; ///< every sample, only with RunOptions::collect
    SampleHistory plot{1024};    ///< min/max envelope of the run (about the plot's pixel width)
    long cycles = 0;             ///< samples received from the loop
    Metrics metrics;
    LoopOutcome outcome;
    CsvLayout layout;
    double samplePeriod = 1.0;
    QString yUnit, uUnit, timeUnit;
    LatencySummary latency;
    QString realtimeStatus;
    std::uint64_t droppedSamples = 0;
    std::uint64_t recordedRows = 0;
    std::uint64_t streamSent = 0, streamDropped = 0; ///< the live stream's datagrams
    std::uint64_t unrecordedSamples = 0;             ///< lost to a failed write of the record
    QString recordPath; ///< the record kept: csvPath, or csvPath.part if it could not be completed
    QStringList warnings;
    dev::DeviceStats deviceStats;        ///< the backend's frame counters at the end of the run
    QString deviceNotice;                ///< the last fault the backend recovered from, if any
    QString plantNote;                   ///< plantNotUsedNote() of the run's device
    std::optional<HealthSummary> health; ///< with RunOptions::health
    long twinAlarms = 0;                 ///< with a twin: the times its monitor raised the alarm
    double twinFirstAlarm = -1.0;        ///< s, the first (or -1)
};

/// Number of loop cycles: scenario.steps + 1 (k = 0..steps), or duration / Ts + 1.
long cycleCount(const RunConfig &config, double samplePeriod);

/// Runs the configuration to its end. Invalid input (the device's settings, the sample
/// period, the controller, the output paths) is refused before anything runs: ConfigError.
RunResult executeRun(const RunConfig &config, const RunOptions &options);

/// "samples" for the paper's Section V plant at its unit sample period, else "s".
QString timeUnitFor(const RunConfig &config, double samplePeriod);

/// What identifies a run in the metrics JSON and the CSV sidecar: program, version,
/// preset, controller, overrides (as given, and their values), plant_seed, start_time.
QJsonObject runIdentity(const RunConfig &config, const QDateTime &startUtc);

/// The run's sidecar NAME.meta.json: runIdentity, every parameter, sample period and time
/// unit, the device, the columns with their units (docs/csv-format.md).
/// With a device that does not simulate a plant (hardware: serial, EtherCAT), what the run
/// makes of the preset's plant section: not used, and what it keeps; empty when the device
/// simulates the plant or the preset has no plant section. Said in the metadata, the
/// metrics, the run's event log and on the terminal (issue 24 item 26).
QString plantNotUsedNote(const RunConfig &config, const dev::DeviceInfo &device);

QJsonObject runMetadata(const RunConfig &config, const QDateTime &startUtc,
                        const dev::DeviceInfo *device, const CsvLayout *layout,
                        double samplePeriod);

/// The same as '#' lines (--csv-comments): tool version, date, preset, every parameter,
/// the device, the units.
QStringList csvMetadata(const QJsonObject &metadata);

/// The metrics; with a configuration, its runIdentity keys too (so a folder of results
/// joins on columns).
QJsonObject metricsJson(const Metrics &metrics, const RunConfig *config = nullptr,
                        const QDateTime &startUtc = QDateTime());
/// A device's counters for the metrics file ("device": frames, stale cycles, skipped
/// samples, the measured clock ratio when the device has a clock).
QJsonObject deviceStatsJson(const dev::DeviceStats &stats);
/// The "health" object of the metrics file (run --health).
QJsonObject healthSummaryJson(const HealthSummary &health);
/// The one-line summary of the adaptation's health.
QString healthSummaryText(const HealthSummary &health);

} // namespace riasmc::app
