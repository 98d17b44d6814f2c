#include "app/engine/recorder.h"

#include "core/param_table.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace riasmc {

namespace {

/// Writes all of data; on failure *done says how much of it reached the file.
bool writeAll(int fd, const char *data, size_t size, std::string *error, size_t *doneOut = nullptr)
{
    size_t done = 0;
    bool ok = true;
    while (done < size) {
        const ssize_t n = ::write(fd, data + done, size - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            if (error)
                *error = std::strerror(errno);
            ok = false;
            break;
        }
        if (n == 0) { // no progress and no error: treat as a full device
            if (error)
                *error = std::strerror(ENOSPC);
            ok = false;
            break;
        }
        done += static_cast<size_t>(n);
    }
    if (doneOut)
        *doneOut = done;
    return ok;
}

bool writeAll(int fd, const std::string &data, std::string *error)
{
    return writeAll(fd, data.data(), data.size(), error);
}

const char *fileKind(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISLNK(mode))
        return "a symbolic link";
    if (S_ISFIFO(mode))
        return "a FIFO (named pipe)";
    if (S_ISSOCK(mode))
        return "a socket";
    if (S_ISCHR(mode) || S_ISBLK(mode))
        return "a device node";
    return "not a regular file";
}

int createExclusive(const std::string &path, std::string *error)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && error) {
        if (errno == EEXIST)
            *error = path +
                     " exists: it was left by a run that did not finish (a crash?). It is kept; "
                     "move or remove it, or record under another name";
        else
            *error = "cannot create " + path + ": " + std::strerror(errno);
    }
    return fd;
}

} // namespace

const char *Recorder::kindName(EngineEvent::Kind kind)
{
    switch (kind) {
    case EngineEvent::Kind::ParamsApplied:
        return "param_applied";
    case EngineEvent::Kind::ParamsRefused:
        return "param_refused";
    case EngineEvent::Kind::EStop:
        return "estop";
    case EngineEvent::Kind::EStopReset:
        return "estop_reset";
    case EngineEvent::Kind::Resumed:
        return "resumed";
    case EngineEvent::Kind::RunEnd:
        return "run_end";
    case EngineEvent::Kind::EstimatorReset:
        return "estimator_reset";
    case EngineEvent::Kind::Fault:
        return "fault";
    case EngineEvent::Kind::Info:
        return "info";
    }
    return "?";
}

std::string outputFileProblem(const std::string &path)
{
    struct stat st
    {
    };
    if (::lstat(path.c_str(), &st) == 0) {
        if (S_ISREG(st.st_mode))
            return {};
        return path + " is " + fileKind(st.st_mode) +
               ": the tool writes regular files only and never replaces anything else; give "
               "the name of a new or regular file";
    }
    if (errno != ENOENT)
        return path + ": " + std::strerror(errno);
    const std::string::size_type slash = path.rfind('/');
    const std::string folder = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        return path + ": the folder " + folder + " does not exist";
    return {};
}

Recorder::Recorder(SpscRing<Sample> &samples, Engine::EventChannel *events, RecorderConfig config)
    : m_samples(samples), m_eventChannel(events), m_config(std::move(config)),
      m_writer(m_config.layout)
{
}

Recorder::~Recorder()
{
    m_stop.store(true);
    if (m_thread.joinable())
        m_thread.join();
    stopSyncThread();
    if (m_fd >= 0)
        ::close(m_fd);
    if (m_eventsFd >= 0)
        ::close(m_eventsFd);
}

std::string Recorder::sidecarPath(const std::string &csvPath, const std::string &suffix)
{
    std::string base = csvPath;
    auto chop = [&base](const char *ending) {
        const size_t n = std::strlen(ending);
        if (base.size() > n && base.compare(base.size() - n, n, ending) == 0)
            base.resize(base.size() - n);
    };
    chop(".part");
    chop(".csv");
    return base + suffix;
}

std::string Recorder::eventsPathFor(const std::string &csvPath)
{
    return sidecarPath(csvPath, ".events.csv");
}

