// libFuzzer target for the serial message layer (devices/serial/codec/messages.cpp) and the
// host's treatment of device text (dev::printableText), run by the CTest
// "serial_messages_libfuzzer". Properties on every input: no crash or sanitizer report; an
// accepted INFO has bounded counts and NUL-terminated strings, packs back to a payload that
// unpacks to the same message; a MEASUREMENT and an ERROR round-trip too; the printable form
// of every device string holds no control character.
#include "devices/device.h"
#include "devices/serial/codec/messages.h"

#include <cstdint>
#include <cstring>
#include <string>

using namespace riasmc::serial;

namespace {

void checkPrintable(const char *text, std::size_t capacity)
{
    if (std::memchr(text, '\0', capacity) == nullptr)
        __builtin_trap(); // not NUL-terminated within its array
    const std::string p = riasmc::dev::printableText(text, std::strlen(text));
    for (const char ch : p) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x20 || c == 0x7f)
            __builtin_trap();
    }
}

bool sameFloat(float a, float b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    InfoMessage info;
    if (unpackInfo(data, size, &info)) {
        if (info.rateCount > kMaxRates)
            __builtin_trap();
        checkPrintable(info.name, sizeof info.name);
        checkPrintable(info.inputUnit, sizeof info.inputUnit);
        checkPrintable(info.outputUnit, sizeof info.outputUnit);
        uint8_t again[kMaxPayload];
        const size_t n = packInfo(info, again);
        if (n == 0 || n > kMaxPayload)
            __builtin_trap();
        InfoMessage back;
        if (!unpackInfo(again, n, &back))
            __builtin_trap();
        if (back.protocolVersion != info.protocolVersion || back.rateCount != info.rateCount ||
            !sameFloat(back.inputMin, info.inputMin) || !sameFloat(back.inputMax, info.inputMax) ||
            !sameFloat(back.safeOutput, info.safeOutput) ||
            std::strcmp(back.name, info.name) != 0 ||
            std::strcmp(back.inputUnit, info.inputUnit) != 0 ||
            std::strcmp(back.outputUnit, info.outputUnit) != 0)
            __builtin_trap();
        for (uint8_t i = 0; i < info.rateCount; ++i)
            if (back.rates[i] != info.rates[i])
                __builtin_trap();
    }
    MeasurementMessage m;
    if (unpackMeasurement(data, size, &m)) {
        uint8_t again[kMaxPayload];
        MeasurementMessage back;
        if (!unpackMeasurement(again, packMeasurement(m, again), &back) ||
            back.deviceTimeUs != m.deviceTimeUs || !sameFloat(back.value, m.value) ||
            back.lastOutputSeq != m.lastOutputSeq || back.status != m.status)
            __builtin_trap();
    }
    ErrorMessage e;
    if (unpackError(data, size, &e)) {
        checkPrintable(e.text, sizeof e.text);
        uint8_t again[kMaxPayload];
        ErrorMessage back;
        if (!unpackError(again, packError(e.code, e.text, again), &back) || back.code != e.code ||
            std::strcmp(back.text, e.text) != 0)
            __builtin_trap();
    }
    uint16_t u16 = 0;
    float f32 = 0;
    uint8_t acked = 0;
    unpackU16(data, size, &u16);
    unpackF32(data, size, &f32);
    unpackAck(data, size, &acked);
    // printableText on raw bytes (any length): never a control character out, bounded length.
    const std::string p = riasmc::dev::printableText(reinterpret_cast<const char *>(data), size);
    if (p.size() > 4 * 256 + 3)
        __builtin_trap();
    for (const char ch : p) {
        const auto c = static_cast<unsigned char>(ch);
        if (c < 0x20 || c == 0x7f)
            __builtin_trap();
    }
    return 0;
}
