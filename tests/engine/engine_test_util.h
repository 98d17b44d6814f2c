#pragma once
// Helpers shared by the engine tests.
#include "app/engine/engine.h"
#include "core/run_loop.h"
#include "core/section5_plant.h"

#include <chrono>
#include <thread>
#include <vector>

namespace riasmc::test {

/// Drains a ring on the calling thread until the engine finished.
inline std::vector<Sample> drainUntilDone(Engine &engine, SpscRing<Sample> &ring)
{
    std::vector<Sample> out;
    Sample s;
    while (engine.running()) {
        while (ring.pop(s))
            out.push_back(s);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    engine.wait();
    while (ring.pop(s))
        out.push_back(s);
    return out;
}

/// A RIASMC parameter set from / to the table's values the engine carries.
inline RiasmcParams riasmcOf(const ParamValues &values)
{
    return riasmcParamTable().toParams(values);
}
inline ParamValues valuesOf(const RiasmcParams &params)
{
    return riasmcParamTable().values(params);
}

inline std::vector<EngineEvent> allEvents(Engine::EventChannel &channel)
{
    std::vector<EngineEvent> out;
    EngineEvent e;
    while (channel.pop(e))
        out.push_back(e);
    return out;
}

} // namespace riasmc::test
