#pragma once
// The command line (README, "The command line"; forms scripts rely on): run, presets, devices,
// identify, compare, --help, --version.
// Exit status: 0 done; 2 bad usage or an invalid value (nothing is run); 3 the run started
// but a device or runtime fault ended it (the record so far is kept); 4 SIGINT, SIGTERM or
// SIGHUP ended the run (the record is kept, closed under its name). docs/guarantees.md.

#include <QStringList>

class QTextStream;

namespace riasmc::app {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitFault = 3;
constexpr int kExitInterrupted = 4;

/// args without the program name. Output goes to stdout / stderr.
int runCommandLine(const QStringList &args);
QString helpText();
/// COMMAND --help: the usage line(s) of COMMAND and its options section of helpText().
QString commandHelpText(const QString &command);

/// The command line's standard output and error streams (one of each for every command, so
/// that what they print stays in order). CLI thread only.
QTextStream &out();
QTextStream &err();
/// SIGINT, SIGTERM and SIGHUP handled as run's stop from the first instruction of main()
/// (a signal in the first ~50 ms took the default action: no exit status 4).
void installEarlyStopHandlers();
/// Their default action again; a signal that came meanwhile is raised now.
void releaseEarlyStopHandlers();
/// Flushes standard output; kExitOk, or kExitFault with a message naming command when the
/// output could not be written (/dev/full, a closed pipe).
int finishOutput(const QString &command);
/// A message cut to a readable size (a bad value it echoes may be megabytes long).
QString cutMessage(const QString &message);
/// Prints "riasmc-tuner: MESSAGE" (cut) on standard error; returns kExitUsage.
int usageError(const QString &message);

} // namespace riasmc::app
