// The torus, as OpenSim 4.1's WrapTorus reduces it to a cylinder. See wrap_kinds.h.
#include <algorithm>
#include <cmath>

#include "path/wrap_kinds.h"
#include "path/wrap_math.h"

namespace sinew::path::internal {

namespace {

// Torus (ring of radius outer_radius in the local xy plane, tube radius inner_radius): find the
// point of the ring closest to the segment's line, put a cylinder tangent to the ring there and
// wrap over that (inside the ring, OpenSim's "+x" of the cylinder).

double ring_residual(const Vec3 &a, const Vec3 &b, double ring, double u) {
    // OpenSim's residual (twice the ring term of the distance derivative; kept as is).
    const Vec3 d = b - a;
    const double mag = d.norm();
    const Vec3 n = d / mag;
    const double c2 = 2.0 * dot3(a, n);
    const double c3 = a[0] * n[0] + a[1] * n[1];
    const double c4 = n[0] * n[0] + n[1] * n[1];
    const double c5 = a[0] * a[0] + a[1] * a[1];
    return c2 + 2.0 * u -
           2.0 * ring * (2.0 * c4 * u + 2.0 * c3) / std::sqrt(u * u * c4 + 2.0 * c3 * u + c5);
}

// Root of ring_residual from u = 0 (OpenSim uses MINPACK's lmdif with 1e-4 tolerances; this
// uses a secant-Newton iteration to full precision).
double ring_root(const Vec3 &a, const Vec3 &b, double ring) {
    double u = 0.0;
    const double scale = std::max((b - a).norm(), ring);
    for (int it = 0; it < 100; ++it) {
        const double f = ring_residual(a, b, ring, u);
        if (!std::isfinite(f)) break;
        const double h = 1e-7 * scale;
        const double df =
            (ring_residual(a, b, ring, u + h) - ring_residual(a, b, ring, u - h)) / (2 * h);
        if (!(std::fabs(df) > 0)) break;
        double du = -f / df;
        const double limit = 0.5 * scale;
        if (du > limit) du = limit;
        if (du < -limit) du = -limit;
        u += du;
        if (std::fabs(du) < 1e-13 * scale) break;
    }
    return u;
}

}  // namespace

WrapStatus wrap_torus(const WrapSurface &tor, const Vec3 &p1, const Vec3 &p2, bool refine,
                      bool exact_geodesic, WrapSegmentResult &out) {
    const double ring = tor.outer_radius;
    const double mag = (p2 - p1).norm();
    if (!(mag > 0)) return WrapStatus::NoWrap;
    const double u1 = ring_root(p1, p2, ring);
    const Vec3 a1 = p1 + u1 * ((p2 - p1) / mag);
    const double dist1 =
        std::sqrt(dot3(a1, a1) + ring * ring - 2.0 * ring * std::sqrt(sq(a1[0]) + sq(a1[1])));
    const double u2 = ring_root(p2, p1, ring);
    const Vec3 a2 = p2 + u2 * ((p1 - p2) / mag);
    const double dist2 =
        std::sqrt(dot3(a2, a2) + ring * ring - 2.0 * ring * std::sqrt(sq(a2[0]) + sq(a2[1])));
    int better = 0;
    if (tor.wrap_sign != 0) {
        const int ax = tor.wrap_axis, sg = tor.wrap_sign;
        const bool ok1 = sign_of(a1[ax]) == sg, ok2 = sign_of(a2[ax]) == sg;
        if (ok1 && ok2)
            better = dist1 < dist2 ? 0 : 1;
        else if (ok1)
            better = 0;
        else if (ok2)
            better = 1;
        else
            return WrapStatus::NoWrap;
    } else {
        better = dist1 < dist2 ? 0 : 1;
    }
    const Vec3 &near_line = better == 0 ? a1 : a2;
    const double rho = std::sqrt(sq(near_line[0]) + sq(near_line[1]));
    const Vec3 on_ring(near_line[0] * ring / rho, near_line[1] * ring / rho, 0.0);

    // Cylinder frame C at the ring point: x towards the torus axis, y = -z of the torus.
    Vec3 cx;
    unit_or_zero(-on_ring, cx);
    const Vec3 cy(0, 0, -1);
    const Vec3 cz = cross3(cx, cy);
    auto to_cyl = [&](const Vec3 &p) {
        const Vec3 d = p - on_ring;
        return Vec3(dot3(cx, d), dot3(cy, d), dot3(cz, d));
    };
    auto from_cyl = [&](const Vec3 &q) { return on_ring + q[0] * cx + q[1] * cy + q[2] * cz; };

    WrapSurface cyl;
    cyl.type = WrapType::Cylinder;
    cyl.radius = tor.inner_radius;
    cyl.length = 10000.0;
    cyl.wrap_axis = 0;  // OpenSim's temporary cylinder is never finalized: its quadrant stays
    cyl.wrap_sign = 1;  // at the WrapObject defaults (axis x, sign +1), which is "+x".
    WrapSegmentResult cyl_out;
    const WrapStatus st =
        wrap_cylinder(cyl, to_cyl(p1), to_cyl(p2), refine, exact_geodesic, cyl_out);
    // OpenSim returns "wrapped" even when the cylinder does not wrap (with stale tangent
    // points and no surface path, so the path ignores it); this returns NoWrap instead.
    if (st != WrapStatus::Wrapped && st != WrapStatus::Mandatory) return WrapStatus::NoWrap;
    out.r1 = from_cyl(cyl_out.r1);
    out.r2 = from_cyl(cyl_out.r2);
    out.arc_length = cyl_out.arc_length;
    return WrapStatus::Wrapped;
}

}  // namespace sinew::path::internal
