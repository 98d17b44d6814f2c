#pragma once
// EtherCAT frame codec: builds the EtherCAT payload (2-byte header + datagrams) in a fixed
// buffer and parses a received payload into views of its datagrams, in place.
//
// Wire layout (little-endian):
//   header u16  = length of all datagrams (bits 0-10) | type 1 << 12
//   datagram    = Cmd u8 | Idx u8 | ADP u16 | ADO u16 | Len/flags u16 | IRQ u16 | data | WKC u16
//   Len/flags   = Len (bits 0-10) | C circulating (bit 14) | M more-follows (bit 15)
// Logical commands carry a 32-bit address whose low word sits in ADP and high word in ADO.
// The M bit of every datagram but the last is set by add(), so a frame is always consistent.
//
// Threading: an EcFrame is a plain value with no shared state. add(), clear() and parse()
// never allocate, so the master's I/O thread uses them on its cyclic path.

#include "devices/ethercat/ec_protocol.h"

#include <array>
#include <cstddef>
#include <cstdint>

namespace riasmc::ec {

/// One datagram inside a frame buffer (data points into that buffer).
struct EcDatagramView
{
    std::uint8_t cmd = 0;
    std::uint8_t idx = 0;
    std::uint16_t adp = 0;
    std::uint16_t ado = 0;
    std::uint16_t length = 0;
    bool more = false;
    bool circulating = false;
    std::uint16_t irq = 0;
    std::uint8_t *data = nullptr; ///< Len bytes
    std::uint16_t wkc = 0;
    std::size_t offset = 0; ///< offset of the datagram header from the start of the payload
    std::uint32_t logicalAddress() const { return adp | (static_cast<std::uint32_t>(ado) << 16); }
};

/// An acyclic datagram carried in a cyclic frame (EcMaster::exchange(extra)): the I/O
/// thread's way to read a register or a mailbox without a frame, or a wait, of its own.
struct EcExtraDatagram
{
    Cmd cmd = Cmd::FPRD;
    std::uint16_t adp = 0;
    std::uint16_t ado = 0;
    std::uint16_t length = 0;
    std::uint8_t *data = nullptr; ///< length bytes: sent for a write; the reply for every command
    int wkc = -1;                 ///< after the exchange; -1: no reply (the frame was lost)
};

class EcFrame
{
public:
    static constexpr int kMaxDatagrams = 32;

    EcFrame() { clear(); }

    /// Empties the frame (header only). Real-time safe.
    void clear();
    /// Appends a datagram with WKC 0; copies `data` (or zeros when null) into it.
    /// Returns its data area in this frame, or nullptr when the frame has no room.
    /// Real-time safe.
    std::uint8_t *add(Cmd cmd, std::uint8_t idx, std::uint16_t adp, std::uint16_t ado,
                      std::uint16_t length, const void *data = nullptr, std::uint16_t irq = 0);
    /// Same for logical commands: the 32-bit address is split into ADP (low) and ADO (high).
    std::uint8_t *addLogical(Cmd cmd, std::uint8_t idx, std::uint32_t address, std::uint16_t length,
                             const void *data = nullptr);

    const std::uint8_t *payload() const { return m_buffer.data(); }
    std::uint8_t *payload() { return m_buffer.data(); }
    /// Bytes of header + datagrams (no Ethernet header, no padding).
    std::size_t size() const { return m_size; }
    int datagramCount() const { return m_count; }
    /// Offset of datagram i's header in payload().
    std::size_t datagramOffset(int i) const { return m_offsets[static_cast<std::size_t>(i)]; }

    /// Parses an EtherCAT payload in place (header + datagrams; trailing padding is
    /// ignored). Fills up to maxViews views and sets *count. Returns nullptr on success or a
    /// static message naming what is malformed. Real-time safe.
    static const char *parse(std::uint8_t *payload, std::size_t size, EcDatagramView *views,
                             int maxViews, int *count);

private:
    std::array<std::uint8_t, kMaxPayload> m_buffer{};
    std::array<std::size_t, kMaxDatagrams> m_offsets{};
    std::size_t m_size = 0;
    int m_count = 0;
};

} // namespace riasmc::ec
