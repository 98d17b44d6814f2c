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

struct PdoEntry
{
    std::uint16_t index;
    std::uint8_t subIndex;
    std::uint8_t dataType; // 5 = USINT, 3 = INT
    std::uint8_t bits;
};

void pdo(Category &c, std::uint16_t index, std::uint8_t sm, const std::vector<PdoEntry> &entries)
{
    c.u16(index);
    c.u8(static_cast<std::uint8_t>(entries.size()));
    c.u8(sm);
    c.u8(0);  // DC sync
    c.u8(0);  // name string index
    c.u16(0); // flags
    for (const PdoEntry &e : entries) {
        c.u16(e.index);
        c.u8(e.subIndex);
        c.u8(0);
        c.u8(e.dataType);
        c.u8(e.bits);
        c.u16(0);
    }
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
    case El3102Pdo::Unknown:
        return "unknown";
    }
    return "?";
}

int el3102BytesPerChannel(El3102Pdo pdo)
{
    return pdo == El3102Pdo::Legacy ? 3 : 4;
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
                                         const TerminalLayout &layout, El3102Pdo pdoLayout)
{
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
    w[0x3E] = 1; // EEPROM size (KiBit - 1)... 2 KiBit
    w[0x3F] = 1; // version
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

    if (kind == TerminalKind::EL3102) {
        Category tx{sii::kCatTxPdo, {}};
        auto standard = [](std::uint16_t object) {
            // BOOL (1) bits, BIT2 (0x31) limits, a 7-bit gap (index 0), INT16 value.
            return std::vector<PdoEntry>{
                {object, 0x01, 1, 1},    {object, 0x02, 1, 1}, {object, 0x03, 0x31, 2},
                {object, 0x05, 0x31, 2}, {object, 0x07, 1, 1}, {0x0000, 0x00, 0, 7},
                {object, 0x0F, 1, 1},    {object, 0x10, 1, 1}, {object, 0x11, 3, 16}};
        };
        if (pdoLayout == El3102Pdo::Legacy) {
            pdo(tx, 0x1A00, 3, {{0x3101, 1, 5, 8}, {0x3101, 2, 3, 16}});
            pdo(tx, 0x1A01, 3, {{0x3102, 1, 5, 8}, {0x3102, 2, 3, 16}});
            pdo(tx, 0x1A02, 0xFF, standard(0x6000)); // listed, not assigned
        } else if (pdoLayout == El3102Pdo::Standard) {
            pdo(tx, 0x1A00, 0xFF, {{0x3101, 1, 5, 8}, {0x3101, 2, 3, 16}}); // not assigned
            pdo(tx, 0x1A02, 3, standard(0x6000));
            pdo(tx, 0x1A04, 3, standard(0x6010));
        } else {
            pdo(tx, 0x1A10, 3, {{0x2000, 1, 7, 32}, {0x2000, 2, 7, 32}}); // UDINT, vendor
        }
        append(w, tx);
    } else {
        Category rx{sii::kCatRxPdo, {}};
        pdo(rx, 0x1600, 2, {{0x7000, 0x01, 3, 16}});
        pdo(rx, 0x1601, 2, {{0x7010, 0x01, 3, 16}});
        append(w, rx);
    }
    w.push_back(sii::kCatEnd);
    w.push_back(0);
    return w;
}

} // namespace riasmc::ec::sim
