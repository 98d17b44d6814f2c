#include "app/engine/udp_stream.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

namespace riasmc {

std::string StreamTarget::url() const
{
    const bool v6 = host.find(':') != std::string::npos;
    return "udp://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::optional<StreamTarget> parseStreamUrl(const std::string &url, std::string *why)
{
    auto fail = [&](const std::string &what) -> std::optional<StreamTarget> {
        if (why)
            *why = "--stream " + url + " is invalid: " + what +
                   " (expected udp://HOST:PORT, e.g. udp://127.0.0.1:9870)";
        return std::nullopt;
    };
    const std::string scheme = "udp://";
    if (url.compare(0, scheme.size(), scheme) != 0)
        return fail("the scheme must be udp://");
    const std::string rest = url.substr(scheme.size());
    StreamTarget t;
    std::string portText;
    if (!rest.empty() && rest[0] == '[') {
        const size_t close = rest.find(']');
        if (close == std::string::npos || close + 1 >= rest.size() || rest[close + 1] != ':')
            return fail("an IPv6 address is written [ADDRESS]:PORT");
        t.host = rest.substr(1, close - 1);
        portText = rest.substr(close + 2);
    } else {
        const size_t colon = rest.rfind(':');
        if (colon == std::string::npos)
            return fail("no port");
        t.host = rest.substr(0, colon);
        portText = rest.substr(colon + 1);
    }
    if (t.host.empty())
        return fail("no host");
    if (portText.empty() || portText.find_first_not_of("0123456789") != std::string::npos ||
        portText.size() > 5 || std::stoi(portText) < 1 || std::stoi(portText) > 65535)
        return fail("the port must be 1..65535");
    t.port = std::stoi(portText);
    return t;
}

SampleStream::SampleStream(SpscRing<Sample> &samples, StreamConfig config)
    : m_samples(samples), m_config(std::move(config)), m_names(csvColumnNames(m_config.layout)),
      m_values(m_names.size())
{
    m_datagram.reserve(4096);
}

SampleStream::~SampleStream()
{
    finish();
    if (m_fd >= 0)
        ::close(m_fd);
}

bool SampleStream::open(std::string *error)
{
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo *found = nullptr;
    const std::string port = std::to_string(m_config.target.port);
    const int rc = ::getaddrinfo(m_config.target.host.c_str(), port.c_str(), &hints, &found);
    if (rc != 0) {
        if (error)
            *error = "--stream " + m_config.target.url() + ": " + ::gai_strerror(rc);
        return false;
    }
    std::string why = "no address";
    for (addrinfo *a = found; a; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            why = std::strerror(errno);
            continue;
        }
        // connect() on UDP only fixes the destination: send() needs no address per datagram.
        if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
            why = std::strerror(errno);
            ::close(fd);
            continue;
        }
        m_fd = fd;
        break;
    }
    ::freeaddrinfo(found);
    if (m_fd < 0 && error)
        *error = "--stream " + m_config.target.url() + ": " + why;
    return m_fd >= 0;
}

void SampleStream::start()
{
    if (m_fd >= 0 && !m_thread.joinable())
        m_thread = std::thread([this] { threadMain(); });
}

void SampleStream::finish()
{
    m_stop.store(true, std::memory_order_release);
    if (m_thread.joinable()) {
        m_thread.join();
        drain();
    }
}

void SampleStream::appendJson(std::string &out, const Sample &s,
                              const std::vector<std::string> &names, double *scratch,
                              const CsvLayout &layout)
{
    csvRowValues(s, layout, scratch);
    out += "{\"timestamp\":";
    appendNumber(out, std::isfinite(s.t) ? s.t : 0.0);
    for (size_t i = 0; i < names.size(); ++i) {
        if (!std::isfinite(scratch[i]))
            continue; // JSON has no NaN; a missing key is a gap in the plot
        out += ",\"";
        out += names[i];
        out += "\":";
        appendNumber(out, scratch[i]);
    }
    out += '}';
}

void SampleStream::drain()
{
    const double period = m_config.rateHz > 0.0 ? 1.0 / m_config.rateHz : 0.0;
    Sample s;
    while (m_samples.pop(s)) {
        if (m_config.rateHz > 0.0 && s.t < m_nextT)
            continue;
        // The next one due a period later, on the grid of this one (no drift, no bursts).
        m_nextT = s.t + period * (1.0 - 1e-9);
        m_datagram.clear();
        appendJson(m_datagram, s, m_names, m_values.data(), m_config.layout);
        const ssize_t n = ::send(m_fd, m_datagram.data(), m_datagram.size(), MSG_DONTWAIT);
        if (n == static_cast<ssize_t>(m_datagram.size()))
            m_sent.fetch_add(1, std::memory_order_relaxed);
        else
            m_sendFailures.fetch_add(1, std::memory_order_relaxed);
    }
}

void SampleStream::threadMain()
{
    while (!m_stop.load(std::memory_order_acquire)) {
        drain();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

} // namespace riasmc
