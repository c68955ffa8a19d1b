// OpenSim Storage files (.sto, .mot): a header, "endheader", a label line starting with "time",
// then one row of numbers per time.
//
// Reading accepts what OpenSim's own Storage reader accepts:
//   - version 0 headers (name, nRows=, nColumns=) and version 1 (adds version=1, inDegrees=),
//     SIMM keys (datarows, datacolumns, name, range, "# ..."), CRLF line ends, trailing tabs;
//   - columns separated by tabs or any whitespace;
//   - a version-0 file named *.mot is in degrees (SIMM motion files), as OpenSim assumes;
//     "Angles are in degrees." in a version-0 header also means degrees.
//   - every data line is read, whatever nRows says (a file cut short by a crash still reads);
//     the declared count is kept in declared_rows.
// Errors (sinew::Error) name the file, the line and the problem: empty file, no endheader, no
// label line, a label count that disagrees with nColumns, a row with the wrong number of
// values, a cell that is not a number.
//
// Writing produces OpenSim 4's layout byte for byte: the name, version=1, nRows=, nColumns=,
// inDegrees=yes|no, the comment lines, endheader, the labels joined by tabs, then each row's
// values joined by tabs, each value printed as printf("%*.*f", precision + 8, precision, x)
// (OpenSim's IO format: 8 characters of pad plus `precision` decimals; output_precision of the
// tools, 8 by default). A precision of kRoundTripPrecision prints the shortest text that reads
// back to the same double instead (not OpenSim's look, but exact).
#pragma once
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace sinew {

// Precision value meaning "shortest exact form" rather than a fixed number of decimals.
constexpr int kRoundTripPrecision = -1;
// OpenSim's default output precision (AbstractTool output_precision, IO precision).
constexpr int kOpenSimDefaultPrecision = 8;

struct Storage {
    std::string name;
    bool in_degrees = false;
    int version = 1;                        // as read; files are always written as version 1
    std::vector<std::string> labels;        // labels[0] == "time"
    std::vector<std::vector<double>> rows;  // rows[i][0] is the time; each row has labels.size()
    // Header lines between the keys and endheader, verbatim (descriptions, SIMM header lines,
    // blank lines), so a file reads and writes back unchanged.
    std::vector<std::string> comments;
    int declared_rows = -1;  // nRows/datarows from the header; -1 if absent

    // Index of the column with this exact label, or -1.
    int column(const std::string &label) const;
    int num_rows() const { return static_cast<int>(rows.size()); }
    int num_columns() const { return static_cast<int>(labels.size()); }
    double time(int row) const { return rows[static_cast<std::size_t>(row)][0]; }
};

Storage read_storage(const std::string &path);
// Parses text as if read from a file called `path` (used in messages and for the .mot rule).
Storage parse_storage(const std::string &text, const std::string &path);

// Writes s (OpenSim 4 layout, see above) to path + ".partial", then renames it to path, so an
// earlier file is replaced only by a complete one. Throws sinew::Error if the file cannot be
// written or a row has the wrong length.
void write_storage(const std::string &path, const Storage &s,
                   int precision = kOpenSimDefaultPrecision);
std::string format_storage(const Storage &s, int precision = kOpenSimDefaultPrecision);

// Creates the folder results go to, with its parents, if it is missing. Throws sinew::Error
// naming the folder and `what` set it (an option or a setup property) when it cannot.
void create_results_folder(const std::string &path, const std::string &what);

// Replaces s.comments with the SIMM motion header OpenSim writes into *_states_degrees.mot
// (blank line, "# SIMM Motion File Header:", name, datacolumns, datarows, otherdata 1,
// range t0 t1) and sets in_degrees; call it after filling the rows.
void set_simm_header(Storage &s);

// Linear interpolation of column `column` at time t. Times must be non-decreasing; at a repeated
// time the later row wins. Outside [first, last] time the end value is held (no extrapolation).
// NaN for an empty storage. Does not allocate.
double interpolate(const Storage &s, int column, double t);

// True if every row's time is >= the previous row's.
bool times_nondecreasing(const Storage &s);

// OpenSim stores rotational coordinates, their speeds and accelerations in degrees when
// inDegrees=yes; translations, muscle states and everything else stay in SI units. Without a
// model, which columns are rotational has to be guessed from the labels: this default guess
// takes a column to be rotational if its canonical name (see compare.h) has no '.', is not
// "time", and its coordinate name does not end in _tx, _ty or _tz (OpenSim's naming of
// translational coordinates). Pass your own predicate when you know the model.
bool looks_rotational(const std::string &label);
using ColumnPredicate = std::function<bool(const std::string &label)>;

// If s.in_degrees, multiplies the rotational columns by pi/180 and clears in_degrees. Returns the
// number of columns converted (0 if the file was already in radians).
int convert_to_radians(Storage &s, const ColumnPredicate &is_rotational = looks_rotational);
// The reverse: if !s.in_degrees, rotational columns times 180/pi, and sets in_degrees.
int convert_to_degrees(Storage &s, const ColumnPredicate &is_rotational = looks_rotational);

// Streams rows to a file as they are produced, so a long run that fails midway leaves a
// readable file with every row written so far.
//
// Design: the header is written at open with the nRows value padded by trailing spaces to a
// fixed width ("nRows=0" followed by spaces; OpenSim and read_storage both trim them). Every
// flush (every `flush_every` rows, and at close) writes the rows and then patches nRows in place,
// so the count on disk never exceeds the rows on disk. close() (or the destructor) then
// rewrites the header without the padding, which makes the finished file byte-identical to
// write_storage's; a file left by a crash keeps the padded header and still reads, in OpenSim
// too. Rows are formatted into a preallocated buffer: write_row does not allocate.
class StorageWriter {
  public:
    StorageWriter(const std::string &path, const std::string &name,
                  const std::vector<std::string> &labels, bool in_degrees = false,
                  int precision = kOpenSimDefaultPrecision, int flush_every = 1,
                  const std::vector<std::string> &comments = {});
    ~StorageWriter();
    StorageWriter(const StorageWriter &) = delete;
    StorageWriter &operator=(const StorageWriter &) = delete;

    // values has labels.size() entries, values[0] the time.
    void write_row(const double *values);
    void write_row(const std::vector<double> &values) { write_row(values.data()); }
    void flush();
    // Finishes the file (exact OpenSim header). Safe to call twice; the destructor calls it and
    // swallows errors, so call it yourself to see them.
    void close();

    int rows_written() const { return rows_; }
    const std::string &path() const { return path_; }

  private:
    void patch_row_count();
    std::string path_;
    std::string name_;
    std::vector<std::string> labels_;
    std::vector<std::string> comments_;
    bool in_degrees_;
    int precision_;
    int flush_every_;
    std::FILE *file_ = nullptr;
    long rows_field_offset_ = 0;  // where the nRows digits start
    int rows_ = 0;
    int unflushed_ = 0;
    std::vector<char> line_;  // one formatted row
};

}  // namespace sinew
