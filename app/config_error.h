#pragma once
// The one error type of app/ for "refused with a reason": invalid input (a preset, an
// override, an option, an output path, a device setting, a sample period the device does
// not support, a controller that cannot be built) refused before anything runs. The
// message names the key and the value and says what is valid. Every refusal is thrown as
// a ConfigError: by the option parsers and output checks, buildRunConfig(),
// RunSession::create(), executeRun() and the tuner's evaluateScenario(); one place turns it
// into exit status 2 (runCommandLine(), app/commands.h), the GUI's RunController shows it.
// Faults of a run that started or of a device (configure, I/O) are not refusals: they end
// the run with exit status 3 and are reported in the run's result.
//
// Threading: plain value.

#include <QString>

namespace riasmc::app {

/// Thrown for bad usage or an invalid value (exit status 2).
struct ConfigError
{
    QString message;
};

} // namespace riasmc::app
