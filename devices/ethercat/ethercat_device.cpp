#include "devices/ethercat/ethercat_device.h"

#include "devices/ethercat/ec_scan.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <net/if.h>
#include <pthread.h>
#include <sched.h>
#include <sstream>

namespace riasmc::ec {

namespace {

double monotonicNow()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

template <typename T> T get(const dev::Settings &s, const std::string &key, T fallback)
{
    const auto it = s.find(key);
    if (it == s.end())
        return fallback;
    if (const T *v = std::get_if<T>(&it->second))
        return *v;
    return fallback;
}

double getNumber(const dev::Settings &s, const std::string &key, double fallback)
{
    const auto it = s.find(key);
    if (it == s.end())
        return fallback;
    if (const double *d = std::get_if<double>(&it->second))
        return *d;
    if (const long long *i = std::get_if<long long>(&it->second))
        return static_cast<double>(*i);
    return fallback;
}

dev::Result parseTerminals(const std::string &text, std::vector<std::uint32_t> *out)
{
    out->clear();
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const auto b = item.find_first_not_of(" \t");
        const auto e = item.find_last_not_of(" \t");
        item = b == std::string::npos ? std::string() : item.substr(b, e - b + 1);
        if (item.empty())
            continue;
        if (item == "EK1100")
            out->push_back(kProductEK1100);
        else if (item == "EL4102")
            out->push_back(kProductEL4102);
        else if (item == "EL3102")
            out->push_back(kProductEL3102);
        else if (item.size() > 2 && (item.rfind("0x", 0) == 0 || item.rfind("0X", 0) == 0)) {
            char *end = nullptr;
            const unsigned long v = std::strtoul(item.c_str() + 2, &end, 16);
            if (!end || *end)
                return dev::Result::failure("device.terminals: \"" + item +
                                            "\" is not a hexadecimal product code");
            out->push_back(static_cast<std::uint32_t>(v));
        } else {
            return dev::Result::failure("device.terminals: \"" + item +
                                        "\" is not a known terminal (valid: EK1100, EL4102, "
                                        "EL3102 or a product code such as 0x0C1E3052)");
        }
    }
    if (out->empty())
        return dev::Result::failure("device.terminals = \"" + text +
                                    "\" lists no terminal (e.g. \"EK1100,EL4102,EL3102\")");
    return dev::Result::success();
}

} // namespace

dev::Result parseStartupSdos(const std::string &text, std::vector<StartupSdo> *out)
{
    out->clear();
    std::stringstream ss(text);
    std::string item;
    int n = 0;
    while (std::getline(ss, item, ';')) {
        const auto b = item.find_first_not_of(" \t");
        if (b == std::string::npos)
            continue;
        item = item.substr(b, item.find_last_not_of(" \t") - b + 1);
        ++n;
        const std::string where =
            "device.sdo entry " + std::to_string(n) + " (\"" + dev::printableText(item) + "\")";
        std::stringstream fields(item);
        std::string slave, object, type, value, extra;
        fields >> slave >> object >> type >> value >> extra;
        if (value.empty() || !extra.empty())
            return dev::Result::failure(where + " is invalid: expected \"SLAVE INDEX:SUB TYPE "
                                                "VALUE\", e.g. \"EL3102 0x8000:06 bool 1\"");
        StartupSdo e;
        e.text = item;
        char *end = nullptr;
        const long pos = std::strtol(slave.c_str(), &end, 10);
        if (end && !*end && pos >= 1 && pos <= 255)
            e.position = static_cast<int>(pos);
        else if (slave == "EK1100" || slave == "EL4102" || slave == "EL3102")
            e.terminal = slave;
        else
            return dev::Result::failure(where + ": slave \"" + dev::printableText(slave) +
                                        "\" is invalid (valid: a position 1..255, or EL4102 / "
                                        "EL3102 for the first such terminal)");
        const auto colon = object.find(':');
        unsigned long index = 0, sub = 0;
        bool okObject = colon != std::string::npos;
        if (okObject) {
            const std::string i = object.substr(0, colon), si = object.substr(colon + 1);
            index = std::strtoul(i.c_str(), &end, 16);
            okObject = !i.empty() && end && !*end && index <= 0xFFFF;
            sub = std::strtoul(si.c_str(), &end, 16);
            okObject = okObject && !si.empty() && end && !*end && sub <= 0xFF;
        }
        if (!okObject)
            return dev::Result::failure(where + ": object \"" + dev::printableText(object) +
                                        "\" is invalid (valid: INDEX:SUB in hexadecimal, e.g. "
                                        "0x8000:06)");
        e.index = static_cast<std::uint16_t>(index);
        e.subIndex = static_cast<std::uint8_t>(sub);
        struct Type
        {
            const char *name;
            int bytes;
            bool isSigned;
        };
        const Type types[] = {{"bool", 1, false}, {"u8", 1, false}, {"u16", 2, false},
                              {"u32", 4, false},  {"i8", 1, true},  {"i16", 2, true},
                              {"i32", 4, true}};
        const Type *t = nullptr;
        for (const Type &k : types)
            if (type == k.name)
                t = &k;
        if (!t)
            return dev::Result::failure(where + ": type \"" + dev::printableText(type) +
                                        "\" is invalid (valid: bool, u8, u16, u32, i8, i16, i32)");
        e.bytes = t->bytes;
        e.isSigned = t->isSigned;
        errno = 0;
        const long long v = std::strtoll(value.c_str(), &end, 0);
        const long long lo = t->isSigned ? -(1LL << (8 * t->bytes - 1)) : 0;
        const long long hi = type == "bool" ? 1
                             : t->isSigned  ? (1LL << (8 * t->bytes - 1)) - 1
                                            : (1LL << (8 * t->bytes)) - 1;
        if (!end || *end || errno || v < lo || v > hi)
            return dev::Result::failure(where + ": value \"" + dev::printableText(value) +
                                        "\" is invalid (valid for " + type + ": " +
                                        std::to_string(lo) + ".." + std::to_string(hi) + ")");
        e.value = v;
        out->push_back(e);
    }
    return dev::Result::success();
}

