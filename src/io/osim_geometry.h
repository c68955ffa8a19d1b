// The visual geometry an .osim file attaches to its bodies, which the model reader (physics
// only) leaves out: meshes (<mesh_file>, 4.x; <geometry_file> / <geometry_files>, 2.x and
// 3.x) and OpenSim's analytic shapes (Sphere, Cylinder, Brick, Ellipsoid), with their scale,
// colour and placement in the body. Geometry on a PhysicalOffsetFrame in a body's
// <components> is placed by that frame.
#pragma once
#include <string>
#include <vector>

#include "model/model_spec.h"

namespace sinew {

enum class GeometryShape { Mesh, Sphere, Cylinder, Brick, Ellipsoid };

struct GeometryItem {
    GeometryShape shape = GeometryShape::Mesh;
    std::string mesh_file;        // as written in the model (Mesh only)
    Vec3d scale{1, 1, 1};         // scale_factors
    Vec3d size{0, 0, 0};          // sphere: radius; cylinder: radius, half height; brick:
                                  // half lengths; ellipsoid: radii
    Vec3d color{0.9, 0.88, 0.8};  // Appearance color (bone white when absent)
    double opacity = 1;
    Placement placement;  // of the geometry in its body
};

struct BodyGeometry {
    std::string body;  // "ground" for the ground
    std::vector<GeometryItem> items;
};

// Reads the geometry of every body that has some. Throws sinew::Error (file and line) if the
// file is not XML or a value is malformed; a file that is not .osim gives an empty list.
std::vector<BodyGeometry> read_osim_geometry(const std::string &path);

}  // namespace sinew
