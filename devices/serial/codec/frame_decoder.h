#pragma once
// Streaming frame decoder: bytes in, checked frames out.
//
// Bytes accumulate until a 0x00 delimiter; the collected bytes are COBS-decoded in place and
// accepted only if they hold at least a header and a CRC and the CRC-16/CCITT-FALSE over
// type, seq and payload matches. Everything else is counted and dropped:
//  - an empty frame (two delimiters in a row) is normal idle filler, not an error;
//  - more than kMaxEncodedBody bytes without a delimiter: `oversize`, and everything up to
//    the next delimiter is discarded (a lost delimiter or garbage costs at most this frame);
//  - invalid COBS: `cobsErrors`; fewer than 5 decoded bytes: `shortFrames`;
//  - CRC mismatch: `crcErrors`.
// So the decoder resynchronises at the next delimiter after any garbage or partial frame,
// and it never accepts a frame whose CRC does not match.
//
// STL-free and C++14 so that the AVR firmware compiles the same source.
// Threading: one thread feeds one decoder; push() is real-time safe (no allocation, bounded
// work: O(kMaxEncodedBody) once per frame).

#include <stddef.h>
#include <stdint.h>

#include "protocol.h"

namespace riasmc {
namespace serial {

/// A decoded frame. `payload` points into the decoder and stays valid until the next push().
struct Frame
{
    uint8_t type = 0;
    uint16_t seq = 0;
    const uint8_t *payload = nullptr;
    size_t length = 0;
};

struct DecoderCounters
{
    uint32_t frames = 0;         ///< good frames accepted
    uint32_t crcErrors = 0;      ///< CRC mismatch
    uint32_t cobsErrors = 0;     ///< not valid COBS
    uint32_t shortFrames = 0;    ///< too short for header + CRC
    uint32_t oversize = 0;       ///< no delimiter within kMaxEncodedBody bytes
    uint32_t discardedBytes = 0; ///< bytes thrown away after an oversize frame

    uint32_t errors() const { return crcErrors + cobsErrors + shortFrames + oversize; }
};

class FrameDecoder
{
public:
    enum class Result
    {
        NeedMore,
        FrameReady,
        Error
    };

    /// Feeds one byte. FrameReady: frame() holds a checked frame. Error: a bad frame was
    /// dropped (see counters()).
    Result push(uint8_t byte);

    const Frame &frame() const { return m_frame; }
    const DecoderCounters &counters() const { return m_counters; }
    /// Forget a partial frame (e.g. after reopening the port); counters are kept.
    void resetStream();
    void resetCounters() { m_counters = DecoderCounters(); }

private:
    Result finishFrame();

    uint8_t m_buffer[kMaxEncodedBody];
    size_t m_length = 0;
    bool m_discarding = false;
    Frame m_frame;
    DecoderCounters m_counters;
};

} // namespace serial
} // namespace riasmc
