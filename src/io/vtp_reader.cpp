#include "io/vtp_reader.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#ifdef SINEW_HAVE_ZLIB
#include <zlib.h>
#endif

#include "io/io_text.h"
#include "model/error.h"

namespace sinew {

namespace {

using tinyxml2::XMLElement;

// Largest array a mesh file may declare (bytes, decoded): far above any bone mesh, far below
// what would exhaust memory.
constexpr std::uint64_t kMaxArrayBytes = std::uint64_t(1) << 30;

struct Context {
    std::string path;
    bool big_endian = false;
    int header_bytes = 4;  // UInt32 or UInt64 block headers
    bool zlib = false;

    [[noreturn]] void fail(const XMLElement *e, const std::string &what) const {
        std::string where = path;
        if (e != nullptr) where += ":" + std::to_string(e->GetLineNum()) + ": <" + e->Name() + ">";
        throw Error(where + ": " + what);
    }
};

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    return buf;
}

int base64_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

// Decodes base64, skipping whitespace. A '=' ends its group of four, and decoding goes on after
// it: VTK encodes the block header and the data as separately padded streams, one after the
// other, and this yields their bytes back to back.
std::vector<unsigned char> decode_base64(const char *text, const Context &ctx,
                                         const XMLElement *e) {
    std::vector<unsigned char> out;
    int group[4], n = 0, pad = 0;
    for (const char *p = text; *p; ++p) {
        char c = *p;
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
        int v = c == '=' ? 0 : base64_value(c);
        if (v < 0) ctx.fail(e, std::string("binary data: '") + c + "' is not base64");
        if (c == '=') {
            if (n < 2) ctx.fail(e, "binary data: misplaced '=' padding");
            ++pad;
        } else if (pad > 0) {
            ctx.fail(e, "binary data: base64 character after '=' inside a group of four");
        }
        group[n++] = v;
        if (n == 4) {
            unsigned triple = (group[0] << 18) | (group[1] << 12) | (group[2] << 6) | group[3];
            out.push_back(static_cast<unsigned char>(triple >> 16));
            if (pad < 2) out.push_back(static_cast<unsigned char>((triple >> 8) & 0xff));
            if (pad < 1) out.push_back(static_cast<unsigned char>(triple & 0xff));
            n = 0;
            pad = 0;
        }
    }
    if (n != 0) ctx.fail(e, "binary data: base64 text ends inside a group of four");
    return out;
}

// An unsigned integer of `bytes` bytes at p, in the file's byte order.
std::uint64_t read_uint(const unsigned char *p, int bytes, bool big_endian) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
        int k = big_endian ? i : bytes - 1 - i;
        v = (v << 8) | p[k];
    }
    return v;
}

struct ArrayType {
    int size = 0;
    bool is_float = false, is_signed = false;
};

ArrayType array_type(const std::string &name, const Context &ctx, const XMLElement *e) {
    static const struct {
        const char *name;
        ArrayType type;
    } kTypes[] = {{"Float32", {4, true, true}}, {"Float64", {8, true, true}},
                  {"Int8", {1, false, true}},   {"UInt8", {1, false, false}},
                  {"Int16", {2, false, true}},  {"UInt16", {2, false, false}},
                  {"Int32", {4, false, true}},  {"UInt32", {4, false, false}},
                  {"Int64", {8, false, true}},  {"UInt64", {8, false, false}}};
    for (const auto &t : kTypes)
        if (name == t.name) return t.type;
    ctx.fail(e, "type=\"" + name + "\" is not a VTK data type (Float32, Float64, Int8 .. UInt64)");
}

double value_at(const unsigned char *p, const ArrayType &t, bool big_endian) {
    unsigned char b[8];
    for (int i = 0; i < t.size; ++i) b[i] = p[big_endian ? t.size - 1 - i : i];
    // b now holds the value little-endian first; assemble it portably.
    std::uint64_t bits = 0;
    for (int i = t.size - 1; i >= 0; --i) bits = (bits << 8) | b[i];
    if (t.is_float) {
        if (t.size == 4) {
            std::uint32_t u = static_cast<std::uint32_t>(bits);
            float f;
            std::memcpy(&f, &u, 4);
            return f;
        }
        double d;
        std::memcpy(&d, &bits, 8);
        return d;
    }
    if (t.is_signed && t.size < 8 && (bits >> (8 * t.size - 1)) != 0)
        bits |= ~std::uint64_t(0) << (8 * t.size);  // sign-extend
    return t.is_signed ? static_cast<double>(static_cast<std::int64_t>(bits))
                       : static_cast<double>(bits);
}

