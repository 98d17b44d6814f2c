#pragma once
// The recorder: its own thread drains a telemetry ring into the run CSV (csv_format.h) and
// the event log into a sidecar NAME.events.csv; the run's metadata (written once, at open)
// goes to a sidecar NAME.meta.json (NAME: the CSV path without ".csv").
//
// Crash safety: both files are written as NAME.part, handed to the kernel at least every
// 100 ms (so a killed process loses at most that much), fdatasync'ed about once a second
// (so a power cut loses at most about a second; by a sync thread of the recorder's own, so
// that the writing never waits for the disk), and renamed to NAME when the run closes.
// A NAME.part that already exists was left by a run that crashed: it is kept, reported,
// and never overwritten (open() refuses). Nor is anything at NAME (or NAME.events.csv)
// that is not a regular file: a directory, a device node, a FIFO, a socket or a symbolic
// link is refused by open() and never renamed over.
//
// A write that fails (a full disk, an I/O error) ends the recording: the file is cut back
// to its last complete row and kept as NAME.part, later samples are counted as unrecorded,
// and RecorderConfig::onWriteError is called once (the run should end as a fault).
//
// Threading: open()/start()/finish() on the owner thread; the rest is internal.

#include "app/engine/engine.h"
#include "core/csv_format.h"
#include "core/sample.h"
#include "core/spsc_ring.h"

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <sys/types.h>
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
    /// Called once, on the recorder's thread (or in finish()), when a write fails.
    std::function<void(const std::string &message)> onWriteError;
};

/// Why path cannot be an output the tool writes (replaces or renames over), or empty when it
/// can: it exists and is not a regular file (directory, device, FIFO, socket, symbolic link),
/// or its folder does not exist.
std::string outputFileProblem(const std::string &path);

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

    /// Rows handed to the file so far (complete rows only).
    std::uint64_t rows() const { return m_rowsWritten.load(std::memory_order_relaxed); }
    /// Samples that reached the recorder but not the file, because a write failed.
    std::uint64_t unrecorded() const { return m_unrecorded.load(std::memory_order_relaxed); }
    /// True once a write failed (the record stays NAME.part).
    bool failed() const { return m_failed.load(std::memory_order_acquire); }
    std::uint64_t events() const { return m_eventRows.load(std::memory_order_relaxed); }
    std::string partPath() const { return m_config.path + ".part"; }
    std::string eventsPath() const { return eventsPathFor(m_config.path); }
    /// The record's file after finish(): NAME, or NAME.part when it could not be completed.
    std::string keptPath() const { return m_keptPath; }
    /// The event sidecar of a CSV path: NAME.csv -> NAME.events.csv.
    static std::string eventsPathFor(const std::string &csvPath);
    std::string metadataPath() const { return sidecarPath(m_config.path, ".meta.json"); }
    /// The sidecar of a run CSV: csvPath without ".csv" (and ".part") plus suffix
    /// (".events.csv", ".meta.json").
    static std::string sidecarPath(const std::string &csvPath, const std::string &suffix);

    /// An event kind's name in NAME.events.csv ("estop", "param_applied", ...).
    static const char *kindName(EngineEvent::Kind kind);
    /// "*.part" files in a folder (leftovers of crashed runs).
    static std::vector<std::string> findLeftovers(const std::string &directory);
    /// One CSV line per parameter a ParamsApplied / ParamsRefused event changes:
    /// {key, old, new}, from the controller's table (ParamTable::diff).
    static std::vector<std::vector<std::string>> diffParams(const EngineEvent &event);

private:
    void threadMain();
    /// The sync thread: fdatasync when the recorder thread asks (about once a second), so
    /// that the writing never waits for the disk.
    void syncMain();
    void stopSyncThread();
    bool drain();
    void writeOut(bool sync);
    /// Writes size bytes of data (lines complete lines) to fd at the end of what is there; on
    /// failure cuts the file back to its last complete line and records the failure. Returns
    /// the complete lines written.
    std::uint64_t writeLines(int fd, const char *data, std::size_t size, std::uint64_t lines,
                             off_t &offset, const std::string &path);
    void fail(const std::string &message);
    std::string eventLines(const EngineEvent &event) const;

    SpscRing<Sample> &m_samples;
    Engine::EventChannel *m_eventChannel;
    RecorderConfig m_config;
    int m_fd = -1, m_eventsFd = -1;
    bool m_metadataWritten = false;
    /// Rows formatted and not yet written: kBatch bytes and one row more (sized in open()).
    static constexpr std::size_t kBatch = 1u << 20;
    CsvRowWriter m_writer;
    std::unique_ptr<char[]> m_rows;
    std::size_t m_rowsUsed = 0;
    std::string m_eventBuffer;
    std::thread m_thread;
    std::thread m_syncThread;
    std::mutex m_syncMutex; ///< guards the three requests below
    std::condition_variable m_syncWake;
    bool m_syncWanted = false, m_syncEvents = false, m_syncStop = false;
    std::atomic<bool> m_stop{false};
    std::atomic<std::uint64_t> m_rowsWritten{0}, m_unrecorded{0}, m_eventRows{0};
    std::uint64_t m_bufferRows = 0;
    off_t m_offset = 0, m_eventsOffset = 0;
    bool m_eventsFailed = false;
    bool m_eventsUnsynced = true; ///< event lines written since the last fdatasync (the header)
    std::atomic<bool> m_failed{false};
    std::string m_error, m_keptPath;
};

} // namespace riasmc
