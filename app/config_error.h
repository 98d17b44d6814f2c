#pragma once
// The one error type of app/ for "refused with a reason": invalid input (a preset, an
// override, an option, an output path) refused before anything runs. The message names the
// value and says what is valid; a command turns it into exit status 2 (usageError()). Faults
// of a run that started (a device, an I/O error) are not refusals: they end the run with
// exit status 3 and are reported in the run's result.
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