EthercatDevice::EthercatDevice()
{
    m_mapping.configure(EcMappingSettings());
}

EthercatDevice::~EthercatDevice()
{
    cleanup();
    stopIoThread();
}

dev::DeviceInfo EthercatDevice::describe()
{
    using T = dev::SettingSpec::Type;
    dev::DeviceInfo i;
    i.name = "ethercat";
    i.displayName = "EtherCAT (EK1100 + EL4102 + EL3102)";
    i.version = "0.1.0";
    i.yUnit = "m";
    i.uUnit = "A";
    i.extraColumns = {"ec_wkc", "ec_al_status", "ec_slave_faults", "ec_lost_frames"};
    i.settings = {
        dev::makeSetting(
            "transport", "Transport", T::Choice, std::string("udp"), "",
            "udp: EtherCAT over UDP (port 34980); raw: Ethernet frames on an interface "
            "(needs CAP_NET_RAW)",
            0, 0, false, {"udp", "raw"}),
        dev::withCheck(dev::makeSetting("host", "UDP host", T::String, std::string("127.0.0.1"), "",
                                        "IPv4 address of the UDP segment (transport udp)"),
                       [](const dev::SettingValue &v) {
                           in_addr a{};
                           return inet_pton(AF_INET, std::get<std::string>(v).c_str(), &a) == 1
                                      ? std::string()
                                      : std::string("expected an IPv4 address such as 127.0.0.1");
                       }),
        dev::makeSetting("port", "UDP port", T::Int, 34980LL, "", "UDP port of the segment", 1,
                         65535, true),
        dev::makeSetting("interface", "Network interface", T::String, std::string(""), "",
                         "interface of the segment (transport raw), e.g. eth1"),
        dev::makeSetting("cycle_period", "Cycle period", T::Double, 0.005, "s",
                         "period of the cyclic process-data exchange", 0.0002, 0.1, true),
        dev::makeSetting(
            "frame_timeout_us", "Frame timeout", T::Int, 0LL, "us",
            "reply timeout of one frame; 0: two cycles, at most 2000 us (SOEM's default)", 0,
            100000, true),
        dev::withCheck(
            dev::makeSetting("terminals", "Expected terminals", T::String,
                             std::string("EK1100,EL4102,EL3102"), "",
                             "terminals in segment order: names or product codes, comma separated"),
            [](const dev::SettingValue &v) {
                std::vector<std::uint32_t> list;
                const dev::Result r = parseTerminals(std::get<std::string>(v), &list);
                const std::string prefix = "device.terminals: ";
                if (r)
                    return std::string();
                return r.message.rfind(prefix, 0) == 0 ? r.message.substr(prefix.size())
                                                       : r.message;
            }),
        dev::makeSetting("output_channel", "EL4102 channel", T::Int, 1LL, "",
                         "analog output channel driving the V/I converter", 1, 2, true),
        dev::makeSetting("input_channel", "EL3102 channel", T::Int, 1LL, "",
                         "analog input channel reading the potentiometer", 1, 2, true),
        dev::makeSetting("vi_gain", "V/I converter gain", T::Double, 0.04, "A/V",
                         "current per volt of the converter (10 V -> 0.4 A)", 1e-6, 10.0, true),
        dev::withCheck(dev::makeSetting("pot_gain", "Potentiometer gain", T::Double, 0.001, "m/V",
                                        "displacement per volt of the potentiometer", -1.0, 1.0,
                                        true),
                       [](const dev::SettingValue &v) {
                           return std::get<double>(v) != 0.0
                                      ? std::string()
                                      : std::string("expected a number in -1..1 other than 0");
                       }),
        dev::makeSetting("pot_zero", "Potentiometer zero", T::Double, 0.0, "V",
                         "potentiometer voltage at zero displacement", -10.0, 10.0, true),
        dev::makeSetting("lost_frame_limit", "Lost-frame limit", T::Int, 10LL, "cycles",
                         "consecutive lost or invalid cycles before the device reports an error", 1,
                         100000, true),
        dev::makeSetting("recovery_timeout", "Recovery timeout", T::Double, 2.0, "s",
                         "time allowed to bring a faulted slave back to OP", 0.05, 60.0, true),
        dev::makeSetting("state_timeout", "State timeout", T::Double, 2.0, "s",
                         "time allowed for one state transition at start-up", 0.05, 60.0, true),
        dev::makeSetting(
            "sm_watchdog_ms", "SM watchdog", T::Int, 0LL, "ms",
            "sync manager watchdog of the terminals: outputs fall to 0 after this time "
            "without process data (0: the terminals' default, 100 ms)",
            0, 6553, true),
        dev::withCheck(
            dev::makeSetting("sdo", "Start-up SDOs", T::String, std::string(""), "",
                             "CoE objects written in PREOP and read back, \"SLAVE INDEX:SUB TYPE "
                             "VALUE\" separated by ';' (e.g. \"EL3102 0x8000:06 bool 1\")"),
            [](const dev::SettingValue &v) {
                std::vector<StartupSdo> list;
                const dev::Result r = parseStartupSdos(std::get<std::string>(v), &list);
                return r ? std::string() : r.message;
            }),
        dev::makeSetting("io_priority", "I/O thread priority", T::Int, 0LL, "",
                         "SCHED_FIFO priority of the I/O thread (0: normal scheduling)", 0, 99,
                         true),
    };
    // The raw transport names its interface: found here, before anything is opened.
    i.checkCombination = [](const dev::Settings &s) -> std::string {
        if (std::get<std::string>(s.at("transport")) != "raw")
            return {};
        const std::string &iface = std::get<std::string>(s.at("interface"));
        if (iface.empty())
            return "device.interface is empty, but device.transport = raw needs the name of "
                   "the network interface the segment is connected to (e.g. "
                   "device.interface=eth1), or device.transport = udp";
        if (iface.size() >= IFNAMSIZ || iface.find('/') != std::string::npos)
            return "device.interface = \"" + dev::printableText(iface, 80) +
                   "\" is invalid: expected a network interface name of 1.." +
                   std::to_string(IFNAMSIZ - 1) + " characters without '/', e.g. eth1";
        return {};
    };
    i.yRange = {-10.0 * 0.001, 10.0 * 0.001};
    i.uRange = {0.0, 0.04 * 10.0};
    return i;
}

