#include "io/storage.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/io_text.h"
#include "io/state_names.h"
#include "model/constants.h"
#include "model/error.h"

namespace sinew {

namespace {

using iotext::trim;

constexpr int kMaxPrecision = 40;
constexpr int kRowsFieldWidth = 10;  // digits reserved for nRows by StorageWriter
// Longest formatted value: sign, 309 integer digits, point, kMaxPrecision decimals, padding.
constexpr std::size_t kMaxValueChars = 1 + 309 + 1 + kMaxPrecision + 8 + kMaxPrecision + 8;

int value_width(int precision) {
    return precision < 0 ? 24 : precision + 8;
}

void check_precision(const std::string &path, int precision) {
    if (precision != kRoundTripPrecision && (precision < 0 || precision > kMaxPrecision)) {
        throw Error(path + ": output precision must be between 0 and " +
                    std::to_string(kMaxPrecision) + " (or kRoundTripPrecision), got " +
                    std::to_string(precision));
    }
}

// Splits text into lines (LF, CRLF or lone CR ends), numbering from 1.
class LineCursor {
  public:
    explicit LineCursor(const std::string &text) : text_(text) {}
    bool next(std::string_view &line) {
        if (pos_ >= text_.size()) return false;
        std::size_t end = text_.find_first_of("\r\n", pos_);
        if (end == std::string::npos) end = text_.size();
        line = std::string_view(text_).substr(pos_, end - pos_);
        pos_ = end;
        if (pos_ < text_.size() && text_[pos_] == '\r') ++pos_;
        if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
        ++number_;
        return true;
    }
    int number() const { return number_; }

  private:
    const std::string &text_;
    std::size_t pos_ = 0;
    int number_ = 0;
};

std::string where(const std::string &path, int line) {
    return path + ":" + std::to_string(line) + ": ";
}

bool ends_with_ci(const std::string &s, const std::string &suffix) {
    if (s.size() < suffix.size()) return false;
    return iotext::lower(s.substr(s.size() - suffix.size())) == suffix;
}

std::string in_quotes(std::string_view s) {
    constexpr std::size_t kMax = 40;
    std::string r = "'";
    r += s.size() > kMax ? std::string(s.substr(0, kMax)) + "..." : std::string(s);
    r += "'";
    return r;
}

std::vector<std::string> split_labels(std::string_view line) {
    std::vector<std::string> labels;
    if (line.find('\t') != std::string_view::npos) {
        std::size_t start = 0;
        while (true) {
            std::size_t tab = line.find('\t', start);
            std::string_view field = line.substr(
                start, tab == std::string_view::npos ? line.size() - start : tab - start);
            labels.emplace_back(trim(field));
            if (tab == std::string_view::npos) break;
            start = tab + 1;
        }
        while (!labels.empty() && labels.back().empty()) labels.pop_back();
        // Leading empty fields (a line starting with a tab) are dropped too.
        auto first = std::find_if(labels.begin(), labels.end(),
                                  [](const std::string &l) { return !l.empty(); });
        labels.erase(labels.begin(), first);
    } else {
        std::size_t pos = 0;
        while (pos < line.size()) {
            std::size_t b = line.find_first_not_of(" \r\n", pos);
            if (b == std::string_view::npos) break;
            std::size_t e = line.find_first_of(" \r\n", b);
            if (e == std::string_view::npos) e = line.size();
            labels.emplace_back(line.substr(b, e - b));
            pos = e;
        }
    }
    return labels;
}

void append_header(std::string &out, const std::string &name, int rows, int columns,
                   bool in_degrees, const std::vector<std::string> &comments) {
    out += name;
    out += "\nversion=1\nnRows=";
    out += std::to_string(rows);
    out += "\nnColumns=";
    out += std::to_string(columns);
    out += in_degrees ? "\ninDegrees=yes\n" : "\ninDegrees=no\n";
    for (const std::string &c : comments) {
        out += c;
        out += '\n';
    }
    out += "endheader\n";
}

void append_labels(std::string &out, const std::vector<std::string> &labels) {
    for (std::size_t i = 0; i < labels.size(); ++i) {
        if (i) out += '\t';
        out += labels[i];
    }
    out += '\n';
}

// Formats one row into buf (tab-separated, newline-terminated); returns its length.
std::size_t format_row(char *buf, std::size_t size, const double *values, std::size_t n,
                       int precision) {
    std::size_t len = 0;
    int width = value_width(precision);
    for (std::size_t i = 0; i < n; ++i) {
        if (i) buf[len++] = '\t';
        len += static_cast<std::size_t>(
            iotext::format_double(buf + len, size - len, values[i], width, precision));
    }
    buf[len++] = '\n';
    return len;
}

}  // namespace

int Storage::column(const std::string &label) const {
    for (std::size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] == label) return static_cast<int>(i);
    }
    return -1;
}

