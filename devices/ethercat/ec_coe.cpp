#include "devices/ethercat/ec_coe.h"

#include "devices/ethercat/ec_master.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

namespace riasmc::ec {

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::uint16_t kSm0Status = reg::kSm0 + 5;
constexpr std::uint16_t kSm1Status = reg::kSm0 + reg::kSmSize + 5;
constexpr std::uint16_t kSm1Activate = reg::kSm0 + reg::kSmSize + 6;
constexpr std::uint8_t kMailboxFull = 0x08;
constexpr std::uint8_t kRepeatBit = 0x02;
/// Reply timeout of one mailbox frame (a long mailbox through a loaded host), microseconds.
constexpr long kMailboxFrameUs = 50000;
/// How long a mailbox write without reply is looked for before it is written again.
constexpr int kTakenWaitMs = 20;

std::string hex(std::uint32_t v, int digits)
{
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
    return buf;
}

std::vector<std::uint8_t> sdoFrame(std::uint8_t command, std::uint16_t index, std::uint8_t sub)
{
    std::vector<std::uint8_t> f(coe::kCoeHeader + 8, 0);
    putU16(f.data(), static_cast<std::uint16_t>(coe::kServiceSdoRequest << 12));
    f[2] = command;
    putU16(f.data() + 3, index);
    f[5] = sub;
    return f;
}

void pause()
{
    std::this_thread::sleep_for(std::chrono::microseconds(200));
}

} // namespace

const char *abortText(std::uint32_t code)
{
    switch (code) {
    case coe::kAbortToggle:
        return "toggle bit not changed";
    case coe::kAbortTimeout:
        return "SDO protocol timeout";
    case coe::kAbortCommand:
        return "client/server command specifier not valid or unknown";
    case coe::kAbortUnsupportedAccess:
        return "unsupported access to an object";
    case coe::kAbortWriteOnly:
        return "attempt to read a write-only object";
    case coe::kAbortReadOnly:
        return "attempt to write a read-only object";
    case coe::kAbortNoObject:
        return "object does not exist in the object dictionary";
    case coe::kAbortNotMappable:
        return "object cannot be mapped into the PDO";
    case coe::kAbortTypeLength:
        return "data type does not match, length of service parameter does not match";
    case coe::kAbortTooLong:
        return "data type does not match, length of service parameter too high";
    case coe::kAbortTooShort:
        return "data type does not match, length of service parameter too low";
    case coe::kAbortNoSubindex:
        return "subindex does not exist";
    case coe::kAbortValueRange:
        return "value range of parameter exceeded";
    case coe::kAbortGeneral:
        return "general error";
    case coe::kAbortDeviceState:
        return "data cannot be transferred or stored because of the present device state";
    default:
        return "other SDO abort code";
    }
}

void EcEmergency::describeTo(char *buf, std::size_t size, const EcSlave &slave) const
{
    if (size == 0)
        return;
    slave.describeTo(buf, size);
    const std::size_t used = std::strlen(buf);
    std::snprintf(buf + used, size - used,
                  ": CoE emergency 0x%04X, error register 0x%02X, data %02X %02X %02X %02X %02X",
                  errorCode, errorRegister, data[0], data[1], data[2], data[3], data[4]);
}

std::string EcEmergency::describe(const EcSlave &slave) const
{
    char buf[256];
    describeTo(buf, sizeof buf, slave);
    return buf;
}

bool EcEmergency::parse(const std::uint8_t *mbx, std::size_t size, int position, EcEmergency *out)
{
    if (size < coe::kMailboxHeader + coe::kCoeHeader + 8)
        return false;
    const std::size_t length = getU16(mbx);
    if ((mbx[5] & 0x0F) != coe::kMailboxTypeCoe || length < coe::kCoeHeader + 8 ||
        length + coe::kMailboxHeader > size ||
        getU16(mbx + coe::kMailboxHeader) >> 12 != coe::kServiceEmergency)
        return false;
    const std::uint8_t *body = mbx + coe::kMailboxHeader + coe::kCoeHeader;
    out->position = position;
    out->errorCode = getU16(body);
    out->errorRegister = body[2];
    std::copy(body + 3, body + 8, out->data);
    return true;
}

