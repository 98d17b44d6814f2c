#include "frame_decoder.h"

#include "cobs.h"
#include "crc16.h"

namespace riasmc {
namespace serial {

FrameDecoder::Result FrameDecoder::push(uint8_t byte)
{
    if (byte == 0x00) {
        if (m_discarding) {
            m_discarding = false;
            m_length = 0;
            return Result::NeedMore; // the oversize error was already reported
        }
        if (m_length == 0)
            return Result::NeedMore; // idle filler / leading delimiter
        return finishFrame();
    }
    if (m_discarding) {
        ++m_counters.discardedBytes;
        return Result::NeedMore;
    }
    if (m_length >= sizeof m_buffer) {
        ++m_counters.oversize;
        m_counters.discardedBytes += static_cast<uint32_t>(m_length) + 1;
        m_length = 0;
        m_discarding = true;
        return Result::Error;
    }
    m_buffer[m_length++] = byte;
    return Result::NeedMore;
}

FrameDecoder::Result FrameDecoder::finishFrame()
{
    const size_t encodedLength = m_length;
    m_length = 0;
    const long decoded = cobsDecode(m_buffer, encodedLength, m_buffer, sizeof m_buffer);
    if (decoded < 0) {
        ++m_counters.cobsErrors;
        return Result::Error;
    }
    const size_t n = static_cast<size_t>(decoded);
    if (n < kHeaderSize + kCrcSize) {
        ++m_counters.shortFrames;
        return Result::Error;
    }
    const size_t covered = n - kCrcSize;
    const uint16_t expected = crc16(m_buffer, covered);
    const uint16_t received = static_cast<uint16_t>(
        (static_cast<uint16_t>(m_buffer[covered]) << 8) | m_buffer[covered + 1]); // big-endian
    if (expected != received) {
        ++m_counters.crcErrors;
        return Result::Error;
    }
    m_frame.type = m_buffer[0];
    m_frame.seq = static_cast<uint16_t>(m_buffer[1] | (static_cast<uint16_t>(m_buffer[2]) << 8));
    m_frame.payload = m_buffer + kHeaderSize;
    m_frame.length = covered - kHeaderSize;
    ++m_counters.frames;
    return Result::FrameReady;
}

void FrameDecoder::resetStream()
{
    m_length = 0;
    m_discarding = false;
}

} // namespace serial
} // namespace riasmc