bool Recorder::open(std::string *error)
{
    const bool sidecar = m_eventChannel && m_config.eventsSidecar;
    const bool meta = !m_config.metadataJson.empty();
    for (const std::string &path : {m_config.path, sidecar ? eventsPath() : m_config.path,
                                    meta ? metadataPath() : m_config.path}) {
        const std::string problem = outputFileProblem(path);
        if (!problem.empty()) {
            if (error)
                *error = problem;
            return false;
        }
    }
    m_fd = createExclusive(partPath(), error);
    if (m_fd < 0)
        return false;
    std::string header;
    for (const std::string &line : m_config.headerLines)
        header += "# " + line + "\n";
    header += csvHeader(m_config.layout);
    std::string why;
    if (!writeAll(m_fd, header, &why)) {
        if (error)
            *error = "cannot write " + partPath() + ": " + why;
        ::close(m_fd);
        m_fd = -1;
        ::unlink(partPath().c_str());
        return false;
    }
    m_offset = static_cast<off_t>(header.size());
    if (m_eventChannel && m_config.eventsSidecar) {
        m_eventsFd = createExclusive(eventsPath() + ".part", error);
        if (m_eventsFd < 0) {
            ::close(m_fd);
            m_fd = -1;
            ::unlink(partPath().c_str());
            return false;
        }
        const std::string eventsHeader = "t,k,kind,key,old,new,message\n";
        if (!writeAll(m_eventsFd, eventsHeader, &why)) {
            if (error)
                *error = "cannot write " + eventsPath() + ".part: " + why;
            for (int *fd : {&m_fd, &m_eventsFd}) {
                ::close(*fd);
                *fd = -1;
            }
            ::unlink(partPath().c_str());
            ::unlink((eventsPath() + ".part").c_str());
            return false;
        }
        m_eventsOffset = static_cast<off_t>(eventsHeader.size());
    }
    if (!m_config.metadataJson.empty()) {
        // Complete at once; NAME.meta.json.part until the run closes, like the CSV.
        const int fd = createExclusive(metadataPath() + ".part", error);
        const bool ok = fd >= 0 && writeAll(fd, m_config.metadataJson, &why);
        if (fd >= 0)
            ::close(fd);
        if (!ok) { // nothing of this run is left behind
            if (fd >= 0 && error)
                *error = "cannot write " + metadataPath() + ".part: " + why;
            for (int *open : {&m_fd, &m_eventsFd})
                if (*open >= 0) {
                    ::close(*open);
                    *open = -1;
                }
            ::unlink(partPath().c_str());
            if (sidecar)
                ::unlink((eventsPath() + ".part").c_str());
            if (fd >= 0)
                ::unlink((metadataPath() + ".part").c_str());
            return false;
        }
        m_metadataWritten = true;
    }
    m_rows = std::make_unique<char[]>(kBatch + m_writer.maxRowLength()); // no growth later
    return true;
}

void Recorder::start()
{
    m_syncThread = std::thread([this] { syncMain(); });
    m_thread = std::thread([this] { threadMain(); });
}

void Recorder::syncMain()
{
    for (;;) {
        bool events = false;
        {
            std::unique_lock<std::mutex> lock(m_syncMutex);
            m_syncWake.wait(lock, [this] { return m_syncWanted || m_syncStop; });
            if (!m_syncWanted)
                return; // stopped, nothing asked
            m_syncWanted = false;
            events = m_syncEvents;
            m_syncEvents = false;
        }
        if (m_fd >= 0 && !m_failed.load(std::memory_order_relaxed) && ::fdatasync(m_fd) != 0)
            fail("cannot write the record " + partPath() + ": " + std::strerror(errno));
        if (events && m_eventsFd >= 0)
            ::fdatasync(m_eventsFd);
    }
}

void Recorder::stopSyncThread()
{
    if (!m_syncThread.joinable())
        return;
    {
        std::lock_guard<std::mutex> lock(m_syncMutex);
        m_syncStop = true;
    }
    m_syncWake.notify_one();
    m_syncThread.join();
}

std::vector<std::vector<std::string>> Recorder::diffParams(const EngineEvent &event)
{
    if (!event.table)
        return {};
    return event.table->diff(event.before, event.after);
}

