#pragma once
// What the device side of the protocol (DeviceEndpoint) needs from the hardware it runs on:
// the AVR firmware implements it with the ADC, a PWM timer and the UART; the simulator with
// a plant model and a pseudo-terminal.
//
// STL-free and C++14 so that the AVR firmware compiles the same source. The destructor is
// protected and non-virtual on purpose: the endpoint never owns or deletes its hardware, and
// a virtual destructor would drag operator delete into the firmware.

#include <stddef.h>
#include <stdint.h>

namespace riasmc {
namespace serial {

class DeviceHardware
{
public:
    enum class OutputReason : uint8_t
    {
        Host, ///< a SET_OUTPUT from the host
        Safe  ///< the safe output: HELLO, DISARM or the watchdog
    };

    /// Samples the sensor, in the input unit announced by INFO. Sets *fault if the reading is
    /// implausible. Called from the endpoint's thread (the main loop on the firmware).
    virtual float readInput(bool *fault) = 0;
    /// Drives the actuator (the value is already clamped to the output range).
    virtual void applyOutput(float value, OutputReason reason, uint16_t seq) = 0;
    /// Sends one complete wire frame (both delimiters included) of the given message type.
    virtual void sendFrame(uint8_t type, const uint8_t *bytes, size_t length) = 0;

protected:
    ~DeviceHardware() = default;
};

} // namespace serial
} // namespace riasmc