dev::DeviceInfo EthercatDevice::info() const
{
    dev::DeviceInfo i = describe();
    i.yRange = {m_mapping.minDisplacement(), m_mapping.maxDisplacement()};
    i.uRange = {0.0, m_mapping.maxCurrent()};
    i.samplePeriod = m_period;
    return i;
}

dev::Result EthercatDevice::doConfigure(const dev::Settings &s)
{
    // Counters describe one configuration (one run).
    m_counters.reset();
    for (std::atomic<std::uint64_t> *c :
         {&m_cycles, &m_wkcErrors, &m_slaveFaults, &m_recoveries, &m_maxInvalid, &m_overruns})
        c->store(0);
    m_maxRoundTripUs = 0.0;
    setFault("");
    m_transportKind = get<std::string>(s, "transport", "udp");
    m_host = get<std::string>(s, "host", "127.0.0.1");
    m_port = static_cast<int>(get<long long>(s, "port", 34980));
    m_interface = get<std::string>(s, "interface", "");
    m_period = getNumber(s, "cycle_period", 0.005);
    m_frameTimeoutUs = static_cast<long>(get<long long>(s, "frame_timeout_us", 0));
    m_lostFrameLimit = static_cast<int>(get<long long>(s, "lost_frame_limit", 10));
    m_recoveryTimeout = getNumber(s, "recovery_timeout", 2.0);
    m_ioPriority = static_cast<int>(get<long long>(s, "io_priority", 0));
    const double stateTimeout = getNumber(s, "state_timeout", 2.0);
    const int smWatchdogMs = static_cast<int>(get<long long>(s, "sm_watchdog_ms", 0));
    m_smWatchdogS = (smWatchdogMs > 0 ? smWatchdogMs : 100) * 1e-3;
    if (dev::Result r = parseTerminals(get<std::string>(s, "terminals", ""), &m_expected); !r)
        return r;
    if (dev::Result r = parseStartupSdos(get<std::string>(s, "sdo", ""), &m_startupSdos); !r)
        return r;
    EcMappingSettings ms;
    ms.outputChannel = static_cast<int>(get<long long>(s, "output_channel", 1));
    ms.inputChannel = static_cast<int>(get<long long>(s, "input_channel", 1));
    ms.viGain = getNumber(s, "vi_gain", 0.04);
    ms.potGain = getNumber(s, "pot_gain", 0.001);
    ms.potZeroVolts = getNumber(s, "pot_zero", 0.0);
    if (dev::Result r = m_mapping.configure(ms); !r)
        return dev::Result::failure("device: " + r.message);
    if (m_frameTimeoutUs == 0)
        m_frameTimeoutUs = std::min(2000L, static_cast<long>(m_period * 2e6));

    if (dev::Result r = openEcTransport(s, &m_transport); !r)
        return r;
    m_master = std::make_unique<EcMaster>(*m_transport);
    m_master->setFrameTimeoutUs(acyclicTimeoutUs());
    m_master->setEepromTimeoutMs(m_transportKind == "raw" ? 20 : 200);
    m_master->setStateTimeoutMs(static_cast<int>(stateTimeout * 1000.0));
    m_master->setSmWatchdogMs(smWatchdogMs);
    if (dev::Result r = m_master->scan(); !r)
        return r;
    if (dev::Result r = m_master->checkConfiguration(m_expected); !r)
        return r;
    int out = -1;
    int in = -1;
    for (std::size_t k = 0; k < m_master->slaves().size(); ++k) {
        const EcSlave &sl = m_master->slaves()[k];
        if (out < 0 && sl.product == kProductEL4102)
            out = static_cast<int>(k);
        if (in < 0 && sl.product == kProductEL3102)
            in = static_cast<int>(k);
    }
    if (out < 0 || in < 0)
        return dev::Result::failure(
            "device.terminals: the segment needs an EL4102 (output) and an EL3102 (input); "
            "found " +
            m_master->describeStates());
    // PREOP; the start-up SDOs; the identity and PDO assignment over CoE; the channels'
    // places in the process data from what the terminals really assign. A refusal on the
    // way takes the segment back to INIT: nothing was driven.
    auto backToInit = [this](dev::Result r) {
        m_master->stop();
        return r;
    };
    if (dev::Result r = m_master->configureMailboxes(); !r)
        return backToInit(r);
    if (dev::Result r = writeStartupSdos(); !r)
        return backToInit(r);
    if (dev::Result r = m_master->readCoeConfiguration(); !r)
        return backToInit(r);
    postEmergencies();
    if (dev::Result r = m_mapping.bind(m_master->slaves()[static_cast<std::size_t>(out)],
                                       m_master->slaves()[static_cast<std::size_t>(in)]);
        !r)
        return backToInit(r);
    if (dev::Result r = m_master->mapProcessData(); !r)
        return r;
    const EcSlave &o = m_master->slaves()[static_cast<std::size_t>(out)];
    const EcSlave &i = m_master->slaves()[static_cast<std::size_t>(in)];
    m_outOffset = o.outputOffset;
    m_inOffset = i.inputOffset;
    // Zero outputs, one round trip: the inputs are valid in SAFEOP.
    std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
    m_master->setFrameTimeoutUs(m_frameTimeoutUs);
    m_epoch = monotonicNow();
    const EcCycleResult r = m_master->exchange();
    if (r.ok())
        publish(m_mapping.readInput(m_master->inputs() + m_inOffset, nullptr), 0.0, r.wkc,
                r.alStatusOr);
    m_failed = false;
    m_faultActive = false;
    m_silentHold = false;
    m_command = 0.0;
    return dev::Result::success();
}

