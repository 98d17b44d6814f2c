#pragma once
// PseudoTerminal: a pty pair opened with posix_openpt/grantpt/unlockpt/ptsname. The master
// side is ours (non-blocking); the slave path (/dev/pts/N) is what a host opens as its serial
// port. The slave is put in raw mode (no echo, no line discipline) and we keep one slave
// descriptor open ourselves, so that the pty lives while hosts open and close it; closing
// the master hangs the slave up, which is how a host sees an unplugged cable.
//
// Threading: not thread-safe; one owner. Methods do system calls (non-real-time).

#include <string>

namespace riasmc::serial {

class PseudoTerminal
{
public:
    PseudoTerminal() = default;
    ~PseudoTerminal();
    PseudoTerminal(const PseudoTerminal &) = delete;
    PseudoTerminal &operator=(const PseudoTerminal &) = delete;

    /// Opens a new pair; on failure returns false with *error naming the failing call.
    bool open(std::string *error);
    /// Closes both sides (the host sees a hang-up).
    void close();
    bool isOpen() const { return m_master >= 0; }
    int masterFd() const { return m_master; }
    const std::string &slavePath() const { return m_slavePath; }

private:
    int m_master = -1;
    int m_slaveKeepAlive = -1;
    std::string m_slavePath;
};

} // namespace riasmc::serial
