#pragma once
// A bus scan for users (`riasmc-tuner ethercat scan`, the GUI's Scan bus): what a slave-info
// tool shows, per slave: position and station address, identity, name, state and AL status
// code as found, SMs, FMMUs, the PDO assignment with every entry, DL port status and DC.
//
// scanBus(): opens the transport the run would use (the same device.* settings: transport,
// host, port, interface, frame_timeout_us), scans (SII), takes the segment to PREOP, reads
// over CoE what the terminals have (identity 0x1018, names 0x1008-0x100A, the PDO assignment
// 0x1C12/0x1C13 with the mapping objects), lays out the process image as the start-up would
// (the FMMUs it would program), then puts the segment back to INIT. Nothing is driven. A CoE
// problem (an identity mismatch, an abort) is reported as a note, not a failure: a scan is
// for finding out.
//
// Threading: non-real-time; blocks for the scan's time (a second or so).

#include "devices/device.h"
#include "devices/ethercat/ec_slave.h"
#include "devices/ethercat/ec_transport.h"

#include <memory>
#include <string>
#include <vector>

namespace riasmc::ec {

/// Opens the transport device.transport/host/port/interface name (the one place that does,
/// for the device and the scan). The message names the setting.
dev::Result openEcTransport(const dev::Settings &settings, std::unique_ptr<EcTransport> *out);

struct EcBusReport
{
    std::string transport; ///< "UDP 127.0.0.1:34980" / "raw Ethernet on ecm"
    std::vector<EcSlave> slaves;
    std::vector<std::string> notes; ///< CoE problems, a state that could not be reached
    int outputBytes = 0;
    int inputBytes = 0;
    int expectedWkc = 0; ///< of the cyclic LRW as this master would lay it out
};

dev::Result scanBus(const dev::Settings &settings, EcBusReport *report);

/// The report as text (one block per slave) and as JSON (an object with "slaves": [...]).
std::string toText(const EcBusReport &report);
std::string toJson(const EcBusReport &report);

} // namespace riasmc::ec