#ifdef SINEW_HAVE_ZLIB
std::vector<unsigned char> inflate_blocks(const std::vector<unsigned char> &raw, const Context &ctx,
                                          const XMLElement *e) {
    const int hb = ctx.header_bytes;
    if (raw.size() < static_cast<std::size_t>(3 * hb))
        ctx.fail(e, "compressed data: the block header is cut short");
    const std::uint64_t blocks = read_uint(raw.data(), hb, ctx.big_endian);
    const std::uint64_t block_size = read_uint(raw.data() + hb, hb, ctx.big_endian);
    const std::uint64_t last_size = read_uint(raw.data() + 2 * hb, hb, ctx.big_endian);
    if (blocks > raw.size() / hb)
        ctx.fail(e, "compressed data: " + std::to_string(blocks) +
                        " blocks declared, more than the data holds");
    const std::uint64_t header = (3 + blocks) * hb;
    if (raw.size() < header) ctx.fail(e, "compressed data: the block sizes are cut short");
    // Sizes are checked before they are multiplied, so that 64-bit headers cannot wrap.
    const bool sizes_ok =
        block_size <= kMaxArrayBytes && last_size <= block_size &&
        (blocks == 0 || blocks - 1 <= kMaxArrayBytes / std::max<std::uint64_t>(block_size, 1));
    std::uint64_t total = !sizes_ok || blocks == 0 ? 0 : (blocks - 1) * block_size + last_size;
    if (blocks > 0 && (!sizes_ok || total > kMaxArrayBytes))
        ctx.fail(e, "compressed data: block sizes " + std::to_string(block_size) + " / " +
                        std::to_string(last_size) + " are not valid");
    std::vector<unsigned char> out(total);
    std::uint64_t in_at = header, out_at = 0;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        std::uint64_t csize = read_uint(raw.data() + (3 + b) * hb, hb, ctx.big_endian);
        std::uint64_t usize = b + 1 == blocks ? last_size : block_size;
        if (csize > raw.size() - in_at)
            ctx.fail(e, "compressed data: block " + std::to_string(b) + " runs past the data");
        if (usize > out.size() - out_at)
            ctx.fail(e, "compressed data: block " + std::to_string(b) + " is larger than declared");
        uLongf got = static_cast<uLongf>(usize);
        int rc =
            uncompress(out.data() + out_at, &got, raw.data() + in_at, static_cast<uLong>(csize));
        if (rc != Z_OK || got != usize)
            ctx.fail(e, "compressed data: block " + std::to_string(b) + " does not inflate to " +
                            std::to_string(usize) + " bytes (zlib status " + std::to_string(rc) +
                            ")");
        in_at += csize;
        out_at += usize;
    }
    return out;
}
#endif

