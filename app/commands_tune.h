#pragma once
// riasmc-tuner tune (app/tune.h, docs/tuning-guide.md). Same exit codes as commands.h.

#include <QStringList>

namespace riasmc::app {

int commandTune(const QStringList &args);
QString tuneHelpText();

} // namespace riasmc::app