EcCoe::EcCoe(EcMaster &master) : m_master(master) {}

std::vector<EcEmergency> EcCoe::takeEmergencies()
{
    std::vector<EcEmergency> out;
    out.swap(m_emergencies);
    return out;
}

std::uint8_t EcCoe::nextCounter(int position)
{
    if (m_counters.size() <= static_cast<std::size_t>(position))
        m_counters.resize(static_cast<std::size_t>(position) + 1, 0);
    std::uint8_t &c = m_counters[static_cast<std::size_t>(position)];
    c = static_cast<std::uint8_t>(c >= 7 ? 1 : c + 1); // 1..7; 0 is never sent
    return c;
}

std::string EcCoe::what(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex) const
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "SDO 0x%04X:%02X", index, subIndex);
    return "EtherCAT: " + slave.describe() + ": " + buf;
}

bool EcCoe::send(const EcSlave &slave, const std::vector<std::uint8_t> &payload, std::string *error)
{
    if (!slave.hasMailbox() ||
        payload.size() + coe::kMailboxHeader > static_cast<std::size_t>(slave.mailboxOutSize)) {
        *error = "the request does not fit its mailbox of " + std::to_string(slave.mailboxOutSize) +
                 " bytes";
        return false;
    }
    std::vector<std::uint8_t> mbx(slave.mailboxOutSize, 0);
    putU16(mbx.data(), static_cast<std::uint16_t>(payload.size()));
    mbx[5] = static_cast<std::uint8_t>(coe::kMailboxTypeCoe | (nextCounter(slave.position) << 4));
    std::copy(payload.begin(), payload.end(), mbx.begin() + coe::kMailboxHeader);
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_timeoutMs);
    for (;;) {
        // SM0's status (0x0805) to SM1's (0x080D) in one read.
        std::uint8_t status[kSm1Status - kSm0Status + 1] = {};
        const int w = m_master.command(Cmd::FPRD, slave.station, kSm0Status, status, sizeof status);
        const bool replyWaiting = status[sizeof status - 1] & kMailboxFull;
        if (w == 1 && !(status[0] & kMailboxFull)) {
            // Written once per try: a frame resent after a late reply would deliver the
            // request twice (see below for a frame that got no reply at all).
            std::vector<std::uint8_t> copy = mbx;
            const int sent =
                m_master.commandOnce(Cmd::FPWR, slave.station, slave.mailboxOutStart, copy.data(),
                                     static_cast<std::uint16_t>(copy.size()), kMailboxFrameUs);
            if (sent == 1)
                return true;
            // No reply: the frame was lost on its way (the terminal never saw the request)
            // or on its way back (the request was taken). The mailbox tells which; when it
            // shows nothing, the same mail goes again with the same counter, which a
            // terminal that did take it drops as a repeat (ETG.1000.4).
            if (sent < 0 && wasTaken(slave, replyWaiting))
                return true;
            if (sent < 0)
                ++m_resends;
            else
                pause(); // WKC 0: SM0 was full after all (written by nobody else: wait)
        } else {
            pause();
        }
        if (Clock::now() > deadline) {
            *error = "its receive mailbox (SM0) stayed full or did not answer for " +
                     std::to_string(m_timeoutMs) + " ms";
            return false;
        }
    }
}

bool EcCoe::wasTaken(const EcSlave &slave, bool replyWaiting)
{
    // Taken: SM0 still holds it (the terminal has not read it yet) or a reply fills SM1
    // within a moment (unless a mail was waiting there before: replyWaiting). kTakenWaitMs is short
    // against a terminal's reply time: waiting longer only delays a request that was lost; a repeat
    // of a taken one costs nothing.
    const auto until = Clock::now() + std::chrono::milliseconds(kTakenWaitMs);
    do {
        std::uint8_t sm0[1] = {};
        if (m_master.command(Cmd::FPRD, slave.station, kSm0Status, sm0, 1) == 1 &&
            (sm0[0] & kMailboxFull))
            return true;
        std::uint8_t sm1[1] = {};
        if (!replyWaiting && m_master.command(Cmd::FPRD, slave.station, kSm1Status, sm1, 1) == 1 &&
            (sm1[0] & kMailboxFull))
            return true;
        pause();
    } while (Clock::now() < until);
    return false;
}

