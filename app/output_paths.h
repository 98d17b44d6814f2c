#pragma once
// The files a command writes, checked before anything runs (exit 2): each must be new or a
// regular file, in an existing folder the tool can write to; "-" is standard output where
// the option allows it; no two outputs may be the same file. Nothing the tool writes
// replaces a directory, a device node, a FIFO, a socket or a symbolic link
// (outputFileProblem() in app/engine/recorder.h, which the recorder applies too).
//
// Threading: CLI thread only.

#include <QByteArray>
#include <QList>
#include <QString>
#include <QStringList>

namespace riasmc::app {

struct OutputFile
{
    QString option; ///< "--csv", as the message names it
    QString path;
    bool stdoutAllowed = false; ///< "-" means standard output
    QStringList alsoWrites;     ///< files written beside it (a record's .part and event log)
};

/// The outputs of a run record at csvPath: the CSV, its .part, the event log, the metadata
/// sidecar NAME.meta.json, and their .part files.
OutputFile recordOutput(const QString &option, const QString &csvPath);

/// Returns when every file can be written. @throws ConfigError (app/config_error.h) with the
/// message for the first problem.
void checkOutputFiles(const QList<OutputFile> &files);

/// Writes data to path through a temporary file renamed at the end, or to standard output
/// for "-"; false with the reason when it could not be written completely (a full disk, an
/// I/O error): a file that was there is then left as it was.
bool writeOutputFile(const QString &path, const QByteArray &data, QString *error);

/// value for a message: at most max characters, a longer one cut with how much was cut.
QString elided(const QString &value, int max = 120);

} // namespace riasmc::app
