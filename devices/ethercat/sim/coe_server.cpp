#include "devices/ethercat/sim/coe_server.h"

#include "devices/ethercat/ec_coe.h"
#include "devices/ethercat/ec_protocol.h"

#include <algorithm>

namespace riasmc::ec::sim {

namespace {

std::vector<std::uint8_t> sdoReply(std::uint8_t command, std::uint16_t index, std::uint8_t sub)
{
    std::vector<std::uint8_t> r(coe::kCoeHeader + 8, 0);
    putU16(r.data(), static_cast<std::uint16_t>(coe::kServiceSdoResponse << 12));
    r[2] = command;
    putU16(r.data() + 3, index);
    r[5] = sub;
    return r;
}

} // namespace

void CoeServer::add(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t> value,
                    Access access, bool isString)
{
    m_od[key(index, sub)] = Object{std::move(value), access, isString};
}

void CoeServer::addUnsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int bytes,
                            Access access)
{
    std::vector<std::uint8_t> v(static_cast<std::size_t>(bytes));
    for (int i = 0; i < bytes; ++i)
        v[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(value >> (8 * i));
    add(index, sub, v, access);
}

void CoeServer::addString(std::uint16_t index, const std::string &text)
{
    add(index, 0, std::vector<std::uint8_t>(text.begin(), text.end()), Access::ReadOnly, true);
}

bool CoeServer::has(std::uint16_t index, std::uint8_t sub) const
{
    return m_od.count(key(index, sub)) != 0;
}

void CoeServer::remove(std::uint16_t index)
{
    for (int sub = 0; sub < 256; ++sub)
        m_od.erase(key(index, static_cast<std::uint8_t>(sub)));
}

std::int64_t CoeServer::integer(std::uint16_t index, std::uint8_t sub, bool isSigned) const
{
    const auto it = m_od.find(key(index, sub));
    if (it == m_od.end() || it->second.value.empty())
        return 0;
    const std::vector<std::uint8_t> &v = it->second.value;
    std::uint64_t u = 0;
    for (std::size_t i = 0; i < v.size() && i < 8; ++i)
        u |= static_cast<std::uint64_t>(v[i]) << (8 * i);
    if (isSigned && v.size() < 8 && (v.back() & 0x80))
        u |= ~std::uint64_t(0) << (8 * v.size());
    return static_cast<std::int64_t>(u);
}

void CoeServer::setUnsigned(std::uint16_t index, std::uint8_t sub, std::uint32_t value)
{
    auto it = m_od.find(key(index, sub));
    if (it == m_od.end())
        return;
    for (std::size_t i = 0; i < it->second.value.size(); ++i)
        it->second.value[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

std::vector<std::uint8_t> CoeServer::emergency(std::uint16_t errorCode, std::uint8_t errorRegister,
                                               const std::uint8_t data[5])
{
    std::vector<std::uint8_t> r(coe::kCoeHeader + 8, 0);
    putU16(r.data(), static_cast<std::uint16_t>(coe::kServiceEmergency << 12));
    putU16(r.data() + 2, errorCode);
    r[4] = errorRegister;
    std::copy(data, data + 5, r.begin() + 5);
    return r;
}

std::vector<std::uint8_t> CoeServer::abort(std::uint16_t index, std::uint8_t sub,
                                           std::uint32_t code)
{
    m_uploading = m_downloading = false;
    ++m_aborts;
    m_lastAbort = code;
    std::vector<std::uint8_t> r = sdoReply(0x80, index, sub);
    putU32(r.data() + 6, code);
    return r;
}

std::uint32_t CoeServer::checkRead(std::uint16_t index, std::uint8_t sub) const
{
    if (m_od.count(key(index, sub)))
        return 0;
    const auto it = m_od.lower_bound(key(index, 0));
    if (it == m_od.end() || (it->first >> 8) != index)
        return coe::kAbortNoObject;
    return coe::kAbortNoSubindex;
}

std::uint32_t CoeServer::write(std::uint16_t index, std::uint8_t sub,
                               const std::vector<std::uint8_t> &d, std::uint8_t state)
{
    if (std::uint32_t code = checkRead(index, sub))
        return code;
    Object &o = m_od[key(index, sub)];
    if (o.access == Access::ReadOnly)
        return coe::kAbortReadOnly;
    if (o.access == Access::PreOpWrite && (state & kAlStateMask) != kStatePreOp)
        return coe::kAbortDeviceState;
    if (!o.isString && d.size() != o.value.size())
        return d.size() > o.value.size() ? coe::kAbortTooLong : coe::kAbortTooShort;
    if (m_validator && !o.isString) {
        std::uint32_t v = 0;
        for (std::size_t i = 0; i < d.size() && i < 4; ++i)
            v |= static_cast<std::uint32_t>(d[i]) << (8 * i);
        if (std::uint32_t code = m_validator(*this, index, sub, v))
            return code;
    }
    o.value = d;
    return 0;
}

std::vector<std::uint8_t> CoeServer::handle(const std::uint8_t *body, std::size_t length,
                                            std::uint8_t state, std::size_t mailboxInSize,
                                            bool *written)
{
    *written = false;
    if (length < coe::kCoeHeader + 1)
        return abort(0, 0, coe::kAbortCommand);
    const std::uint16_t service = getU16(body) >> 12;
    if (service != coe::kServiceSdoRequest)
        return {}; // nothing else is served here
    const std::uint8_t *sdo = body + coe::kCoeHeader;
    const std::size_t sdoLength = length - coe::kCoeHeader;
    const std::uint8_t cmd = sdo[0];
    const std::uint8_t ccs = cmd >> 5;
    const std::uint16_t index = sdoLength >= 3 ? getU16(sdo + 1) : 0;
    const std::uint8_t sub = sdoLength >= 4 ? sdo[3] : 0;
    const std::size_t initiateRoom = mailboxInSize > coe::kMailboxHeader + coe::kCoeHeader + 8
                                         ? mailboxInSize - coe::kMailboxHeader - coe::kCoeHeader - 8
                                         : 0;
    const std::size_t segmentRoom = mailboxInSize - coe::kMailboxHeader - coe::kCoeHeader - 1;
    switch (ccs) {
    case 2: { // upload initiate
        if (sdoLength < 8)
            return abort(index, sub, coe::kAbortCommand);
        m_downloading = false;
        if (std::uint32_t code = checkRead(index, sub))
            return abort(index, sub, code);
        const std::vector<std::uint8_t> &v = m_od[key(index, sub)].value;
        if (v.size() <= 4 && !v.empty()) {
            std::vector<std::uint8_t> r =
                sdoReply(static_cast<std::uint8_t>(0x43 | ((4 - v.size()) << 2)), index, sub);
            std::copy(v.begin(), v.end(), r.begin() + 6);
            return r;
        }
        std::vector<std::uint8_t> r = sdoReply(0x41, index, sub);
        putU32(r.data() + 6, static_cast<std::uint32_t>(v.size()));
        const std::size_t n = std::min(initiateRoom, v.size());
        r.insert(r.end(), v.begin(), v.begin() + static_cast<long>(n));
        m_upload = v;
        m_uploadPos = n;
        m_uploadToggle = 0;
        m_uploading = n < v.size();
        return r;
    }
    case 3: { // upload segment
        if (!m_uploading)
            return abort(index, sub, coe::kAbortCommand);
        if ((cmd & 0x10) != m_uploadToggle)
            return abort(index, sub, coe::kAbortToggle);
        const std::size_t n = std::min(segmentRoom, m_upload.size() - m_uploadPos);
        const bool last = m_uploadPos + n == m_upload.size();
        std::vector<std::uint8_t> r(coe::kCoeHeader + 1 + std::max<std::size_t>(n, 7), 0);
        putU16(r.data(), static_cast<std::uint16_t>(coe::kServiceSdoResponse << 12));
        r[2] =
            static_cast<std::uint8_t>(m_uploadToggle | (n < 7 ? (7 - n) << 1 : 0) | (last ? 1 : 0));
        std::copy(m_upload.begin() + static_cast<long>(m_uploadPos),
                  m_upload.begin() + static_cast<long>(m_uploadPos + n), r.begin() + 3);
        m_uploadPos += n;
        m_uploadToggle ^= 0x10;
        m_uploading = !last;
        return r;
    }
    case 1: { // download initiate
        if (sdoLength < 8)
            return abort(index, sub, coe::kAbortCommand);
        m_uploading = false;
        std::vector<std::uint8_t> data;
        if (cmd & 0x02) { // expedited
            const std::size_t n = (cmd & 0x01) ? 4 - ((cmd >> 2) & 3) : 4;
            data.assign(sdo + 4, sdo + 4 + n);
        } else {
            const std::size_t size = getU32(sdo + 4);
            data.assign(sdo + 8, sdo + sdoLength);
            if (data.size() > size)
                data.resize(size);
            if (data.size() < size) {
                if (std::uint32_t code = checkRead(index, sub))
                    return abort(index, sub, code);
                m_download = data;
                m_downloadSize = size;
                m_downloadIndex = index;
                m_downloadSub = sub;
                m_downloadToggle = 0;
                m_downloading = true;
                return sdoReply(0x60, index, sub);
            }
        }
        if (std::uint32_t code = write(index, sub, data, state))
            return abort(index, sub, code);
        *written = true;
        return sdoReply(0x60, index, sub);
    }
    case 0: { // download segment
        if (!m_downloading)
            return abort(index, sub, coe::kAbortCommand);
        if ((cmd & 0x10) != m_downloadToggle)
            return abort(m_downloadIndex, m_downloadSub, coe::kAbortToggle);
        const std::size_t unused = (cmd >> 1) & 7;
        const std::size_t n = sdoLength - 1 > 7 ? sdoLength - 1 : 7 - unused;
        m_download.insert(m_download.end(), sdo + 1, sdo + 1 + std::min(n, sdoLength - 1));
        std::vector<std::uint8_t> r(coe::kCoeHeader + 8, 0);
        putU16(r.data(), static_cast<std::uint16_t>(coe::kServiceSdoResponse << 12));
        r[2] = static_cast<std::uint8_t>(0x20 | m_downloadToggle);
        m_downloadToggle ^= 0x10;
        if (cmd & 0x01) {
            m_downloading = false;
            if (m_download.size() != m_downloadSize)
                return abort(m_downloadIndex, m_downloadSub, coe::kAbortTypeLength);
            if (std::uint32_t code = write(m_downloadIndex, m_downloadSub, m_download, state))
                return abort(m_downloadIndex, m_downloadSub, code);
            *written = true;
        }
        return r;
    }
    case 4: // abort from the master
        m_uploading = m_downloading = false;
        return {};
    default:
        return abort(index, sub, coe::kAbortCommand);
    }
}

} // namespace riasmc::ec::sim
