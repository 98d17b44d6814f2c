#include "app/json_reader.h"

#include "app/config_error.h"
#include "app/file_names.h"

#include <QFile>
#include <QJsonArray>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace riasmc::app {

QString textPosition(const QByteArray &text, qsizetype offset)
{
    offset = std::min<qsizetype>(std::max<qsizetype>(offset, 0), text.size());
    const QByteArray before = text.left(offset);
    const qsizetype lineStart = before.lastIndexOf('\n') + 1;
    // The column counts characters, not bytes (a UTF-8 sequence is one column).
    const qsizetype column = QString::fromUtf8(before.mid(lineStart)).size() + 1;
    return QStringLiteral("line %1, column %2").arg(before.count('\n') + 1).arg(column);
}

namespace {

/// Scans a document Qt has accepted for a key given twice in one object. Returns "" or the
/// message. Only the structure matters: strings are skipped (their escapes decoded for keys),
/// numbers and literals are passed over.
class DuplicateScan
{
public:
    explicit DuplicateScan(const QByteArray &text) : m_text(text) {}

    QString run()
    {
        struct Frame
        {
            bool object = false;
            bool expectKey = false;
            std::vector<std::pair<QString, qsizetype>> keys;
        };
        std::vector<Frame> stack;
        for (qsizetype i = 0; i < m_text.size(); ++i) {
            const char c = m_text[i];
            if (c == '{' || c == '[') {
                stack.push_back({c == '{', c == '{', {}});
            } else if (c == '}' || c == ']') {
                if (!stack.empty())
                    stack.pop_back();
            } else if (c == ',') {
                if (!stack.empty() && stack.back().object)
                    stack.back().expectKey = true;
            } else if (c == '"') {
                const qsizetype start = i;
                const QString s = readString(&i);
                if (!stack.empty() && stack.back().object && stack.back().expectKey) {
                    stack.back().expectKey = false;
                    for (const auto &[key, at] : stack.back().keys)
                        if (key == s)
                            return QStringLiteral("duplicate key '%1' at %2 (first at %3): "
                                                  "give each key once")
                                .arg(printableName(s), textPosition(m_text, start),
                                     textPosition(m_text, at));
                    stack.back().keys.emplace_back(s, start);
                }
            }
        }
        return {};
    }

private:
    /// The string starting at *i (a '"'); *i ends on its closing quote.
    QString readString(qsizetype *i)
    {
        QByteArray raw;
        qsizetype j = *i + 1;
        for (; j < m_text.size() && m_text[j] != '"'; ++j) {
            if (m_text[j] == '\\' && j + 1 < m_text.size())
                raw += m_text[j++];
            raw += m_text[j];
        }
        *i = j;
        if (!raw.contains('\\'))
            return QString::fromUtf8(raw);
        // Escapes: let Qt decode the string it has already accepted.
        const QJsonDocument d = QJsonDocument::fromJson("[\"" + raw + "\"]");
        return d.array().at(0).toString();
    }

    const QByteArray &m_text;
};

} // namespace

QJsonDocument parseJson(const QByteArray &text, QString *error)
{
    QJsonParseError pe{};
    QJsonDocument doc = QJsonDocument::fromJson(text, &pe);
    if (pe.error != QJsonParseError::NoError) {
        if (error)
            *error = QStringLiteral("malformed JSON at ") + textPosition(text, pe.offset) +
                     QStringLiteral(": ") + pe.errorString();
        return {};
    }
    if (const QString dup = DuplicateScan(text).run(); !dup.isEmpty()) {
        if (error)
            *error = dup;
        return {};
    }
    return doc;
}

QByteArray readInputFile(const QString &path, const QString &what, qint64 maxBytes)
{
    const auto refuse = [&](const QString &why) {
        throw ConfigError{what + QStringLiteral(": ") + why};
    };
    if (path.startsWith(QLatin1String(":/"))) { // a built-in resource
        QFile f(path);
        if (!f.open(QIODevice::ReadOnly))
            refuse(QStringLiteral("cannot open ") + path + QStringLiteral(": ") + f.errorString());
        return f.readAll();
    }
    const QByteArray name = argumentBytes(path);
    // O_NONBLOCK: a FIFO with no writer opens at once (and is refused below).
    const int fd = ::open(name.constData(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        refuse(QStringLiteral("cannot open ") + printableName(path) + QStringLiteral(": ") +
               QString::fromLocal8Bit(std::strerror(errno)));
    struct Closer
    {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st
    {
    };
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        refuse(printableName(path) +
               QStringLiteral(" is not a regular file (a device, a FIFO, a socket or a folder); "
                              "give a file"));
    if (st.st_size > maxBytes)
        refuse(printableName(path) +
               QStringLiteral(" is %1 bytes, larger than the limit of %2 bytes for this input")
                   .arg(st.st_size)
                   .arg(maxBytes));
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    QByteArray data;
    char buf[65536];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            refuse(printableName(path) + QStringLiteral(": ") +
                   QString::fromLocal8Bit(std::strerror(errno)));
        if (n == 0)
            break;
        if (data.size() + n > maxBytes) // grew while read
            refuse(printableName(path) +
                   QStringLiteral(" is larger than the limit of %1 bytes for this input")
                       .arg(maxBytes));
        data.append(buf, n);
    }
    return data;
}

QJsonObject readJsonObjectFile(const QString &path, const QString &what, qint64 maxBytes)
{
    const QByteArray bytes = readInputFile(path, what, maxBytes);
    QString error;
    const QJsonDocument doc = parseJson(bytes, &error);
    if (doc.isNull())
        throw ConfigError{what + QStringLiteral(": ") + error};
    if (!doc.isObject())
        throw ConfigError{what + QStringLiteral(": the top level must be a JSON object")};
    return doc.object();
}

} // namespace riasmc::app
