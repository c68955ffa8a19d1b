// Wrap surfaces (cylinder, sphere, ellipsoid, torus): given the two ends of one straight path
// segment, expressed in the surface's own frame, decide whether the segment wraps and, if it
// does, return the two tangent points and the length of the surface path between them.
//
// The decision logic and the numerical methods follow OpenSim 4.1's WrapCylinder, WrapSphere,
// WrapEllipsoid and WrapTorus (Peter Loan's SIMM algorithms), re-implemented here so that the
// lengths agree with OpenSim to rounding. Everything is a pure function of its arguments: no
// state carries over from one call to the next, nothing allocates.
#pragma once
#include <SimTKcommon.h>

#include "model/model_spec.h"

namespace sinew::path {

// OpenSim's WrapObject::WrapAction codes, in its order (the order matters: the path code
// treats "> 0" as "wrap information present").
enum class WrapStatus { NoWrap = 0, InsideRadius = 1, Wrapped = 2, Mandatory = 3 };

// One wrap surface, as plain data in its own frame W. The placement X_BW (W in the body B)
// is kept by the caller.
struct WrapSurface {
    WrapType type = WrapType::Cylinder;
    double radius = 0;                // cylinder, sphere
    double length = 0;                // cylinder
    SimTK::Vec3 dimensions{0, 0, 0};  // ellipsoid semi-axes
    double inner_radius = 0;          // torus tube radius
    double outer_radius = 0;          // torus ring radius
    // Quadrant: wrap_sign 0 means "all"; otherwise wrapping is constrained to the half space
    // where sign(coordinate wrap_axis) == wrap_sign.
    int wrap_axis = 0;
    int wrap_sign = 0;
};

struct WrapSegmentResult {
    SimTK::Vec3 r1{0, 0, 0};  // tangent point nearer the segment's first end, in W
    SimTK::Vec3 r2{0, 0, 0};  // tangent point nearer the segment's second end, in W
    double arc_length = 0;    // length of the surface path from r1 to r2
    // With ellipsoid_geodesic: no geodesic was found, and this is OpenSim's path instead.
    bool geodesic_missed = false;
};

// Tuning that differs between OpenSim releases.
struct WrapOptions {
    // OpenSim 4.4 and later skip the cylinder's tangent-point refinement when a path has a
    // single wrap and no visualizer (opensim-core PR #3125). OpenSim 4.1 always refines.
    bool skip_cylinder_refinement = false;
    // Place the cylinder's tangent points on the exact geodesic (the cylinder unrolled), rather
    // than OpenSim's iterative refinement to within 0.1 degree of tangency. The geodesic makes
    // the forces along the segments equal -T dL/dq exactly; OpenSim's tangent points are off
    // by a small fraction of the moment arm, enough to change a simulation's result visibly
    // (docs/design_notes.md item 5), so the default stays OpenSim's.
    bool cylinder_geodesic = false;
    // Replace the ellipsoid's planar "hybrid" path by the true shortest path (a surface
    // geodesic between tangent segments; ellipsoid_geodesic.h), started from OpenSim's path.
    // OpenSim's path is kept where the geodesic search does not converge.
    bool ellipsoid_geodesic = false;
};

// Parses OpenSim's quadrant names ("all", "x", "+x", "-x", "X", ...). Returns false if the
// name is not one OpenSim accepts.
bool parse_quadrant(const std::string &name, int &wrap_axis, int &wrap_sign);

// Wraps the segment p1 -> p2 (both in W) over the surface. `single_wrap` is true when the path
// has exactly one PathWrap (used only with skip_cylinder_refinement). Fills `out` only when the
// return value is Wrapped or Mandatory.
WrapStatus wrap_segment(const WrapSurface &surface, WrapMethod method, const SimTK::Vec3 &p1,
                        const SimTK::Vec3 &p2, bool single_wrap, const WrapOptions &options,
                        WrapSegmentResult &out);

namespace detail {
// The cylinder without its early NoWrap decisions (every case computed in full, as OpenSim
// does); wrap_segment must give the same answer bit for bit. Exposed for tests.
WrapStatus wrap_cylinder_unscreened(const WrapSurface &cylinder, const SimTK::Vec3 &p1,
                                    const SimTK::Vec3 &p2, bool refine, bool exact_geodesic,
                                    WrapSegmentResult &out);

// OpenSim's test that the cylinder's refined path meets its surface tangentially: the angles
// whose cosines are a and b (the segment to the tangent point and the helix's first piece,
// against the axis) within 0.1 degree, |acos a - acos b| <= 0.1 deg, decided without arc cosines
// where a bound settles it and with them otherwise; the same answer as the arc cosines' for
// every a and b. Exposed for tests.
bool cylinder_tangency_within(double a, double b);

// The sum, over the 298 samples r1 + (j / 300) r12 (j = 1..298) of a chord inside the
// ellipsoid with these semi-axes (centred at the origin), of the unit vectors to the samples'
// closest surface points: the ellipsoid "hybrid" method's fan, by interpolation. Returns false
// where the interpolant cannot be trusted (wrap_segment then sums the samples one by one).
// Exposed for tests.
bool fan_direction_sum_interpolated(const SimTK::Vec3 &semi_axes, const SimTK::Vec3 &r1,
                                    const SimTK::Vec3 &r12, SimTK::Vec3 &sum);
}  // namespace detail

}  // namespace sinew::path
