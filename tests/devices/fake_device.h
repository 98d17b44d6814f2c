#pragma once
// A fake device for the loader, lifecycle and engine tests: a first-order plant behind the
// Device interface, which can be told to fail or stall at a given cycle. It records every
// value that reached its "hardware" so tests can check what was written.

#include "devices/device.h"

#include <atomic>
#include <vector>

namespace riasmc::test {

class FakeDevice : public dev::Device
{
public:
    dev::DeviceInfo info() const override
    {
        dev::DeviceInfo i;
        i.name = "fake";
        i.displayName = "Fake device (tests)";
        i.version = "0.9";
        i.yUnit = "m";
        i.uUnit = "A";
        i.uRange = {0.0, 0.4};
        i.safeOutput = 0.0;
        i.samplePeriods = {0.001};
        i.extraColumns = {"fake_state"};
        dev::SettingSpec fail;
        fail.key = "fail_at";
        fail.label = "read fails at this cycle (-1: never)";
        fail.type = dev::SettingSpec::Type::Int;
        fail.defaultValue = -1LL;
        fail.hasRange = true;
        fail.min = -1;
        fail.max = 1e9;
        dev::SettingSpec stall = fail;
        stall.key = "stall_at";
        stall.label = "reads go stale from this cycle (-1: never)";
        i.settings = {fail, stall};
        return i;
    }

    std::vector<double> hardwareWrites; ///< every value that reached the "hardware"
    long reads = 0;

protected:
    dev::Result doConfigure(const dev::Settings &s) override
    {
        m_failAt = std::get<long long>(s.at("fail_at"));
        m_stallAt = std::get<long long>(s.at("stall_at"));
        return dev::Result::success();
    }
    dev::Result doActivate() override { return dev::Result::success(); }
    dev::Result doDeactivate() override { return dev::Result::success(); }
    void doCleanup() override {}
    dev::IoStatus doRead(double, dev::Measurement &m) override
    {
        ++reads;
        if (m_failAt >= 0 && reads > m_failAt) {
            setError("fake device: link lost at cycle " + std::to_string(reads - 1));
            return dev::IoStatus::Error;
        }
        m.y = m_state;
        m.nExtra = 1;
        m.extra[0] = m_state;
        if (m_stallAt >= 0 && reads > m_stallAt)
            return dev::IoStatus::Stale;
        return dev::IoStatus::Ok;
    }
    dev::IoStatus doWrite(double, double u) override
    {
        hardwareWrites.push_back(u);
        m_state += 0.05 * (u - m_state);
        return dev::IoStatus::Ok;
    }
    void doSafeOutput() override { hardwareWrites.push_back(info().safeOutput); }

private:
    long long m_failAt = -1, m_stallAt = -1;
    double m_state = 0.0;
};

} // namespace riasmc::test