dev::Result EthercatDevice::writeStartupSdos()
{
    int n = 0;
    for (const StartupSdo &e : m_startupSdos) {
        ++n;
        const std::string where =
            "device.sdo entry " + std::to_string(n) + " (\"" + dev::printableText(e.text) + "\")";
        const EcSlave *slave = nullptr;
        for (const EcSlave &s : m_master->slaves())
            if (!slave && (e.position ? s.position == e.position : s.name == e.terminal))
                slave = &s;
        if (!slave)
            return dev::Result::failure(where + ": no such slave on the segment (found: " +
                                        m_master->describeStates() + ")");
        if (!slave->hasCoe())
            return dev::Result::failure(where + ": " + slave->describe() + " has no CoE mailbox");
        std::vector<std::uint8_t> data(static_cast<std::size_t>(e.bytes));
        for (int i = 0; i < e.bytes; ++i)
            data[static_cast<std::size_t>(i)] =
                static_cast<std::uint8_t>(static_cast<std::uint64_t>(e.value) >> (8 * i));
        if (dev::Result r = m_master->coe().download(*slave, e.index, e.subIndex, data); !r)
            return dev::Result::failure(where + " was refused: " + r.message);
        std::vector<std::uint8_t> back;
        if (dev::Result r = m_master->coe().upload(*slave, e.index, e.subIndex, &back); !r)
            return dev::Result::failure(where + " could not be read back: " + r.message);
        if (back != data) {
            std::string got;
            char buf[4];
            for (std::uint8_t b : back) {
                std::snprintf(buf, sizeof buf, "%02X", b);
                got += (got.empty() ? "" : " ") + std::string(buf);
            }
            return dev::Result::failure(where + ": written, but it reads back as " +
                                        (got.empty() ? std::string("nothing") : got) +
                                        " (bytes, little-endian)");
        }
    }
    return dev::Result::success();
}