bool EcCoe::repeat(const EcSlave &slave)
{
    std::uint8_t act[2] = {};
    if (m_master.command(Cmd::FPRD, slave.station, kSm1Activate, act, 2) != 1)
        return false;
    const std::uint8_t want = static_cast<std::uint8_t>((act[0] ^ kRepeatBit) & kRepeatBit);
    std::uint8_t w[1] = {static_cast<std::uint8_t>((act[0] & ~kRepeatBit) | want)};
    if (m_master.command(Cmd::FPWR, slave.station, kSm1Activate, w, 1) != 1)
        return false;
    ++m_repeats;
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_timeoutMs);
    while (Clock::now() < deadline) {
        std::uint8_t ack[1] = {};
        if (m_master.command(Cmd::FPRD, slave.station, kSm1Activate + 1, ack, 1) == 1 &&
            (ack[0] & kRepeatBit) == want)
            return true;
        pause();
    }
    return false;
}

bool EcCoe::readMailbox(const EcSlave &slave, std::vector<std::uint8_t> *mbx, std::string *error)
{
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_timeoutMs);
    for (;;) {
        std::uint8_t status[1] = {};
        if (m_master.command(Cmd::FPRD, slave.station, kSm1Status, status, 1) == 1 &&
            (status[0] & kMailboxFull)) {
            mbx->assign(slave.mailboxInSize, 0);
            // Once: reading the whole SM1 area empties it, so a frame resent blindly after a
            // lost reply would find it empty (or holding the next mail).
            const int w = m_master.commandOnce(Cmd::FPRD, slave.station, slave.mailboxInStart,
                                               mbx->data(), slave.mailboxInSize, kMailboxFrameUs);
            if (w == 1)
                return true;
            if (w < 0) {
                // No reply. SM1 still full: the read never reached the terminal, read again.
                // Empty: the ESC released the mail and the reply carrying it was lost: ask
                // for it again with SM1's repeat request.
                std::uint8_t after[1] = {};
                if (m_master.command(Cmd::FPRD, slave.station, kSm1Status, after, 1) == 1 &&
                    !(after[0] & kMailboxFull) && !repeat(slave)) {
                    *error = "a mailbox reply was lost and the repeat request was not answered";
                    return false;
                }
                continue;
            }
        }
        if (Clock::now() > deadline) {
            *error = "no reply within " + std::to_string(m_timeoutMs) + " ms";
            return false;
        }
        pause();
    }
}

bool EcCoe::receiveSdo(const EcSlave &slave, std::vector<std::uint8_t> *sdo, std::string *error)
{
    const auto deadline = Clock::now() + std::chrono::milliseconds(m_timeoutMs);
    for (;;) {
        std::vector<std::uint8_t> mbx;
        if (!readMailbox(slave, &mbx, error))
            return false;
        const std::size_t length = getU16(mbx.data());
        const std::uint8_t type = mbx[5] & 0x0F;
        if (length + coe::kMailboxHeader > mbx.size() || length < coe::kCoeHeader) {
            *error = "a malformed mailbox reply (length " + std::to_string(length) + ")";
            return false;
        }
        if (type == 0) { // mailbox error reply: the slave did not take the request
            *error = "a mailbox error reply (code " +
                     hex(length >= 4 ? getU16(mbx.data() + coe::kMailboxHeader + 2) : 0, 4) + ")";
            return false;
        }
        if (type == coe::kMailboxTypeCoe) {
            const std::uint16_t service = getU16(mbx.data() + coe::kMailboxHeader) >> 12;
            const std::uint8_t *body = mbx.data() + coe::kMailboxHeader + coe::kCoeHeader;
            const std::size_t bodyLength = length - coe::kCoeHeader;
            EcEmergency e;
            if (service == coe::kServiceEmergency &&
                EcEmergency::parse(mbx.data(), mbx.size(), slave.position, &e)) {
                m_emergencies.push_back(e);
            } else if (service == coe::kServiceSdoResponse || service == coe::kServiceSdoRequest) {
                sdo->assign(body, body + bodyLength);
                return true;
            }
        }
        if (Clock::now() > deadline) {
            *error = "no SDO reply within " + std::to_string(m_timeoutMs) + " ms";
            return false;
        }
    }
}

