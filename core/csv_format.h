#pragma once
// The run CSV (docs/csv-format.md, "Columns"): one row per step k,
//
//   k, t, y_ref, y, u, e, lambda, sigma_hat, zeta_hat, chi, s, b1..b<nb>, a1..a<na>,
//   p0..p<np-1>, q0..q<nq-1>, R, flags, <plant/device columns>, <timing columns>
//
// Numbers are written in the shortest form that reads back to the same double
// (std::to_chars); NaN as "nan". flags is a '|'-separated list of flag names (empty when
// nothing happened). The column names are the first line; the run's metadata (units,
// parameters, device) goes to a sidecar NAME.meta.json (recorder.h). With the older layout
// (--csv-comments) '#' metadata lines come before the column names: readers skip them.
//
// Threading: CsvRowWriter::write() does not allocate.

#include "core/sample.h"

#include <cstdint>
#include <string>
#include <vector>

namespace riasmc {

struct CsvLayout
{
    int nb = 0, na = 0, np = 0, nq = 0;
    std::vector<std::string> extraNames; ///< plant / device columns
    bool timing = false;                 ///< append wake_latency_us, compute_us
};

/// Layout from a first sample (its nb, na, np, nq, nExtra) and the extra names.
CsvLayout layoutFor(const Sample &first, std::vector<std::string> extraNames, bool timing);

/// The column names, in file order.
std::vector<std::string> csvColumnNames(const CsvLayout &layout);
/// The header line: csvColumnNames joined by ',' with a trailing '\n'.
std::string csvHeader(const CsvLayout &layout);
/// The number of every column of csvColumnNames, in the same order (flags as its bit mask);
/// out must hold csvColumnNames(layout).size() values.
void csvRowValues(const Sample &sample, const CsvLayout &layout, double *out);
/// Writes rows (the recorder's), into a caller's buffer without touching the heap. It keeps the
/// text of each column's last value, and a value bit-for-bit equal to the previous row's (the
/// estimates and weights, held between adaptation steps) or to the number before it in the row is
/// copied instead of formatted again; integral values (k, t in samples, a piecewise-constant y*)
/// take a short path.
class CsvRowWriter
{
public:
    explicit CsvRowWriter(const CsvLayout &layout);
    /// The longest a row can be, '\n' included.
    std::size_t maxRowLength() const { return m_maxRow; }
    /// Writes one row (with '\n') at out, which must have maxRowLength() bytes; returns the
    /// end of what was written.
    char *write(char *out, const Sample &sample);

private:
    struct Column
    {
        std::uint64_t bits = 0;
        bool valid = false;
        unsigned char length = 0;
        char text[48] = {}; ///< room for shortestNumber()'s fixed-size moves
    };
    /// ",text" of v at p; alt: an earlier column of the row whose text v may share.
    char *number(char *p, Column &column, double v, const Column *alt = nullptr);
    static constexpr std::size_t kNumberRoom = 33; ///< ',' and 32 bytes per number in a row
    static constexpr std::size_t kNumberCopy = 32; ///< bytes copied per number (text <= 24)
    CsvLayout m_layout;
    std::size_t m_maxRow = 0;
    std::vector<Column> m_columns;
    const Column *m_previous = nullptr; ///< the row's last number (a neighbour's equal value)
};
/// "weights_held|clamped"
std::string flagsText(std::uint32_t flags);
/// Inverse of flagsText (unknown names ignored).
std::uint32_t parseFlags(const std::string &text);
/// One text field as every CSV the tool writes it (the run, its event log, tune's
/// evaluations, identify's u, y): in double quotes when it holds ',', '"', a line break or
/// leading/trailing blanks, a quote doubled and a line break written as a space; otherwise
/// as it is. splitCsvLine() (core/csv_reader.h) reads it back.
std::string csvField(const std::string &text);
/// Fields joined with ',', each through csvField().
std::string csvLine(const std::vector<std::string> &fields);
/// Appends the shortest round-trip form of v.
void appendNumber(std::string &out, double v);

} // namespace riasmc