void EthercatDevice::postEmergencies()
{
    for (const EcEmergency &e : m_master->coe().takeEmergencies()) {
        const auto &sl = m_master->slaves();
        const std::string text = e.position >= 1 && e.position <= static_cast<int>(sl.size())
                                     ? e.describe(sl[static_cast<std::size_t>(e.position - 1)])
                                     : std::string("EtherCAT: CoE emergency from position ") +
                                           std::to_string(e.position);
        setFault(text);
    }
}

dev::Result EthercatDevice::doActivate()
{
    if (!m_master)
        return dev::Result::failure("EtherCAT: not configured");
    m_command = 0.0;
    m_failed = false;
    m_faultActive = false;
    m_silentHold = false;
    m_consecutiveInvalid = 0;
    std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
    m_master->setFrameTimeoutUs(acyclicTimeoutUs());
    dev::Result r = m_master->goOperational();
    if (!r) {
        m_master->setFrameTimeoutUs(m_frameTimeoutUs);
        return r;
    }
    m_epoch = monotonicNow();
    m_latest.publish(Published{}); // nothing fresh until the first exchange in OP
    // A first measurement in OP, so that the first read() after activate() is fresh.
    const EcCycleResult first = m_master->exchange();
    m_master->setFrameTimeoutUs(m_frameTimeoutUs);
    if (first.ok())
        publish(m_mapping.readInput(m_master->inputs() + m_inOffset, nullptr), 0.0, first.wkc,
                first.alStatusOr);
    m_mailboxPoll.prepare(m_master->slaves(),
                          std::max(1, static_cast<int>(kEmergencyPollS / m_period + 0.5)));
    m_stopIo = false;
    m_io = std::thread([this] { ioLoop(); });
    return dev::Result::success();
}

void EthercatDevice::stopIoThread()
{
    m_stopIo = true;
    if (m_io.joinable())
        m_io.join();
}

