#pragma once
// LagPlant: a first-order lag, the simulator's built-in plant (`--plant lag`) and the one the
// serial tests drive. Exact zero-order-hold discretisation of  tau dy/dt = -y + K u :
//
//     y(k+1) = a y(k) + (1 - a) K u(k),   a = exp(-T / tau)
//
// so a constant input u settles at y = K u with time constant tau, whatever the period T.
// Output unit "1" (normalised), input unit "1"; y(0) = y0.
//
// Threading: as riasmc::Plant (configured off the loop; output/advance real-time safe).

#include "core/plant.h"

namespace riasmc::serial {

class LagPlant final : public riasmc::Plant
{
public:
    /// @pre tau > 0, period > 0 (otherwise std::invalid_argument naming the value).
    LagPlant(double tau = 0.1, double gain = 1.0, double period = 0.005, double y0 = 0.0);

    const char *typeName() const override { return "lag"; }
    double samplePeriod() const override { return m_period; }
    void reset() override;
    double output() const override { return m_y; }
    void advance(double u) override;
    double time() const override { return m_k * m_period; }
    const char *outputUnit() const override { return "1"; }
    const char *inputUnit() const override { return "1"; }

private:
    double m_tau, m_gain, m_period, m_y0;
    double m_a;
    double m_y;
    long m_k = 0;
};

} // namespace riasmc::serial
