// VTK XML PolyData (.vtp) meshes, the bone geometry OpenSim models name in <mesh_file>.
//
// Reads Points and the Polys and Strips cell arrays of every Piece and returns triangles
// (polygons fanned, strips split with alternating winding); Verts and Lines are skipped. Data
// arrays may be format="ascii" or format="binary" (base64, a UInt32 or UInt64 header as the
// file's header_type says, optionally compressed="vtkZLibDataCompressor"), little or big
// endian. Appended data is refused with a clear message. Errors (sinew::Error) name the file,
// the element and the value.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sinew {

struct TriangleMesh {
    std::vector<float> points;             // x, y, z per point
    std::vector<std::uint32_t> triangles;  // three point indices per triangle
    int num_points() const { return static_cast<int>(points.size() / 3); }
    int num_triangles() const { return static_cast<int>(triangles.size() / 3); }
};

TriangleMesh read_vtp(const std::string &path);
// Parses text as if read from a file called `path` (used in messages).
TriangleMesh parse_vtp(const std::string &text, const std::string &path);

// True if this build reads zlib-compressed binary arrays.
bool vtp_zlib_supported();

}  // namespace sinew
