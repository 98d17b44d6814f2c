#pragma once
// The one CSV reader (the run CSV of core/csv_format.h, and any file of samples a user gives
// identify): record by record, with
//   - lines of at most kMaxLineBytes (a longer line is refused, so a reader's memory is
//     bounded: /dev/zero is refused at once);
//   - empty lines and lines starting with '#' (the --csv-comments metadata) skipped;
//   - fields split at ',', double quotes protecting commas ("" is a literal quote), '\r'
//     dropped (CRLF files);
//   - line numbers (1-based, every physical line counted) for messages.
// Numbers in the C locale's form whatever the process locale (csvNumber()).
//
// Threading: one reader per thread; not real-time safe (allocates).

#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace riasmc {

class CsvReader
{
public:
    static constexpr std::size_t kMaxLineBytes = std::size_t(1) << 20;

    enum class Next
    {
        Record, ///< fields holds the next record
        End,    ///< no more records
        TooLong ///< the line at lineNumber() is longer than kMaxLineBytes
    };

    /// Opens the file; false with *error ("PATH: is a directory, not a CSV file", "PATH: is
    /// not a regular file ...", "PATH: cannot open the file") when it cannot be read.
    bool open(const std::string &path, std::string *error);
    /// The next record (the header is the first one).
    Next next(std::vector<std::string> &fields);
    /// The physical line of the last record (or of the end).
    long lineNumber() const { return m_line; }

private:
    std::ifstream m_in;
    std::string m_buffer;
    long m_line = 0;
};

/// Splits one line into fields (quotes as above).
std::vector<std::string> splitCsvLine(const std::string &line);
/// A field without its leading and trailing white space.
std::string trimmedField(const std::string &field);
/// The number a field holds ("2.5", " 1e-3 ", "nan", "inf"), in the C locale's form; nullopt
/// unless the trimmed field is one number.
std::optional<double> csvNumber(const std::string &field);

} // namespace riasmc
