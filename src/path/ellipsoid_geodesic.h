// The shortest path from p1 over an ellipsoid to p2: a straight segment to the tangent point
// r1, a geodesic of the surface from r1 to r2, a straight segment on to p2, each joint smooth.
// Being a true shortest path, its length's gradient is carried by the end segments alone
// (envelope property): tensions along the segments then apply exactly -T dL/dq, which
// OpenSim's planar "hybrid" path does not (it is off by millimetres of moment arm on arm26).
//
// Found by shooting: from a guess of r1 and the arc length (OpenSim's hybrid path), Newton's
// method moves r1 over the surface and changes the length until the segment from p1 is tangent
// at r1 and the geodesic, integrated from r1 in that segment's direction, ends at a point r2
// whose tangent line passes through p2. A pure function of its arguments; allocates nothing.
#pragma once
#include <SimTKcommon.h>

namespace sinew::path {

// `semi_axes` of the ellipsoid (centred at the origin, axes along x, y, z); p1, p2 outside it,
// in its frame. On entry r1, r2 and arc_length hold the guess; on success (true) they hold the
// geodesic path. On failure (no convergence) they are left as they came.
bool ellipsoid_geodesic_path(const SimTK::Vec3 &semi_axes, const SimTK::Vec3 &p1,
                             const SimTK::Vec3 &p2, SimTK::Vec3 &r1, SimTK::Vec3 &r2,
                             double &arc_length);

}  // namespace sinew::path