// The values of one DataArray, as doubles; `count` values are expected.
std::vector<double> read_data_array(const XMLElement *e, std::uint64_t count, const Context &ctx) {
    const char *type_name = e->Attribute("type");
    if (type_name == nullptr) ctx.fail(e, "DataArray without a type attribute");
    const ArrayType type = array_type(type_name, ctx, e);
    const char *format = e->Attribute("format");
    const std::string fmt = format ? format : "ascii";
    const char *text = e->GetText() ? e->GetText() : "";
    if (count * type.size > kMaxArrayBytes)
        ctx.fail(e, std::to_string(count) + " values is more than a mesh may hold");
    std::vector<double> values;
    values.reserve(static_cast<std::size_t>(count));
    if (fmt == "ascii") {
        std::istringstream in(text);
        std::string word;
        while (in >> word) {
            double v;
            if (!iotext::parse_double(word, v))
                ctx.fail(e, "'" + word.substr(0, 40) + "' is not a number");
            if (values.size() == count)
                ctx.fail(e,
                         "more than the " + std::to_string(count) + " values the piece declares");
            values.push_back(v);
        }
    } else if (fmt == "binary") {
        std::vector<unsigned char> raw = decode_base64(text, ctx, e);
        std::vector<unsigned char> data;
        if (ctx.zlib) {
#ifdef SINEW_HAVE_ZLIB
            data = inflate_blocks(raw, ctx, e);
#else
            ctx.fail(e, "zlib-compressed data, and this build of Sinew has no zlib");
#endif
        } else {
            if (raw.size() < static_cast<std::size_t>(ctx.header_bytes))
                ctx.fail(e, "binary data shorter than its header");
            std::uint64_t bytes = read_uint(raw.data(), ctx.header_bytes, ctx.big_endian);
            if (bytes > raw.size() - ctx.header_bytes)
                ctx.fail(e, "binary data: the header declares " + std::to_string(bytes) +
                                " bytes, the data holds " +
                                std::to_string(raw.size() - ctx.header_bytes));
            data.assign(raw.begin() + ctx.header_bytes, raw.begin() + ctx.header_bytes + bytes);
        }
        if (data.size() % type.size != 0)
            ctx.fail(e, "binary data of " + std::to_string(data.size()) +
                            " bytes is not a whole number of " + type_name + " values");
        for (std::size_t at = 0; at + type.size <= data.size(); at += type.size)
            values.push_back(value_at(data.data() + at, type, ctx.big_endian));
    } else {
        ctx.fail(e, "format=\"" + fmt +
                        "\" is not supported (ascii or binary; appended data cannot be read)");
    }
    if (values.size() != count)
        ctx.fail(e, std::to_string(values.size()) + " values where the piece declares " +
                        std::to_string(count));
    return values;
}

const XMLElement *named_array(const XMLElement *parent, const char *name) {
    for (const XMLElement *a = parent->FirstChildElement("DataArray"); a;
         a = a->NextSiblingElement("DataArray"))
        if (a->Attribute("Name") && std::strcmp(a->Attribute("Name"), name) == 0) return a;
    return nullptr;
}

std::uint64_t count_attribute(const XMLElement *piece, const char *name, const Context &ctx) {
    const char *v = piece->Attribute(name);
    if (v == nullptr) return 0;
    double d;
    if (!iotext::parse_double(v, d) || d < 0 || d != static_cast<double>(static_cast<long>(d)) ||
        d > 1e9)
        ctx.fail(piece, std::string(name) + "=\"" + v + "\" is not a valid count");
    return static_cast<std::uint64_t>(d);
}

// Cells of one kind (Polys or Strips): connectivity and offsets, as point indices per cell.
void read_cells(const XMLElement *piece, const char *kind, std::uint64_t cells,
                std::uint32_t first_point, std::uint32_t num_points, const Context &ctx,
                TriangleMesh &mesh) {
    const XMLElement *block = piece->FirstChildElement(kind);
    if (cells == 0) return;
    if (block == nullptr)
        ctx.fail(piece, "declares " + std::to_string(cells) + " " + kind + " but has no <" + kind +
                            "> element");
    const XMLElement *offs_e = named_array(block, "offsets");
    const XMLElement *conn_e = named_array(block, "connectivity");
    if (offs_e == nullptr || conn_e == nullptr)
        ctx.fail(block, "needs DataArrays named connectivity and offsets");
    std::vector<double> offsets = read_data_array(offs_e, cells, ctx);
    double previous = 0;
    for (std::uint64_t c = 0; c < cells; ++c) {
        if (!(offsets[c] >= previous) || offsets[c] > kMaxArrayBytes)
            ctx.fail(offs_e, "offset " + num(offsets[c]) + " of cell " + std::to_string(c) +
                                 " is out of order");
        previous = offsets[c];
    }
    std::vector<double> conn =
        read_data_array(conn_e, static_cast<std::uint64_t>(offsets.back()), ctx);
    std::size_t begin = 0;
    for (std::uint64_t c = 0; c < cells; ++c) {
        const std::size_t end = static_cast<std::size_t>(offsets[c]);
        for (std::size_t k = begin; k < end; ++k)
            if (!(conn[k] >= 0 && conn[k] < num_points && conn[k] == std::floor(conn[k])))
                ctx.fail(conn_e, "point index " + num(conn[k]) + " of cell " + std::to_string(c) +
                                     " is outside 0.." + std::to_string(num_points) + "-1");
        auto point = [&](std::size_t k) {
            return first_point + static_cast<std::uint32_t>(conn[k]);
        };
        const bool strip = std::strcmp(kind, "Strips") == 0;
        for (std::size_t k = begin + 2; k < end; ++k) {
            std::uint32_t a = strip ? point(k - 2) : point(begin), b = point(k - 1), d = point(k);
            if (strip && (k - begin) % 2 == 1) std::swap(a, b);
            mesh.triangles.insert(mesh.triangles.end(), {a, b, d});
        }
        begin = end;
    }
}

}  // namespace

