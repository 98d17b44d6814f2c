#include "app/file_names.h"

namespace riasmc::app {

namespace {

/// The length of the valid UTF-8 sequence at p (end: the end of the text), else 0.
int utf8Length(const unsigned char *p, const unsigned char *end)
{
    const unsigned char c = p[0];
    int n = 0;
    char32_t cp = 0;
    if (c < 0x80)
        return 1;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
        cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        cp = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        cp = c & 0x07;
    } else {
        return 0;
    }
    if (end - p < n)
        return 0;
    for (int i = 1; i < n; ++i) {
        if ((p[i] & 0xC0) != 0x80)
            return 0;
        cp = (cp << 6) | (p[i] & 0x3F);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
        (cp >= 0xD800 && cp <= 0xDFFF))
        return 0; // overlong, out of range, or a surrogate
    return n;
}

} // namespace

QString argumentString(const QByteArray &bytes)
{
    QString text;
    text.reserve(bytes.size());
    const auto *p = reinterpret_cast<const unsigned char *>(bytes.constData());
    const unsigned char *end = p + bytes.size();
    while (p < end) {
        const int n = utf8Length(p, end);
        if (n == 0) {
            text += QChar(static_cast<char16_t>(0xDC00 + *p));
            ++p;
        } else {
            text += QString::fromUtf8(reinterpret_cast<const char *>(p), n);
            p += n;
        }
    }
    return text;
}

QByteArray argumentBytes(const QString &text)
{
    QByteArray bytes;
    bytes.reserve(text.size());
    qsizetype start = 0;
    for (qsizetype i = 0; i <= text.size(); ++i) {
        const bool escaped = i < text.size() && text[i].unicode() >= 0xDC80 &&
                             text[i].unicode() <= 0xDCFF &&
                             (i == 0 || !text[i - 1].isHighSurrogate());
        if (i == text.size() || escaped) {
            bytes += text.mid(start, i - start).toUtf8();
            if (escaped)
                bytes += static_cast<char>(text[i].unicode() - 0xDC00);
            start = i + 1;
        }
    }
    return bytes;
}

QString printableName(const QString &text)
{
    QString out;
    for (qsizetype i = 0; i < text.size(); ++i) {
        const char16_t c = text[i].unicode();
        if (c >= 0xDC80 && c <= 0xDCFF && (i == 0 || !text[i - 1].isHighSurrogate()))
            out += QStringLiteral("\\x%1").arg(c - 0xDC00, 2, 16, QLatin1Char('0'));
        else if (c < 0x20 || c == 0x7F || (c >= 0x80 && c < 0xA0) || c == 0x2028 || c == 0x2029 ||
                 (c >= 0x202A && c <= 0x202E) || (c >= 0x2066 && c <= 0x2069))
            out += QStringLiteral("\\u%1").arg(c, 4, 16, QLatin1Char('0'));
        else
            out += text[i];
    }
    return out;
}

} // namespace riasmc::app
