#pragma once
// The recorder: its own thread drains a telemetry ring into the run CSV (csv_format.h) and
// the event log into a sidecar NAME.events.csv; the run's metadata (written once, at open)
// goes to a sidecar NAME.meta.json (NAME: the CSV path without ".csv").
//
// Crash safety: both files are written as NAME.part, handed to the kernel at least every
// 100 ms (so a killed process loses at most that much), fdatasync'ed about once a second
// (so a power cut loses at most about a second), and renamed to NAME when the run closes.
// A NAME.part that already exists was left by a run that crashed: it is kept, reported,
// and never overwritten (open() refuses).
//
// Threading: open()/start()/finish() on the owner thread; the rest is internal.

#include "core/csv_format.h"
#include "core/engine.h"
#include "core/sample.h"
#include "core/spsc_ring.h"

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace riasmc {

struct RecorderConfig
{
    std::string path;                     ///< final CSV path
    std::vector<std::string> headerLines; ///< metadata, written as "# line" before the header
    std::string metadataJson;             ///< NAME.meta.json (empty: no metadata sidecar)
    CsvLayout layout;
    bool eventsSidecar = true; ///< NAME.events.csv (when events are given)
    double flushIntervalS = 0.1;
    double syncIntervalS = 1.0;
};

class Recorder
{
public:
    /// events may be null (no sidecar).
    Recorder(SpscRing<Sample> &samples, Engine::EventChannel *events, RecorderConfig config);
    ~Recorder();
    Recorder(const Recorder &) = delete;
    Recorder &operator=(const Recorder &) = delete;

    /// Creates NAME.part (and the events .part) and writes the header; false with a message
    /// when a leftover .part exists or the file cannot be created.
    bool open(std::string *error);
    void start();
    /// Drains what is left, syncs, closes and renames. Call after the engine stopped.
    bool finish(std::string *error);

    std::uint64_t rows() const { return m_rows.load(std::memory_order_relaxed); }
    std::uint64_t events() const { return m_eventRows.load(std::memory_order_relaxed); }
    std::string partPath() const { return m_config.path + ".part"; }
    std::string eventsPath() const;
    std::string metadataPath() const;

    /// The sidecar of a run CSV: csvPath without ".csv" (and ".part") plus suffix
    /// (".events.csv", ".meta.json").
    static std::string sidecarPath(const std::string &csvPath, const std::string &suffix);

    /// "*.part" files in a folder (leftovers of crashed runs).
    static std::vector<std::string> findLeftovers(const std::string &directory);
    /// One CSV line per changed parameter between two sets: {key, old, new}.
    static std::vector<std::vector<std::string>> diffParams(const RiasmcParams &before,
                                                            const RiasmcParams &after);

private:
    void threadMain();
    bool drain();
    void writeOut(bool sync);
    std::string eventLines(const EngineEvent &event) const;

    SpscRing<Sample> &m_samples;
    Engine::EventChannel *m_eventChannel;
    RecorderConfig m_config;
    int m_fd = -1, m_eventsFd = -1;
    bool m_metadataWritten = false;
    std::string m_buffer, m_eventBuffer;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<std::uint64_t> m_rows{0}, m_eventRows{0};
    std::string m_error;
};

} // namespace riasmc
