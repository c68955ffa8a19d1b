// The .vtp reader on OpenSim's arm26 bone meshes (../shared/reference/Geometry): every file
// reads, its triangles index its points, and the counts agree with the files' own headers.
// Skipped (exit 77) without the reference data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/vtp_reader.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;

const std::string kGeometry = sinew::test::reference_path("Geometry");

// Runs before the tests: without the meshes the whole program is a skip.
const bool kHaveMeshes = [] {
    if (fs::is_directory(kGeometry)) return true;
    std::printf("SKIP: needs the arm26 meshes in %s\n", kGeometry.c_str());
    std::exit(77);
}();

// A count attribute of the file's first Piece, found by text search (not the reader's code).
long header_count(const std::string &text, const std::string &name) {
    const auto at = text.find(name + "=\"");
    return at == std::string::npos ? -1 : std::stol(text.substr(at + name.size() + 2));
}

// Number of values in the (ASCII) connectivity array: a polygon of n points fans into n - 2
// triangles, so the triangles number this minus twice the polygons.
long connectivity_values(const std::string &text) {
    // (std::regex would recurse over the long array and overflow the stack.)
    const auto name = text.find("Name=\"connectivity\"");
    if (name == std::string::npos) return -1;
    const auto begin = text.find('>', name) + 1, end = text.find('<', begin);
    std::istringstream in(text.substr(begin, end - begin));
    long n = 0;
    std::string word;
    while (in >> word) ++n;
    return n;
}

TEST(VtpSharedMeshes, EveryArm26MeshReads) {
    ASSERT_TRUE(kHaveMeshes);
    int files = 0;
    long triangles = 0;
    for (const auto &entry : fs::directory_iterator(kGeometry)) {
        if (entry.path().extension() != ".vtp") continue;
        SCOPED_TRACE(entry.path().string());
        std::ifstream in(entry.path());
        std::stringstream text;
        text << in.rdbuf();
        const sinew::TriangleMesh mesh = sinew::read_vtp(entry.path().string());
        EXPECT_EQ(mesh.num_points(), header_count(text.str(), "NumberOfPoints"));
        EXPECT_EQ(mesh.num_triangles(),
                  connectivity_values(text.str()) - 2 * header_count(text.str(), "NumberOfPolys"));
        for (auto i : mesh.triangles) ASSERT_LT(i, static_cast<unsigned>(mesh.num_points()));
        // Bones in metres: every point within 1 m of the body origin.
        for (float p : mesh.points) ASSERT_LT(std::fabs(p), 1.0f);
        triangles += mesh.num_triangles();
        ++files;
    }
    std::printf("read %d meshes, %ld triangles\n", files, triangles);
    EXPECT_GE(files, 30);
}

TEST(VtpSharedMeshes, HumerusSpansTheUpperArm) {
    const sinew::TriangleMesh m = sinew::read_vtp(kGeometry + "/arm_r_humerus.vtp");
    float lo = 1e9f, hi = -1e9f;
    for (int i = 0; i < m.num_points(); ++i) {
        lo = std::min(lo, m.points[3 * i + 1]);
        hi = std::max(hi, m.points[3 * i + 1]);
    }
    // arm26's humerus runs from the shoulder (y = 0) down to the elbow (y = -0.2904 m).
    std::printf("humerus y from %.4f to %.4f m\n", lo, hi);
    EXPECT_GT(hi - lo, 0.25f);
    EXPECT_LT(lo, -0.25f);
}

}  // namespace
