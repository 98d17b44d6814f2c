#pragma once
// Arguments and file names are bytes on Linux, not necessarily UTF-8. A QString made with
// QString::fromLocal8Bit() replaces a byte that is not UTF-8 by U+FFFD, and a file opened
// under that name is another file (`--csv $'r\xff.csv'` replaced "r\uFFFD.csv"). These two
// functions carry such bytes through a QString losslessly: a byte that is not part of valid
// UTF-8 becomes the lone surrogate U+DC80 + byte (as Python's "surrogateescape"), and comes
// back as the same byte. Every path the tool opens from an argument goes to the file system
// through argumentBytes() (readInputFile(), writeOutputFile(), the recorder).
//
// Threading: plain functions.

#include <QByteArray>
#include <QString>

namespace riasmc::app {

/// bytes as a QString: valid UTF-8 decoded, every other byte as U+DC80 + byte.
QString argumentString(const QByteArray &bytes);
/// The inverse of argumentString(): the bytes the user gave.
QByteArray argumentBytes(const QString &text);
/// text for a message on a terminal: escaped bytes as \xNN, control characters as \uNNNN
/// (a name never moves the cursor or rings the bell).
QString printableName(const QString &text);

} // namespace riasmc::app
