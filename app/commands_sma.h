#pragma once
// The SMA-rig commands of the command line (paper Section VI): identification of theta(0)
// and the comparison of controllers on one scenario. Same exit codes as commands.h.

#include <QStringList>

namespace riasmc::app {

/// riasmc-tuner identify FILE.csv [--na N --nb N --method rls|ls --u COL --y COL ...], or
/// identify --generate [--preset P --csv OUT | --write-presets DIR ...]: theta(0) and the fit
/// as JSON on stdout (identify.h; the options are in helpText()).
int commandIdentify(const QStringList &args);
/// riasmc-tuner compare --preset NAME.. | --all [--controllers a,b,.. --plot PNG --out-dir DIR
/// --csv-dir DIR --doc FILE.md --set K=V]: markdown table on stdout, plots (compare.h). Every
/// option and preset is checked before anything runs.
int commandCompare(const QStringList &args);

} // namespace riasmc::app