dev::Result EthercatDevice::doDeactivate()
{
    m_command = 0.0;
    stopIoThread();
    if (!m_master)
        return dev::Result::success();
    if (m_master->silent()) // gone: no state requests to wait for (the I/O thread sent 0)
        return dev::Result::failure("EtherCAT: the segment does not answer; its terminals' SM "
                                    "watchdog puts their outputs to 0");
    m_master->setFrameTimeoutUs(acyclicTimeoutUs());
    std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
    m_master->exchange();
    m_master->acknowledgeErrors();
    dev::Result r = m_master->requestState(kStateSafeOp, false);
    m_master->setFrameTimeoutUs(m_frameTimeoutUs);
    return r;
}

void EthercatDevice::doCleanup()
{
    stopIoThread();
    if (m_master && !m_master->silent()) { // a segment that is gone is not stopped frame by frame
        m_master->setFrameTimeoutUs(acyclicTimeoutUs());
        if (!m_master->slaves().empty()) {
            m_master->acknowledgeErrors();
            m_master->stop();
        }
    }
    m_master.reset();
    if (m_transport)
        m_transport->close();
    m_transport.reset();
}

void EthercatDevice::publish(double y, double deviceTime, int wkc, int al)
{
    m_latest.publish(Published{y, deviceTime, monotonicNow(), wkc, al});
}

dev::IoStatus EthercatDevice::doRead(double /*t*/, dev::Measurement &out)
{
    if (m_failed.load(std::memory_order_acquire))
        return dev::IoStatus::Error;
    m_latest.take(m_lastRead); // wait-free: the newest value, whatever the I/O thread does
    const Published &p = m_lastRead;
    out.y = p.y;
    out.deviceTime = p.deviceTime;
    out.nExtra = 4;
    out.extra[0] = p.wkc;
    out.extra[1] = p.al;
    out.extra[2] = static_cast<double>(m_slaveFaults.load(std::memory_order_relaxed));
    out.extra[3] = static_cast<double>(dev::DeviceCounters::value(m_counters.lostFrames));
    // Fresh: a valid reply within two cycles plus the frame timeout.
    const double maxAge = 2.0 * m_period + m_frameTimeoutUs * 1e-6;
    const bool fresh = p.mono >= 0.0 && monotonicNow() - p.mono <= maxAge;
    if (state() != dev::DeviceState::Active || m_faultActive.load(std::memory_order_acquire) ||
        m_silentHold.load(std::memory_order_acquire) || !fresh) {
        dev::DeviceCounters::add(m_counters.staleCycles);
        return dev::IoStatus::Stale;
    }
    return dev::IoStatus::Ok;
}

dev::IoStatus EthercatDevice::doWrite(double /*t*/, double u)
{
    if (m_failed.load(std::memory_order_acquire))
        return dev::IoStatus::Error;
    m_command.store(std::isfinite(u) ? u : 0.0, std::memory_order_relaxed);
    // While a slave fault is recovered, or the segment has been silent for longer than its SM
    // watchdog, the I/O thread puts 0 on the wire, not u.
    return m_faultActive.load(std::memory_order_acquire) ||
                   m_silentHold.load(std::memory_order_acquire)
               ? dev::IoStatus::Held
               : dev::IoStatus::Ok;
}

void EthercatDevice::doSafeOutput()
{
    m_command.store(0.0, std::memory_order_relaxed);
}

void EthercatDevice::setFault(const std::string &text)
{
    std::lock_guard<std::mutex> lock(m_faultMutex);
    m_lastFault = text;
}

std::string EthercatDevice::lastFault() const
{
    std::lock_guard<std::mutex> lock(m_faultMutex);
    return m_lastFault;
}

void EthercatDevice::trip(const std::string &message)
{
    if (m_failed.load())
        return;
    setError(message); // written before m_failed is released: read by the owner after Error
    m_failed.store(true, std::memory_order_release);
}