namespace {
bool isAbort(const std::vector<std::uint8_t> &sdo, std::uint32_t *code)
{
    if (sdo.size() >= 8 && sdo[0] == 0x80) {
        *code = getU32(sdo.data() + 4);
        return true;
    }
    return false;
}
std::string abortMessage(std::uint32_t code)
{
    return "aborted with " + hex(code, 8) + " (" + abortText(code) + ")";
}
} // namespace

dev::Result EcCoe::upload(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                          std::vector<std::uint8_t> *out)
{
    out->clear();
    m_lastAbort = 0;
    std::string error;
    auto fail = [&](const std::string &why) {
        return dev::Result::failure(what(slave, index, subIndex) + " read: " + why);
    };
    if (!send(slave, sdoFrame(0x40, index, subIndex), &error))
        return fail(error);
    std::vector<std::uint8_t> sdo;
    std::uint32_t code = 0;
    for (;;) {
        if (!receiveSdo(slave, &sdo, &error))
            return fail(error);
        // A reply to an earlier request (a terminal that answered a request twice) is skipped.
        if (sdo.size() >= 4 && (getU16(sdo.data() + 1) != index || sdo[3] != subIndex))
            continue;
        break;
    }
    if (isAbort(sdo, &code)) {
        m_lastAbort = code;
        return fail(abortMessage(code));
    }
    if (sdo.size() < 8 || (sdo[0] & 0xE0) != 0x40 || getU16(sdo.data() + 1) != index ||
        sdo[3] != subIndex)
        return fail("an unexpected reply (command " + hex(sdo.empty() ? 0 : sdo[0], 2) + ")");
    if (sdo[0] & 0x02) { // expedited
        const int n = (sdo[0] & 0x01) ? 4 - ((sdo[0] >> 2) & 3) : 4;
        out->assign(sdo.begin() + 4, sdo.begin() + 4 + n);
        return dev::Result::success();
    }
    const std::uint32_t size = getU32(sdo.data() + 4);
    if (size > 65536)
        return fail("an announced size of " + std::to_string(size) + " bytes");
    out->assign(sdo.begin() + 8, sdo.end());
    if (out->size() > size)
        out->resize(size);
    std::uint8_t toggle = 0;
    while (out->size() < size) {
        std::vector<std::uint8_t> req(coe::kCoeHeader + 8, 0);
        putU16(req.data(), static_cast<std::uint16_t>(coe::kServiceSdoRequest << 12));
        req[2] = static_cast<std::uint8_t>(0x60 | toggle);
        if (!send(slave, req, &error) || !receiveSdo(slave, &sdo, &error))
            return fail(error + " (segment after " + std::to_string(out->size()) + " bytes)");
        if (isAbort(sdo, &code))
            return fail(abortMessage(code));
        if (sdo.empty() || (sdo[0] & 0xE0) != 0x00 || (sdo[0] & 0x10) != toggle)
            return fail("a segment with a wrong command or toggle bit");
        const std::size_t unused = (sdo[0] >> 1) & 7;
        const std::size_t n = sdo.size() - 1 > 7 ? sdo.size() - 1 : 7 - unused;
        if (n > sdo.size() - 1)
            return fail("a short segment");
        out->insert(out->end(), sdo.begin() + 1, sdo.begin() + 1 + static_cast<long>(n));
        toggle ^= 0x10;
        if (sdo[0] & 0x01)
            break;
    }
    if (out->size() != size)
        return fail("received " + std::to_string(out->size()) + " of " + std::to_string(size) +
                    " bytes");
    return dev::Result::success();
}