Storage read_storage(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open storage file: " + std::strerror(errno));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw Error(path + ": error while reading the file");
    return parse_storage(buffer.str(), path);
}

namespace {

// The header's state while it is read.
struct HeaderState {
    bool seen_name = false;
    int declared_columns = -1;
};

// A header line other than endheader, version, nRows, nColumns and inDegrees: kept verbatim
// (some SIMM keys also carry information); the first such line names the storage.
void read_other_header_line(std::string_view line, std::string_view t, std::string_view key,
                            std::string_view rest, Storage &s, HeaderState &h) {
    if (!h.seen_name && key != "name" && key != "datarows" && key != "datacolumns") {
        s.name = std::string(t);
        h.seen_name = true;
        return;
    }
    h.seen_name = true;
    s.comments.emplace_back(line);
    int count = 0;
    if (key == "name") {
        s.name = std::string(rest);
    } else if (key == "datarows" && iotext::parse_int(rest, count)) {
        if (s.declared_rows < 0) s.declared_rows = count;
    } else if (key == "datacolumns" && iotext::parse_int(rest, count)) {
        if (h.declared_columns < 0) h.declared_columns = count;
    } else if (key == "Angles" && s.version == 0) {
        if (t == "Angles are in degrees.") s.in_degrees = true;
        if (t == "Angles are in radians.") s.in_degrees = false;
    }
}

// One header key with its value (`rest`); false for endheader.
bool read_header_key(std::string_view line, std::string_view t, const std::string &path, int n,
                     Storage &s, HeaderState &h) {
    std::size_t delim = t.find_first_of(" \t=");
    std::string_view key = t.substr(0, delim);
    std::size_t rest_at = delim == std::string_view::npos ? std::string_view::npos
                                                          : t.find_first_not_of(" \t=", delim);
    std::string_view rest =
        rest_at == std::string_view::npos ? std::string_view() : t.substr(rest_at);
    if (key == "endheader") return false;
    if (key == "version") {
        if (!iotext::parse_int(rest, s.version) || s.version < 0) {
            throw Error(where(path, n) + "version must be a whole number, got " + in_quotes(rest));
        }
    } else if (key == "nRows" || key == "nr") {
        if (!iotext::parse_int(rest, s.declared_rows) || s.declared_rows < 0) {
            throw Error(where(path, n) + std::string(key) + " must be a whole number >= 0, got " +
                        in_quotes(rest));
        }
    } else if (key == "nColumns" || key == "nc") {
        if (!iotext::parse_int(rest, h.declared_columns) || h.declared_columns < 1) {
            throw Error(where(path, n) + std::string(key) + " must be a whole number >= 1, got " +
                        in_quotes(rest));
        }
    } else if (key == "inDegrees") {
        std::string v = iotext::lower(rest);
        if (v == "yes" || v == "y" || v == "true") {
            s.in_degrees = true;
        } else if (v == "no" || v == "n" || v == "false") {
            s.in_degrees = false;
        } else {
            throw Error(where(path, n) + "inDegrees must be yes or no, got " + in_quotes(rest));
        }
    } else {
        read_other_header_line(line, t, key, rest, s, h);
        return true;
    }
    h.seen_name = true;
    return true;
}

// The header, up to and including its endheader line; returns nColumns (-1: not given).
int read_storage_header(LineCursor &cursor, const std::string &path, Storage &s) {
    HeaderState h;
    std::string_view line;
    bool seen_end = false;
    while (cursor.next(line)) {
        std::string_view t = trim(line);
        if (t.empty()) {
            if (h.seen_name) s.comments.emplace_back(line);
            continue;
        }
        if (!read_header_key(line, t, path, cursor.number(), s, h)) {
            seen_end = true;
            break;
        }
    }
    if (!seen_end) {
        throw Error(where(path, cursor.number()) +
                    "no 'endheader' line: a storage header must end with one");
    }
    // SIMM motion files (version 0, .mot) are in degrees, as OpenSim assumes.
    if (s.version < 1 && ends_with_ci(path, ".mot")) s.in_degrees = true;
    return h.declared_columns;
}

// The column label line after endheader, checked against the header's nColumns.
void read_storage_labels(LineCursor &cursor, const std::string &path, int declared_columns,
                         Storage &s) {
    std::string_view line;
    bool have_labels = false;
    while (cursor.next(line)) {
        if (trim(line).empty()) continue;
        s.labels = split_labels(line);
        have_labels = true;
        break;
    }
    const int label_line = cursor.number();
    if (!have_labels) {
        throw Error(where(path, label_line) +
                    "no column label line after endheader (expected 'time' and the column "
                    "names)");
    }
    for (std::size_t i = 0; i < s.labels.size(); ++i) {
        if (s.labels[i].empty()) {
            throw Error(where(path, label_line) + "column " + std::to_string(i + 1) +
                        " has an empty label");
        }
    }
    if (iotext::lower(s.labels[0]) != "time") {
        throw Error(where(path, label_line) + "the first column label must be 'time', got " +
                    in_quotes(s.labels[0]));
    }
    if (declared_columns > 0 && declared_columns != static_cast<int>(s.labels.size())) {
        throw Error(where(path, label_line) +
                    "the header says nColumns=" + std::to_string(declared_columns) +
                    " but the label line has " + std::to_string(s.labels.size()) + " labels");
    }
}

// The values of one row line into `row`; returns how many the line has (0: a blank line).
std::size_t read_storage_row(std::string_view line, const LineCursor &cursor,
                             const std::string &path, const Storage &s, std::vector<double> &row) {
    const std::size_t ncol = s.labels.size();
    std::size_t count = 0;
    std::size_t pos = 0;
    while (pos < line.size()) {
        std::size_t b = line.find_first_not_of(" \t", pos);
        if (b == std::string_view::npos) break;
        std::size_t e = line.find_first_of(" \t", b);
        if (e == std::string_view::npos) e = line.size();
        std::string_view token = line.substr(b, e - b);
        if (count < ncol) {
            if (!iotext::parse_double(token, row[count])) {
                throw Error(where(path, cursor.number()) + "column " + std::to_string(count + 1) +
                            " (" + s.labels[count] + "): " + in_quotes(token) + " is not a number");
            }
        }
        ++count;
        pos = e;
    }
    return count;
}

// The rows after the label line.
void read_storage_rows(LineCursor &cursor, std::size_t text_size, const std::string &path,
                       Storage &s) {
    const std::size_t ncol = s.labels.size();
    // nRows is a hint only: a row takes at least two characters a column, so never reserve more
    // rows than the text can hold (a corrupt nRows=2000000000 must not allocate gigabytes).
    if (s.declared_rows > 0) {
        const std::size_t fit = text_size / (2 * ncol) + 1;
        s.rows.reserve(std::min(static_cast<std::size_t>(s.declared_rows), fit));
    }
    std::vector<double> row(ncol);
    std::string_view line;
    while (cursor.next(line)) {
        const std::size_t count = read_storage_row(line, cursor, path, s, row);
        if (count == 0) continue;  // blank line
        if (count != ncol) {
            throw Error(where(path, cursor.number()) + "row has " + std::to_string(count) +
                        " values, expected " + std::to_string(ncol) + " (one per column label)");
        }
        s.rows.push_back(row);
    }
}

}  // namespace

