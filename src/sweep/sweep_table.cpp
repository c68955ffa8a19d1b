#include "sweep/sweep_table.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/error.h"

namespace sinew::sweep {

namespace {

std::string read_all(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

long run_of(const std::string &path, const std::string &line, int number) {
    const std::vector<std::string> cells = csv_cells(line);
    char *end = nullptr;
    const long run = cells.empty() ? -1 : std::strtol(cells[0].c_str(), &end, 10);
    if (cells.empty() || cells[0].empty() || *end != '\0' || run < 0)
        throw Error(path + ":" + std::to_string(number) + ": not a row of a sweep table ('" +
                    line.substr(0, 60) + "')");
    return run;
}

}  // namespace

std::string csv_line(const std::vector<std::string> &cells) {
    std::string out;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (i) out += ',';
        std::string c = cells[i];
        for (char &ch : c)  // one line per row, whatever a value holds
            if (ch == '\n' || ch == '\r') ch = ' ';
        if (c.find_first_of(",\"") == std::string::npos) {
            out += c;
            continue;
        }
        out += '"';
        for (char ch : c) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        out += '"';
    }
    return out + "\n";
}

std::vector<std::string> csv_cells(const std::string &line) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
                cells.back() += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                cells.back() += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            cells.emplace_back();
        } else {
            cells.back() += c;
        }
    }
    return cells;
}

std::set<long> completed_runs(const std::string &path, const std::vector<std::string> &header) {
    std::set<long> done;
    if (!std::filesystem::exists(path)) return done;
    std::string text = read_all(path);
    const auto last_newline = text.rfind('\n');
    const std::size_t complete = last_newline == std::string::npos ? 0 : last_newline + 1;
    if (complete < text.size()) {  // a row cut short: dropped, its run made again
        std::filesystem::resize_file(path, complete);
        text.resize(complete);
    }
    std::istringstream in(text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        if (number == 1) {
            if (line != csv_line(header).substr(0, csv_line(header).size() - 1))
                throw Error(path + ": its columns are not this spec's (" + line.substr(0, 80) +
                            "...); give another --output, or remove it to start again");
            continue;
        }
        done.insert(run_of(path, line, number));
    }
    return done;
}

void sort_table(const std::string &path) {
    std::istringstream in(read_all(path));
    std::string header, line;
    std::getline(in, header);
    std::vector<std::pair<long, std::string>> rows;
    int number = 1;
    while (std::getline(in, line)) rows.emplace_back(run_of(path, line, ++number), line);
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto &a, const auto &b) { return a.first < b.first; });
    const std::string partial = path + ".partial";
    {
        std::ofstream out(partial, std::ios::binary);
        out << header << "\n";
        for (const auto &r : rows) out << r.second << "\n";
        if (!out) throw Error(partial + ": cannot write the sorted table");
    }
    std::filesystem::rename(partial, path);
}

TableWriter::TableWriter(const std::string &path, const std::vector<std::string> &header,
                         bool append)
    : path_(path) {
    const bool fresh = !append || !std::filesystem::exists(path);
    file_ = std::fopen(path.c_str(), fresh ? "wb" : "ab");
    if (!file_) throw Error(path + ": cannot write the table: " + std::strerror(errno));
    if (fresh) write(csv_line(header));
}

TableWriter::~TableWriter() {
    close();
}

void TableWriter::write(const std::string &line) {
    if (!file_) return;
    // One fwrite and a flush: a killed sweep leaves whole rows (and at most one cut short).
    if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
        throw Error(path_ + ": cannot write the table: " + std::strerror(errno));
}

void TableWriter::close() {
    if (file_) std::fclose(file_);
    file_ = nullptr;
}

}  // namespace sinew::sweep
