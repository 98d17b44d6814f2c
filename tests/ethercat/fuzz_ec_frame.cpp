// libFuzzer target for the EtherCAT frame parser (devices/ethercat/ec_frame.cpp), run by the
// CTest "ethercat_frame_libfuzzer". Properties on every input: no crash or sanitizer report;
// an accepted frame's datagram views lie inside the input, in order, without overlap; their
// M bits chain them (all but the last set); a frame that fits an Ethernet payload can be
// re-built from its views by EcFrame::add().
#include "devices/ethercat/ec_frame.h"

#include <cstdint>
#include <cstring>
#include <vector>

using namespace riasmc::ec;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    std::vector<uint8_t> buf(data, data + size);
    EcDatagramView views[EcFrame::kMaxDatagrams];
    int count = -1;
    if (EcFrame::parse(buf.data(), buf.size(), views, EcFrame::kMaxDatagrams, &count) != nullptr)
        return 0;
    if (count < 0 || count > EcFrame::kMaxDatagrams)
        __builtin_trap();
    const uint8_t *begin = buf.data();
    const uint8_t *end = begin + buf.size();
    const uint8_t *previousEnd = begin + kEcHeaderSize;
    EcFrame rebuilt;
    for (int i = 0; i < count; ++i) {
        const EcDatagramView &v = views[i];
        if (v.data < previousEnd || v.data + v.length + 2 > end)
            __builtin_trap(); // outside the input, or overlapping the previous datagram
        previousEnd = v.data + v.length + 2;
        if (v.more != (i + 1 < count))
            __builtin_trap();
        if (!rebuilt.add(static_cast<Cmd>(v.cmd), v.idx, v.adp, v.ado, v.length, v.data, v.irq) &&
            size <= kMaxPayload)
            __builtin_trap(); // a parsed frame of an Ethernet payload's size fits a frame
    }
    return 0;
}