dev::Result EcCoe::uploadUnsigned(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                                  std::uint32_t *value)
{
    std::vector<std::uint8_t> data;
    if (dev::Result r = upload(slave, index, subIndex, &data); !r)
        return r;
    if (data.empty() || data.size() > 4)
        return dev::Result::failure(what(slave, index, subIndex) +
                                    " read: " + std::to_string(data.size()) +
                                    " bytes where an unsigned value of 1 to 4 was expected");
    *value = 0;
    for (std::size_t i = 0; i < data.size(); ++i)
        *value |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    return dev::Result::success();
}

dev::Result EcCoe::download(const EcSlave &slave, std::uint16_t index, std::uint8_t subIndex,
                            const std::vector<std::uint8_t> &data)
{
    std::string error;
    m_lastAbort = 0;
    auto fail = [&](const std::string &why) {
        return dev::Result::failure(what(slave, index, subIndex) + " write: " + why);
    };
    std::vector<std::uint8_t> req;
    std::size_t sent = 0;
    if (data.size() <= 4 && !data.empty()) {
        req = sdoFrame(static_cast<std::uint8_t>(0x23 | ((4 - data.size()) << 2)), index, subIndex);
        std::copy(data.begin(), data.end(), req.begin() + 6);
        sent = data.size();
    } else {
        req = sdoFrame(0x21, index, subIndex);
        putU32(req.data() + 6, static_cast<std::uint32_t>(data.size()));
        const std::size_t room = slave.mailboxOutSize > coe::kMailboxHeader + req.size()
                                     ? slave.mailboxOutSize - coe::kMailboxHeader - req.size()
                                     : 0;
        sent = std::min(room, data.size());
        req.insert(req.end(), data.begin(), data.begin() + static_cast<long>(sent));
    }
    if (!send(slave, req, &error))
        return fail(error);
    std::vector<std::uint8_t> sdo;
    for (;;) {
        if (!receiveSdo(slave, &sdo, &error))
            return fail(error);
        if (sdo.size() >= 4 && (getU16(sdo.data() + 1) != index || sdo[3] != subIndex))
            continue; // a reply to an earlier request
        break;
    }
    std::uint32_t code = 0;
    if (isAbort(sdo, &code)) {
        m_lastAbort = code;
        return fail(abortMessage(code));
    }
    if (sdo.size() < 4 || sdo[0] != 0x60 || getU16(sdo.data() + 1) != index || sdo[3] != subIndex)
        return fail("an unexpected reply (command " + hex(sdo.empty() ? 0 : sdo[0], 2) + ")");
    std::uint8_t toggle = 0;
    const std::size_t segRoom = slave.mailboxOutSize - coe::kMailboxHeader - coe::kCoeHeader - 1;
    while (sent < data.size()) {
        const std::size_t n = std::min(segRoom, data.size() - sent);
        const bool last = sent + n == data.size();
        std::vector<std::uint8_t> seg(coe::kCoeHeader + 1 + std::max<std::size_t>(n, 7), 0);
        putU16(seg.data(), static_cast<std::uint16_t>(coe::kServiceSdoRequest << 12));
        seg[2] = static_cast<std::uint8_t>(toggle | (n < 7 ? (7 - n) << 1 : 0) | (last ? 1 : 0));
        std::copy(data.begin() + static_cast<long>(sent),
                  data.begin() + static_cast<long>(sent + n), seg.begin() + 3);
        if (!send(slave, seg, &error) || !receiveSdo(slave, &sdo, &error))
            return fail(error + " (segment after " + std::to_string(sent) + " bytes)");
        if (isAbort(sdo, &code))
            return fail(abortMessage(code));
        if (sdo.empty() || sdo[0] != (0x20 | toggle))
            return fail("a segment reply with a wrong command or toggle bit");
        sent += n;
        toggle ^= 0x10;
    }
    return dev::Result::success();
}

