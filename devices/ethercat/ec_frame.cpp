#include "devices/ethercat/ec_frame.h"

#include <cstring>

namespace riasmc::ec {

const char *cmdName(std::uint8_t cmd)
{
    static const char *const kNames[] = {"NOP",  "APRD", "APWR", "APRW", "FPRD",
                                         "FPWR", "FPRW", "BRD",  "BWR",  "BRW",
                                         "LRD",  "LWR",  "LRW",  "ARMW", "FRMW"};
    return cmd < sizeof kNames / sizeof kNames[0] ? kNames[cmd] : "unknown";
}

const char *alStateName(std::uint8_t state)
{
    switch (state & kAlStateMask) {
    case kStateInit:
        return "INIT";
    case kStatePreOp:
        return "PREOP";
    case kStateBoot:
        return "BOOT";
    case kStateSafeOp:
        return "SAFEOP";
    case kStateOp:
        return "OP";
    case kStateNone:
        return "NONE";
    default:
        return "mixed";
    }
}

const char *alStatusCodeText(std::uint16_t code)
{
    switch (code) {
    case alcode::kNoError:
        return "no error";
    case alcode::kUnspecified:
        return "unspecified error";
    case alcode::kInvalidStateChange:
        return "invalid requested state change";
    case alcode::kUnknownState:
        return "unknown requested state";
    case alcode::kInvalidMailboxConfig:
        return "invalid mailbox configuration";
    case alcode::kInvalidSmConfig:
        return "invalid sync manager configuration";
    case alcode::kSmWatchdog:
        return "sync manager watchdog";
    case alcode::kInvalidOutputConfig:
        return "invalid output configuration";
    case alcode::kInvalidInputConfig:
        return "invalid input configuration";
    default:
        return "other AL status code";
    }
}

const char *terminalName(std::uint32_t productCode)
{
    switch (productCode) {
    case kProductEK1100:
        return "EK1100";
    case kProductEL3102:
        return "EL3102";
    case kProductEL4102:
        return "EL4102";
    default:
        return nullptr;
    }
}

void EcFrame::clear()
{
    m_size = kEcHeaderSize;
    m_count = 0;
    putU16(m_buffer.data(), static_cast<std::uint16_t>(kEcTypeDatagrams << 12));
}

std::uint8_t *EcFrame::add(Cmd cmd, std::uint8_t idx, std::uint16_t adp, std::uint16_t ado,
                           std::uint16_t length, const void *data, std::uint16_t irq)
{
    if (m_count >= kMaxDatagrams || length > kMaxDatagramData ||
        m_size + kDatagramOverhead + length > kMaxPayload ||
        m_size - kEcHeaderSize + kDatagramOverhead + length > 0x07FF)
        return nullptr;
    if (m_count > 0) { // the previous datagram now has a successor
        std::uint8_t *prev = m_buffer.data() + m_offsets[static_cast<std::size_t>(m_count - 1)];
        putU16(prev + 6, static_cast<std::uint16_t>(getU16(prev + 6) | 0x8000));
    }
    std::uint8_t *d = m_buffer.data() + m_size;
    d[0] = static_cast<std::uint8_t>(cmd);
    d[1] = idx;
    putU16(d + 2, adp);
    putU16(d + 4, ado);
    putU16(d + 6, static_cast<std::uint16_t>(length & 0x07FF));
    putU16(d + 8, irq);
    if (data)
        std::memcpy(d + kDatagramHeaderSize, data, length);
    else
        std::memset(d + kDatagramHeaderSize, 0, length);
    putU16(d + kDatagramHeaderSize + length, 0);
    m_offsets[static_cast<std::size_t>(m_count++)] = m_size;
    m_size += kDatagramOverhead + length;
    putU16(m_buffer.data(), static_cast<std::uint16_t>(((m_size - kEcHeaderSize) & 0x07FF) |
                                                       (kEcTypeDatagrams << 12)));
    return d + kDatagramHeaderSize;
}

std::uint8_t *EcFrame::addLogical(Cmd cmd, std::uint8_t idx, std::uint32_t address,
                                  std::uint16_t length, const void *data)
{
    return add(cmd, idx, static_cast<std::uint16_t>(address & 0xFFFF),
               static_cast<std::uint16_t>(address >> 16), length, data);
}

const char *EcFrame::parse(std::uint8_t *payload, std::size_t size, EcDatagramView *views,
                           int maxViews, int *count)
{
    *count = 0;
    if (size < kEcHeaderSize)
        return "frame shorter than the 2-byte EtherCAT header";
    const std::uint16_t header = getU16(payload);
    if ((header >> 12) != kEcTypeDatagrams)
        return "EtherCAT header type is not 1 (datagrams)";
    if (header & 0x0800)
        return "EtherCAT header reserved bit 11 is set";
    const std::size_t total = header & 0x07FF;
    if (kEcHeaderSize + total > size)
        return "EtherCAT header length exceeds the frame";
    std::size_t pos = kEcHeaderSize;
    const std::size_t end = kEcHeaderSize + total;
    bool more = true;
    while (more) {
        if (pos + kDatagramOverhead > end)
            return "datagram header runs past the EtherCAT length";
        std::uint8_t *d = payload + pos;
        const std::uint16_t lenFlags = getU16(d + 6);
        const std::uint16_t len = lenFlags & 0x07FF;
        if (pos + kDatagramOverhead + len > end)
            return "datagram data runs past the EtherCAT length";
        more = (lenFlags & 0x8000) != 0;
        if (*count < maxViews) {
            EcDatagramView &v = views[*count];
            v.cmd = d[0];
            v.idx = d[1];
            v.adp = getU16(d + 2);
            v.ado = getU16(d + 4);
            v.length = len;
            v.more = more;
            v.circulating = (lenFlags & 0x4000) != 0;
            v.irq = getU16(d + 8);
            v.data = d + kDatagramHeaderSize;
            v.wkc = getU16(d + kDatagramHeaderSize + len);
            v.offset = pos;
        } else {
            return "too many datagrams in one frame";
        }
        ++*count;
        pos += kDatagramOverhead + len;
    }
    if (pos != end)
        return "EtherCAT length does not match the datagrams (last datagram has M = 0 early)";
    return nullptr;
}

} // namespace riasmc::ec
