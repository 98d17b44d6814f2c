#pragma once
// The SMA-rig commands of the command line (paper Section VI): identification of theta(0)
// and the comparison of controllers on one scenario. Same exit codes as commands.h.

#include <QStringList>

namespace riasmc::app {

/// riasmc-tuner identify FILE.csv --na N --nb N [--generate ...]: theta(0) and the fit as JSON.
int commandIdentify(const QStringList &args);
/// riasmc-tuner compare --preset NAME --controllers a,b,..: metrics table and overlay plots.
int commandCompare(const QStringList &args);

} // namespace riasmc::app