dev::Result EcCoe::readPdoAssignment(EcSlave &slave)
{
    struct Direction
    {
        std::uint16_t assignObject;
        bool inputs;
    };
    for (const Direction d : {Direction{0x1C12, false}, Direction{0x1C13, true}}) {
        std::uint32_t count = 0;
        if (dev::Result r = uploadUnsigned(slave, d.assignObject, 0, &count); !r) {
            if (m_lastAbort == coe::kAbortNoObject)
                continue; // no assignment object for this direction: the SII's PDOs stay
            return r;
        }
        if (count > 32)
            return dev::Result::failure(what(slave, d.assignObject, 0) + ": " +
                                        std::to_string(count) + " PDOs assigned (at most 32)");
        std::vector<EcPdoEntry> entries;
        int bits = 0;
        for (std::uint32_t k = 1; k <= count; ++k) {
            std::uint32_t pdo = 0;
            if (dev::Result r =
                    uploadUnsigned(slave, d.assignObject, static_cast<std::uint8_t>(k), &pdo);
                !r)
                return r;
            std::uint32_t n = 0;
            if (dev::Result r = uploadUnsigned(slave, static_cast<std::uint16_t>(pdo), 0, &n); !r)
                return r;
            for (std::uint32_t j = 1; j <= n && j <= 64; ++j) {
                std::uint32_t m = 0;
                if (dev::Result r = uploadUnsigned(slave, static_cast<std::uint16_t>(pdo),
                                                   static_cast<std::uint8_t>(j), &m);
                    !r)
                    return r;
                EcPdoEntry e;
                e.pdo = static_cast<std::uint16_t>(pdo);
                e.index = static_cast<std::uint16_t>(m >> 16);
                e.subIndex = static_cast<std::uint8_t>((m >> 8) & 0xFF);
                e.bits = static_cast<std::uint8_t>(m & 0xFF);
                e.bitOffset = bits;
                bits += e.bits;
                entries.push_back(e);
            }
        }
        (d.inputs ? slave.inputEntries : slave.outputEntries) = entries;
        (d.inputs ? slave.inputBits : slave.outputBits) = bits;
    }
    slave.pdosFromCoe = true;
    return dev::Result::success();
}

dev::Result EcCoe::checkIdentity(const EcSlave &slave)
{
    std::uint32_t v[3] = {};
    for (int k = 0; k < 3; ++k)
        if (dev::Result r = uploadUnsigned(slave, 0x1018, static_cast<std::uint8_t>(k + 1), &v[k]);
            !r)
            return r;
    const std::uint32_t sii[3] = {slave.vendor, slave.product, slave.revision};
    const char *names[3] = {"vendor", "product code", "revision"};
    std::string problems;
    for (int k = 0; k < 3; ++k)
        if (v[k] != sii[k])
            problems += std::string(problems.empty() ? "" : ", ") + names[k] + " " + hex(v[k], 8) +
                        " in CoE 0x1018:0" + std::to_string(k + 1) + " but " + hex(sii[k], 8) +
                        " in the SII";
    if (problems.empty())
        return dev::Result::success();
    return dev::Result::failure("EtherCAT: " + slave.describe() +
                                ": identity mismatch: " + problems +
                                " (the EEPROM does not describe this terminal's firmware)");
}

void EcMailboxPoll::prepare(const std::vector<EcSlave> &slaves, int statusEvery)
{
    m_slaves.clear();
    std::size_t largest = 2;
    for (const EcSlave &s : slaves)
        if (s.hasCoe() && s.hasMailbox() && s.mailboxInSize > 0) {
            m_slaves.push_back(s);
            largest = std::max<std::size_t>(largest, s.mailboxInSize);
        }
    m_buffer.assign(largest, 0);
    m_statusEvery = std::max(1, statusEvery);
    m_countdown = m_statusEvery;
    m_current = 0;
    m_step = Step::Wait;
    m_statusReads = 0;
    m_repeats = 0;
}

