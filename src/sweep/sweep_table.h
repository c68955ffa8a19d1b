// The results table of a sweep: CSV, one row per run, written as rows arrive (each row one
// write, flushed), sorted by run once every run is in.
#pragma once
#include <cstdio>
#include <set>
#include <string>
#include <vector>

namespace sinew::sweep {

// Cells joined by commas, quoted where needed (RFC 4180), ending in '\n'; a line break inside
// a cell becomes a space, so that a row is one line.
std::string csv_line(const std::vector<std::string> &cells);
// The cells of one line (without its '\n').
std::vector<std::string> csv_cells(const std::string &line);

// For --resume: the runs an existing table already holds (any status). A last line without its
// '\n' (a write cut short) is cut off the file. Throws sinew::Error when the table's header is
// not `header` (another spec wrote it) or a row is malformed. A missing file holds no runs.
std::set<long> completed_runs(const std::string &path, const std::vector<std::string> &header);

// Rewrites the table with its rows in run order (through a temporary file and a rename).
void sort_table(const std::string &path);

// Appends rows to the table; not thread-safe (the caller serialises).
class TableWriter {
  public:
    // append: keep the existing rows (resume); else start with the header.
    TableWriter(const std::string &path, const std::vector<std::string> &header, bool append);
    ~TableWriter();
    TableWriter(const TableWriter &) = delete;
    TableWriter &operator=(const TableWriter &) = delete;
    void write(const std::string &line);  // one csv_line
    void close();

  private:
    std::string path_;
    std::FILE *file_ = nullptr;
};

}  // namespace sinew::sweep
