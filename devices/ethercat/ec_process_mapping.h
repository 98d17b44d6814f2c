#pragma once
// Mapping between the controller's quantities and the terminals' process data:
//
//   output: current u [A] -> V/I converter input voltage V = u / viGain  [viGain in A/V]
//           -> EL4102 counts c = round(V / outputFullScaleVolts * 0x7FFF), clamped to
//              0..0x7FFF (the EL4102 is a 0..10 V terminal: 0 = 0 V, 0x7FFF = 10 V)
//   input:  EL3102 counts c (INT16, 0x7FFF = +10 V, 0x8000 = -10 V)
//           -> V = c * inputFullScaleVolts / 0x7FFF
//           -> displacement y [m] = potGain * (V - potZeroVolts)  [potGain in m/V]
//
// Where the channels sit in the terminals' process data is read from their assigned PDO
// entries (bind(): from CoE 0x1C12/0x1C13 and the mapping objects, or the SII PDO categories
// when a terminal has no CoE), accepting every layout Beckhoff documents:
//  - EL41x2 (EL4102): channel 1/2 is 0x3001:01/0x3002:01 (RxPDOs 0x1600/0x1601, the
//    default), 0x7010:01/0x7020:01 (0x1602/0x1603) or 0x6411:01/02 (0x1610), INT16;
//  - EL31x2 (EL3102): channel 1/2 is 0x3101:02/0x3102:02 with its status byte :01 (the
//    legacy PDOs 0x1A00/0x1A01, 3 bytes per channel), or 0x6000:11/0x6010:11 with the status
//    bits :01 underrange, :02 overrange, :07 error (standard 0x1A02/0x1A04, 4 bytes per
//    channel) or without them (compact 0x1A03/0x1A05, 2 bytes).
// Values must be 16 bits and byte-aligned. A terminal whose PDOs carry anything else (e.g.
// the 4-channel EL41x4's 0x7000:01) is refused, naming what it maps and what is accepted.
// Until bind(), the default layouts: EL4102 bytes 2(ch-1)..+1; EL3102 status byte 3(ch-1),
// value 3(ch-1)+1..+2.
// Status as readInput() reports it: bit 0 underrange, 1 overrange, 6 error.
//
// Threading: configure() is non-real-time; the conversions are pure and real-time safe.

#include "devices/device.h"
#include "devices/ethercat/ec_slave.h"

#include <cstdint>

namespace riasmc::ec {

struct EcMappingSettings
{
    int outputChannel = 1;              ///< EL4102 channel driving the V/I converter (1..2)
    int inputChannel = 1;               ///< EL3102 channel reading the potentiometer (1..2)
    double viGain = 0.04;               ///< A/V of the V/I converter (10 V -> 0.4 A)
    double potGain = 0.001;             ///< m/V of the potentiometer (1 mm per volt)
    double potZeroVolts = 0.0;          ///< potentiometer voltage at y = 0
    double outputFullScaleVolts = 10.0; ///< EL4102: volts at 0x7FFF
    double inputFullScaleVolts = 10.0;  ///< EL3102: volts at 0x7FFF
};

class EcProcessMapping
{
public:
    /// Validates the settings; the message names the value and the valid range.
    dev::Result configure(const EcMappingSettings &settings);
    const EcMappingSettings &settings() const { return m_settings; }
    /// Finds the configured channels in the terminals' PDO entries (after the scan, before
    /// any state change); a layout without them is refused with a message naming the
    /// terminal and its mapping. Non-real-time.
    dev::Result bind(const EcSlave &el4102, const EcSlave &el3102);
    /// The byte offsets found (within the terminal's outputs / inputs).
    int outputValueByte() const { return m_outValueByte; }
    int inputValueByte() const { return m_inValueByte; }

    /// Largest current the output can command: viGain * outputFullScaleVolts.
    double maxCurrent() const { return m_settings.viGain * m_settings.outputFullScaleVolts; }
    /// Displacement range the input can read (at -/+ full scale).
    double minDisplacement() const;
    double maxDisplacement() const;

    std::int16_t currentToCounts(double amps) const;
    double countsToCurrent(std::int16_t counts) const;
    double countsToDisplacement(std::int16_t counts) const;
    std::int16_t displacementToCounts(double metres) const;

    /// Writes u into the EL4102 output area (its first byte in the output image).
    void writeOutput(std::uint8_t *el4102Outputs, double amps) const;
    /// Reads y from the EL3102 input area; *status gets the channel's status byte.
    double readInput(const std::uint8_t *el3102Inputs, std::uint8_t *status) const;

private:
    void useLegacyLayout();
    /// The displacement the potentiometer chain reads at volts on the EL3102 input.
    double displacementAtVolts(double volts) const;

    EcMappingSettings m_settings;
    int m_outValueByte = 0;
    int m_inValueByte = 1;
    int m_inStatusByte = 0;               ///< legacy status U8, -1 none
    int m_inStatusBits[3] = {-1, -1, -1}; ///< standard: under, over, error bit offsets
};

} // namespace riasmc::ec
