#include "app/output_paths.h"

#include "app/commands.h"
#include "app/config_error.h"
#include "app/engine/recorder.h"
#include "app/file_names.h"

#include <QDir>
#include <QFileInfo>
#include <QSaveFile>
#include <QTextStream>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace riasmc::app {

namespace {

/// Two paths name the same file when they have the same inode (existing files, hard links
/// included) or the same canonical folder and name (files still to be created).
QString identity(const QString &path)
{
    struct stat st
    {
    };
    if (::stat(argumentBytes(path).constData(), &st) == 0)
        return QStringLiteral("inode %1 %2")
            .arg(static_cast<qulonglong>(st.st_dev))
            .arg(static_cast<qulonglong>(st.st_ino));
    const QFileInfo info(path);
    return QStringLiteral("path ") + QDir(info.absolutePath()).canonicalPath() + QLatin1Char('/') +
           info.fileName();
}

QString folderProblem(const QString &path)
{
    const QString folder = QFileInfo(path).absolutePath();
    if (::access(argumentBytes(folder).constData(), W_OK | X_OK) != 0)
        return path + QStringLiteral(": cannot write in the folder ") + folder +
               QStringLiteral(": ") + QString::fromLocal8Bit(std::strerror(errno));
    return {};
}

} // namespace

OutputFile recordOutput(const QString &option, const QString &csvPath)
{
    const std::string bytes = argumentBytes(csvPath).toStdString();
    const QString events =
        argumentString(QByteArray::fromStdString(Recorder::eventsPathFor(bytes)));
    const QString meta =
        argumentString(QByteArray::fromStdString(Recorder::sidecarPath(bytes, ".meta.json")));
    return {option,
            csvPath,
            false,
            {csvPath + QStringLiteral(".part"), events, events + QStringLiteral(".part"), meta,
             meta + QStringLiteral(".part")}};
}

namespace {

/// The first problem, else empty.
QString outputFilesProblem(const QList<OutputFile> &files)
{
    QList<QPair<QString, QString>> seen; // identity, "OPTION PATH"
    for (const OutputFile &f : files) {
        if (f.path.isEmpty())
            continue;
        const QString what = f.option + QLatin1Char(' ') + elided(f.path);
        if (f.path == QLatin1String("-")) {
            if (!f.stdoutAllowed)
                return what +
                       QStringLiteral(": standard output is not available for this output; give a "
                                      "file name");
            continue;
        }
        QStringList paths{f.path};
        if (!f.path.endsWith(QLatin1Char('/')))
            paths << f.alsoWrites;
        for (const QString &p : paths) {
            if (p.endsWith(QLatin1String(".part")) && p != f.path)
                continue; // a leftover .part is the recorder's to report (kept, never touched)
            const std::string problem = outputFileProblem(argumentBytes(p).toStdString());
            if (!problem.empty())
                return f.option + QStringLiteral(": ") +
                       elided(QString::fromStdString(problem), 400);
        }
        if (f.path.endsWith(QLatin1Char('/')))
            return what + QStringLiteral(": names a folder; give a file name");
        if (const QString problem = folderProblem(f.path); !problem.isEmpty())
            return f.option + QStringLiteral(": ") + problem;
        for (const QString &p : paths) {
            const QString id = identity(p);
            for (const auto &[otherId, other] : seen)
                if (otherId == id)
                    return what + QStringLiteral(" and ") + other +
                           QStringLiteral(" are the same file (") + elided(p) +
                           QStringLiteral("): give each output its own file");
            seen.append({id, what});
        }
    }
    return {};
}

} // namespace

void checkOutputFiles(const QList<OutputFile> &files)
{
    if (const QString problem = outputFilesProblem(files); !problem.isEmpty())
        throw ConfigError{problem};
}

bool writeOutputFile(const QString &path, const QByteArray &data, QString *error)
{
    if (path == QLatin1String("-")) {
        QTextStream &s = out();
        s << data;
        s.flush();
        if (s.status() != QTextStream::Ok) {
            if (error)
                *error = QStringLiteral("standard output: the write failed");
            s.resetStatus();
            return false;
        }
        return true;
    }
    // Checked again here: every writer goes through this function, whether or not its
    // command checked its outputs before it ran.
    const QByteArray name = argumentBytes(path); // the user's bytes (app/file_names.h)
    if (const std::string problem = outputFileProblem(name.toStdString()); !problem.empty()) {
        if (error)
            *error = argumentString(QByteArray::fromStdString(problem));
        return false;
    }
    // A temporary file beside it, renamed over it once complete: a failed write (a full
    // disk) leaves the old file as it was. The mode is the old file's, else 0666 & ~umask.
    QByteArray temp = name + ".XXXXXX";
    const int fd = ::mkstemp(temp.data());
    const auto failed = [&](const QString &why) {
        if (error)
            *error = printableName(path) + QStringLiteral(": ") + why;
        return false;
    };
    if (fd < 0)
        return failed(QString::fromLocal8Bit(std::strerror(errno)));
    struct stat old
    {
    };
    mode_t mode = 0;
    if (::stat(name.constData(), &old) == 0) {
        mode = old.st_mode & 07777;
    } else {
        const mode_t mask = ::umask(0);
        ::umask(mask);
        mode = 0666 & ~mask;
    }
    ::fchmod(fd, mode);
    qsizetype done = 0;
    while (done < data.size()) {
        const ssize_t n =
            ::write(fd, data.constData() + done, static_cast<size_t>(data.size() - done));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            const int e = errno;
            ::close(fd);
            ::unlink(temp.constData());
            return failed(QString::fromLocal8Bit(std::strerror(n < 0 ? e : ENOSPC)));
        }
        done += n;
    }
    if (::close(fd) != 0) {
        const int e = errno;
        ::unlink(temp.constData());
        return failed(QString::fromLocal8Bit(std::strerror(e)));
    }
    if (::rename(temp.constData(), name.constData()) != 0) {
        const int e = errno;
        ::unlink(temp.constData());
        return failed(QString::fromLocal8Bit(std::strerror(e)));
    }
    return true;
}

QString elided(const QString &value, int max)
{
    if (value.size() <= max)
        return value;
    return value.left(max) + QStringLiteral("… (%1 more characters)").arg(value.size() - max);
}

} // namespace riasmc::app
