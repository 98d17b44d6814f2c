#pragma once
// A simple first-order plant standing in for the SMA actuator in unit tests and when
// core/sma_plant.h is not built:
//
//   tau dy/dt = K u - y        (y in metres, u in amperes)
//   exact zero-order-hold discretisation over the sample period Ts:
//   y(k+1) = a y(k) + (1 - a) K u(k),   a = exp(-Ts / tau)
//
// Defaults: K = 0.02 m/A (0.4 A -> 8 mm), tau = 0.5 s, Ts = 1 ms.
//
// Threading: as riasmc::Plant (output()/advance() real-time safe, control thread only).

#include "core/plant.h"

namespace riasmc::ec::sim {

class FirstOrderPlant : public riasmc::Plant
{
public:
    FirstOrderPlant(double gain = 0.02, double timeConstant = 0.5, double samplePeriod = 0.001);

    const char *typeName() const override { return "first-order"; }
    double samplePeriod() const override { return m_samplePeriod; }
    void reset() override;
    double output() const override { return m_y; }
    void advance(double u) override;
    double time() const override { return m_k * m_samplePeriod; }
    const char *outputUnit() const override { return "m"; }
    const char *inputUnit() const override { return "A"; }

    double gain() const { return m_gain; }
    double timeConstant() const { return m_timeConstant; }

private:
    double m_gain;
    double m_timeConstant;
    double m_samplePeriod;
    double m_a;
    double m_y = 0.0;
    long m_k = 0;
};

} // namespace riasmc::ec::sim
