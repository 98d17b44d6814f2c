#include "devices/ethercat/sim/sii_image.h"

#include "devices/ethercat/ec_protocol.h"

#include <string>

namespace riasmc::ec::sim {

namespace {

/// Collects a category as bytes, then packs it into words.
struct Category
{
    std::uint16_t type;
    std::vector<std::uint8_t> bytes;
    void u8(std::uint8_t v) { bytes.push_back(v); }
    void u16(std::uint16_t v)
    {
        bytes.push_back(static_cast<std::uint8_t>(v & 0xFF));
        bytes.push_back(static_cast<std::uint8_t>(v >> 8));
    }
};

void append(std::vector<std::uint16_t> &w, Category c)
{
    if (c.bytes.size() % 2)
        c.bytes.push_back(0);
    w.push_back(c.type);
    w.push_back(static_cast<std::uint16_t>(c.bytes.size() / 2));
    for (std::size_t i = 0; i < c.bytes.size(); i += 2)
        w.push_back(static_cast<std::uint16_t>(c.bytes[i] | (c.bytes[i + 1] << 8)));
}

void pdo(Category &c, const SimPdo &p, std::uint8_t sm)
{
    c.u16(p.index);
    c.u8(static_cast<std::uint8_t>(p.entries.size()));
    c.u8(sm);
    c.u8(0);  // DC sync
    c.u8(0);  // name string index
    c.u16(0); // flags
    for (const SimPdoEntry &e : p.entries) {
        c.u16(e.index);
        c.u8(e.subIndex);
        c.u8(0);
        c.u8(e.dataType);
        c.u8(e.bits);
        c.u16(0);
    }
}

bool contains(const std::vector<std::uint16_t> &list, std::uint16_t v)
{
    for (std::uint16_t x : list)
        if (x == v)
            return true;
    return false;
}

SimPdoEntry value(std::uint16_t index, std::uint8_t sub, int channel)
{
    return {index, sub, 3, 16, channel, PdoRole::Value};
}

/// The EL3102's "AI Standard" channel object: 16 status bits then the INT16 value.
SimPdo standardPdo(std::uint16_t pdoIndex, std::uint16_t object, int ch)
{
    return {pdoIndex,
            {{object, 0x01, 1, 1, ch, PdoRole::Underrange},
             {object, 0x02, 1, 1, ch, PdoRole::Overrange},
             {object, 0x03, 0x31, 2, ch, PdoRole::Other},
             {object, 0x05, 0x31, 2, ch, PdoRole::Other},
             {object, 0x07, 1, 1, ch, PdoRole::Error},
             {0x0000, 0x00, 0, 7, 0, PdoRole::Gap},
             {object, 0x0F, 1, 1, ch, PdoRole::Other},
             {object, 0x10, 1, 1, ch, PdoRole::Other},
             value(object, 0x11, ch)}};
}

void sm(Category &c, std::uint16_t start, std::uint16_t length, std::uint8_t control,
        std::uint8_t enable, std::uint8_t type)
{
    c.u16(start);
    c.u16(length);
    c.u8(control);
    c.u8(0);
    c.u8(enable);
    c.u8(type);
}

} // namespace

const SimPdo *TerminalPdos::find(std::uint16_t index) const
{
    for (const std::vector<SimPdo> *list : {&rx, &tx})
        for (const SimPdo &p : *list)
            if (p.index == index)
                return &p;
    return nullptr;
}

int TerminalPdos::assignedBits(bool inputs) const
{
    int bits = 0;
    for (std::uint16_t index : inputs ? txAssign : rxAssign)
        if (const SimPdo *p = find(index))
            for (const SimPdoEntry &e : p->entries)
                bits += e.bits;
    return bits;
}

TerminalPdos terminalPdos(TerminalKind kind, El4102Pdo out, El3102Pdo in)
{
    TerminalPdos t;
    if (kind == TerminalKind::EL4102) {
        if (out == El4102Pdo::El41x4) {
            t.rx = {{0x1600, {value(0x7000, 0x01, 1)}}, {0x1601, {value(0x7010, 0x01, 2)}}};
            t.rxAssign = {0x1600, 0x1601};
            return t;
        }
        t.rx = {{0x1600, {value(0x3001, 0x01, 1)}},
                {0x1601, {value(0x3002, 0x01, 2)}},
                {0x1602, {value(0x7010, 0x01, 1)}},
                {0x1603, {value(0x7020, 0x01, 2)}},
                {0x1610, {value(0x6411, 0x01, 1), value(0x6411, 0x02, 2)}}};
        t.rxAssign = out == El4102Pdo::Standard   ? std::vector<std::uint16_t>{0x1602, 0x1603}
                     : out == El4102Pdo::Combined ? std::vector<std::uint16_t>{0x1610}
                                                  : std::vector<std::uint16_t>{0x1600, 0x1601};
    } else if (kind == TerminalKind::EL3102) {
        if (in == El3102Pdo::Unknown) {
            t.tx = {{0x1A10,
                     {{0x2000, 0x01, 7, 32, 1, PdoRole::Other},
                      {0x2000, 0x02, 7, 32, 2, PdoRole::Other}}}};
            t.txAssign = {0x1A10};
            return t;
        }
        t.tx = {{0x1A00, {{0x3101, 0x01, 5, 8, 1, PdoRole::StatusByte}, value(0x3101, 0x02, 1)}},
                {0x1A01, {{0x3102, 0x01, 5, 8, 2, PdoRole::StatusByte}, value(0x3102, 0x02, 2)}},
                standardPdo(0x1A02, 0x6000, 1),
                {0x1A03, {value(0x6000, 0x11, 1)}},
                standardPdo(0x1A04, 0x6010, 2),
                {0x1A05, {value(0x6010, 0x11, 2)}}};
        t.txAssign = in == El3102Pdo::Standard  ? std::vector<std::uint16_t>{0x1A02, 0x1A04}
                     : in == El3102Pdo::Compact ? std::vector<std::uint16_t>{0x1A03, 0x1A05}
                                                : std::vector<std::uint16_t>{0x1A00, 0x1A01};
    }
    return t;
}

const char *toString(TerminalKind kind)
{
    switch (kind) {
    case TerminalKind::EK1100:
        return "EK1100";
    case TerminalKind::EL4102:
        return "EL4102";
    case TerminalKind::EL3102:
        return "EL3102";
    }
    return "?";
}

const char *toString(El3102Pdo pdo)
{
    switch (pdo) {
    case El3102Pdo::Legacy:
        return "legacy";
    case El3102Pdo::Standard:
        return "standard";
    case El3102Pdo::Compact:
        return "compact";
    case El3102Pdo::Unknown:
        return "unknown";
    }
    return "?";
}

const char *toString(El4102Pdo pdo)
{
    switch (pdo) {
    case El4102Pdo::Default:
        return "default";
    case El4102Pdo::Standard:
        return "standard";
    case El4102Pdo::Combined:
        return "combined";
    case El4102Pdo::El41x4:
        return "el41x4";
    }
    return "?";
}

std::uint32_t productCodeOf(TerminalKind kind)
{
    switch (kind) {
    case TerminalKind::EK1100:
        return kProductEK1100;
    case TerminalKind::EL4102:
        return kProductEL4102;
    case TerminalKind::EL3102:
        return kProductEL3102;
    }
    return 0;
}

std::uint8_t siiChecksum(const std::vector<std::uint16_t> &words)
{
    std::uint8_t crc = 0xFF;
    for (int i = 0; i < 14; ++i) {
        const std::uint16_t w = words[static_cast<std::size_t>(i / 2)];
        crc ^= static_cast<std::uint8_t>((i & 1) ? (w >> 8) : (w & 0xFF));
        for (int b = 0; b < 8; ++b)
            crc = static_cast<std::uint8_t>((crc & 0x80) ? ((crc << 1) ^ 0x07) : (crc << 1));
    }
    return crc;
}

std::vector<std::uint16_t> buildSiiImage(TerminalKind kind, std::uint32_t productCode,
                                         const TerminalLayout &layout,
                                         const TerminalPdos &givenPdos)
{
    const TerminalPdos pdos =
        givenPdos.rx.empty() && givenPdos.tx.empty() ? terminalPdos(kind) : givenPdos;
    if (productCode == 0)
        productCode = productCodeOf(kind);
    std::vector<std::uint16_t> w(sii::kFirstCategory, 0);
    w[0] = 0x0C08; // PDI control: EK1100-like defaults; not interpreted by the master
    w[7] = 0;
    auto put32 = [&](std::size_t at, std::uint32_t v) {
        w[at] = static_cast<std::uint16_t>(v & 0xFFFF);
        w[at + 1] = static_cast<std::uint16_t>(v >> 16);
    };
    put32(sii::kVendor, kVendorBeckhoff);
    put32(sii::kProduct, productCode);
    put32(sii::kRevision, kind == TerminalKind::EK1100 ? 0x00120000 : 0x00140000);
    put32(sii::kSerial, 0x00000000);
    const bool mailbox = kind != TerminalKind::EK1100;
    if (mailbox) {
        w[sii::kRxMailboxOffset] = layout.mailboxOut;
        w[sii::kRxMailboxSize] = layout.mailboxOutSize;
        w[sii::kTxMailboxOffset] = layout.mailboxIn;
        w[sii::kTxMailboxSize] = layout.mailboxInSize;
        w[sii::kMailboxProtocols] = 0x0004; // CoE
    }
    w[0x3E] = 0x000F; // EEPROM size in KiBit - 1: 16 KiBit = 2 KiB, as real terminals
    w[0x3F] = 1;      // version
    w[7] = siiChecksum(w);

    const std::string order = toString(kind);
    const std::string name = kind == TerminalKind::EK1100   ? "EK1100 EtherCAT Coupler"
                             : kind == TerminalKind::EL4102 ? "EL4102 2Ch. Ana. Output 0-10V"
                                                            : "EL3102 2Ch. Ana. Input +/-10V Diff.";
    Category strings{sii::kCatStrings, {}};
    strings.u8(2);
    for (const std::string *s : {&order, &name}) {
        strings.u8(static_cast<std::uint8_t>(s->size()));
        for (char ch : *s)
            strings.u8(static_cast<std::uint8_t>(ch));
    }
    append(w, strings);

    Category general{sii::kCatGeneral, {}};
    general.u8(0); // group string
    general.u8(0); // image string
    general.u8(1); // order string
    general.u8(2); // name string
    for (int i = 4; i < 32; ++i)
        general.u8(i == 5 && mailbox ? 0x01 : 0); // CoE details: SDO enabled
    append(w, general);

    if (!mailbox) {
        w.push_back(sii::kCatEnd);
        return w;
    }
    Category fmmu{sii::kCatFmmu, {}};
    fmmu.u8(1); // outputs
    fmmu.u8(2); // inputs
    fmmu.u8(3); // SM status
    append(w, fmmu);

    Category sms{sii::kCatSm, {}};
    sm(sms, layout.mailboxOut, layout.mailboxOutSize, smctl::kMailboxOut, 1, sii::kSmMailboxOut);
    sm(sms, layout.mailboxIn, layout.mailboxInSize, smctl::kMailboxIn, 1, sii::kSmMailboxIn);
    // Process data SMs: the length is left to the master (sized from the PDOs).
    sm(sms, layout.outputs, 0, smctl::kOutputs, 0, sii::kSmOutputs);
    sm(sms, layout.inputs, 0, smctl::kInputs, 0, sii::kSmInputs);
    append(w, sms);

    for (const bool inputs : {true, false}) {
        const std::vector<SimPdo> &list = inputs ? pdos.tx : pdos.rx;
        if (list.empty())
            continue;
        Category c{inputs ? sii::kCatTxPdo : sii::kCatRxPdo, {}};
        const std::vector<std::uint16_t> &assign = inputs ? pdos.txAssign : pdos.rxAssign;
        for (const SimPdo &p : list)
            pdo(c, p, contains(assign, p.index) ? (inputs ? 3 : 2) : 0xFF);
        append(w, c);
    }
    w.push_back(sii::kCatEnd);
    w.push_back(0);
    return w;
}

} // namespace riasmc::ec::sim