Storage parse_storage(const std::string &text, const std::string &path) {
    if (trim(text).empty()) throw Error(path + ": the storage file is empty");
    Storage s;
    s.version = 0;  // until a version= line says otherwise (OpenSim's rule)
    LineCursor cursor(text);
    const int declared_columns = read_storage_header(cursor, path, s);
    read_storage_labels(cursor, path, declared_columns, s);
    read_storage_rows(cursor, text.size(), path, s);
    return s;
}

std::string format_storage(const Storage &s, int precision) {
    check_precision(s.name, precision);
    std::string out;
    const std::size_t ncol = s.labels.size();
    append_header(out, s.name, static_cast<int>(s.rows.size()), static_cast<int>(ncol),
                  s.in_degrees, s.comments);
    append_labels(out, s.labels);
    std::vector<char> buf(ncol * kMaxValueChars + 2);
    for (std::size_t r = 0; r < s.rows.size(); ++r) {
        if (s.rows[r].size() != ncol) {
            throw Error("storage '" + s.name + "': row " + std::to_string(r + 1) + " has " +
                        std::to_string(s.rows[r].size()) + " values, expected " +
                        std::to_string(ncol));
        }
        std::size_t len = format_row(buf.data(), buf.size(), s.rows[r].data(), ncol, precision);
        out.append(buf.data(), len);
    }
    return out;
}

