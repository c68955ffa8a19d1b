// The ellipsoid (centred at the origin, semi-axes along x, y, z), as OpenSim 4.1's
// WrapEllipsoid decides and measures it. All work is done in coordinates scaled by
// 3 / (a + b + c), as OpenSim does. See wrap_kinds.h.
#include <algorithm>
#include <cmath>

#include "path/ellipsoid_closest.h"
#include "path/ellipsoid_fan.h"
#include "path/ellipsoid_geodesic.h"
#include "path/wrap_kinds.h"
#include "path/wrap_math.h"

namespace sinew::path::internal {

namespace {

constexpr double kMuBlendMin = 0.7073;  // below: the fan estimate only
constexpr double kMuBlendMax = 0.9;     // above: the axis-plane estimate only
constexpr double kSvBoundaryBlend = 0.3;
constexpr double kEllipsoidTiny = 1e-8;

// Solves A x = b for a symmetric 4x4 A by an LDL^T factorisation (A = J J^T plus damping on
// the diagonal, so no pivoting is needed); false on a zero pivot (A singular).
bool solve_symmetric4(const double A[4][4], const double b[4], double x[4]) {
    double L[4][4] = {}, d[4], inv_d[4];
    for (int k = 0; k < 4; ++k) {
        double dk = A[k][k];
        for (int j = 0; j < k; ++j) dk -= L[k][j] * L[k][j] * d[j];
        if (!(std::fabs(dk) >= 1e-300)) return false;
        d[k] = dk;
        inv_d[k] = 1.0 / dk;
        for (int i = k + 1; i < 4; ++i) {
            double v = A[i][k];
            for (int j = 0; j < k; ++j) v -= L[i][j] * L[k][j] * d[j];
            L[i][k] = v * inv_d[k];
        }
    }
    double y[4];
    for (int i = 0; i < 4; ++i) {
        y[i] = b[i];
        for (int j = 0; j < i; ++j) y[i] -= L[i][j] * y[j];
    }
    for (int i = 3; i >= 0; --i) {
        x[i] = y[i] * inv_d[i];
        for (int j = i + 1; j < 4; ++j) x[i] -= L[j][i] * x[j];
    }
    return true;
}

// x^100 by squaring (six multiplications instead of pow).
inline double power100(double x) {
    const double x2 = x * x, x4 = x2 * x2, x8 = x4 * x4, x16 = x8 * x8, x32 = x16 * x16;
    return x32 * x32 * x32 * x4;
}

// Moves r (starting on the surface) to the point where the line from p touches the ellipsoid
// (centred at the origin, semi-axes a), staying in the plane vs.x + vs4 = 0: a damped
// Gauss-Newton iteration on four residuals (plane, surface, tangent plane through r, tangent
// plane through p), as in OpenSim. OpenSim's centre offset m is zero here, and the Jacobian's
// constant and repeated entries are taken as such: 2 (2 r) / a^2 is exactly twice the surface
// normal 2 r / a^2, J J^T is symmetric, and its last row is (0, 0, 1, 1); each remaining
// operation is OpenSim's, in its order.
void ellipsoid_tangent(double pe, Vec3 &r, const Vec3 &p, const Vec3 &a, const Vec3 &vs,
                       double vs4) {
    if (std::fabs(pe) < 0.0001) {
        r = p;
        return;
    }
    const int max_outer = 50, max_inner = 1000;
    double alpha = 0.01;
    const Vec3 inv_a2(1.0 / sq(a[0]), 1.0 / sq(a[1]), 1.0 / sq(a[2]));
    Vec3 nr;  // the surface normal 2 r / a^2 at the current r
    for (int i = 0; i < 3; ++i) nr[i] = 2.0 * r[i] * inv_a2[i];
    double d1 = -dot3(nr, r);
    double e[4];
    auto residuals = [&]() {
        for (int i = 0; i < 3; ++i) nr[i] = 2.0 * r[i] * inv_a2[i];
        e[0] = dot3(vs, r) + vs4;
        e[1] = -1.0;
        for (int i = 0; i < 3; ++i) e[1] += sq(r[i]) * inv_a2[i];
        e[2] = dot3(nr, r) + d1;
        e[3] = dot3(nr, p) + d1;
        return sq(e[0]) + sq(e[1]) + sq(e[2]) + sq(e[3]);
    };
    Vec3 pm, np;  // the unit direction to p; the column 2 p / a^2, fixed
    unit_or_zero(p, pm);
    for (int i = 0; i < 3; ++i) np[i] = 2.0 * p[i] * inv_a2[i];
    double ssq_old = residuals();
    double ssq = ssq_old;
    for (int outer = 0; ssq > kEllipsoidTiny && outer < max_outer; ++outer) {
        // Rows 0..2 of the Jacobian (row 3 is (0, 0, 1, 1)); nr is current after residuals().
        double J[3][4];
        for (int i = 0; i < 3; ++i) {
            J[i][0] = vs[i];
            J[i][1] = nr[i];
            J[i][2] = 2.0 * nr[i];
            J[i][3] = np[i];
        }
        Vec3 pr;
        unit_or_zero(p - r, pr);
        const double pcos = dot3(pr, pm);
        const double damp = pcos > 0.1 ? 1.0 - power100(pcos) : 1.0;
        double g[4], JJ[4][4], diag[4], step[4] = {0, 0, 0, 0};
        for (int i = 0; i < 3; ++i) {
            g[i] = 0.0;
            for (int j = 0; j < 4; ++j) g[i] -= J[i][j] * e[j];
        }
        g[3] = -e[2] - e[3];
        for (int i = 0; i < 3; ++i) {
            for (int j = i; j < 3; ++j) {
                double v = 0.0;
                for (int k = 0; k < 4; ++k) v += J[i][k] * J[j][k];
                JJ[i][j] = JJ[j][i] = v;
            }
            JJ[i][3] = JJ[3][i] = J[i][2] + J[i][3];
        }
        JJ[3][3] = 2.0;
        for (int i = 0; i < 4; ++i) diag[i] = JJ[i][i];
        // Increase the damping until a step lowers the residual.
        for (int inner = 0; ssq >= ssq_old && inner < max_inner; ++inner) {
            for (int i = 0; i < 4; ++i) JJ[i][i] = diag[i] * (1.0 + alpha);
            double x[4];
            if (!solve_symmetric4(JJ, g, x)) x[0] = x[1] = x[2] = x[3] = 0.0;
            for (int i = 0; i < 4; ++i) step[i] = damp / 16.0 * x[i];
            for (int i = 0; i < 3; ++i) r[i] += step[i];
            d1 += step[3];
            ssq_old = ssq;
            ssq = residuals();
            alpha *= 4.0;
        }
        alpha /= 8.0;
        // Then lengthen the step while it keeps helping, and back off one.
        double grow = 0.5;
        for (int inner = 0; ssq <= ssq_old && inner < max_inner; ++inner) {
            grow *= 2.0;
            for (int i = 0; i < 3; ++i) r[i] += step[i] * grow;
            d1 += step[3] * grow;
            ssq_old = ssq;
            ssq = residuals();
        }
        for (int i = 0; i < 3; ++i) r[i] -= step[i] * grow;
        d1 -= step[3] * grow;
        ssq = residuals();
        ssq_old = ssq;
    }
}

// Length of the sampled surface path from r1 to r2 in the plane (vs, vs4), going the short way
// or (far_side) the long way; also returns the first and last interior samples. Lengths in
// scaled units. Returns the number of path points.
int ellipsoid_surface_path(const Vec3 &r1, const Vec3 &r2, const Vec3 &m, const Vec3 &a,
                           const Vec3 &vs, double vs4, bool far_side, double factor, double &length,
                           Vec3 &first_inner, Vec3 &last_inner) {
    const double seg = 0.001;  // OpenSim's sampling, 1 mm (model in metres)
    const double chord = (r1 - r2).norm() / factor;
    if (chord < seg) {
        length = chord * factor;
        return 2;
    }
    int pieces = static_cast<int>(chord / seg);
    if (pieces > 499) pieces = 499;
    const int interior = pieces - 1;

    int imax = 0;
    for (int i = 1; i < 3; ++i)
        if (std::fabs(vs[i]) > std::fabs(vs[imax])) imax = i;
    Vec3 u(0, 0, 0);
    u[imax] = 1.0;
    const double mu = (-dot3(vs, m) - vs4) / dot3(vs, u);
    const Vec3 a0 = m + mu * u;  // centre of the fan of rays, in the wrap plane
    Vec3 ar1, ar2;
    unit_or_zero(r1 - a0, ar1);
    unit_or_zero(r2 - a0, ar2);
    const double phi0 = std::acos(dot3(ar1, ar2));
    const double dphi = far_side ? -(2 * kPi - phi0) / pieces : phi0 / pieces;
    Vec3 vsz;
    unit_or_zero(cross3(ar1, ar2), vsz);
    const Vec3 vsy = cross3(vsz, ar1);

    Vec3 f2;
    for (int j = 0; j < 3; ++j) f2[j] = (a0[j] - m[j]) / a[j];
    const double cc = dot3(f2, f2) - 1.0;
    length = 0.0;
    Vec3 prev = r1;
    for (int i = 0; i < interior; ++i) {
        const double phi = (i + 1) * dphi;
        const Vec3 ray = std::cos(phi) * ar1 + std::sin(phi) * vsy;
        Vec3 f1;
        for (int j = 0; j < 3; ++j) f1[j] = ray[j] / a[j];
        const double aa = dot3(f1, f1);
        const double bb = 2.0 * dot3(f1, f2);
        const double reach = (-bb + std::sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa);
        const Vec3 s = a0 + reach * ray;
        if (i == 0) first_inner = s;
        if (i == interior - 1) last_inner = s;
        length += (s - prev).norm();
        prev = s;
    }
    length += (r2 - prev).norm();
    return pieces + 1;
}

// Starts for the geodesic search where OpenSim's own path is too far from the geodesic for
// Newton's method: the planar paths (as OpenSim lays them) in six planes through p1 and p2, each
// round both sides of the chord. Polishes each into a geodesic path and keeps the shortest.
// Scaled coordinates as in wrap_ellipsoid; `mid` is the chord's midpoint (inside), `n0` a
// normal of one plane through p1 and p2.
bool shortest_geodesic_from_planes(const Vec3 &dims, double factor, const Vec3 &P1, const Vec3 &P2,
                                   const Vec3 &a, double p1e, double p2e, const Vec3 &mid,
                                   const Vec3 &n0, WrapSegmentResult &out) {
    const Vec3 m(0, 0, 0), p1 = P1 * factor, p2 = P2 * factor;
    Vec3 chord;
    unit_or_zero(p2 - p1, chord);
    const Vec3 n1 = cross3(chord, n0);
    double best = kInf;
    for (int k = 0; k < 6; ++k) {
        const double phi = k * kPi / 6.0;
        const Vec3 vs = std::cos(phi) * n0 + std::sin(phi) * n1;
        const double vs4 = -dot3(vs, p1);
        Vec3 across;
        if (unit_or_zero(cross3(vs, chord), across) == 0.0) continue;
        for (double side : {1.0, -1.0}) {
            // Where the ray from the chord's midpoint across the chord leaves the surface.
            Vec3 f1, f2;
            for (int i = 0; i < 3; ++i) {
                f1[i] = side * across[i] / a[i];
                f2[i] = mid[i] / a[i];
            }
            const double aa = dot3(f1, f1), bb = 2.0 * dot3(f1, f2), cc = dot3(f2, f2) - 1.0;
            const double reach = (-bb + std::sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa);
            if (!std::isfinite(reach)) continue;
            Vec3 r1 = mid + reach * side * across, r2 = r1, w1, w2;
            ellipsoid_tangent(p1e, r1, p1, a, vs, vs4);
            ellipsoid_tangent(p2e, r2, p2, a, vs, vs4);
            double length = 0;
            ellipsoid_surface_path(r1, r2, m, a, vs, vs4, false, factor, length, w1, w2);
            Vec3 g1 = r1 / factor, g2;
            double arc = length / factor;
            if (!ellipsoid_geodesic_path(dims, P1, P2, g1, g2, arc)) continue;
            const double total = (P1 - g1).norm() + arc + (P2 - g2).norm();
            if (total < best) {
                best = total;
                out.r1 = g1;
                out.r2 = g2;
                out.arc_length = arc;
            }
        }
    }
    return best < kInf;
}

// Where the segment enters and leaves the ellipsoid (r1 nearer p1's end); false if it does not
// cut it. Scaled coordinates, centre m.
bool segment_cuts_ellipsoid(const Vec3 &p1, const Vec3 &p2, const Vec3 &m, const Vec3 &a, Vec3 &r1,
                            Vec3 &r2) {
    const Vec3 p21 = p1 - p2;  // from p2 to p1
    Vec3 f1, f2;
    for (int i = 0; i < 3; ++i) {
        f1[i] = p21[i] / a[i];
        f2[i] = (p2[i] - m[i]) / a[i];
    }
    const double aa = dot3(f1, f1), bb = 2.0 * dot3(f1, f2), cc = dot3(f2, f2) - 1.0;
    const double disc = sq(bb) - 4.0 * aa * cc;
    if (disc < 0.0) return false;
    const double l1 = (-bb + std::sqrt(disc)) / (2.0 * aa);
    const double l2 = (-bb - std::sqrt(disc)) / (2.0 * aa);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return false;
    r1 = p2 + l1 * p21;
    r2 = p2 + l2 * p21;
    return true;
}

// A surface point c1 that, with p1 and p2, fixes the wrap plane; fan_weight is the share of the
// fan estimate in it (-infinity: none), from_c1 whether the tangent searches start from it.
struct WrapPlanePoint {
    Vec3 c1{0, 0, 0};
    double fan_weight = -kInf;
    bool from_c1 = true;
};

// The fan estimate, blended with the axis-plane estimate c1 when mu lies between the blend
// limits: the average direction from chord samples to their nearest surface points.
void blend_fan_estimate(const Vec3 &a, const Vec3 &r1, const Vec3 &r12, double mu,
                        WrapPlanePoint &plane) {
    const Vec3 sv_mid = r1 + 0.5 * r12;
    Vec3 v_sum;
    if (!detail::fan_direction_sum_interpolated(a, r1, r12, v_sum))
        v_sum = fan_direction_sum(a, r1, r12);
    unit_or_zero(v_sum, v_sum);
    const Vec3 fan_c1 = sv_mid + v_sum;
    if (mu <= kMuBlendMin) {
        plane.c1 = nearest_on_ellipsoid(a, fan_c1);
        plane.fan_weight = 1.0;
        return;
    }
    const double tt = (mu - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
    const double one_minus = 1.0 - tt;
    const Vec3 fan_surface = nearest_on_ellipsoid(a, fan_c1);
    const Vec3 blend = tt * plane.c1 + one_minus * fan_surface;
    plane.c1 = nearest_on_ellipsoid(a, blend);
    plane.fan_weight = one_minus;
}

// OpenSim's three methods: the axis-plane estimate (where the chord crosses the coordinate
// plane normal to the axis most parallel to the segment), the fan estimate, or (hybrid) a blend
// of the two by that axis' share of the segment's direction; the midpoint method takes the
// surface point nearest the chord's middle.
WrapPlanePoint wrap_plane_point(WrapMethod method, const Vec3 &a, const Vec3 &m, const Vec3 &p21,
                                const Vec3 &r1, const Vec3 &r2) {
    WrapPlanePoint plane;
    if (method != WrapMethod::Hybrid && method != WrapMethod::Axial) {  // midpoint
        plane.c1 = nearest_on_ellipsoid(a, r1 + 0.5 * (r2 - r1));
        return plane;
    }
    const Vec3 r12 = r2 - r1;
    Vec3 mu;
    unit_or_zero(p21, mu);
    double t[3];
    Vec3 t_sv[3];
    for (int i = 0; i < 3; ++i) {
        mu[i] = std::fabs(mu[i]);
        t[i] = (m[i] - r1[i]) / r12[i];
        t_sv[i] = r1 + t[i] * r12;
    }
    int best = 0;
    for (int i = 1; i < 3; ++i)
        if (mu[i] > mu[best]) best = i;
    if (method == WrapMethod::Hybrid && mu[best] > kMuBlendMin) {
        // Fade the axis-plane estimate out when its crossing is near the chord's ends.
        double s = 1.0;
        if (t[best] < 0.0 || t[best] > 1.0)
            s = 0.0;
        else if (t[best] < kSvBoundaryBlend)
            s = t[best] / kSvBoundaryBlend;
        else if (t[best] > (1.0 - kSvBoundaryBlend))
            s = (1.0 - t[best]) / kSvBoundaryBlend;
        if (s < 1.0) mu[best] = kMuBlendMin + s * (mu[best] - kMuBlendMin);
    }
    if (method == WrapMethod::Axial || mu[best] > kMuBlendMin)
        plane.c1 = nearest_on_ellipsoid(a, t_sv[best], best);  // only the chosen plane's
    if (method == WrapMethod::Hybrid && mu[best] < kMuBlendMax)
        blend_fan_estimate(a, r1, r12, mu[best], plane);
    if (method == WrapMethod::Axial) plane.from_c1 = t[best] > 0.0 && t[best] < 1.0;
    return plane;
}

// Quadrant: flips c1 to the active side if needed (and restarts the tangent searches there).
void flip_to_active_side(const WrapSurface &ell, const Vec3 &m, const Vec3 &a,
                         WrapPlanePoint &plane, Vec3 &r1, Vec3 &r2) {
    const int ax = ell.wrap_axis;
    Vec3 &c1 = plane.c1;
    if (sign_of(c1[ax] - m[ax]) == ell.wrap_sign) return;
    const Vec3 orig_c1 = c1;
    c1[ax] = -c1[ax];
    r1 = r2 = c1;
    // OpenSim compares fan_weight with -infinity using a difference, which is never "equal";
    // so an axis-plane-only estimate is never blended here.
    double fan_weight = plane.fan_weight;
    if (fan_weight > 1.0) fan_weight = 1.0;
    if (fan_weight > 0.0) {
        const double bisection = (orig_c1[ax] + c1[ax]) / 2.0;
        c1[ax] = c1[ax] + fan_weight * (bisection - c1[ax]);
        c1 = nearest_on_ellipsoid(a, c1);
    }
}

// The surface path's length in the plane (vs, vs4); with a quadrant, round the far side if the
// short way doubles back along a straight segment (a wrong-way wrap).
double quadrant_surface_path(const WrapSurface &ell, const Vec3 &p1, const Vec3 &p2, const Vec3 &r1,
                             const Vec3 &r2, const Vec3 &m, const Vec3 &a, const Vec3 &vs,
                             double vs4, double factor) {
    bool far_side = false;
    double length = 0;
    for (;;) {
        Vec3 w1, w2;
        const int npts =
            ellipsoid_surface_path(r1, r2, m, a, vs, vs4, far_side, factor, length, w1, w2);
        if (ell.wrap_sign != 0 && npts > 2 && !far_side) {
            Vec3 r1p1, r1w1, r2p2, r2w2;
            unit_or_zero(p1 - r1, r1p1);
            unit_or_zero(w1 - r1, r1w1);
            unit_or_zero(p2 - r2, r2p2);
            unit_or_zero(w2 - r2, r2w2);
            if (dot3(r1p1, r1w1) > 0.0 || dot3(r2p2, r2w2) > 0.0) {
                far_side = true;
                continue;
            }
        }
        break;
    }
    return length;
}

}  // namespace

WrapStatus wrap_ellipsoid(const WrapSurface &ell, WrapMethod method, const Vec3 &P1, const Vec3 &P2,
                          bool geodesic, WrapSegmentResult &out) {
    const Vec3 &dims = ell.dimensions;
    const double factor = 3.0 / (dims[0] + dims[1] + dims[2]);
    const Vec3 p1 = P1 * factor, p2 = P2 * factor, m(0, 0, 0), a = dims * factor;

    double p1e = -1.0, p2e = -1.0;
    for (int i = 0; i < 3; ++i) {
        p1e += sq((p1[i] - m[i]) / a[i]);
        p2e += sq((p2[i] - m[i]) / a[i]);
    }
    if (p1e < -0.0001 || p2e < -0.0001) return WrapStatus::InsideRadius;

    const Vec3 p21 = p1 - p2;  // from p2 to p1
    Vec3 p1m, p2m;
    unit_or_zero(p1 - m, p1m);
    unit_or_zero(p2 - m, p2m);
    if (std::fabs(dot3(p1m, p2m) - 1.0) < 0.0001)
        return WrapStatus::NoWrap;  // ends collinear with centre
    Vec3 r1, r2;                    // entry and exit points of the segment, then the tangent points
    if (!segment_cuts_ellipsoid(p1, p2, m, a, r1, r2)) return WrapStatus::NoWrap;
    const Vec3 chord_mid = r1 + 0.5 * (r2 - r1);

    WrapPlanePoint plane = wrap_plane_point(method, a, m, p21, r1, r2);
    if (plane.from_c1) r1 = r2 = plane.c1;  // keeps the path on c1's side
    if (ell.wrap_sign != 0) flip_to_active_side(ell, m, a, plane, r1, r2);

    Vec3 vs;
    unit_or_zero(cross3(p21, p1 - plane.c1), vs);
    const double vs4 = -dot3(vs, plane.c1);
    ellipsoid_tangent(p1e, r1, p1, a, vs, vs4);
    ellipsoid_tangent(p2e, r2, p2, a, vs, vs4);
    const double length = quadrant_surface_path(ell, p1, p2, r1, r2, m, a, vs, vs4, factor);

    out.arc_length = length / factor;
    out.r1 = r1 / factor;
    out.r2 = r2 / factor;
    if (geodesic) {
        // The true shortest path, from OpenSim's; from other starts where that fails. If none
        // converges (design note 5), OpenSim's path stays, and the result says so.
        WrapSegmentResult g = out;
        if (ellipsoid_geodesic_path(dims, P1, P2, g.r1, g.r2, g.arc_length) ||
            shortest_geodesic_from_planes(dims, factor, P1, P2, a, p1e, p2e, chord_mid, vs, g))
            out = g;
        else
            out.geodesic_missed = true;
    }
    return WrapStatus::Mandatory;
}

}  // namespace sinew::path::internal