void EthercatDevice::superviseAndRecover(const EcCycleResult &r, double now)
{
    const std::uint8_t al = r.alStatusOr;
    const bool healthy = r.alValid && !(al & kAlErrorFlag) && (al & kAlStateMask) == kStateOp;
    if (!m_faultActive.load(std::memory_order_relaxed)) {
        if (!r.alValid || healthy)
            return;
        m_faultActive.store(true, std::memory_order_release);
        m_slaveFaults.fetch_add(1, std::memory_order_relaxed);
        std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
        m_master->readAlStatus();
        setFault("EtherCAT: slave fault during operation: " + m_master->describeStates() +
                 "; outputs set to 0, recovery started");
        postNotice(lastFault().c_str());
        m_faultStart = now;
        m_phase = RecoveryPhase::Acknowledge;
        m_phaseStart = now;
    }
    if (healthy) {
        m_faultActive.store(false, std::memory_order_release);
        m_recoveries.fetch_add(1, std::memory_order_relaxed);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.0f ms", (now - m_faultStart) * 1e3);
        setFault(lastFault() + "; recovered to OP after " + buf);
        postNotice((std::string("EtherCAT: the segment recovered to OP after ") + buf +
                    "; outputs live again")
                       .c_str());
        return;
    }
    if (now - m_faultStart > m_recoveryTimeout) {
        m_master->readAlStatus();
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g s", m_recoveryTimeout);
        trip("EtherCAT: recovery failed: the segment did not return to OP within " +
             std::string(buf) + " (" + m_master->describeStates() + "); outputs are at 0");
        return;
    }
    switch (m_phase) {
    case RecoveryPhase::Acknowledge:
        m_master->acknowledgeErrors();
        m_phase = RecoveryPhase::RequestOp;
        m_phaseStart = now;
        break;
    case RecoveryPhase::RequestOp:
        if (r.alValid && !(al & kAlErrorFlag)) {
            m_master->requestStateNoWait(kStateOp);
            m_phase = RecoveryPhase::WaitOp;
            m_phaseStart = now;
        } else if (now - m_phaseStart > 0.1) {
            m_phase = RecoveryPhase::Acknowledge;
        }
        break;
    case RecoveryPhase::WaitOp:
        if (r.alValid && (al & kAlErrorFlag))
            m_phase = RecoveryPhase::Acknowledge;
        else if (now - m_phaseStart > 0.5)
            m_phase = RecoveryPhase::RequestOp;
        break;
    }
}

