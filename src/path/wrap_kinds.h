// The four wrap surfaces, one file each (wrap_cylinder.cpp, wrap_sphere.cpp, wrap_ellipsoid.cpp,
// wrap_torus.cpp), behind wrap_segment (wrap_surfaces.cpp). Same contract as wrap_segment: `out`
// is filled only when the result is Wrapped or Mandatory.
#pragma once
#include "path/wrap_surfaces.h"

namespace sinew::path::internal {

// Cylinder: axis = local z, centred at the origin. `refine`: OpenSim's tangent-point refinement;
// `exact_geodesic`: the unrolled geodesic instead. `screen`: decide the clear NoWrap cases
// early; false computes them in full, as OpenSim does (for the test that the two agree).
WrapStatus wrap_cylinder(const WrapSurface &cylinder, const SimTK::Vec3 &p1, const SimTK::Vec3 &p2,
                         bool refine, bool exact_geodesic, WrapSegmentResult &out,
                         bool screen = true);

// Sphere, centred at the origin.
WrapStatus wrap_sphere(const WrapSurface &sphere, const SimTK::Vec3 &p1, const SimTK::Vec3 &p2,
                       WrapSegmentResult &out);

// Ellipsoid, centred at the origin, semi-axes along x, y, z. `geodesic`: the true shortest
// path, started from OpenSim's.
WrapStatus wrap_ellipsoid(const WrapSurface &ellipsoid, WrapMethod method, const SimTK::Vec3 &p1,
                          const SimTK::Vec3 &p2, bool geodesic, WrapSegmentResult &out);

// Torus: a ring of radius outer_radius in the local xy plane, tube radius inner_radius.
WrapStatus wrap_torus(const WrapSurface &torus, const SimTK::Vec3 &p1, const SimTK::Vec3 &p2,
                      bool refine, bool exact_geodesic, WrapSegmentResult &out);

}  // namespace sinew::path::internal