bool vtp_zlib_supported() {
#ifdef SINEW_HAVE_ZLIB
    return true;
#else
    return false;
#endif
}

TriangleMesh parse_vtp(const std::string &text, const std::string &path) {
    tinyxml2::XMLDocument doc;
    Context ctx;
    ctx.path = path;
    if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
        throw Error(path + ":" + std::to_string(doc.ErrorLineNum()) +
                    ": not valid XML: " + doc.ErrorStr());
    const XMLElement *root = doc.RootElement();
    if (root == nullptr || std::strcmp(root->Name(), "VTKFile") != 0)
        throw Error(path + ": not a VTK XML file (no <VTKFile> root)");
    const char *type = root->Attribute("type");
    if (type == nullptr || std::strcmp(type, "PolyData") != 0)
        ctx.fail(root, std::string("type=\"") + (type ? type : "") + "\": only PolyData is read");
    if (const char *order = root->Attribute("byte_order")) {
        ctx.big_endian = std::strcmp(order, "BigEndian") == 0;
        if (!ctx.big_endian && std::strcmp(order, "LittleEndian") != 0)
            ctx.fail(root, std::string("byte_order=\"") + order + "\" is not valid");
    }
    if (const char *ht = root->Attribute("header_type")) {
        if (std::strcmp(ht, "UInt64") == 0)
            ctx.header_bytes = 8;
        else if (std::strcmp(ht, "UInt32") != 0)
            ctx.fail(root, std::string("header_type=\"") + ht + "\" is not UInt32 or UInt64");
    }
    if (const char *comp = root->Attribute("compressor")) {
        if (std::strcmp(comp, "vtkZLibDataCompressor") == 0)
            ctx.zlib = true;
        else if (*comp)
            ctx.fail(root, std::string("compressor=\"") + comp +
                               "\" is not supported (vtkZLibDataCompressor only)");
    }
    const XMLElement *poly = root->FirstChildElement("PolyData");
    if (poly == nullptr) ctx.fail(root, "no <PolyData> element");
    if (root->FirstChildElement("AppendedData"))
        ctx.fail(root->FirstChildElement("AppendedData"),
                 "appended data is not supported (write the file with inline ascii or binary "
                 "arrays)");
    TriangleMesh mesh;
    for (const XMLElement *piece = poly->FirstChildElement("Piece"); piece;
         piece = piece->NextSiblingElement("Piece")) {
        const std::uint64_t np = count_attribute(piece, "NumberOfPoints", ctx);
        if (mesh.points.size() / 3 + np > 0xffffffffu) ctx.fail(piece, "too many points");
        const std::uint32_t first = static_cast<std::uint32_t>(mesh.points.size() / 3);
        if (np > 0) {
            const XMLElement *pts = piece->FirstChildElement("Points");
            const XMLElement *arr = pts ? pts->FirstChildElement("DataArray") : nullptr;
            if (arr == nullptr) ctx.fail(piece, "no <Points><DataArray>");
            if (arr->IntAttribute("NumberOfComponents", 1) != 3)
                ctx.fail(arr, "Points need NumberOfComponents=\"3\"");
            for (double v : read_data_array(arr, 3 * np, ctx)) {
                if (!std::isfinite(v)) ctx.fail(arr, "a point coordinate is not finite");
                mesh.points.push_back(static_cast<float>(v));
            }
        }
        const std::uint32_t n = static_cast<std::uint32_t>(np);
        read_cells(piece, "Polys", count_attribute(piece, "NumberOfPolys", ctx), first, n, ctx,
                   mesh);
        read_cells(piece, "Strips", count_attribute(piece, "NumberOfStrips", ctx), first, n, ctx,
                   mesh);
    }
    return mesh;
}

TriangleMesh read_vtp(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open mesh file");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_vtp(text.str(), path);
}

}  // namespace sinew
