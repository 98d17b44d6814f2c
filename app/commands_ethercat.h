#pragma once
// The EtherCAT commands of the command line. Same exit codes as commands.h.

#include <QStringList>

namespace riasmc::app {

/// riasmc-tuner ethercat scan [--preset P] [--set device.KEY=VALUE ...] [--json]: what is on
/// the bus (devices/ethercat/ec_scan.h), over the transport the run would use (the preset's
/// and --set's device.transport, host, port, interface, frame_timeout_us). Exit 0 with the
/// report on stdout; 2 for bad usage or settings; 3 when the bus cannot be scanned.
int commandEthercat(const QStringList &args);

} // namespace riasmc::app
