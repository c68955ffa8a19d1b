// The .vtp reader on small files written here: ASCII, base64 binary with UInt32 and UInt64
// headers, zlib-compressed blocks, big-endian data, strips, several pieces, and bad files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#if __has_include(<zlib.h>)
#include <zlib.h>
#define TEST_HAVE_ZLIB 1
#endif

#include "io/vtp_reader.h"
#include "model/error.h"

namespace {

// A unit square split into two triangles by its polygon fan, plus one triangle: 5 points.
const std::vector<float> kPoints = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 0.5f, 2};
const std::vector<std::int32_t> kConnectivity = {0, 1, 2, 3, 0, 1, 4};
const std::vector<std::int32_t> kOffsets = {4, 7};

std::string base64(const std::vector<unsigned char> &bytes) {
    static const char *digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        unsigned v = bytes[i] << 16;
        if (i + 1 < bytes.size()) v |= bytes[i + 1] << 8;
        if (i + 2 < bytes.size()) v |= bytes[i + 2];
        out += digits[(v >> 18) & 63];
        out += digits[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? digits[(v >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? digits[v & 63] : '=';
    }
    return out;
}

template <class T>
std::vector<unsigned char> bytes_of(const std::vector<T> &v, bool big_endian) {
    std::vector<unsigned char> out(v.size() * sizeof(T));
    std::memcpy(out.data(), v.data(), out.size());
    if (big_endian)
        for (std::size_t i = 0; i < out.size(); i += sizeof(T))
            std::reverse(out.begin() + i, out.begin() + i + sizeof(T));
    return out;
}

std::vector<unsigned char> uint_bytes(std::uint64_t v, int size, bool big_endian) {
    std::vector<unsigned char> out(size);
    for (int i = 0; i < size; ++i) out[big_endian ? size - 1 - i : i] = (v >> (8 * i)) & 0xff;
    return out;
}

enum class Encoding { Ascii, Binary, BinaryOneStream, Zlib };

struct Layout {
    Encoding encoding = Encoding::Ascii;
    int header_bytes = 4;
    bool big_endian = false;
};

template <class T>
std::string encode(const std::vector<T> &v, const Layout &l) {
    if (l.encoding == Encoding::Ascii) {
        std::string s;
        for (T x : v) s += std::to_string(x) + " ";
        return s;
    }
    std::vector<unsigned char> data = bytes_of(v, l.big_endian);
    if (l.encoding == Encoding::Zlib) {
#ifdef TEST_HAVE_ZLIB
        uLongf size = compressBound(data.size());
        std::vector<unsigned char> packed(size);
        compress(packed.data(), &size, data.data(), data.size());
        packed.resize(size);
        std::vector<unsigned char> header;
        for (std::uint64_t h : {std::uint64_t(1), std::uint64_t(data.size()),
                                std::uint64_t(data.size()), std::uint64_t(size)}) {
            auto b = uint_bytes(h, l.header_bytes, l.big_endian);
            header.insert(header.end(), b.begin(), b.end());
        }
        return base64(header) + base64(packed);
#else
        return "";
#endif
    }
    std::vector<unsigned char> header = uint_bytes(data.size(), l.header_bytes, l.big_endian);
    if (l.encoding == Encoding::BinaryOneStream) {
        header.insert(header.end(), data.begin(), data.end());
        return base64(header);
    }
    return base64(header) + base64(data);  // VTK's way: header and data padded separately
}

std::string vtp_text(const Layout &l) {
    const char *format = l.encoding == Encoding::Ascii ? "ascii" : "binary";
    std::string root = "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"";
    root += l.big_endian ? "BigEndian" : "LittleEndian";
    root += std::string("\" header_type=\"") + (l.header_bytes == 8 ? "UInt64" : "UInt32") + "\"";
    if (l.encoding == Encoding::Zlib) root += " compressor=\"vtkZLibDataCompressor\"";
    auto array = [&](const char *type, const char *name, int comps, const std::string &body) {
        return std::string("<DataArray type=\"") + type + "\" Name=\"" + name +
               "\" NumberOfComponents=\"" + std::to_string(comps) + "\" format=\"" + format +
               "\">" + body + "</DataArray>";
    };
    return "<?xml version=\"1.0\"?>\n" + root +
           ">\n<PolyData><Piece NumberOfPoints=\"5\" NumberOfPolys=\"2\">\n<Points>" +
           array("Float32", "Points", 3, encode(kPoints, l)) + "</Points>\n<Polys>" +
           array("Int32", "connectivity", 1, encode(kConnectivity, l)) +
           array("Int32", "offsets", 1, encode(kOffsets, l)) +
           "</Polys></Piece></PolyData></VTKFile>\n";
}

void expect_square_and_triangle(const sinew::TriangleMesh &m) {
    ASSERT_EQ(m.num_points(), 5);
    for (std::size_t i = 0; i < kPoints.size(); ++i) EXPECT_EQ(m.points[i], kPoints[i]) << i;
    const std::vector<std::uint32_t> triangles = {0, 1, 2, 0, 2, 3, 0, 1, 4};
    EXPECT_EQ(m.triangles, triangles);
}

TEST(VtpReader, Ascii) {
    expect_square_and_triangle(sinew::parse_vtp(vtp_text({}), "ascii.vtp"));
}

TEST(VtpReader, BinaryWithUInt32AndUInt64Headers) {
    for (int header : {4, 8}) {
        for (Encoding e : {Encoding::Binary, Encoding::BinaryOneStream}) {
            Layout l{e, header, false};
            SCOPED_TRACE("header bytes " + std::to_string(header));
            expect_square_and_triangle(sinew::parse_vtp(vtp_text(l), "binary.vtp"));
        }
    }
}

TEST(VtpReader, BigEndianBinary) {
    Layout l{Encoding::Binary, 4, true};
    expect_square_and_triangle(sinew::parse_vtp(vtp_text(l), "big.vtp"));
}

TEST(VtpReader, ZlibCompressed) {
#ifndef TEST_HAVE_ZLIB
    GTEST_SKIP() << "zlib.h not available to write the compressed file";
#else
    if (!sinew::vtp_zlib_supported()) GTEST_SKIP() << "built without zlib";
    for (int header : {4, 8}) {
        Layout l{Encoding::Zlib, header, false};
        expect_square_and_triangle(sinew::parse_vtp(vtp_text(l), "zlib.vtp"));
    }
#endif
}

TEST(VtpReader, StripsAndPiecesAppendTriangles) {
    const std::string text =
        "<VTKFile type=\"PolyData\"><PolyData>"
        "<Piece NumberOfPoints=\"4\" NumberOfStrips=\"1\"><Points><DataArray type=\"Float64\" "
        "NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 1 1 0</DataArray></Points>"
        "<Strips><DataArray type=\"Int64\" Name=\"connectivity\">0 1 2 3</DataArray>"
        "<DataArray type=\"Int64\" Name=\"offsets\">4</DataArray></Strips></Piece>"
        "<Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\"><Points><DataArray type=\"Float32\" "
        "NumberOfComponents=\"3\">0 0 1 1 0 1 0 1 1</DataArray></Points>"
        "<Polys><DataArray type=\"UInt8\" Name=\"connectivity\">0 1 2</DataArray>"
        "<DataArray type=\"UInt8\" Name=\"offsets\">3</DataArray></Polys></Piece>"
        "</PolyData></VTKFile>";
    sinew::TriangleMesh m = sinew::parse_vtp(text, "strips.vtp");
    EXPECT_EQ(m.num_points(), 7);
    // The strip's second triangle flips its winding; the second piece's indices are offset.
    const std::vector<std::uint32_t> triangles = {0, 1, 2, 2, 1, 3, 4, 5, 6};
    EXPECT_EQ(m.triangles, triangles);
}

void expect_error(const std::string &text, const std::string &fragment) {
    try {
        sinew::parse_vtp(text, "bad.vtp");
        ADD_FAILURE() << "no error; expected one mentioning " << fragment;
    } catch (const sinew::Error &e) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("bad.vtp"), std::string::npos) << e.what();
    }
}

TEST(VtpReader, BadFilesNameTheProblem) {
    const std::string good = vtp_text({});
    auto replaced = [&](const std::string &from, const std::string &to) {
        std::string s = good;
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    expect_error("not xml <", "not valid XML");
    expect_error("<VTKFile type=\"UnstructuredGrid\"/>", "only PolyData");
    expect_error(replaced("0 1 2 3 0 1 4", "0 1 2 3 0 1 9"), "point index 9");
    expect_error(replaced("4 7", "5 4"), "out of order");
    expect_error(replaced("NumberOfPoints=\"5\"", "NumberOfPoints=\"6\""), "declares 18");
    expect_error(replaced("0.500000", "zz"), "'zz' is not a number");
    expect_error(replaced("type=\"Int32\"", "type=\"Int33\""), "Int33");
    Layout bin{Encoding::Binary, 4, false};
    std::string b = vtp_text(bin);
    b.replace(b.find("format=\"binary\">") + 16, 1, "*");
    expect_error(b, "not base64");
    expect_error(replaced("<PolyData>", "<AppendedData/><PolyData>"), "appended");
}

}  // namespace
