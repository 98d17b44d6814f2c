#pragma once
// A device (devices/device.h) as the control loop's I/O endpoint, and the one guard every
// backend's measurements pass before they reach the controller: a measurement that is not
// finite, or lies outside the input range the device declared (DeviceInfo::yRange), is
// rejected. The loop then sees the last valid measurement with status Stale (so a run of
// rejected samples trips the engine's watchdog like a silent device) and the sample carries
// kFlagRejectedInput; rejectedCount() counts them. A rejected first measurement (nothing
// valid to hold) is an Error.
//
// Threading: read()/write() on the control thread (real-time safe as the device's own
// read()/write() are); goSafe() and errorText() may block briefly / allocate (fault path).

#include "core/run_loop.h"
#include "devices/device.h"

#include <atomic>
#include <cstdint>

namespace riasmc {

class DeviceIo final : public LoopIo
{
public:
    explicit DeviceIo(dev::Device &device);
    Status read(double t, double &y, Sample &sample) override;
    Status write(double t, double u) override;
    double safeOutput() const override { return m_safe; }
    void goSafe() override;
    std::string errorText() const override;
    /// A device that streams on its own clock (DeviceInfo::clocksLoop) clocks the loop.
    bool clocksLoop() const override { return m_clocksLoop; }
    bool waitInput(const timespec &until, std::int64_t &arrivalNs) override;
    dev::Device &device() { return m_device; }

    bool takeNotice(char *text, std::size_t capacity) override;
    bool rejection(double &value, double &min, double &max) const override;
    /// Measurements rejected by the guard so far (any thread).
    std::uint64_t rejectedCount() const { return m_rejected.load(std::memory_order_relaxed); }
    /// The last rejected value (any thread; NaN-safe to print).
    double lastRejected() const { return m_lastRejected.load(std::memory_order_relaxed); }
    /// The accepted input range: [min, max] (infinite bounds when the device declared none).
    double inputMin() const { return m_min; }
    double inputMax() const { return m_max; }
    /// Whether v passes the guard.
    bool acceptable(double v) const;

private:
    dev::Device &m_device;
    double m_safe;
    bool m_clocksLoop = false;
    double m_min, m_max;
    bool m_haveGood = false;
    double m_lastGood = 0.0;
    bool m_guardFault = false;
    dev::Device::Notice m_notice; ///< takeNotice()'s scratch
    std::atomic<std::uint64_t> m_rejected{0};
    std::atomic<double> m_lastRejected{0.0};
};

} // namespace riasmc
