#pragma once
// One run, set up and owned: the controller, the device (a plugin), the engine with its
// telemetry rings and event log, and the recorder. The CLI runs a session to its end; the
// GUI starts one and drains it on a timer. Both use this class, so a GUI run and a
// headless run are the same run.
//
// Threading: owner thread only (GUI or CLI); the loop runs on the engine's thread.

#include "app/engine/engine.h"
#include "app/engine/recorder.h"
#include "app/engine/udp_stream.h"
#include "app/file_names.h"
#include "app/run_config.h"
#include "core/adaptation_health.h"
#include "core/metrics.h"
#include "core/riasmc_controller.h"
#include "devices/device.h"

#include "core/sma_twin.h"
#include <QDateTime>
#include <QString>
#include <QStringList>

#include <functional>
#include <memory>
#include <optional>

namespace riasmc {
class DeviceIo;
}

namespace riasmc::app {

/// The run's controller; samplePeriod is the loop's (the excitation's schedule is in seconds).
std::unique_ptr<Controller> makeController(const RunConfig &config, double samplePeriod = 0.005);

/// The loop period of a run: scenario.sample_period_s, else the period the device is
/// configured for, else the first it supports. @throws ConfigError for a scenario period the
/// device does not support.
double loopSamplePeriod(const RunConfig &config, const dev::DeviceInfo &info);
/// The engine's configuration of a run, what every run path shares (`run`, the GUI, the
/// tuner's evaluations): the period, the cycles and the safety layer (the device's output
/// range, safety.slew_rate, safety.watchdog_cycles). Pacing and rings are the caller's.
EngineConfig engineConfigFor(const RunConfig &config, const dev::DeviceInfo &info,
                             double samplePeriod, long cycles);

struct SessionOptions
{
    Pacing pacing;
    QString csvPath;          ///< empty: no recording
    bool csvComments = false; ///< metadata as '#' lines before the CSV header too
    QDateTime startUtc;       ///< the run's start time in its metadata (invalid: now)
    QString streamUrl;        ///< udp://HOST:PORT: a live stream of the samples (empty: none)
    double streamRateHz = 50; ///< samples per second of run time in the stream (<= 0: all)
    /// Samples per telemetry ring; 0: sized from the rate (4096 unpaced, where the loop
    /// waits for its consumers; else two seconds of samples at the paced rate, 4096..65536).
    std::size_t ringCapacity = 1u << 16;
    bool extraEventChannel = false; ///< a second event consumer (the GUI's markers)
    /// Unpaced runs: every sample goes to this on the control thread itself (Engine::
    /// setLoopThreadConsumer) instead of through a ring that poll() drains: no hand-off
    /// between threads. poll() then hands nothing. Ignored when paced.
    std::function<void(const Sample &)> loopThreadSink;
    /// For RunController::open(): set loopThreadSink to the controller's own take() (its
    /// statistics are then written by the control thread: read them after the run ends).
    bool samplesOnLoopThread = false;
    /// The adaptation's health beside the loop (core/adaptation_health.h, with the limits of
    /// healthSettingsFor() the run's sample period): its health_* columns follow the device's
    /// in the CSV, the stream and the samples; its warnings are events.
    bool health = false;
    /// The twin beside the loop (core/sma_twin.h): its columns y_twin, residual, twin_alarm
    /// follow the device's in the CSV, the stream and the samples; its alarms are events.
    std::optional<SmaTwinSettings> twin;
};

class RunSession
{
public:
    /// Builds everything; nothing moves yet. Invalid input (no such backend, a setting, the
    /// sample period, the controller, the stream or the record's path) is refused with a
    /// ConfigError (app/config_error.h); a device that fails to configure (a fault) returns
    /// null with the reason in *error.
    static std::unique_ptr<RunSession> create(const RunConfig &config,
                                              const SessionOptions &options, QString *error);
    ~RunSession();

    /// Activates the device and starts the recorder and the control thread.
    bool start(QString *error);
    bool running() const { return m_engine->running(); }
    /// Hands every new sample to the callback (owner thread); returns how many.
    int poll(const std::function<void(const Sample &)> &onSample);
    void requestStop() { m_engine->requestStop(); }
    /// A stop with a reason, logged as an event (e.g. "interrupted by SIGTERM").
    void requestStop(const std::string &reason) { m_engine->requestStop(reason); }
    /// Waits for the loop, drains, drives the device safe and closes it, closes the record.
    /// Returns the outcome; warnings (e.g. a record that could not be renamed) go to *warnings.
    LoopOutcome finish(QStringList *warnings);

    Engine &engine() { return *m_engine; }
    Controller &controller() { return *m_controller; }
    dev::Device &device() { return *m_device; }
    const dev::DeviceInfo &deviceInfo() const { return m_info; }
    const CsvLayout &layout() const { return m_layout; }
    double samplePeriod() const { return m_samplePeriod; }
    long cycles() const { return m_cycles; }
    const RunConfig &config() const { return m_config; }
    /// The GUI's event consumer (SessionOptions::extraEventChannel), else null.
    Engine::EventChannel *extraEvents() { return m_extraEvents; }
    std::uint64_t recordedRows() const { return m_recorder ? m_recorder->rows() : 0; }
    /// Samples lost to a failed write of the record (the run then ends as a fault).
    std::uint64_t unrecordedSamples() const { return m_recorder ? m_recorder->unrecorded() : 0; }
    /// After finish(): the record's file (NAME, or NAME.part when it could not be completed).
    QString recordPath() const
    {
        return m_recorder ? argumentString(QByteArray::fromStdString(m_recorder->keptPath()))
                          : QString(); // its bytes kept (app/file_names.h)
    }
    std::uint64_t droppedSamples() const { return m_collector ? m_collector->drops() : 0; }
    /// The live stream (SessionOptions::streamUrl), else null.
    const SampleStream *stream() const { return m_stream.get(); }
    /// The health monitor (SessionOptions::health), else null. Read its summary after the run.
    const AdaptationHealth *health() const { return m_health.get(); }

private:
    RunSession() = default;
    RunConfig m_config;
    std::unique_ptr<Controller> m_controller;
    std::unique_ptr<dev::Device> m_device;
    dev::DeviceInfo m_info;
    std::unique_ptr<DeviceIo> m_io;
    std::unique_ptr<Reference> m_reference;
    std::unique_ptr<SampleSink> m_loopThreadSink; ///< outlives the engine's thread
    std::unique_ptr<Engine> m_engine;
    std::unique_ptr<Recorder> m_recorder;
    std::unique_ptr<SampleStream> m_stream;
    std::unique_ptr<AdaptationHealth> m_health;
    std::unique_ptr<SmaTwin> m_twin;
    SpscRing<Sample> *m_collector = nullptr; ///< null when the samples go to loopThreadSink
    Engine::EventChannel *m_extraEvents = nullptr;
    CsvLayout m_layout;
    double m_samplePeriod = 1.0;
    long m_cycles = 0;
    bool m_started = false, m_finished = false;
};

} // namespace riasmc::app
