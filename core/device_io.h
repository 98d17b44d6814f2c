#pragma once
// A device (devices/device.h) as the control loop's I/O endpoint.
//
// Threading: read()/write() on the control thread (real-time safe as the device's own
// read()/write() are); goSafe() and errorText() may block briefly / allocate (fault path).

#include "core/run_loop.h"
#include "devices/device.h"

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
    dev::Device &device() { return m_device; }

private:
    dev::Device &m_device;
    double m_safe;
    int m_extraOffset = 0;
};

} // namespace riasmc
