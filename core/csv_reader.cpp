#include "core/csv_reader.h"

#include "core/cli_args.h"

#include <cctype>
#include <sys/stat.h>

namespace riasmc {

bool CsvReader::open(const std::string &path, std::string *error)
{
    auto fail = [&](const std::string &why) {
        if (error)
            *error = path + ": " + why;
        return false;
    };
    struct stat st
    {
    };
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        return fail("is a directory, not a CSV file");
    // A FIFO with no writer would block the open forever, a device never ends.
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        return fail("is not a regular file (a device, a FIFO or a socket); give a file");
    m_in.open(path, std::ios::binary);
    m_line = 0;
    if (!m_in)
        return fail("cannot open the file");
    return true;
}

CsvReader::Next CsvReader::next(std::vector<std::string> &fields)
{
    std::streambuf *sb = m_in.rdbuf();
    for (;;) {
        // One line, up to '\n' or the end, keeping at most kMaxLineBytes.
        m_buffer.clear();
        bool any = false, newline = false;
        for (;;) {
            const int c = sb->sbumpc();
            if (c == std::char_traits<char>::eof())
                break;
            any = true;
            if (c == '\n') {
                newline = true;
                break;
            }
            if (m_buffer.size() >= kMaxLineBytes) {
                ++m_line;
                return Next::TooLong;
            }
            m_buffer += static_cast<char>(c);
        }
        if (!any)
            return Next::End;
        ++m_line;
        const std::string t = trimmedField(m_buffer);
        if (t.empty() || t[0] == '#') {
            if (!newline)
                return Next::End;
            continue;
        }
        fields = splitCsvLine(m_buffer);
        return Next::Record;
    }
}

std::vector<std::string> splitCsvLine(const std::string &line)
{
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                fields.back() += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                fields.back() += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            fields.emplace_back();
        } else if (c != '\r') {
            fields.back() += c;
        }
    }
    return fields;
}

std::string trimmedField(const std::string &field)
{
    std::size_t b = 0, e = field.size();
    while (b < e && std::isspace(static_cast<unsigned char>(field[b])))
        ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(field[e - 1])))
        --e;
    return field.substr(b, e - b);
}

std::optional<double> csvNumber(const std::string &field)
{
    return cli::parseNumber(trimmedField(field));
}

} // namespace riasmc