std::string Recorder::eventLines(const EngineEvent &ev) const
{
    std::string prefix;
    appendNumber(prefix, ev.t);
    prefix += "," + std::to_string(ev.k) + "," + kindName(ev.kind) + ",";
    std::string lines;
    if (ev.kind == EngineEvent::Kind::ParamsApplied ||
        ev.kind == EngineEvent::Kind::ParamsRefused) {
        const auto changes = diffParams(ev);
        for (const auto &c : changes)
            lines += prefix + c[0] + "," + csvField(c[1]) + "," + csvField(c[2]) + "," +
                     csvField(ev.text) + "\n";
        if (changes.empty())
            lines += prefix + ",,," + csvField(ev.text[0] ? ev.text : "no change") + "\n";
    } else {
        lines += prefix + ",,," + csvField(ev.text) + "\n";
    }
    return lines;
}

bool Recorder::drain()
{
    bool any = false;
    // Bounded: in an unpaced run the ring never empties, and the buffer must still go out
    // to the file (every 1 MB), not grow with the run. The rows are formatted from the ring's
    // slots in place, a batch at a time (no copy of each sample, one release per batch).
    const bool failed = m_failed.load(std::memory_order_relaxed);
    char *const rows = m_rows.get();
    const std::size_t rowMax = m_writer.maxRowLength();
    if (failed || !rows) { // once: the producer may go on filling the ring
        const std::size_t taken = m_samples.consume([](const Sample &) {});
        m_unrecorded.fetch_add(taken, std::memory_order_relaxed);
        any = taken > 0;
    }
    while (!failed && rows && m_rowsUsed < kBatch) {
        // Rows that surely fit before the batch is full (at least one: the buffer has room
        // for one row beyond kBatch).
        const std::size_t room = (kBatch - m_rowsUsed) / rowMax + 1;
        char *p = rows + m_rowsUsed;
        const std::size_t taken =
            m_samples.consume([&](const Sample &s) { p = m_writer.write(p, s); }, room);
        if (taken == 0)
            break;
        m_rowsUsed = static_cast<std::size_t>(p - rows);
        m_bufferRows += taken;
        any = true;
    }
    if (m_eventChannel) {
        EngineEvent ev;
        while (m_eventChannel->pop(ev)) {
            if (!m_eventsFailed)
                m_eventBuffer += eventLines(ev);
            any = true;
        }
    }
    return any;
}

void Recorder::fail(const std::string &message)
{
    if (m_failed.exchange(true, std::memory_order_acq_rel))
        return;
    m_error = message;
    if (m_config.onWriteError)
        m_config.onWriteError(message);
}

std::uint64_t Recorder::writeLines(int fd, const char *data, std::size_t size, std::uint64_t lines,
                                   off_t &offset, const std::string &path)
{
    std::string why;
    size_t done = 0;
    if (writeAll(fd, data, size, &why, &done)) {
        offset += static_cast<off_t>(size);
        return lines; // all of them: no need to count
    }
    // Keep complete lines only: cut what reached the file back to its last newline.
    size_t keep = done;
    while (keep > 0 && data[keep - 1] != '\n')
        --keep;
    offset += static_cast<off_t>(keep);
    if (::ftruncate(fd, offset) != 0)
        why +=
            std::string("; cutting it back to complete rows failed too: ") + std::strerror(errno);
    ::lseek(fd, offset, SEEK_SET);
    const auto kept = static_cast<std::uint64_t>(std::count(data, data + keep, '\n'));
    fail("cannot write the record " + path + ": " + why);
    return kept;
}

