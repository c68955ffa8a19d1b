// Octave text and numpy .npz writers; see matrix_files.h. The .npz is a zip archive of .npy
// files, stored uncompressed, written here so the command needs neither numpy nor zlib.
#include "cli/matrix_files.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "model/error.h"

namespace sinew::cli {

namespace {

std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

size_t longest(const std::vector<std::string> &values) {
    size_t n = 0;
    for (const auto &s : values) n = std::max(n, s.size());
    return n;
}

// ---- .npy and zip ---------------------------------------------------------------------

void put_u16(std::string &out, unsigned v) {
    out += static_cast<char>(v & 0xff);
    out += static_cast<char>((v >> 8) & 0xff);
}
void put_u32(std::string &out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

std::uint32_t crc32(const std::string &data) {
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t n = 0; n < 256; ++n) {
            std::uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : data) c = table[(c ^ b) & 0xff] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

// A .npy file (format 1.0): the header dict padded so the data starts at a multiple of 64.
std::string npy(const std::string &descr, const std::string &shape, const std::string &data) {
    std::string header =
        "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
    const size_t unpadded = 10 + header.size() + 1;
    header.append((64 - unpadded % 64) % 64, ' ');
    header += '\n';
    std::string out = "\x93NUMPY";
    out += '\x01';
    out += '\x00';
    put_u16(out, static_cast<unsigned>(header.size()));
    return out + header + data;
}

std::string npy_matrix(const NamedMatrix &m) {
    std::string data;
    for (double v : m.values) {
        std::uint64_t bits;
        static_assert(sizeof bits == sizeof v, "IEEE double");
        std::memcpy(&bits, &v, sizeof v);
        for (int i = 0; i < 8; ++i) data += static_cast<char>((bits >> (8 * i)) & 0xff);
    }
    return npy("<f8", "(" + std::to_string(m.rows) + ", " + std::to_string(m.cols) + ")", data);
}

// Names as a numpy unicode array (UTF-32 little endian; the names are ASCII or UTF-8 bytes,
// each byte one code point below 256 otherwise).
std::string npy_strings(const NamedStrings &s) {
    const size_t width = std::max<size_t>(longest(s.values), 1);
    std::string data;
    for (const auto &v : s.values)
        for (size_t i = 0; i < width; ++i)
            put_u32(data, i < v.size() ? static_cast<unsigned char>(v[i]) : 0u);
    return npy("<U" + std::to_string(width), "(" + std::to_string(s.values.size()) + ",)", data);
}

struct ZipEntry {
    std::string name, data;
    std::uint32_t crc = 0, offset = 0;
};

void local_header(std::string &out, const ZipEntry &e) {
    put_u32(out, 0x04034b50u);
    put_u16(out, 20);    // version needed
    put_u16(out, 0);     // flags
    put_u16(out, 0);     // stored
    put_u16(out, 0);     // time
    put_u16(out, 0x21);  // date: 1980-01-01
    put_u32(out, e.crc);
    put_u32(out, static_cast<std::uint32_t>(e.data.size()));
    put_u32(out, static_cast<std::uint32_t>(e.data.size()));
    put_u16(out, static_cast<unsigned>(e.name.size()));
    put_u16(out, 0);  // extra
    out += e.name;
}

void central_header(std::string &out, const ZipEntry &e) {
    put_u32(out, 0x02014b50u);
    put_u16(out, 20);  // made by
    put_u16(out, 20);  // needed
    put_u16(out, 0);
    put_u16(out, 0);
    put_u16(out, 0);
    put_u16(out, 0x21);
    put_u32(out, e.crc);
    put_u32(out, static_cast<std::uint32_t>(e.data.size()));
    put_u32(out, static_cast<std::uint32_t>(e.data.size()));
    put_u16(out, static_cast<unsigned>(e.name.size()));
    put_u16(out, 0);  // extra
    put_u16(out, 0);  // comment
    put_u16(out, 0);  // disk
    put_u16(out, 0);  // internal attributes
    put_u32(out, 0);  // external attributes
    put_u32(out, e.offset);
    out += e.name;
}

std::string zip(std::vector<ZipEntry> entries) {
    std::string out;
    for (auto &e : entries) {
        e.crc = crc32(e.data);
        e.offset = static_cast<std::uint32_t>(out.size());
        local_header(out, e);
        out += e.data;
    }
    const auto directory = static_cast<std::uint32_t>(out.size());
    for (const auto &e : entries) central_header(out, e);
    const auto directory_size = static_cast<std::uint32_t>(out.size()) - directory;
    put_u32(out, 0x06054b50u);
    put_u16(out, 0);
    put_u16(out, 0);
    put_u16(out, static_cast<unsigned>(entries.size()));
    put_u16(out, static_cast<unsigned>(entries.size()));
    put_u32(out, directory_size);
    put_u32(out, directory);
    put_u16(out, 0);
    return out;
}

bool ends_with(const std::string &s, const std::string &tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::string octave_text(const MatrixFile &file) {
    std::string out = "# " + file.comment + "\n";
    for (const auto &m : file.matrices) {
        out += "# name: " + m.name + "\n# type: matrix\n# rows: " + std::to_string(m.rows) +
               "\n# columns: " + std::to_string(m.cols) + "\n";
        for (int i = 0; i < m.rows; ++i) {
            for (int j = 0; j < m.cols; ++j)
                out += " " + number_text(m.values[static_cast<size_t>(i) * m.cols + j]);
            out += "\n";
        }
        out += "\n\n";
    }
    // A char matrix, one padded row per name (cellstr() trims them).
    for (const auto &s : file.strings) {
        const size_t width = longest(s.values);
        out += "# name: " + s.name +
               "\n# type: string\n# elements: " + std::to_string(s.values.size()) + "\n";
        for (const auto &v : s.values)
            out += "# length: " + std::to_string(width) + "\n" + v +
                   std::string(width - v.size(), ' ') + "\n";
        out += "\n\n";
    }
    return out;
}

std::string npz_bytes(const MatrixFile &file) {
    std::vector<ZipEntry> entries;
    for (const auto &m : file.matrices) entries.push_back({m.name + ".npy", npy_matrix(m)});
    for (const auto &s : file.strings) entries.push_back({s.name + ".npy", npy_strings(s)});
    return zip(entries);
}

void write_matrix_file(const std::string &path, const MatrixFile &file) {
    std::string bytes;
    if (ends_with(path, ".txt"))
        bytes = octave_text(file);
    else if (ends_with(path, ".npz"))
        bytes = npz_bytes(file);
    else
        throw Error(path + ": the output must end in .txt (Octave text) or .npz (numpy)");
    const std::string partial = path + ".partial";
    {
        std::ofstream f(partial, std::ios::binary);
        f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        if (!f) throw Error(path + ": cannot write " + partial);
    }
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) throw Error(path + ": cannot rename " + partial + ": " + ec.message());
}

}  // namespace sinew::cli
