// RIASMC serial device: reference firmware for an ATmega328P board (Arduino Uno/Nano class,
// 16 MHz). It speaks the device side of the RIASMC serial protocol (docs/serial-protocol.md)
// with the same codec and state machine as the host's simulator (devices/serial/codec), so
// the two cannot drift apart.
//
// Pins and peripherals:
//   UART0 (PD0 RX, PD1 TX)  115 200 baud 8N1 (U2X, UBRR 16: +2.1 % error, within tolerance);
//                           interrupt-driven receive (64 B ring) and transmit (128 B ring).
//   ADC0 (PC0, Arduino A0)  the potentiometer; AVcc reference; 10 bits mapped linearly onto
//                           [kInputMin, kInputMax] metres.
//   OC1A (PB1, Arduino D9)  PWM to the V/I converter (through its RC filter): Timer1 fast PWM,
//                           TOP = 1999, 8 kHz, duty = u / kOutputMax. 0 A is the safe output.
//   Timer0                  the microsecond clock: prescaler 64 (4 us per tick), overflow
//                           interrupt every 1.024 ms; a free-running u32, wrap-safe.
//   WDT                     the AVR's own watchdog (250 ms) resets a hung firmware, which then
//                           boots with the safe output; the protocol's watchdog (host silence)
//                           is DeviceEndpoint's.
//
// Build: see devices/serial/firmware/Makefile (avr-g++ -mmcu=atmega328p), flash with avrdude.

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>
#include <stdint.h>
#include <string.h>

#include "devices/serial/codec/device_endpoint.h"

using namespace riasmc::serial;

// Called if a pure virtual function is ever called (it is not): required by avr-g++.
extern "C" void __cxa_pure_virtual()
{
    for (;;) {
    }
}

namespace {

// Calibration of the rig: potentiometer stroke and the V/I converter's full scale.
constexpr float kInputMin = -0.005f; // m at ADC 0
constexpr float kInputMax = 0.020f;  // m at ADC 1023
constexpr float kOutputMin = 0.0f;   // A
constexpr float kOutputMax = 0.4f;   // A at 100 % duty
constexpr float kSafeOutput = 0.0f;  // A
constexpr uint16_t kPwmTop = 1999;   // 16 MHz / (1 + 1999) = 8 kHz

// --- microsecond clock (Timer0) ---
volatile uint32_t g_timer0Overflows = 0;

ISR(TIMER0_OVF_vect)
{
    ++g_timer0Overflows;
}

uint32_t micros()
{
    uint8_t sreg = SREG;
    cli();
    uint32_t overflows = g_timer0Overflows;
    uint8_t ticks = TCNT0;
    if ((TIFR0 & _BV(TOV0)) && ticks < 255)
        ++overflows; // an overflow is pending that the ISR has not counted yet
    SREG = sreg;
    return ((overflows << 8) | ticks) * 4UL;
}

// --- UART rings ---
constexpr uint8_t kRxSize = 64;  // power of two
constexpr uint8_t kTxSize = 128; // power of two: holds a whole INFO frame
volatile uint8_t g_rx[kRxSize];
volatile uint8_t g_rxHead = 0, g_rxTail = 0;
volatile uint8_t g_tx[kTxSize];
volatile uint8_t g_txHead = 0, g_txTail = 0;
volatile bool g_rxOverflow = false;

ISR(USART_RX_vect)
{
    const uint8_t byte = UDR0;
    const uint8_t next = static_cast<uint8_t>((g_rxHead + 1) & (kRxSize - 1));
    if (next == g_rxTail) {
        g_rxOverflow = true; // dropped: the frame's CRC will fail and the decoder resyncs
        return;
    }
    g_rx[g_rxHead] = byte;
    g_rxHead = next;
}

ISR(USART_UDRE_vect)
{
    if (g_txHead == g_txTail) {
        UCSR0B &= static_cast<uint8_t>(~_BV(UDRIE0));
        return;
    }
    UDR0 = g_tx[g_txTail];
    g_txTail = static_cast<uint8_t>((g_txTail + 1) & (kTxSize - 1));
}

void uartInit()
{
    UCSR0A = _BV(U2X0);
    UBRR0 = 16;                         // 16 MHz / (8 * (16 + 1)) = 117 647 baud
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00); // 8N1
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

// Queues bytes for transmission. A frame that does not fit is dropped whole (a late
// measurement is worth less than the next one); the host counts the gap.
void uartWrite(const uint8_t *bytes, size_t length)
{
    const uint8_t used = static_cast<uint8_t>((g_txHead - g_txTail) & (kTxSize - 1));
    if (length > static_cast<size_t>(kTxSize - 1 - used))
        return;
    for (size_t i = 0; i < length; ++i) {
        g_tx[g_txHead] = bytes[i];
        g_txHead = static_cast<uint8_t>((g_txHead + 1) & (kTxSize - 1));
    }
    UCSR0B |= _BV(UDRIE0);
}

// --- ADC and PWM ---
void adcInit()
{
    ADMUX = _BV(REFS0);                                        // AVcc reference, channel 0
    ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0); // 125 kHz ADC clock
    DIDR0 = _BV(ADC0D);
}

