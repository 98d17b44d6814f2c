#include "app/engine/device_io.h"
#include "app/engine/engine.h"

#include "core/sample.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace riasmc {

namespace {

/// The device's declared range, or no bound at all when it declared none (min >= max).
void declaredRange(const dev::DeviceInfo &info, double &lo, double &hi)
{
    lo = -std::numeric_limits<double>::infinity();
    hi = std::numeric_limits<double>::infinity();
    const dev::Range r = info.yRange;
    if (std::isfinite(r.min) && std::isfinite(r.max) && r.min < r.max) {
        lo = r.min;
        hi = r.max;
    }
}

} // namespace

DeviceIo::DeviceIo(dev::Device &device) : m_device(device)
{
    const dev::DeviceInfo info = device.info();
    m_safe = info.safeOutput;
    m_clocksLoop = info.clocksLoop;
    declaredRange(info, m_min, m_max);
}

bool DeviceIo::waitInput(const timespec &until, std::int64_t &arrivalNs)
{
    const std::int64_t untilNs =
        static_cast<std::int64_t>(until.tv_sec) * 1000000000 + until.tv_nsec;
    return m_device.waitMeasurement(untilNs, &arrivalNs);
}

// The event log keeps what a device says whole: its error after the engine's "device read
// failed at k = ..: ", its notices as they are.
static_assert(sizeof(EngineEvent::text) >= dev::Device::kMaxErrorText + 64 &&
                  sizeof(EngineEvent::text) >= sizeof(dev::Device::Notice::text),
              "an engine event holds a device's whole error or notice");

bool DeviceIo::takeNotice(char *text, std::size_t capacity)
{
    // Into a member: a Notice is 480 bytes to zero, every cycle, for a queue nearly always empty.
    if (capacity == 0 || !m_device.takeNotice(m_notice))
        return false;
    std::snprintf(text, capacity, "%s", m_notice.text);
    return true;
}

bool DeviceIo::rejection(double &value, double &min, double &max) const
{
    value = lastRejected();
    min = m_min;
    max = m_max;
    return rejectedCount() > 0;
}

bool DeviceIo::acceptable(double v) const
{
    return std::isfinite(v) && v >= m_min && v <= m_max;
}

LoopIo::Status DeviceIo::read(double t, double &y, Sample &sample)
{
    dev::Measurement m;
    const dev::IoStatus st = m_device.read(t, m);
    const int n = std::min(m.nExtra, kMaxExtra);
    sample.nExtra = n;
    for (int i = 0; i < n; ++i)
        sample.extra[i] = m.extra[i];
    Status status = Status::Error;
    switch (st) {
    case dev::IoStatus::Ok:
        status = Status::Ok;
        break;
    case dev::IoStatus::Stale:
        status = Status::Stale;
        break;
    case dev::IoStatus::Held: // not a read status
    case dev::IoStatus::Refused:
    case dev::IoStatus::Error:
        y = m.y;
        return Status::Error;
    }
    if (acceptable(m.y)) {
        m_haveGood = true;
        m_lastGood = m.y;
        y = m.y;
        return status;
    }
    // The guard: never an input to the estimator. A stale repeat of a value already rejected
    // is not counted again.
    if (status == Status::Ok) {
        m_rejected.fetch_add(1, std::memory_order_relaxed);
        m_lastRejected.store(m.y, std::memory_order_relaxed);
        sample.flags |= kFlagRejectedInput;
    }
    if (!m_haveGood) {
        // Nothing valid to hold: a fresh invalid first measurement is a fault; a stale read
        // before any measurement came is not a measurement (the nearest valid value to 0).
        y = std::clamp(0.0, m_min, m_max);
        if (status == Status::Stale)
            return Status::Stale;
        m_guardFault = true;
        return Status::Error;
    }
    y = m_lastGood;
    return Status::Stale;
}

LoopIo::Status DeviceIo::write(double t, double u)
{
    switch (m_device.write(t, u)) {
    case dev::IoStatus::Ok:
    case dev::IoStatus::Stale:
        return Status::Ok;
    case dev::IoStatus::Held:
        return Status::Stale;
    case dev::IoStatus::Refused:
    case dev::IoStatus::Error:
        break;
    }
    return Status::Error;
}

void DeviceIo::goSafe()
{
    m_device.deactivate();
}

std::string DeviceIo::errorText() const
{
    if (m_guardFault) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "the device's first measurement %.9g is invalid (not finite or outside "
                      "its declared input range [%.9g, %.9g]); nothing valid to control with",
                      lastRejected(), m_min, m_max);
        return buf;
    }
    const std::string e = m_device.lastError();
    if (!e.empty())
        return e;
    return std::string("device is ") + dev::toString(m_device.state());
}

} // namespace riasmc
