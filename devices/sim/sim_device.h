#pragma once
// The simulated-plant device: a Plant (the paper's Section V plant or the SMA rig with its
// scenario events) behind the Device interface, paced by the engine like any hardware.
// read() returns the plant's measured output of the current sample; write(u) holds u over
// one sample and advances the plant. No settings: the plant comes typed,
// configure(settings, plant) with core's PlantConfig (configure(settings): the default one).
//
// Threading: as devices/device.h (read/write real-time safe: the plants do not allocate).

#include "core/plant.h"
#include "devices/device.h"

#include <memory>

namespace riasmc::sim {

class SimDevice final : public dev::Device
{
public:
    SimDevice();
    ~SimDevice() override;
    /// The description before configuration (generic units; simulatesPlant).
    static dev::DeviceInfo describe();
    dev::DeviceInfo info() const override;
    dev::DeviceStats stats() const override;
    /// The plant (configured only).
    Plant *plant() { return m_plant.get(); }

protected:
    dev::Result doConfigure(const dev::Settings &settings) override;
    dev::Result doConfigurePlant(const dev::Settings &settings, const PlantConfig &plant) override;
    dev::Result doActivate() override;
    dev::Result doDeactivate() override;
    void doCleanup() override;
    dev::IoStatus doRead(double t, dev::Measurement &out) override;
    dev::IoStatus doWrite(double t, double u) override;

private:
    std::unique_ptr<Plant> m_plant;
    std::uint64_t m_reads = 0, m_writes = 0;
};

} // namespace riasmc::sim