uint16_t adcRead()
{
    ADCSRA |= _BV(ADSC);
    while (ADCSRA & _BV(ADSC)) {
    } // ~104 us
    return ADC;
}

void pwmInit()
{
    DDRB |= _BV(DDB1); // OC1A
    TCCR1A = _BV(COM1A1) | _BV(WGM11);
    TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS10); // fast PWM, TOP = ICR1, no prescaler
    ICR1 = kPwmTop;
    OCR1A = 0;
}

void pwmWrite(float amps)
{
    float duty = (amps - kOutputMin) / (kOutputMax - kOutputMin);
    if (!(duty > 0.0f))
        duty = 0.0f; // also NaN
    if (duty > 1.0f)
        duty = 1.0f;
    OCR1A = static_cast<uint16_t>(duty * kPwmTop + 0.5f);
}

void timer0Init()
{
    TCCR0A = 0;
    TCCR0B = _BV(CS01) | _BV(CS00); // prescaler 64
    TIMSK0 = _BV(TOIE0);
}

class BoardHardware final : public DeviceHardware
{
public:
    float readInput(bool *fault) override
    {
        const uint16_t counts = adcRead();
        // The rails mean a broken wiper or a disconnected sensor.
        *fault = counts == 0 || counts == 1023;
        return kInputMin + (kInputMax - kInputMin) * (static_cast<float>(counts) / 1023.0f);
    }
    void applyOutput(float value, OutputReason, uint16_t) override { pwmWrite(value); }
    void sendFrame(uint8_t, const uint8_t *bytes, size_t length) override
    {
        uartWrite(bytes, length);
    }
};

InfoMessage boardInfo()
{
    InfoMessage info;
    info.protocolVersion = kProtocolVersion;
    info.inputMin = kInputMin;
    info.inputMax = kInputMax;
    info.outputMin = kOutputMin;
    info.outputMax = kOutputMax;
    info.safeOutput = kSafeOutput;
    info.defaultRateHz = 200;
    info.defaultWatchdogMs = 100;
    info.minWatchdogMs = 10;
    info.maxWatchdogMs = 5000;
    // 115 200 baud carries ~500 measurement frames/s; 200 Hz leaves room for the host's.
    info.rateCount = 3;
    info.rates[0] = 50;
    info.rates[1] = 100;
    info.rates[2] = 200;
    strncpy(info.name, "riasmc-avr328p", kMaxNameLength);
    strncpy(info.inputUnit, "m", kMaxUnitLength);
    strncpy(info.outputUnit, "A", kMaxUnitLength);
    return info;
}

BoardHardware g_hardware;

} // namespace

int main()
{
    MCUSR = 0;
    wdt_disable();
    pwmInit(); // safe output (0 % duty) before anything else
    timer0Init();
    adcInit();
    uartInit();
    sei();
    wdt_enable(WDTO_250MS);

    static DeviceEndpoint endpoint(boardInfo(), g_hardware);
    uint32_t nextSample = micros();
    uint8_t chunk[16];
    for (;;) {
        wdt_reset();
        // Drain the receive ring.
        uint8_t n = 0;
        while (n < sizeof chunk && g_rxTail != g_rxHead) {
            chunk[n++] = g_rx[g_rxTail];
            g_rxTail = static_cast<uint8_t>((g_rxTail + 1) & (kRxSize - 1));
        }
        const uint32_t now = micros();
        if (n)
            endpoint.receive(chunk, n, now);
        endpoint.poll(now);
        if (static_cast<int32_t>(now - nextSample) >= 0) {
            endpoint.sample(now);
            nextSample += endpoint.samplePeriodUs();
            while (static_cast<int32_t>(now - nextSample) >= 0)
                nextSample += endpoint.samplePeriodUs(); // overrun: skip, keep the grid
        }
    }
}