void write_storage(const std::string &path, const Storage &s, int precision) {
    check_precision(path, precision);
    std::string text = format_storage(s, precision);
    // Written beside and renamed over the target, so a failure never leaves a truncated file
    // in place of an earlier good one.
    const std::string partial = path + ".partial";
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
        std::remove(partial.c_str());
        throw Error(path + ": error while writing the storage file");
    }
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) {
        std::remove(partial.c_str());
        throw Error(path + ": cannot replace the file: " + ec.message());
    }
}

void set_simm_header(Storage &s) {
    char t0[400], t1[400];
    double first = s.rows.empty() ? 0.0 : s.rows.front()[0];
    double last = s.rows.empty() ? 0.0 : s.rows.back()[0];
    iotext::format_double(t0, sizeof(t0), first, 0, 6);
    iotext::format_double(t1, sizeof(t1), last, 0, 6);
    s.comments = {"",
                  "# SIMM Motion File Header:",
                  "name " + s.name,
                  "datacolumns " + std::to_string(s.labels.size()),
                  "datarows " + std::to_string(s.rows.size()),
                  "otherdata 1",
                  std::string("range ") + t0 + " " + t1};
    s.in_degrees = true;
}

double interpolate(const Storage &s, int column, double t) {
    if (s.rows.empty() || column < 0 || column >= static_cast<int>(s.labels.size())) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    const std::size_t c = static_cast<std::size_t>(column);
    auto after = std::upper_bound(
        s.rows.begin(), s.rows.end(), t,
        [](double value, const std::vector<double> &row) { return value < row[0]; });
    if (after == s.rows.begin()) return s.rows.front()[c];
    if (after == s.rows.end()) return s.rows.back()[c];
    const std::vector<double> &hi = *after;
    const std::vector<double> &lo = *(after - 1);
    double dt = hi[0] - lo[0];
    if (!(dt > 0)) return lo[c];
    double w = (t - lo[0]) / dt;
    return lo[c] + w * (hi[c] - lo[c]);
}

bool times_nondecreasing(const Storage &s) {
    for (std::size_t i = 1; i < s.rows.size(); ++i) {
        if (s.rows[i][0] < s.rows[i - 1][0]) return false;
    }
    return true;
}

bool looks_rotational(const std::string &label) {
    std::string name = canonical_state_name(label);
    if (name.empty() || iotext::lower(name) == "time") return false;
    if (name.find('.') != std::string::npos) return false;
    if (name.find('/') != std::string::npos) return false;
    auto ends = [&](const char *suffix) {
        std::size_t n = std::strlen(suffix);
        return name.size() >= n && name.compare(name.size() - n, n, suffix) == 0;
    };
    if (ends("_u")) name.resize(name.size() - 2);
    if (ends("_tx") || ends("_ty") || ends("_tz")) return false;
    if (ends("_moment") || ends("_force")) return false;
    return true;
}

namespace {
int scale_columns(Storage &s, const ColumnPredicate &is_rotational, double factor) {
    const ColumnPredicate &pred = is_rotational ? is_rotational : ColumnPredicate(looks_rotational);
    int converted = 0;
    for (std::size_t c = 1; c < s.labels.size(); ++c) {
        if (!pred(s.labels[c])) continue;
        for (auto &row : s.rows) row[c] *= factor;
        ++converted;
    }
    return converted;
}
}  // namespace

int convert_to_radians(Storage &s, const ColumnPredicate &is_rotational) {
    if (!s.in_degrees) return 0;
    int n = scale_columns(s, is_rotational, kPi / 180.0);
    s.in_degrees = false;
    return n;
}

int convert_to_degrees(Storage &s, const ColumnPredicate &is_rotational) {
    if (s.in_degrees) return 0;
    int n = scale_columns(s, is_rotational, 180.0 / kPi);
    s.in_degrees = true;
    return n;
}

// ---------------------------------------------------------------------------------------------
// StorageWriter