void EthercatDevice::ioLoop()
{
    if (m_ioPriority > 0) {
        sched_param sp{};
        sp.sched_priority = m_ioPriority;
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); // best effort
    }
    const long periodNs = static_cast<long>(m_period * 1e9);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    double lastReplyAt = monotonicNow(); // activate() ended on a valid exchange
    while (!m_stopIo.load(std::memory_order_relaxed)) {
        // One clock read for the silence check and the round trip (which so includes the few
        // nanoseconds of writing the outputs).
        const double sentAt = monotonicNow();
        // Silent for longer than the terminals' SM watchdog: they have dropped to SAFEOP+ERR
        // with their outputs at 0. Writing the live command now would put it on the wire the
        // moment they are back in OP, before a reply has shown their state: write 0 until one
        // does (the supervision then takes over: a fault is recovered, an OP segment goes live).
        if (!m_silentHold.load(std::memory_order_relaxed) && sentAt - lastReplyAt > m_smWatchdogS) {
            m_silentHold.store(true, std::memory_order_release);
            char buf[160];
            std::snprintf(buf, sizeof buf,
                          "EtherCAT: no reply for over the SM watchdog (%.0f ms): outputs held at "
                          "0 until the segment answers",
                          m_smWatchdogS * 1e3);
            postNotice(buf);
        }
        const bool outputsLive = !m_faultActive.load(std::memory_order_relaxed) &&
                                 !m_failed.load(std::memory_order_relaxed) &&
                                 !m_silentHold.load(std::memory_order_relaxed);
        if (outputsLive)
            m_mapping.writeOutput(m_master->outputs() + m_outOffset,
                                  m_command.load(std::memory_order_relaxed));
        else
            std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
        EcExtraDatagram *mailbox = m_mailboxPoll.next();
        const EcCycleResult r = m_master->exchange(mailbox);
        const double now = monotonicNow();
        EcEmergency emergency;
        if (mailbox && m_mailboxPoll.done(&emergency)) {
            m_emergencies.fetch_add(1, std::memory_order_relaxed);
            if (const EcSlave *from = m_mailboxPoll.slave(emergency.position)) {
                char text[256] = "EtherCAT: ";
                emergency.describeTo(text + 10, sizeof text - 10, *from);
                postNotice(text);
            }
        }
        if (r.status != EcCycleResult::Status::Lost &&
            (now - sentAt) * 1e6 > m_maxRoundTripUs.load(std::memory_order_relaxed))
            m_maxRoundTripUs.store((now - sentAt) * 1e6, std::memory_order_relaxed);
        m_cycles.fetch_add(1, std::memory_order_relaxed);
        dev::DeviceCounters::add(m_counters.framesSent);
        if (r.lateReplies)
            dev::DeviceCounters::add(m_counters.lateFrames,
                                     static_cast<std::uint64_t>(r.lateReplies));
        switch (r.status) {
        case EcCycleResult::Status::Ok:
        case EcCycleResult::Status::WkcMismatch:
        case EcCycleResult::Status::Corrupt:
            dev::DeviceCounters::add(m_counters.framesReceived);
            break;
        default:
            break;
        }
        // Supervision first: a measurement showing a slave out of OP is published after the
        // fault flag is set, so that the cycle that reads it also finds its output held.
        if (!m_failed.load(std::memory_order_relaxed) && r.status != EcCycleResult::Status::Lost)
            superviseAndRecover(r, now);
        if (r.status != EcCycleResult::Status::Lost) {
            lastReplyAt = now;
            if (r.alValid && m_silentHold.load(std::memory_order_relaxed)) {
                // The segment's state is known again: a fault holds the outputs from here.
                m_silentHold.store(false, std::memory_order_release);
                postNotice(m_faultActive.load(std::memory_order_relaxed)
                               ? "EtherCAT: the segment answers again (a slave fault is being "
                                 "recovered)"
                               : "EtherCAT: the segment answers again in OP; outputs live again");
            }
        }
        if (r.ok()) {
            m_consecutiveInvalid = 0;
            publish(m_mapping.readInput(m_master->inputs() + m_inOffset, nullptr), now - m_epoch,
                    r.wkc, r.alStatusOr);
        } else {
            ++m_consecutiveInvalid;
            if (r.status == EcCycleResult::Status::Lost)
                dev::DeviceCounters::add(m_counters.lostFrames);
            else
                dev::DeviceCounters::add(m_counters.errorFrames);
            if (r.status == EcCycleResult::Status::WkcMismatch)
                m_wkcErrors.fetch_add(1, std::memory_order_relaxed);
            if (static_cast<std::uint64_t>(m_consecutiveInvalid) > m_maxInvalid.load())
                m_maxInvalid.store(static_cast<std::uint64_t>(m_consecutiveInvalid));
            if (m_consecutiveInvalid >= m_lostFrameLimit && !m_failed.load()) {
                std::string why = toString(r.status);
                if (r.status == EcCycleResult::Status::WkcMismatch)
                    why += " (WKC " + std::to_string(r.wkc) + ", expected " +
                           std::to_string(r.expectedWkc) + ")";
                trip("EtherCAT watchdog: " + std::to_string(m_consecutiveInvalid) +
                     " consecutive cycles without a valid reply over " + m_transport->describe() +
                     " (limit device.lost_frame_limit = " + std::to_string(m_lostFrameLimit) +
                     "; last: " + why + "); outputs are driven to 0");
            }
        }

        next.tv_nsec += periodNs;
        while (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            ++next.tv_sec;
        }
        timespec cur{};
        clock_gettime(CLOCK_MONOTONIC, &cur);
        const double lag = (cur.tv_sec - next.tv_sec) + (cur.tv_nsec - next.tv_nsec) * 1e-9;
        if (lag > 0.0)
            m_overruns.fetch_add(1, std::memory_order_relaxed);
        if (lag > m_period)
            next = cur; // missed more than a cycle: restart the schedule instead of bursting
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
        }
    }
    // Leave the outputs at 0 on the wire.
    std::fill(m_master->outputs(), m_master->outputs() + m_master->outputSize(), 0);
    m_master->exchange();
}

dev::DeviceStats EthercatDevice::stats() const
{
    return m_counters.snapshot();
}

EthercatStats EthercatDevice::ethercatStats() const
{
    EthercatStats s;
    s.cycles = m_cycles.load(std::memory_order_relaxed);
    s.wkcErrors = m_wkcErrors.load(std::memory_order_relaxed);
    s.slaveFaults = m_slaveFaults.load(std::memory_order_relaxed);
    s.recoveries = m_recoveries.load(std::memory_order_relaxed);
    s.maxConsecutiveInvalid = m_maxInvalid.load(std::memory_order_relaxed);
    s.overruns = m_overruns.load(std::memory_order_relaxed);
    s.emergencies = m_emergencies.load(std::memory_order_relaxed);
    s.maxRoundTripUs = m_maxRoundTripUs.load(std::memory_order_relaxed);
    s.watchdogTripped = m_failed.load(std::memory_order_relaxed);
    s.faultActive = m_faultActive.load(std::memory_order_relaxed);
    return s;
}

} // namespace riasmc::ec
