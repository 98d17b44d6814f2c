#include "devices/ethercat/ec_transport.h"

#include <cerrno>
#include <cstring>
#include <poll.h>
#include <time.h>
#include <unistd.h>

namespace riasmc::ec {

namespace {

long long monotonicNs()
{
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<long long>(now.tv_sec) * 1000000000LL + now.tv_nsec;
}

} // namespace

ReceiveDeadline::ReceiveDeadline(long timeoutUs)
    : m_deadlineNs(monotonicNs() + static_cast<long long>(timeoutUs < 0 ? 0 : timeoutUs) * 1000LL)
{
}

int ReceiveDeadline::wait(int fd)
{
    for (;;) {
        if (m_expired)
            return 0;
        const long long leftNs = m_deadlineNs - monotonicNs();
        if (leftNs <= 0)
            m_expired = true; // this look is the last
        const timespec ts{static_cast<time_t>(leftNs > 0 ? leftNs / 1000000000LL : 0),
                          static_cast<long>(leftNs > 0 ? leftNs % 1000000000LL : 0)};
        pollfd pfd{fd, POLLIN, 0};
        const int r = ::ppoll(&pfd, 1, &ts, nullptr);
        if (r > 0)
            return 1;
        if (r < 0 && errno != EINTR)
            return -1;
        // A timeout or a signal: the loop decides by the clock.
    }
}

long EcTransport::receive(std::uint8_t *buffer, std::size_t capacity, long timeoutUs)
{
    const int fd = m_fd;
    if (fd < 0)
        return -1;
    ReceiveDeadline deadline(timeoutUs);
    for (;;) {
        const int r = deadline.wait(fd);
        if (r < 0)
            m_lastError = describe() + ": poll: " + std::strerror(errno);
        if (r <= 0)
            return r;
        if (const long n = readOne(buffer, capacity); n != 0)
            return n;
    }
}

bool EcTransport::sendDone(long sent, std::size_t size, const char *what)
{
    if (sent == static_cast<long>(size))
        return true;
    m_lastError = std::string(what) + " send: " + (sent < 0 ? std::strerror(errno) : "short write");
    return false;
}

void EcTransport::closeSocket()
{
    if (m_fd >= 0)
        ::close(m_fd);
    m_fd = -1;
}

} // namespace riasmc::ec