StorageWriter::StorageWriter(const std::string &path, const std::string &name,
                             const std::vector<std::string> &labels, bool in_degrees, int precision,
                             int flush_every, const std::vector<std::string> &comments)
    : path_(path),
      name_(name),
      labels_(labels),
      comments_(comments),
      in_degrees_(in_degrees),
      precision_(precision),
      flush_every_(flush_every < 1 ? 1 : flush_every) {
    check_precision(path, precision);
    if (labels_.empty() || iotext::lower(labels_[0]) != "time") {
        throw Error(path + ": a storage's first column must be 'time'");
    }
    if (name_.find_first_of("\r\n") != std::string::npos) {
        throw Error(path + ": storage name must be one line, got " + in_quotes(name_));
    }
    line_.resize(labels_.size() * kMaxValueChars + 2);

    file_ = std::fopen(path.c_str(), "w+b");  // read back at close
    if (!file_) throw Error(path + ": cannot open for writing: " + std::strerror(errno));
    // Header with a fixed-width nRows field (the count, then spaces).
    std::string head = name_ + "\nversion=1\nnRows=";
    rows_field_offset_ = static_cast<long>(head.size());
    head += std::string("0") + std::string(kRowsFieldWidth - 1, ' ');
    head += "\nnColumns=" + std::to_string(labels_.size());
    head += in_degrees_ ? "\ninDegrees=yes\n" : "\ninDegrees=no\n";
    for (const std::string &c : comments_) head += c + "\n";
    head += "endheader\n";
    append_labels(head, labels_);
    if (std::fwrite(head.data(), 1, head.size(), file_) != head.size()) {
        std::fclose(file_);
        file_ = nullptr;
        throw Error(path + ": error while writing the storage header");
    }
    std::fflush(file_);
}

StorageWriter::~StorageWriter() {
    try {
        close();
    } catch (...) {
        // The destructor must not throw; the file keeps its padded header and still reads.
    }
}

void StorageWriter::write_row(const double *values) {
    if (!file_) throw Error(path_ + ": write_row after close");
    std::size_t len = format_row(line_.data(), line_.size(), values, labels_.size(), precision_);
    if (std::fwrite(line_.data(), 1, len, file_) != len) {
        throw Error(path_ + ": error while writing row " + std::to_string(rows_ + 1));
    }
    ++rows_;
    if (++unflushed_ >= flush_every_) flush();
}

void StorageWriter::patch_row_count() {
    char digits[32];
    int n = std::snprintf(digits, sizeof(digits), "%-*d", kRowsFieldWidth, rows_);
    long end = std::ftell(file_);
    if (n != kRowsFieldWidth || end < 0 || std::fseek(file_, rows_field_offset_, SEEK_SET) != 0 ||
        std::fwrite(digits, 1, kRowsFieldWidth, file_) !=
            static_cast<std::size_t>(kRowsFieldWidth) ||
        std::fseek(file_, end, SEEK_SET) != 0) {
        throw Error(path_ + ": error while updating nRows");
    }
}

void StorageWriter::flush() {
    if (!file_) return;
    // Rows first, then the count, so the count on disk never exceeds the rows on disk.
    if (std::fflush(file_) != 0) throw Error(path_ + ": error while flushing rows");
    patch_row_count();
    if (std::fflush(file_) != 0) throw Error(path_ + ": error while flushing nRows");
    unflushed_ = 0;
}

void StorageWriter::close() {
    if (!file_) return;
    flush();
    long header_end = rows_field_offset_ + kRowsFieldWidth;
    std::FILE *src = file_;
    file_ = nullptr;
    // Rewrite with the exact header: copy everything after the nRows field into a new file.
    std::string tmp_path = path_ + ".tmp";
    std::FILE *dst = std::fopen(tmp_path.c_str(), "wb");
    bool ok = dst != nullptr;
    if (ok) {
        std::string head = name_ + "\nversion=1\nnRows=" + std::to_string(rows_);
        ok = std::fwrite(head.data(), 1, head.size(), dst) == head.size();
    }
    if (ok) ok = std::fseek(src, header_end, SEEK_SET) == 0;
    std::vector<char> chunk(1 << 16);
    while (ok) {
        std::size_t got = std::fread(chunk.data(), 1, chunk.size(), src);
        if (got > 0) ok = std::fwrite(chunk.data(), 1, got, dst) == got;
        if (got < chunk.size()) {
            if (std::ferror(src)) ok = false;
            break;
        }
    }
    std::fclose(src);
    if (dst && std::fclose(dst) != 0) ok = false;
    if (!ok) {
        std::remove(tmp_path.c_str());
        throw Error(path_ +
                    ": could not finish the storage file (it keeps a padded nRows "
                    "header and reads as it is)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp_path, path_, ec);
    if (ec) {
        std::remove(tmp_path.c_str());
        throw Error(path_ + ": could not replace the file with its finished copy: " + ec.message());
    }
}

void create_results_folder(const std::string &path, const std::string &what) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw Error(what + " '" + path + "': cannot create the folder: " + ec.message());
}

}  // namespace sinew
