// libFuzzer target for the streaming frame decoder (built and run by the CTest
// "serial_decoder_libfuzzer" when clang++ is available). Properties checked on every input:
// no crash or sanitizer report; every accepted frame re-encodes and decodes to itself; the
// error counters never exceed the number of delimiters plus oversize events.
#include "devices/serial/codec/frame_decoder.h"
#include "devices/serial/codec/frame_encoder.h"

#include <cstdint>
#include <cstring>

using namespace riasmc::serial;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FrameDecoder decoder;
    size_t zeros = 0;
    for (size_t i = 0; i < size; ++i) {
        zeros += data[i] == 0;
        if (decoder.push(data[i]) != FrameDecoder::Result::FrameReady)
            continue;
        const Frame f = decoder.frame();
        uint8_t payload[kMaxPayload];
        if (f.length > kMaxPayload)
            __builtin_trap();
        std::memcpy(payload, f.payload, f.length);
        uint8_t wire[kMaxWireFrame];
        const size_t n = encodeFrame(f.type, f.seq, payload, f.length, wire, sizeof wire);
        if (n == 0)
            __builtin_trap();
        FrameDecoder check;
        int frames = 0;
        for (size_t k = 0; k < n; ++k)
            if (check.push(wire[k]) == FrameDecoder::Result::FrameReady) {
                ++frames;
                const Frame &g = check.frame();
                if (g.type != f.type || g.seq != f.seq || g.length != f.length ||
                    std::memcmp(g.payload, payload, f.length) != 0)
                    __builtin_trap();
            }
        if (frames != 1)
            __builtin_trap();
    }
    const DecoderCounters &c = decoder.counters();
    if (c.frames + c.crcErrors + c.cobsErrors + c.shortFrames > zeros)
        __builtin_trap();
    return 0;
}
