#pragma once
// The transport a master (or the virtual segment) exchanges EtherCAT payloads over:
// the 2-byte EtherCAT header and its datagrams, without any Ethernet/IP/UDP header.
// Implementations: EcUdpTransport (EtherCAT over UDP, port 0x88A4) and EcRawTransport
// (raw Ethernet frames of EtherType 0x88A4 on a named interface).
//
// Threading: one thread at a time uses a transport. send() and receive() do not allocate
// and block at most for the given timeout, so the master's I/O thread calls them every
// cycle; open/close are non-real-time.

#include <cstddef>
#include <cstdint>
#include <string>

namespace riasmc::ec {

class EcTransport
{
public:
    virtual ~EcTransport() = default;
    EcTransport() = default;
    EcTransport(const EcTransport &) = delete;
    EcTransport &operator=(const EcTransport &) = delete;

    /// Sends one payload; false when the socket refused it (see lastError()).
    virtual bool send(const std::uint8_t *payload, std::size_t size) = 0;
    /// Waits up to timeoutUs microseconds for one payload and copies it to buffer.
    /// Returns its size, 0 on timeout, -1 on a socket error. Frames that are not EtherCAT
    /// (wrong EtherType, our own transmissions, empty datagrams) are skipped, and do not
    /// hold the wait past its timeout (ReceiveDeadline). The same for every transport: each
    /// reads its frames with readOne().
    long receive(std::uint8_t *buffer, std::size_t capacity, long timeoutUs);
    /// Text for messages, e.g. "udp 127.0.0.1:34980" or "raw eth0".
    virtual std::string describe() const = 0;
    bool isOpen() const { return m_fd >= 0; }
    virtual void close() = 0;
    /// Message of the last failed call (non-real-time).
    const std::string &lastError() const { return m_lastError; }

protected:
    /// Reads one frame without blocking: the size (> 0) of its payload, copied to buffer (at
    /// most capacity bytes); 0 when there was none or it is skipped; -1 on a socket error,
    /// said in m_lastError.
    virtual long readOne(std::uint8_t *buffer, std::size_t capacity) = 0;

    /// After a send() of size bytes that returned sent: true when all of it went, else false
    /// with m_lastError "<what> send: <reason>".
    bool sendDone(long sent, std::size_t size, const char *what);
    /// Closes the socket (if open).
    void closeSocket();

    int m_fd = -1; ///< the socket (every transport is one); -1 while closed
    std::string m_lastError;
};

/// The wait of one receive() (CLOCK_MONOTONIC, no allocation): wait() until the socket is
/// readable or the deadline has passed. Past the deadline it takes one last look without
/// blocking (a payload that came just in time is not lost) and from then on says 0, so that
/// frames to skip (a flood of them) cannot hold receive() past its timeout.
class ReceiveDeadline
{
public:
    explicit ReceiveDeadline(long timeoutUs);
    /// 1: fd is readable; 0: the deadline has passed; -1: poll failed (errno). A signal
    /// waits on.
    int wait(int fd);

private:
    long long m_deadlineNs = 0;
    bool m_expired = false;
};

} // namespace riasmc::ec