void Recorder::writeOut(bool sync)
{
    if (m_fd >= 0 && m_rowsUsed > 0 && !m_failed.load(std::memory_order_relaxed)) {
        const std::uint64_t lines =
            writeLines(m_fd, m_rows.get(), m_rowsUsed, m_bufferRows, m_offset, partPath());
        m_rowsWritten.fetch_add(lines, std::memory_order_relaxed);
        if (lines < m_bufferRows)
            m_unrecorded.fetch_add(m_bufferRows - lines, std::memory_order_relaxed);
    }
    m_rowsUsed = 0;
    m_bufferRows = 0;
    if (m_eventsFd >= 0 && !m_eventBuffer.empty() && !m_eventsFailed) {
        const bool before = m_failed.load(std::memory_order_relaxed);
        const auto eventLines = static_cast<std::uint64_t>(
            std::count(m_eventBuffer.begin(), m_eventBuffer.end(), '\n'));
        const std::uint64_t lines =
            writeLines(m_eventsFd, m_eventBuffer.data(), m_eventBuffer.size(), eventLines,
                       m_eventsOffset, eventsPath() + ".part");
        m_eventRows.fetch_add(lines, std::memory_order_relaxed);
        m_eventsUnsynced = true;
        // The sample file may have failed already: the event log still takes the fault event
        // while it can; it stops at its own first failure.
        if (!before && m_failed.load(std::memory_order_relaxed))
            m_eventsFailed = true;
        else if (lines != eventLines)
            m_eventsFailed = true;
    }
    m_eventBuffer.clear();
    if (sync && m_syncThread.joinable()) { // the sync thread waits for the disk, not this one
        {
            std::lock_guard<std::mutex> lock(m_syncMutex);
            m_syncWanted = true;
            m_syncEvents = m_syncEvents || m_eventsUnsynced;
        }
        m_syncWake.notify_one();
        m_eventsUnsynced = false;
    } else if (sync) {
        if (m_fd >= 0 && !m_failed.load(std::memory_order_relaxed) && ::fdatasync(m_fd) != 0)
            fail("cannot write the record " + partPath() + ": " + std::strerror(errno));
        if (m_eventsFd >= 0 && m_eventsUnsynced) // nothing new: no need to wait for the disk
            ::fdatasync(m_eventsFd);
        m_eventsUnsynced = false;
    }
}

void Recorder::threadMain()
{
    using clock = std::chrono::steady_clock;
    auto lastFlush = clock::now(), lastSync = clock::now();
    const auto flushEvery = std::chrono::duration<double>(m_config.flushIntervalS);
    const auto syncEvery = std::chrono::duration<double>(m_config.syncIntervalS);
    while (!m_stop.load(std::memory_order_acquire)) {
        const bool busy = drain(); // then more may be waiting: no pause
        const auto now = clock::now();
        const bool sync = now - lastSync >= syncEvery;
        if (now - lastFlush >= flushEvery || m_rowsUsed >= kBatch || sync) {
            writeOut(sync);
            lastFlush = now;
            if (sync)
                lastSync = now;
        }
        if (!busy)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

bool Recorder::finish(std::string *error)
{
    m_stop.store(true, std::memory_order_release);
    if (m_thread.joinable())
        m_thread.join();
    stopSyncThread(); // after its last request: the final sync below is done here
    while (drain())
        writeOut(false);
    writeOut(true);
    bool ok = true;
    std::string message;
    auto closeAndRename = [&](int &fd, const std::string &part, const std::string &final,
                              bool keepPart) -> std::string {
        if (fd < 0)
            return final;
        ::fsync(fd);
        ::close(fd);
        fd = -1;
        if (keepPart)
            return part;
        // Never rename over something that became a non-regular file during the run.
        std::string problem = outputFileProblem(final);
        if (problem.empty() && ::rename(part.c_str(), final.c_str()) != 0)
            problem = "cannot rename " + part + " to " + final + ": " + std::strerror(errno);
        if (problem.empty())
            return final;
        ok = false;
        message += (message.empty() ? "" : "; ") + problem + "; the record is kept as " + part;
        return part;
    };
    const bool failed = m_failed.load(std::memory_order_acquire);
    m_keptPath = closeAndRename(m_fd, partPath(), m_config.path, failed);
    closeAndRename(m_eventsFd, eventsPath() + ".part", eventsPath(), failed);
    if (m_metadataWritten) {
        int fd = ::open((metadataPath() + ".part").c_str(), O_RDONLY | O_CLOEXEC);
        closeAndRename(fd, metadataPath() + ".part", metadataPath(), failed);
        m_metadataWritten = false;
    }
    if (failed) {
        ok = false;
        message = m_error + "; the record is kept as " + partPath() + " with its " +
                  std::to_string(rows()) + " complete rows; " + std::to_string(unrecorded()) +
                  " samples were not recorded" + (message.empty() ? "" : "; " + message);
    }
    if (!ok && error)
        *error = message;
    return ok;
}

std::vector<std::string> Recorder::findLeftovers(const std::string &directory)
{
    std::vector<std::string> found;
    DIR *dir = ::opendir(directory.c_str());
    if (!dir)
        return found;
    while (dirent *entry = ::readdir(dir)) {
        const std::string name = entry->d_name;
        if (name.size() > 5 && name.compare(name.size() - 5, 5, ".part") == 0)
            found.push_back(directory + "/" + name);
    }
    ::closedir(dir);
    return found;
}

} // namespace riasmc
