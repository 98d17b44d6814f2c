#pragma once
// FirstOrderPlant: the one first-order test plant of the device simulators (the serial
// simulator's `--plant lag`, the EtherCAT segment's `--plant first-order`, the AVR board
// harness of the tests). Exact zero-order-hold discretisation of
//
//     tau dy/dt = -y + K u      ->      y(k+1) = a y(k) + (1 - a) K u(k),  a = exp(-T / tau)
//
// so a constant input u settles at y = K u with time constant tau, whatever the period T.
// y(0) = y0. The units are what the simulator announces (the serial lag plant is
// normalised, "1" and "1"; the EtherCAT rig's stand-in for the SMA wire is in m and A).
//
// Threading: as riasmc::Plant (configured off the loop; output()/advance() real-time safe).

#include "core/plant.h"

namespace riasmc::dev {

class FirstOrderPlant final : public riasmc::Plant
{
public:
    /// @pre tau > 0 and period > 0, finite (otherwise std::invalid_argument naming the
    /// value and what is valid); the units must outlive the plant (string literals).
    FirstOrderPlant(double gain, double tau, double period, double y0 = 0.0,
                    const char *outputUnit = "1", const char *inputUnit = "1");

    const char *typeName() const override { return "first-order"; }
    double samplePeriod() const override { return m_period; }
    void reset() override;
    double output() const override { return m_y; }
    void advance(double u) override;
    double time() const override { return static_cast<double>(m_k) * m_period; }
    const char *outputUnit() const override { return m_outputUnit; }
    const char *inputUnit() const override { return m_inputUnit; }

    double gain() const { return m_gain; }
    double timeConstant() const { return m_tau; }

private:
    double m_gain, m_tau, m_period, m_y0;
    double m_a;
    double m_y;
    long m_k = 0;
    const char *m_outputUnit;
    const char *m_inputUnit;
};

} // namespace riasmc::dev
