#include "devices/ethercat/ec_master.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

namespace riasmc::ec {

namespace {

using Clock = std::chrono::steady_clock;

std::string hex(std::uint32_t v, int digits)
{
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
    return buf;
}

std::string productText(std::uint32_t product)
{
    const char *name = terminalName(product);
    return std::string(name ? name : "unknown terminal") + " (" + hex(product, 8) + ")";
}

// Start-up and shutdown frames are resent when their reply is lost: with 5 % frame loss a
// start-up sends thousands of them, and 3 tries failed one start-up in five; 8 tries make a
// lost command about 4e-11 likely per command. The first try waits one frame timeout; each
// retry waits twice as long as the one before, up to kAcyclicMaxTimeoutUs, so that a host
// that is busy for tens of milliseconds (start-up runs outside the real-time loop) delays
// the start-up instead of failing it, while a lost frame still costs one short timeout.
constexpr int kAcyclicRetries = 8;
// A segment that left kSilentAfterFrames frames in a row unanswered (a frozen or killed
// simulator, a pulled cable) is gone (silent()): a command then tries once (no 8 growing
// timeouts each), so that driving it safe and closing it take milliseconds, not seconds
// (Quit, a fault). At 5 % frame loss, 8 losses in a row happen about 4e-11 of the time; any
// reply ends it.
constexpr long kAcyclicMaxTimeoutUs = 50000;
constexpr int kMaxSiiWords = 2048;

} // namespace

const char *toString(EcCycleResult::Status status)
{
    switch (status) {
    case EcCycleResult::Status::Ok:
        return "ok";
    case EcCycleResult::Status::Lost:
        return "frame lost (no reply within the frame timeout)";
    case EcCycleResult::Status::WkcMismatch:
        return "working counter mismatch";
    case EcCycleResult::Status::Corrupt:
        return "malformed reply";
    case EcCycleResult::Status::SendFailed:
        return "send failed";
    }
    return "?";
}

void EcSlave::describeTo(char *buf, std::size_t size) const
{
    std::snprintf(buf, size, "%s at position %d (station 0x%04X, product 0x%08X)",
                  name.empty() ? "slave" : name.c_str(), position, station, product);
}

std::string EcSlave::describe() const
{
    char buf[160];
    describeTo(buf, sizeof buf);
    return buf;
}

std::string EcSlave::describeState() const
{
    std::string s = alStateName(alStatus);
    if (alStatus & kAlErrorFlag)
        s += "+ERR, AL status code " + hex(alStatusCode, 4) + " (" +
             alStatusCodeText(alStatusCode) + ")";
    return s;
}

std::string EcSlave::describePdos(bool inputs) const
{
    const std::vector<EcPdoEntry> &list = inputs ? inputEntries : outputEntries;
    std::string out;
    std::uint16_t pdo = 0;
    bool open = false;
    char buf[48];
    for (const EcPdoEntry &e : list) {
        if (!open || e.pdo != pdo) {
            if (open)
                out += "}, ";
            std::snprintf(buf, sizeof buf, "%s 0x%04X {", inputs ? "TxPDO" : "RxPDO", e.pdo);
            out += buf;
            pdo = e.pdo;
            open = true;
        } else {
            out += ", ";
        }
        std::snprintf(buf, sizeof buf, "0x%04X:%02X %d bit", e.index, e.subIndex, e.bits);
        out += buf;
    }
    return open ? out + "}" : std::string("no PDO");
}

EcMaster::EcMaster(EcTransport &transport) : m_transport(transport) {}

int EcMaster::transact(long timeoutUs, int *lateReplies)
{
    const std::uint8_t idx = m_frame.payload()[kEcHeaderSize + 1];
    if (!m_transport.send(m_frame.payload(), m_frame.size()))
        return -1;
    ++m_framesSent;
    const auto deadline = Clock::now() + std::chrono::microseconds(timeoutUs);
    for (;;) {
        const long remain = static_cast<long>(
            std::chrono::duration_cast<std::chrono::microseconds>(deadline - Clock::now()).count());
        if (remain <= 0) {
            ++m_unanswered;
            return 0;
        }
        const long n = m_transport.receive(m_rxBuffer.data(), m_rxBuffer.size(), remain);
        if (n == 0) {
            ++m_unanswered;
            return 0;
        }
        if (n < 0)
            return -1;
        int count = 0;
        if (EcFrame::parse(m_rxBuffer.data(), static_cast<std::size_t>(n), m_views.data(),
                           static_cast<int>(m_views.size()), &count) != nullptr ||
            count != m_frame.datagramCount()) {
            if (lateReplies)
                ++*lateReplies;
            continue; // a foreign or broken frame: not the reply we wait for
        }
        if (m_views[0].idx != idx) {
            if (lateReplies)
                ++*lateReplies;
            continue; // a late reply of an earlier frame
        }
        ++m_framesReceived;
        m_unanswered = 0;
        return count;
    }
}

int EcMaster::command(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data,
                      std::uint16_t length)
{
    return datagram(cmd, adp, ado, data, length, kAcyclicRetries, m_frameTimeoutUs);
}

int EcMaster::commandOnce(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data,
                          std::uint16_t length, long timeoutUs)
{
    return datagram(cmd, adp, ado, data, length, 1, std::max(timeoutUs, m_frameTimeoutUs));
}

int EcMaster::datagram(Cmd cmd, std::uint16_t adp, std::uint16_t ado, void *data,
                       std::uint16_t length, int tries, long timeoutUs)
{
    // A read request carries zeros, not what the buffer held (e.g. the previous reply).
    const bool readOnly = cmd == Cmd::APRD || cmd == Cmd::FPRD || cmd == Cmd::BRD ||
                          cmd == Cmd::LRD || cmd == Cmd::NOP;
    for (int attempt = 0; attempt < tries; ++attempt) {
        if (attempt > 0 && m_unanswered >= kSilentAfterFrames)
            break; // the segment is gone: one try, no growing timeouts
        m_frame.clear();
        if (!m_frame.add(cmd, ++m_idx, adp, ado, length, readOnly ? nullptr : data))
            return -1;
        const int n = transact(timeoutUs, nullptr);
        timeoutUs = std::max(timeoutUs, std::min(2 * timeoutUs, kAcyclicMaxTimeoutUs));
        if (n < 0)
            return -1;
        if (n == 0)
            continue;
        const EcDatagramView &v = m_views[0];
        if (v.cmd != static_cast<std::uint8_t>(cmd) || v.length != length)
            return -1;
        if (data && length)
            std::memcpy(data, v.data, length);
        return v.wkc;
    }
    return -1;
}

bool EcMaster::readSiiChunk(std::uint16_t station, std::uint16_t word, std::uint8_t *out,
                            int *bytes)
{
    auto deadline = Clock::now() + std::chrono::milliseconds(m_eepromTimeoutMs);
    for (int attempt = 0; attempt < 5; ++attempt) {
        std::uint8_t status[2] = {};
        // Wait until not busy; clear error bits left by an earlier command.
        // The deadline is judged by when a status read was sent: a reply delayed by a busy
        // host is not the EEPROM being busy.
        bool lost = false;
        for (;;) {
            const bool late = Clock::now() > deadline;
            if (command(Cmd::FPRD, station, reg::kEepromControl, status, 2) != 1) {
                lost = true; // even after the retries: start the chunk again
                break;
            }
            if (!(getU16(status) & eeprom::kBusy))
                break;
            if (late)
                return false;
        }
        if (lost)
            continue;
        if (getU16(status) & eeprom::kErrorMask) {
            std::uint8_t zero[2] = {};
            command(Cmd::FPWR, station, reg::kEepromControl, zero, 2);
        }
        std::uint8_t cmd[6] = {};
        putU16(cmd, eeprom::kCmdRead);
        putU32(cmd + 2, word);
        if (command(Cmd::FPWR, station, reg::kEepromControl, cmd, 6) != 1)
            continue;
        // The EEPROM's own time to read starts with the command.
        deadline = Clock::now() + std::chrono::milliseconds(m_eepromTimeoutMs);
        std::uint16_t st = 0;
        for (;;) {
            const bool late = Clock::now() > deadline;
            if (command(Cmd::FPRD, station, reg::kEepromControl, status, 2) != 1) {
                st = eeprom::kAckError; // unknown: start the chunk again
                break;
            }
            st = getU16(status);
            if (!(st & eeprom::kBusy))
                break;
            if (late)
                return false;
        }
        if (st & eeprom::kAckError)
            continue; // retry, as SOEM does on a command/ACK error
        if (st & eeprom::kErrorMask)
            return false;
        *bytes = (st & eeprom::kRead8Bytes) ? 8 : 4;
        if (command(Cmd::FPRD, station, reg::kEepromData, out,
                    static_cast<std::uint16_t>(*bytes)) == 1)
            return true;
    }
    return false;
}

bool EcMaster::readSii(std::uint16_t station, std::vector<std::uint16_t> &words, std::string *error)
{
    words.clear();
    auto ensure = [&](std::size_t upTo) {
        while (words.size() < upTo) {
            if (words.size() >= static_cast<std::size_t>(kMaxSiiWords))
                return false;
            std::uint8_t chunk[8] = {};
            int bytes = 0;
            if (!readSiiChunk(station, static_cast<std::uint16_t>(words.size()), chunk, &bytes))
                return false;
            for (int i = 0; i + 1 < bytes; i += 2)
                words.push_back(getU16(chunk + i));
        }
        return true;
    };
    if (!ensure(sii::kFirstCategory + 2)) {
        *error = "SII read failed at station " + hex(station, 4) + " (EEPROM registers 0x0502)";
        return false;
    }
    std::size_t pos = sii::kFirstCategory;
    for (;;) {
        if (!ensure(pos + 2)) {
            *error = "SII category list of station " + hex(station, 4) + " is unterminated";
            return false;
        }
        const std::uint16_t type = words[pos];
        const std::uint16_t size = words[pos + 1];
        if (type == sii::kCatEnd || type == 0)
            return true;
        if (!ensure(pos + 2 + size)) {
            *error = "SII category " + std::to_string(type) + " of station " + hex(station, 4) +
                     " could not be read";
            return false;
        }
        pos += 2 + size;
    }
}

void EcMaster::parseSii(EcSlave &s, const std::vector<std::uint16_t> &w)
{
    auto u32 = [&](std::size_t i) { return w[i] | (static_cast<std::uint32_t>(w[i + 1]) << 16); };
    s.vendor = u32(sii::kVendor);
    s.product = u32(sii::kProduct);
    s.revision = u32(sii::kRevision);
    s.serial = u32(sii::kSerial);
    s.mailboxOutStart = w[sii::kRxMailboxOffset];
    s.mailboxOutSize = w[sii::kRxMailboxSize];
    s.mailboxInStart = w[sii::kTxMailboxOffset];
    s.mailboxInSize = w[sii::kTxMailboxSize];
    s.mailboxProtocols = w[sii::kMailboxProtocols];
    s.syncManagers.clear();
    s.fmmuUsage.clear();
    s.pdosFromCoe = false;
    s.outputBits = s.inputBits = 0;
    s.outputEntries.clear();
    s.inputEntries.clear();
    s.outputSm = s.inputSm = -1;
    std::vector<std::string> strings;
    int nameIndex = 0;
    int orderIndex = 0;
    // Category data as bytes, for the byte-oriented structures inside.
    auto byteAt = [&](std::size_t wordBase, std::size_t b) -> std::uint8_t {
        const std::uint16_t v = w[wordBase + b / 2];
        return static_cast<std::uint8_t>((b & 1) ? (v >> 8) : (v & 0xFF));
    };
    std::size_t pos = sii::kFirstCategory;
    while (pos + 2 <= w.size()) {
        const std::uint16_t type = w[pos];
        const std::size_t words = w[pos + 1];
        const std::size_t base = pos + 2;
        if (type == sii::kCatEnd || type == 0 || base + words > w.size())
            break;
        const std::size_t bytes = words * 2;
        if (type == sii::kCatStrings && bytes >= 1) {
            const int n = byteAt(base, 0);
            std::size_t b = 1;
            for (int i = 0; i < n && b < bytes; ++i) {
                const std::size_t len = byteAt(base, b++);
                std::string str;
                for (std::size_t k = 0; k < len && b < bytes; ++k)
                    str.push_back(static_cast<char>(byteAt(base, b++)));
                strings.push_back(dev::printableText(str)); // device text: escaped
            }
        } else if (type == sii::kCatGeneral && bytes >= 4) {
            orderIndex = byteAt(base, 2); // group, image, order, name string indexes
            nameIndex = byteAt(base, 3);
        } else if (type == sii::kCatFmmu) {
            for (std::size_t b = 0; b < bytes; ++b)
                if (byteAt(base, b) != 0 && byteAt(base, b) != 0xFF)
                    s.fmmuUsage.push_back(byteAt(base, b));
        } else if (type == sii::kCatSm) {
            for (std::size_t b = 0; b + 8 <= bytes; b += 8) {
                EcSmConfig sm;
                sm.start = static_cast<std::uint16_t>(byteAt(base, b) | (byteAt(base, b + 1) << 8));
                sm.length =
                    static_cast<std::uint16_t>(byteAt(base, b + 2) | (byteAt(base, b + 3) << 8));
                sm.control = byteAt(base, b + 4);
                sm.enable = byteAt(base, b + 6);
                sm.type = byteAt(base, b + 7);
                const int index = static_cast<int>(s.syncManagers.size());
                if (sm.type == sii::kSmOutputs && s.outputSm < 0)
                    s.outputSm = index;
                if (sm.type == sii::kSmInputs && s.inputSm < 0)
                    s.inputSm = index;
                s.syncManagers.push_back(sm);
            }
        } else if (type == sii::kCatTxPdo || type == sii::kCatRxPdo) {
            const bool tx = type == sii::kCatTxPdo;
            int &totalBits = tx ? s.inputBits : s.outputBits;
            std::vector<EcPdoEntry> &list = tx ? s.inputEntries : s.outputEntries;
            std::size_t b = 0;
            while (b + 8 <= bytes) {
                const auto pdoIndex =
                    static_cast<std::uint16_t>(byteAt(base, b) | (byteAt(base, b + 1) << 8));
                const int entries = byteAt(base, b + 2);
                const bool assigned = byteAt(base, b + 3) != 0xFF; // 0xFF: not assigned to an SM
                b += 8;
                for (int e = 0; e < entries && b + 8 <= bytes; ++e, b += 8) {
                    EcPdoEntry entry;
                    entry.pdo = pdoIndex;
                    entry.index =
                        static_cast<std::uint16_t>(byteAt(base, b) | (byteAt(base, b + 1) << 8));
                    entry.subIndex = byteAt(base, b + 2);
                    entry.bits = byteAt(base, b + 5);
                    entry.bitOffset = totalBits;
                    if (assigned) {
                        totalBits += entry.bits;
                        list.push_back(entry);
                    }
                }
            }
        }
        pos = base + words;
    }
    auto text = [&](int index) {
        return index > 0 && index <= static_cast<int>(strings.size())
                   ? strings[static_cast<std::size_t>(index - 1)]
                   : std::string();
    };
    s.name = text(orderIndex);
    s.description = text(nameIndex);
    if (s.name.empty() && terminalName(s.product))
        s.name = terminalName(s.product);
}

dev::Result EcMaster::scan()
{
    m_slaves.clear();
    m_mapped = false;
    std::uint8_t b1[1] = {0};
    std::uint8_t w2[2] = {};
    if (command(Cmd::BWR, 0, 0x0103, b1, 1) < 0)
        return dev::Result::failure("EtherCAT: no reply from the segment over " +
                                    m_transport.describe() +
                                    " (is the segment powered and connected, or the virtual "
                                    "segment running?)");
    // The states as found, before the reset to INIT (what a bus scan shows a user).
    std::vector<std::pair<std::uint8_t, std::uint16_t>> found;
    {
        std::uint8_t t0[2] = {};
        const int n0 = command(Cmd::BRD, 0, reg::kType, t0, 2);
        for (int n = 1; n <= n0; ++n) {
            std::uint8_t st[6] = {};
            const bool ok =
                command(Cmd::APRD, static_cast<std::uint16_t>(1 - n), reg::kAlStatus, st, 6) == 1;
            found.emplace_back(ok ? static_cast<std::uint8_t>(getU16(st) & 0x1F) : 0,
                               ok ? getU16(st + 4) : 0);
        }
    }
    for (int i = 0; i < 2; ++i) {
        putU16(w2, kStateInit | kAlErrorFlag);
        command(Cmd::BWR, 0, reg::kAlControl, w2, 2);
    }
    std::uint8_t type[2] = {};
    const int count = command(Cmd::BRD, 0, reg::kType, type, 2);
    if (count <= 0)
        return dev::Result::failure("EtherCAT: no slave answered the broadcast read on " +
                                    m_transport.describe());
    // Defaults (SOEM ecx_set_slaves_to_default).
    command(Cmd::BWR, 0, reg::kDlControl + 1, b1, 1);
    putU16(w2, 0x0004);
    command(Cmd::BWR, 0, reg::kEventMask, w2, 2);
    std::uint8_t zeros[48] = {};
    command(Cmd::BWR, 0, reg::kRxErrorCounters, zeros, 8);
    command(Cmd::BWR, 0, reg::kFmmu0, zeros, 48);
    command(Cmd::BWR, 0, reg::kSm0, zeros, 32);
    // Distributed clocks back to their defaults: a previous master may have left SYNC0/1
    // active (0x0981), which would keep firing the terminals' sync events.
    command(Cmd::BWR, 0, reg::kDcSyncActivation, zeros, 1);
    command(Cmd::BWR, 0, reg::kDcSystemTime, zeros, 8);
    putU16(w2, 0x1000);
    command(Cmd::BWR, 0, reg::kDcSpeedCounterStart, w2, 2);
    putU16(w2, 0x0C00);
    command(Cmd::BWR, 0, reg::kDcTimeFilterDepth, w2, 2);
    putU16(w2, kStateInit | kAlErrorFlag);
    command(Cmd::BWR, 0, reg::kAlControl, w2, 2);
    std::uint8_t eep[1] = {2};
    command(Cmd::BWR, 0, reg::kEepromConfig, eep, 1);
    eep[0] = 0;
    command(Cmd::BWR, 0, reg::kEepromConfig, eep, 1);

    for (int n = 1; n <= count; ++n) {
        EcSlave s;
        s.position = n;
        s.station = static_cast<std::uint16_t>(0x1000 + n);
        if (static_cast<std::size_t>(n) <= found.size()) {
            s.foundAlStatus = found[static_cast<std::size_t>(n - 1)].first;
            s.foundAlStatusCode = found[static_cast<std::size_t>(n - 1)].second;
        }
        const std::uint16_t adp = static_cast<std::uint16_t>(1 - n); // auto-increment address
        putU16(w2, s.station);
        if (command(Cmd::APWR, adp, reg::kStationAddress, w2, 2) != 1)
            return dev::Result::failure("EtherCAT: slave at position " + std::to_string(n) +
                                        " did not accept its station address");
        std::uint8_t dl[1] = {static_cast<std::uint8_t>(n == 1 ? 1 : 0)};
        command(Cmd::APWR, adp, reg::kDlControl, dl, 1);
        std::vector<std::uint16_t> words;
        std::string error;
        if (!readSii(s.station, words, &error))
            return dev::Result::failure("EtherCAT: " + error);
        parseSii(s, words);
        std::uint8_t f[2] = {};
        if (command(Cmd::FPRD, s.station, reg::kFeatures, f, 2) == 1)
            s.features = getU16(f);
        if (command(Cmd::FPRD, s.station, reg::kDlStatus, f, 2) == 1)
            s.dlStatus = getU16(f);
        m_slaves.push_back(s);
    }
    return dev::Result::success();
}

std::string EcMaster::describeProducts(const std::vector<std::uint32_t> &products) const
{
    std::string out;
    for (std::size_t i = 0; i < products.size(); ++i)
        out += (i ? ", " : "") + std::to_string(i + 1) + ": " + productText(products[i]);
    return out.empty() ? "nothing" : out;
}

dev::Result EcMaster::checkConfiguration(const std::vector<std::uint32_t> &expected) const
{
    std::vector<std::uint32_t> found;
    for (const EcSlave &s : m_slaves)
        found.push_back(s.product);
    std::string problems;
    const std::size_t n = std::max(found.size(), expected.size());
    for (std::size_t i = 0; i < n; ++i) {
        const std::string pos = "position " + std::to_string(i + 1);
        if (i >= found.size())
            problems += "; " + pos + ": " + productText(expected[i]) + " is missing";
        else if (i >= expected.size())
            problems += "; " + pos + ": unexpected " + productText(found[i]);
        else if (found[i] != expected[i])
            problems += "; " + pos + ": found " + productText(found[i]) + ", expected " +
                        productText(expected[i]);
        else if (m_slaves[i].vendor != kVendorBeckhoff)
            problems += "; " + pos + ": vendor " + hex(m_slaves[i].vendor, 8) +
                        " is not Beckhoff (0x00000002)";
    }
    if (problems.empty())
        return dev::Result::success();
    return dev::Result::failure("EtherCAT configuration mismatch" + problems.substr(1) +
                                ". Found: " + describeProducts(found) +
                                ". Expected: " + describeProducts(expected) + ".");
}

dev::Result EcMaster::configureMailboxes()
{
    for (const EcSlave &s : m_slaves) {
        if (!s.hasMailbox())
            continue;
        std::uint8_t sm[16] = {};
        putU16(sm + 0, s.mailboxOutStart);
        putU16(sm + 2, s.mailboxOutSize);
        sm[4] = smctl::kMailboxOut;
        sm[6] = 1;
        putU16(sm + 8, s.mailboxInStart);
        putU16(sm + 10, s.mailboxInSize);
        sm[12] = smctl::kMailboxIn;
        sm[14] = 1;
        if (command(Cmd::FPWR, s.station, reg::kSm0, sm, 16) != 1)
            return dev::Result::failure("EtherCAT: " + s.describe() +
                                        " did not accept its mailbox sync managers");
    }
    std::uint8_t eep[1] = {1}; // EEPROM to the PDI, as SOEM does before PREOP
    command(Cmd::BWR, 0, reg::kEepromConfig, eep, 1);
    return requestState(kStatePreOp);
}

void EcMaster::readCoeNames(EcSlave &s)
{
    const std::pair<std::uint16_t, std::string *> names[] = {
        {0x1008, &s.coeName}, {0x1009, &s.coeHardware}, {0x100A, &s.coeSoftware}};
    for (const auto &[index, text] : names) {
        std::vector<std::uint8_t> v;
        if (m_coe.upload(s, index, 0, &v))
            *text = dev::printableText(std::string(v.begin(), v.end()));
    }
}

dev::Result EcMaster::readCoeConfiguration()
{
    for (EcSlave &s : m_slaves) {
        if (!s.hasCoe())
            continue;
        if (dev::Result r = m_coe.checkIdentity(s); !r)
            return r;
        readCoeNames(s);
        if (dev::Result r = m_coe.readPdoAssignment(s); !r)
            return r;
    }
    return dev::Result::success();
}

int EcMaster::layOut()
{
    int outOffset = 0;
    int inOffset = 0;
    int nOut = 0;
    int nIn = 0;
    for (EcSlave &s : m_slaves) {
        s.outputOffset = outOffset;
        outOffset += s.outputBytes();
        if (s.outputBytes() > 0)
            ++nOut;
        if (s.inputBytes() > 0)
            ++nIn;
    }
    m_outputSize = outOffset;
    for (EcSlave &s : m_slaves) {
        s.inputOffset = inOffset;
        inOffset += s.inputBytes();
    }
    m_inputSize = inOffset;
    return 2 * nOut + nIn;
}

dev::Result EcMaster::mapProcessData()
{
    const int expectedWkc = layOut();
    for (EcSlave &s : m_slaves) {
        int fmmu = 0;
        for (int dir = 0; dir < 2; ++dir) {
            const bool out = dir == 0;
            const int smIndex = out ? s.outputSm : s.inputSm;
            const int bytes = out ? s.outputBytes() : s.inputBytes();
            if (smIndex < 0)
                continue;
            EcSmConfig sm = s.syncManagers[static_cast<std::size_t>(smIndex)];
            sm.length = static_cast<std::uint16_t>(bytes); // sized from the PDOs, as SOEM
            std::uint8_t regs[8] = {};
            putU16(regs, sm.start);
            putU16(regs + 2, sm.length);
            regs[4] = sm.control;
            regs[6] = bytes > 0 ? 1 : 0; // enable when there is data
            if (command(Cmd::FPWR, s.station,
                        static_cast<std::uint16_t>(reg::kSm0 + reg::kSmSize * smIndex), regs,
                        8) != 1)
                return dev::Result::failure("EtherCAT: " + s.describe() + " did not accept SM" +
                                            std::to_string(smIndex));
            if (bytes == 0)
                continue;
            std::uint8_t f[16] = {};
            putU32(f,
                   static_cast<std::uint32_t>(out ? s.outputOffset : m_outputSize + s.inputOffset));
            putU16(f + 4, static_cast<std::uint16_t>(bytes));
            f[6] = 0;
            f[7] = 7;
            putU16(f + 8, sm.start);
            f[10] = 0;
            f[11] = out ? kFmmuWrite : kFmmuRead;
            f[12] = 1;
            if (command(Cmd::FPWR, s.station,
                        static_cast<std::uint16_t>(reg::kFmmu0 + reg::kFmmuSize * fmmu), f,
                        16) != 1)
                return dev::Result::failure("EtherCAT: " + s.describe() + " did not accept FMMU" +
                                            std::to_string(fmmu));
            ++fmmu;
        }
    }
    if (m_smWatchdogMs > 0) {
        std::uint8_t w[2] = {};
        putU16(w, 2498); // 25 MHz / (2498 + 2) = 10 kHz: 100 us per tick
        command(Cmd::BWR, 0, reg::kWatchdogDivider, w, 2);
        putU16(w, static_cast<std::uint16_t>(std::min(m_smWatchdogMs * 10, 0xFFFF)));
        if (command(Cmd::BWR, 0, reg::kSmWatchdogTime, w, 2) != static_cast<int>(m_slaves.size()))
            return dev::Result::failure("EtherCAT: not every slave accepted the SM watchdog time");
    }
    m_outputs.assign(static_cast<std::size_t>(m_outputSize), 0);
    m_inputs.assign(static_cast<std::size_t>(m_inputSize), 0);
    m_expectedWkc = expectedWkc;
    m_mapped = true;
    return requestState(kStateSafeOp, false);
}

bool EcMaster::readAlStatus()
{
    bool all = true;
    for (EcSlave &s : m_slaves) {
        std::uint8_t st[6] = {};
        if (command(Cmd::FPRD, s.station, reg::kAlStatus, st, 6) != 1) {
            all = false;
            continue;
        }
        s.alStatus = static_cast<std::uint8_t>(getU16(st) & 0x1F);
        s.alStatusCode = getU16(st + 4);
    }
    return all;
}

bool EcMaster::acknowledgeErrors()
{
    bool ok = readAlStatus();
    for (EcSlave &s : m_slaves) {
        if (!(s.alStatus & kAlErrorFlag))
            continue;
        std::uint8_t w[2] = {};
        putU16(w, static_cast<std::uint16_t>((s.alStatus & kAlStateMask) | kAlErrorFlag));
        ok = command(Cmd::FPWR, s.station, reg::kAlControl, w, 2) == 1 && ok;
    }
    return ok;
}

bool EcMaster::requestStateNoWait(std::uint8_t state)
{
    std::uint8_t w[2] = {};
    putU16(w, state);
    return command(Cmd::BWR, 0, reg::kAlControl, w, 2) == static_cast<int>(m_slaves.size());
}

std::string EcMaster::describeStates() const
{
    std::string out;
    for (const EcSlave &s : m_slaves)
        out += (out.empty() ? "" : "; ") + s.describe() + ": " + s.describeState();
    return out;
}

dev::Result EcMaster::requestState(std::uint8_t state, bool cyclic)
{
    if (cyclic && !m_mapped)
        return dev::Result::failure("EtherCAT: process data are not mapped yet");
    if (cyclic)
        exchange(); // one process-data round trip before the request (SOEM)
    if (!requestStateNoWait(state))
        return dev::Result::failure(std::string("EtherCAT: not every slave received the ") +
                                    alStateName(state) + " request over " + m_transport.describe());
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_stateTimeoutMs);
    for (;;) {
        std::uint8_t orStatus = 0;
        bool answered = false;
        if (cyclic) {
            const EcCycleResult r = exchange();
            answered = r.alValid;
            orStatus = r.alStatusOr;
        } else {
            std::uint8_t st[2] = {};
            answered =
                command(Cmd::BRD, 0, reg::kAlStatus, st, 2) == static_cast<int>(m_slaves.size());
            orStatus = st[0];
        }
        if (answered && (orStatus & kAlErrorFlag)) {
            readAlStatus();
            std::string refused;
            for (const EcSlave &s : m_slaves)
                if (s.alStatus & kAlErrorFlag)
                    refused += (refused.empty() ? "" : "; ") + s.describe() + " is in " +
                               s.describeState();
            return dev::Result::failure(std::string("EtherCAT: the transition to ") +
                                        alStateName(state) + " was refused: " + refused);
        }
        if (answered && (orStatus & kAlStateMask) == state)
            return dev::Result::success();
        if (Clock::now() > deadline) {
            readAlStatus();
            return dev::Result::failure(std::string("EtherCAT: timeout after ") +
                                        std::to_string(m_stateTimeoutMs) + " ms waiting for " +
                                        alStateName(state) + ": " + describeStates());
        }
        if (cyclic)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        else
            std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
}

dev::Result EcMaster::stop()
{
    if (m_slaves.empty())
        return dev::Result::success();
    if (m_mapped) {
        std::fill(m_outputs.begin(), m_outputs.end(), 0);
        exchange(); // zero outputs on the wire before leaving OP
    }
    // Down through SAFEOP only from above it: a request for SAFEOP from INIT or PREOP is an
    // invalid step up, which a terminal refuses with its error bit set, and then ignores the
    // INIT request that follows (it would stay in INIT+ERR).
    readAlStatus();
    bool aboveSafeOp = false;
    for (const EcSlave &s : m_slaves)
        aboveSafeOp = aboveSafeOp || (s.alStatus & kAlStateMask) > kStateSafeOp;
    dev::Result r = aboveSafeOp ? requestState(kStateSafeOp, false) : dev::Result::success();
    acknowledgeErrors();
    dev::Result r2 = requestState(kStateInit, false);
    m_mapped = false;
    return r ? r2 : r;
}

EcCycleResult EcMaster::exchange(EcExtraDatagram *extra)
{
    EcCycleResult result;
    result.expectedWkc = static_cast<std::uint16_t>(m_expectedWkc);
    const std::uint16_t imageSize = static_cast<std::uint16_t>(m_outputSize + m_inputSize);
    m_frame.clear();
    std::uint8_t *lrw = m_frame.addLogical(Cmd::LRW, ++m_idx, 0, imageSize);
    if (!lrw) {
        result.status = EcCycleResult::Status::SendFailed;
        return result;
    }
    if (m_outputSize > 0)
        std::memcpy(lrw, m_outputs.data(), static_cast<std::size_t>(m_outputSize));
    m_frame.add(Cmd::BRD, m_idx, 0, reg::kAlStatus, 2);
    if (extra) {
        extra->wkc = -1;
        const bool read = extra->cmd == Cmd::FPRD || extra->cmd == Cmd::APRD;
        if (!m_frame.add(extra->cmd, m_idx, extra->adp, extra->ado, extra->length,
                         read ? nullptr : extra->data))
            extra = nullptr; // no room: not carried this time
    }
    const int n = transact(m_frameTimeoutUs, &result.lateReplies);
    if (n < 0) {
        result.status = EcCycleResult::Status::SendFailed;
        return result;
    }
    if (n == 0) {
        result.status = EcCycleResult::Status::Lost;
        return result;
    }
    if (extra && n >= 3) {
        const EcDatagramView &x = m_views[2];
        if (x.cmd == static_cast<std::uint8_t>(extra->cmd) && x.length == extra->length) {
            if (extra->data && extra->length)
                std::memcpy(extra->data, x.data, extra->length);
            extra->wkc = x.wkc;
        }
    }
    const EcDatagramView &l = m_views[0];
    const EcDatagramView &b = m_views[1];
    if (l.cmd != static_cast<std::uint8_t>(Cmd::LRW) || l.length != imageSize ||
        b.cmd != static_cast<std::uint8_t>(Cmd::BRD) || b.length != 2) {
        result.status = EcCycleResult::Status::Corrupt;
        return result;
    }
    result.wkc = l.wkc;
    result.alValid = b.wkc == m_slaves.size();
    result.alStatusOr = b.data[0];
    if (l.wkc != m_expectedWkc) {
        result.status = EcCycleResult::Status::WkcMismatch;
        return result;
    }
    if (m_inputSize > 0)
        std::memcpy(m_inputs.data(), l.data + m_outputSize, static_cast<std::size_t>(m_inputSize));
    result.status = EcCycleResult::Status::Ok;
    return result;
}

} // namespace riasmc::ec
