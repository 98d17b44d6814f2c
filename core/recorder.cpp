#include "core/recorder.h"

#include "core/params.h"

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

bool writeAll(int fd, const std::string &data, std::string *error)
{
    size_t done = 0;
    while (done < data.size()) {
        const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            if (error)
                *error = std::strerror(errno);
            return false;
        }
        done += static_cast<size_t>(n);
    }
    return true;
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

std::string csvQuote(const std::string &text)
{
    if (text.find_first_of(",\"\n") == std::string::npos)
        return text;
    std::string q = "\"";
    for (char c : text) {
        if (c == '"')
            q += '"';
        q += c == '\n' ? ' ' : c;
    }
    return q + "\"";
}

const char *kindName(EngineEvent::Kind kind)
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
    case EngineEvent::Kind::EstimatorReset:
        return "estimator_reset";
    case EngineEvent::Kind::Fault:
        return "fault";
    case EngineEvent::Kind::Info:
        return "info";
    }
    return "?";
}

} // namespace

Recorder::Recorder(SpscRing<Sample> &samples, Engine::EventChannel *events, RecorderConfig config)
    : m_samples(samples), m_eventChannel(events), m_config(std::move(config))
{
}

Recorder::~Recorder()
{
    m_stop.store(true);
    if (m_thread.joinable())
        m_thread.join();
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

std::string Recorder::eventsPath() const
{
    return sidecarPath(m_config.path, ".events.csv");
}

std::string Recorder::metadataPath() const
{
    return sidecarPath(m_config.path, ".meta.json");
}

bool Recorder::open(std::string *error)
{
    m_fd = createExclusive(partPath(), error);
    if (m_fd < 0)
        return false;
    std::string header;
    for (const std::string &line : m_config.headerLines)
        header += "# " + line + "\n";
    header += csvHeader(m_config.layout);
    if (!writeAll(m_fd, header, error))
        return false;
    if (m_eventChannel && m_config.eventsSidecar) {
        m_eventsFd = createExclusive(eventsPath() + ".part", error);
        if (m_eventsFd < 0) {
            ::close(m_fd);
            m_fd = -1;
            ::unlink(partPath().c_str());
            return false;
        }
        if (!writeAll(m_eventsFd, "t,k,kind,key,old,new,message\n", error))
            return false;
    }
    if (!m_config.metadataJson.empty()) {
        // Complete at once; NAME.meta.json.part until the run closes, like the CSV.
        const int fd = createExclusive(metadataPath() + ".part", error);
        if (fd < 0) { // nothing of this run is left behind
            ::close(m_fd);
            m_fd = -1;
            ::unlink(partPath().c_str());
            if (m_eventsFd >= 0) {
                ::close(m_eventsFd);
                m_eventsFd = -1;
                ::unlink((eventsPath() + ".part").c_str());
            }
            return false;
        }
        const bool ok = writeAll(fd, m_config.metadataJson, error);
        ::close(fd);
        if (!ok)
            return false;
        m_metadataWritten = true;
    }
    m_buffer.reserve(1 << 20);
    return true;
}

void Recorder::start()
{
    m_thread = std::thread([this] { threadMain(); });
}

std::vector<std::vector<std::string>> Recorder::diffParams(const RiasmcParams &a,
                                                           const RiasmcParams &b)
{
    std::vector<std::vector<std::string>> out;
    auto num = [&](const char *key, double x, double y) {
        if (x != y && !(std::isnan(x) && std::isnan(y)))
            out.push_back({key, formatNumber(x), formatNumber(y)});
    };
    auto poly = [&](const char *key, const Poly &x, const Poly &y) {
        if (x.size() != y.size() || Poly::maxAbsDifference(x, y) != 0.0)
            out.push_back({key, formatPoly(x), formatPoly(y)});
    };
    num("controller.na", a.na, b.na);
    num("controller.nb", a.nb, b.nb);
    num("controller.epsilon", a.epsilon, b.epsilon);
    num("controller.chi_bar", a.chiBar, b.chiBar);
    poly("controller.gamma", a.gamma, b.gamma);
    poly("controller.theta0", a.theta0, b.theta0);
    num("controller.sigma0", a.sigma0, b.sigma0);
    num("controller.r0", a.r0, b.r0);
    if (a.fixedWeights != b.fixedWeights)
        out.push_back({"controller.type", a.fixedWeights ? "riasmc-fixed" : "riasmc",
                       b.fixedWeights ? "riasmc-fixed" : "riasmc"});
    poly("controller.p_fixed", a.pFixed, b.pFixed);
    poly("controller.q_fixed", a.qFixed, b.qFixed);
    num("controller.u_min", a.uMin, b.uMin);
    num("controller.u_max", a.uMax, b.uMax);
    return out;
}

std::string Recorder::eventLines(const EngineEvent &ev) const
{
    std::string prefix;
    appendNumber(prefix, ev.t);
    prefix += "," + std::to_string(ev.k) + "," + kindName(ev.kind) + ",";
    std::string lines;
    if (ev.kind == EngineEvent::Kind::ParamsApplied ||
        ev.kind == EngineEvent::Kind::ParamsRefused) {
        const auto changes = diffParams(ev.before, ev.after);
        for (const auto &c : changes)
            lines += prefix + c[0] + "," + csvQuote(c[1]) + "," + csvQuote(c[2]) + "," +
                     csvQuote(ev.text) + "\n";
        if (changes.empty())
            lines += prefix + ",,," + csvQuote(ev.text[0] ? ev.text : "no change") + "\n";
    } else {
        lines += prefix + ",,," + csvQuote(ev.text) + "\n";
    }
    return lines;
}

bool Recorder::drain()
{
    bool any = false;
    Sample s;
    while (m_samples.pop(s)) {
        appendCsvRow(m_buffer, s, m_config.layout);
        m_rows.fetch_add(1, std::memory_order_relaxed);
        any = true;
    }
    if (m_eventChannel) {
        EngineEvent ev;
        while (m_eventChannel->pop(ev)) {
            m_eventBuffer += eventLines(ev);
            m_eventRows.fetch_add(1, std::memory_order_relaxed);
            any = true;
        }
    }
    return any;
}

void Recorder::writeOut(bool sync)
{
    if (m_fd >= 0 && !m_buffer.empty()) {
        if (!writeAll(m_fd, m_buffer, &m_error) && m_error.empty())
            m_error = "write failed";
        m_buffer.clear();
    }
    if (m_eventsFd >= 0 && !m_eventBuffer.empty()) {
        writeAll(m_eventsFd, m_eventBuffer, &m_error);
        m_eventBuffer.clear();
    }
    if (sync) {
        if (m_fd >= 0)
            ::fdatasync(m_fd);
        if (m_eventsFd >= 0)
            ::fdatasync(m_eventsFd);
    }
}

void Recorder::threadMain()
{
    using clock = std::chrono::steady_clock;
    auto lastFlush = clock::now(), lastSync = clock::now();
    const auto flushEvery = std::chrono::duration<double>(m_config.flushIntervalS);
    const auto syncEvery = std::chrono::duration<double>(m_config.syncIntervalS);
    while (!m_stop.load(std::memory_order_acquire)) {
        drain();
        const auto now = clock::now();
        const bool sync = now - lastSync >= syncEvery;
        if (now - lastFlush >= flushEvery || m_buffer.size() > (1u << 20) || sync) {
            writeOut(sync);
            lastFlush = now;
            if (sync)
                lastSync = now;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

bool Recorder::finish(std::string *error)
{
    m_stop.store(true, std::memory_order_release);
    if (m_thread.joinable())
        m_thread.join();
    drain();
    writeOut(true);
    bool ok = m_error.empty();
    if (!ok && error)
        *error = m_config.path + ": " + m_error;
    auto closeAndRename = [&](int &fd, const std::string &part, const std::string &final) {
        if (fd < 0)
            return;
        ::fsync(fd);
        ::close(fd);
        fd = -1;
        if (::rename(part.c_str(), final.c_str()) != 0) {
            ok = false;
            if (error)
                *error = "cannot rename " + part + " to " + final + ": " + std::strerror(errno);
        }
    };
    closeAndRename(m_fd, partPath(), m_config.path);
    closeAndRename(m_eventsFd, eventsPath() + ".part", eventsPath());
    if (m_metadataWritten) {
        int fd = ::open((metadataPath() + ".part").c_str(), O_RDONLY | O_CLOEXEC);
        closeAndRename(fd, metadataPath() + ".part", metadataPath());
        m_metadataWritten = false;
    }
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