const EcSlave *EcMailboxPoll::slave(int position) const
{
    for (const EcSlave &s : m_slaves)
        if (s.position == position)
            return &s;
    return nullptr;
}

void EcMailboxPoll::carry(Cmd cmd, std::uint16_t ado, std::uint16_t length)
{
    m_datagram.cmd = cmd;
    m_datagram.adp = m_slaves[m_current].station;
    m_datagram.ado = ado;
    m_datagram.length = length;
    m_datagram.data = m_buffer.data();
    m_datagram.wkc = -1;
}

EcExtraDatagram *EcMailboxPoll::next()
{
    if (m_slaves.empty())
        return nullptr;
    const EcSlave &s = m_slaves[m_current];
    switch (m_step) {
    case Step::Wait:
        if (--m_countdown > 0)
            return nullptr;
        m_countdown = m_statusEvery;
        m_step = Step::Status;
        [[fallthrough]];
    case Step::Status:
    case Step::StatusAfterLoss:
        m_buffer[0] = 0;
        carry(Cmd::FPRD, kSm1Status, 1);
        break;
    case Step::Read:
        std::fill(m_buffer.begin(), m_buffer.end(), 0);
        carry(Cmd::FPRD, s.mailboxInStart, s.mailboxInSize);
        break;
    case Step::RepeatRead:
        carry(Cmd::FPRD, kSm1Activate, 1);
        break;
    case Step::RepeatWrite:
        carry(Cmd::FPWR, kSm1Activate, 1); // m_buffer[0] holds the toggled value
        break;
    case Step::RepeatAck:
        carry(Cmd::FPRD, kSm1Activate + 1, 1);
        break;
    }
    return &m_datagram;
}

bool EcMailboxPoll::done(EcEmergency *out)
{
    if (m_slaves.empty() || m_step == Step::Wait)
        return false;
    const int wkc = m_datagram.wkc;
    auto nextSlave = [this] {
        m_current = (m_current + 1) % m_slaves.size();
        m_step = Step::Wait;
    };
    switch (m_step) {
    case Step::Wait:
        break;
    case Step::Status:
    case Step::StatusAfterLoss:
        if (wkc < 0)
            break; // the frame was lost: the status is read again
        ++m_statusReads;
        if (wkc == 1 && (m_buffer[0] & kMailboxFull))
            m_step = Step::Read;
        else if (m_step == Step::StatusAfterLoss && wkc == 1)
            m_step = Step::RepeatRead; // the ESC released the mail, its reply was lost
        else
            nextSlave();
        break;
    case Step::Read:
        if (wkc < 0) {
            m_step = Step::StatusAfterLoss; // still in SM1, or released and lost?
            break;
        }
        if (wkc == 1) {
            const EcSlave &s = m_slaves[m_current];
            const bool emergency =
                EcEmergency::parse(m_buffer.data(), s.mailboxInSize, s.position, out);
            nextSlave();
            return emergency;
        }
        nextSlave(); // empty after all
        break;
    case Step::RepeatRead:
        if (wkc == 1) {
            m_repeatWant = static_cast<std::uint8_t>((m_buffer[0] ^ kRepeatBit) & kRepeatBit);
            m_buffer[0] = static_cast<std::uint8_t>((m_buffer[0] & ~kRepeatBit) | m_repeatWant);
            m_step = Step::RepeatWrite;
        } else if (wkc == 0) {
            nextSlave();
        }
        break;
    case Step::RepeatWrite:
        if (wkc == 1) {
            ++m_repeats;
            m_ackWaits = 0;
            m_step = Step::RepeatAck;
        } else if (wkc == 0) {
            nextSlave();
        } // lost: written again (the same value)
        break;
    case Step::RepeatAck:
        if (wkc == 1 && (m_buffer[0] & kRepeatBit) == m_repeatWant)
            m_step = Step::Status; // acknowledged: the mail is in SM1 again
        else if (++m_ackWaits > 1000)
            nextSlave(); // not acknowledged within 1000 cycles: given up
        break;
    }
    return false;
}

} // namespace riasmc::ec
