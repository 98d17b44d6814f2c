#include "devices/ethercat/ec_scan.h"

#include "devices/ethercat/ec_master.h"
#include "devices/ethercat/ec_raw_transport.h"
#include "devices/ethercat/ec_udp_transport.h"

#include <cstdio>

namespace riasmc::ec {

namespace {

template <typename T> T get(const dev::Settings &s, const std::string &key, T fallback)
{
    const auto it = s.find(key);
    if (it == s.end())
        return fallback;
    if (const T *v = std::get_if<T>(&it->second))
        return *v;
    return fallback;
}

std::string hex(std::uint32_t v, int digits)
{
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
    return buf;
}

const char *smTypeName(std::uint8_t type)
{
    switch (type) {
    case sii::kSmMailboxOut:
        return "mailbox out";
    case sii::kSmMailboxIn:
        return "mailbox in";
    case sii::kSmOutputs:
        return "outputs";
    case sii::kSmInputs:
        return "inputs";
    default:
        return "unused";
    }
}

std::string protocols(std::uint16_t p)
{
    std::string out;
    const std::pair<std::uint16_t, const char *> names[] = {{0x0001, "AoE"}, {0x0002, "EoE"},
                                                            {0x0004, "CoE"}, {0x0008, "FoE"},
                                                            {0x0010, "SoE"}, {0x0020, "VoE"}};
    for (const auto &[bit, name] : names)
        if (p & bit)
            out += (out.empty() ? "" : ", ") + std::string(name);
    return out.empty() ? "none" : out;
}

std::string jsonString(const std::string &s)
{
    std::string out = "\"";
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += ch;
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

/// The FMMUs the start-up programs for this slave: outputs (write) then inputs (read).
struct PlannedFmmu
{
    std::uint32_t logical;
    int bytes;
    std::uint16_t physical;
    bool write;
};
std::vector<PlannedFmmu> plannedFmmus(const EcSlave &s, int outputImage)
{
    std::vector<PlannedFmmu> f;
    if (s.outputSm >= 0 && s.outputBytes() > 0)
        f.push_back({static_cast<std::uint32_t>(s.outputOffset), s.outputBytes(),
                     s.syncManagers[static_cast<std::size_t>(s.outputSm)].start, true});
    if (s.inputSm >= 0 && s.inputBytes() > 0)
        f.push_back({static_cast<std::uint32_t>(outputImage + s.inputOffset), s.inputBytes(),
                     s.syncManagers[static_cast<std::size_t>(s.inputSm)].start, false});
    return f;
}

int smLength(const EcSlave &s, std::size_t k)
{
    const EcSmConfig &sm = s.syncManagers[k];
    if (static_cast<int>(k) == s.outputSm)
        return s.outputBytes();
    if (static_cast<int>(k) == s.inputSm)
        return s.inputBytes();
    return sm.length;
}

} // namespace

dev::Result openEcTransport(const dev::Settings &s, std::unique_ptr<EcTransport> *out)
{
    const std::string kind = get<std::string>(s, "transport", "udp");
    if (kind == "raw") {
        const std::string iface = get<std::string>(s, "interface", "");
        if (iface.empty())
            return dev::Result::failure(
                "device.interface is empty: the raw transport needs the name of the network "
                "interface the segment is connected to (e.g. device.interface=eth1)");
        auto raw = std::make_unique<EcRawTransport>();
        if (dev::Result r = raw->open(iface); !r)
            return r;
        *out = std::move(raw);
        return dev::Result::success();
    }
    auto udp = std::make_unique<EcUdpTransport>();
    const std::string host = get<std::string>(s, "host", "127.0.0.1");
    const int port = static_cast<int>(get<long long>(s, "port", 34980));
    if (dev::Result r = udp->openClient(host, port); !r)
        return dev::Result::failure("device.host/port: " + r.message);
    *out = std::move(udp);
    return dev::Result::success();
}

dev::Result scanBus(const dev::Settings &settings, EcBusReport *report)
{
    *report = EcBusReport();
    std::unique_ptr<EcTransport> transport;
    if (dev::Result r = openEcTransport(settings, &transport); !r)
        return r;
    report->transport = transport->describe();
    const bool raw = get<std::string>(settings, "transport", "udp") == "raw";
    const long frameTimeout = get<long long>(settings, "frame_timeout_us", 0);
    EcMaster m(*transport);
    m.setFrameTimeoutUs(std::max(frameTimeout, raw ? 2000L : 10000L));
    m.setEepromTimeoutMs(raw ? 20 : 200);
    if (dev::Result r = m.scan(); !r)
        return r;
    if (const dev::Result pre = m.configureMailboxes(); !pre) {
        report->notes.push_back("PREOP not reached, CoE not read: " + pre.message);
    } else {
        for (std::size_t k = 0; k < m.slaves().size(); ++k) {
            // One slave at a time, so that one terminal's CoE problem spares the others.
            EcSlave s = m.slaves()[k];
            if (!s.hasCoe())
                continue;
            if (const dev::Result id = m.coe().checkIdentity(s); !id)
                report->notes.push_back(id.message);
            m.readCoeNames(s);
            EcSlave withCoe = s;
            if (const dev::Result pdo = m.coe().readPdoAssignment(withCoe); !pdo)
                report->notes.push_back(pdo.message + " (the SII's PDOs are shown)");
            else
                s = withCoe;
            m.replaceSlave(s);
        }
        for (const EcEmergency &e : m.coe().takeEmergencies())
            report->notes.push_back(
                e.describe(m.slaves()[static_cast<std::size_t>(e.position - 1)]));
    }
    report->expectedWkc = m.layOut();
    report->outputBytes = m.outputSize();
    report->inputBytes = m.inputSize();
    m.readAlStatus();
    report->slaves = m.slaves();
    if (dev::Result r = m.stop(); !r)
        report->notes.push_back("back to INIT: " + r.message);
    return dev::Result::success();
}

std::string toText(const EcBusReport &rep)
{
    std::string o = "EtherCAT bus on " + rep.transport + ": " + std::to_string(rep.slaves.size()) +
                    " slave" + (rep.slaves.size() == 1 ? "" : "s") + "\n";
    for (const EcSlave &s : rep.slaves) {
        EcSlave found = s;
        found.alStatus = s.foundAlStatus;
        found.alStatusCode = s.foundAlStatusCode;
        o += "\nSlave " + std::to_string(s.position) + ": " + (s.name.empty() ? "?" : s.name) +
             (s.description.empty() ? "" : " \"" + s.description + "\"") + "\n";
        o += "  station " + hex(s.station, 4) + ", vendor " + hex(s.vendor, 8) + ", product " +
             hex(s.product, 8) + ", revision " + hex(s.revision, 8) + ", serial " +
             hex(s.serial, 8) + "\n";
        o += "  state as found " + found.describeState() + " (AL status code " +
             hex(s.foundAlStatusCode, 4) + "), after the scan " + s.describeState() + "\n";
        std::string ports;
        for (int p = 0; p < 4; ++p)
            ports += std::string(p ? ", " : "") + std::to_string(p) +
                     (s.portOpen(p) ? " open" : " closed");
        o += "  DL status " + hex(s.dlStatus, 4) + " (ports " + ports + "); DC " +
             (s.hasDc() ? "yes" : "no") + "\n";
        if (s.hasMailbox())
            o += "  mailbox out " + hex(s.mailboxOutStart, 4) + " (" +
                 std::to_string(s.mailboxOutSize) + " bytes), in " + hex(s.mailboxInStart, 4) +
                 " (" + std::to_string(s.mailboxInSize) + " bytes), protocols " +
                 protocols(s.mailboxProtocols) + "\n";
        else
            o += "  no mailbox\n";
        if (!s.coeName.empty() || !s.coeSoftware.empty())
            o += "  CoE: device name \"" + s.coeName + "\", hardware \"" + s.coeHardware +
                 "\", firmware \"" + s.coeSoftware + "\"\n";
        for (std::size_t k = 0; k < s.syncManagers.size(); ++k) {
            const EcSmConfig &sm = s.syncManagers[k];
            o += "  SM" + std::to_string(k) + " " + hex(sm.start, 4) + " " +
                 std::to_string(smLength(s, k)) + " bytes, control " + hex(sm.control, 2) + ", " +
                 smTypeName(sm.type) + "\n";
        }
        int n = 0;
        for (const PlannedFmmu &f : plannedFmmus(s, rep.outputBytes))
            o += "  FMMU" + std::to_string(n++) + " logical " + hex(f.logical, 8) + ", " +
                 std::to_string(f.bytes) + " bytes -> " + hex(f.physical, 4) + ", " +
                 (f.write ? "write (outputs)" : "read (inputs)") + "\n";
        const char *source = s.pdosFromCoe ? "CoE 0x1C12/0x1C13" : "SII";
        for (const bool inputs : {false, true}) {
            const std::vector<EcPdoEntry> &list = inputs ? s.inputEntries : s.outputEntries;
            if (list.empty())
                continue;
            o += std::string("  ") + (inputs ? "inputs" : "outputs") + " (" +
                 std::to_string(inputs ? s.inputBytes() : s.outputBytes()) + " bytes, from " +
                 source + "):\n";
            std::uint16_t pdo = 0;
            for (const EcPdoEntry &e : list) {
                if (e.pdo != pdo) {
                    o +=
                        std::string("    ") + (inputs ? "TxPDO " : "RxPDO ") + hex(e.pdo, 4) + "\n";
                    pdo = e.pdo;
                }
                char buf[96];
                std::snprintf(buf, sizeof buf, "      0x%04X:%02X %2d bit at byte %d.%d\n", e.index,
                              e.subIndex, e.bits, e.bitOffset / 8, e.bitOffset % 8);
                o += buf;
            }
        }
    }
    o += "\nProcess image: " + std::to_string(rep.outputBytes) + " output + " +
         std::to_string(rep.inputBytes) + " input bytes, expected WKC of the cyclic LRW " +
         std::to_string(rep.expectedWkc) + "\n";
    for (const std::string &n : rep.notes)
        o += "note: " + n + "\n";
    return o;
}

std::string toJson(const EcBusReport &rep)
{
    std::string o = "{\n  \"transport\": " + jsonString(rep.transport) + ",\n  \"slaves\": [";
    bool firstSlave = true;
    for (const EcSlave &s : rep.slaves) {
        o += firstSlave ? "\n" : ",\n";
        firstSlave = false;
        o += "    {\"position\": " + std::to_string(s.position) +
             ", \"station\": " + std::to_string(s.station) + ", \"name\": " + jsonString(s.name) +
             ", \"description\": " + jsonString(s.description) +
             ",\n     \"vendor\": " + std::to_string(s.vendor) +
             ", \"product\": " + std::to_string(s.product) +
             ", \"revision\": " + std::to_string(s.revision) +
             ", \"serial\": " + std::to_string(s.serial) +
             ",\n     \"state_found\": " + jsonString(alStateName(s.foundAlStatus)) +
             ", \"al_status_found\": " + std::to_string(s.foundAlStatus) +
             ", \"al_status_code_found\": " + std::to_string(s.foundAlStatusCode) +
             ", \"state\": " + jsonString(alStateName(s.alStatus)) +
             ", \"al_status_code\": " + std::to_string(s.alStatusCode) +
             ",\n     \"dl_status\": " + std::to_string(s.dlStatus) + ", \"ports_open\": [";
        for (int p = 0; p < 4; ++p)
            o += std::string(p ? ", " : "") + (s.portOpen(p) ? "true" : "false");
        o += "], \"dc\": " + std::string(s.hasDc() ? "true" : "false") +
             ",\n     \"mailbox\": {\"out_start\": " + std::to_string(s.mailboxOutStart) +
             ", \"out_size\": " + std::to_string(s.mailboxOutSize) +
             ", \"in_start\": " + std::to_string(s.mailboxInStart) +
             ", \"in_size\": " + std::to_string(s.mailboxInSize) +
             ", \"protocols\": " + std::to_string(s.mailboxProtocols) + "}" +
             ", \"coe\": {\"device_name\": " + jsonString(s.coeName) +
             ", \"hardware\": " + jsonString(s.coeHardware) +
             ", \"firmware\": " + jsonString(s.coeSoftware) + "},\n     \"sm\": [";
        for (std::size_t k = 0; k < s.syncManagers.size(); ++k) {
            const EcSmConfig &sm = s.syncManagers[k];
            o += std::string(k ? ", " : "") + "{\"index\": " + std::to_string(k) +
                 ", \"start\": " + std::to_string(sm.start) +
                 ", \"length\": " + std::to_string(smLength(s, k)) +
                 ", \"control\": " + std::to_string(sm.control) +
                 ", \"type\": " + jsonString(smTypeName(sm.type)) + "}";
        }
        o += "],\n     \"fmmu\": [";
        int n = 0;
        for (const PlannedFmmu &f : plannedFmmus(s, rep.outputBytes))
            o += std::string(n++ ? ", " : "") + "{\"logical\": " + std::to_string(f.logical) +
                 ", \"length\": " + std::to_string(f.bytes) +
                 ", \"physical\": " + std::to_string(f.physical) +
                 ", \"type\": " + (f.write ? "\"write\"" : "\"read\"") + "}";
        o += "],\n     \"pdo_source\": " + jsonString(s.pdosFromCoe ? "coe" : "sii");
        for (const bool inputs : {false, true}) {
            o += std::string(",\n     \"") + (inputs ? "inputs" : "outputs") + "\": [";
            const std::vector<EcPdoEntry> &list = inputs ? s.inputEntries : s.outputEntries;
            for (std::size_t k = 0; k < list.size(); ++k) {
                const EcPdoEntry &e = list[k];
                o += std::string(k ? ", " : "") + "{\"pdo\": " + std::to_string(e.pdo) +
                     ", \"index\": " + std::to_string(e.index) +
                     ", \"subindex\": " + std::to_string(e.subIndex) +
                     ", \"bits\": " + std::to_string(e.bits) +
                     ", \"bit_offset\": " + std::to_string(e.bitOffset) + "}";
            }
            o += "]";
        }
        o += "}";
    }
    o += "\n  ],\n  \"output_bytes\": " + std::to_string(rep.outputBytes) +
         ",\n  \"input_bytes\": " + std::to_string(rep.inputBytes) +
         ",\n  \"expected_wkc\": " + std::to_string(rep.expectedWkc) + ",\n  \"notes\": [";
    for (std::size_t k = 0; k < rep.notes.size(); ++k)
        o += std::string(k ? ", " : "") + jsonString(rep.notes[k]);
    return o + "]\n}\n";
}

} // namespace riasmc::ec
