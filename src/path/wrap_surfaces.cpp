// Wrap surface algorithms. See wrap_surfaces.h. The structure (which candidate tangent point
// is chosen, which tolerances, which iteration) mirrors OpenSim 4.1 so that path lengths agree;
// comments note where OpenSim's behaviour is surprising and kept on purpose.
#include "path/wrap_surfaces.h"

#include <cmath>
#include <limits>

#include "path/ellipsoid_geodesic.h"

namespace sinew::path {

using SimTK::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// SIMM's "equal within round-off" threshold.
constexpr double kRoundoff = 2e-13;
constexpr double kLineEpsilon = 1e-5;

inline double sq(double x) {
    return x * x;
}
inline int sign_of(double x) {
    return x >= 0.0 ? 1 : -1;
}
inline double dot3(const Vec3 &a, const Vec3 &b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 cross3(const Vec3 &a, const Vec3 &b) {
    return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}
inline double dist_sq(const Vec3 &a, const Vec3 &b) {
    return sq(b[0] - a[0]) + sq(b[1] - a[1]) + sq(b[2] - a[2]);
}

// Unit vector of v into out (zero if v is zero); returns |v|.
double unit_or_zero(const Vec3 &v, Vec3 &out) {
    const double mag = std::sqrt(dot3(v, v));
    if (mag == 0.0) {
        out = Vec3(0, 0, 0);
        return 0.0;
    }
    const double inv = 1.0 / mag;
    out = Vec3(inv * v[0], inv * v[1], inv * v[2]);
    return mag;
}

// Foot of the perpendicular from pt to the line through line_pt with direction line_dir (any
// length); t is the parameter along line_dir in units of |line_dir|.
void foot_on_line(const Vec3 &pt, const Vec3 &line_pt, const Vec3 &line_dir, Vec3 &foot,
                  double &t) {
    Vec3 to_pt, dir;
    const double mag = unit_or_zero(pt - line_pt, to_pt);
    const double dir_mag = unit_or_zero(line_dir, dir);
    t = dot3(to_pt, dir) * mag;
    foot = line_pt + t * dir;
    t = t / dir_mag;
}

double det3(const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Closest points between the lines p1-p2 and p3-p4: q1 = p1 + s (p2 - p1) and q2 = p3 + t (p4 -
// p3). Returns false (and NaN parameters) for parallel lines.
bool closest_between_lines(const Vec3 &p1, const Vec3 &p2, const Vec3 &p3, const Vec3 &p4, Vec3 &q1,
                           double &s, Vec3 &q2, double &t) {
    Vec3 d1, d2;
    const double len1 = unit_or_zero(p2 - p1, d1);
    const double len2 = unit_or_zero(p4 - p3, d2);
    const Vec3 n = cross3(d1, d2);
    const double denom = dot3(n, n);
    if (std::fabs(denom) <= kRoundoff) {
        s = t = kNaN;
        return false;
    }
    double m[3][3] = {
        {p3[0] - p1[0], p3[1] - p1[1], p3[2] - p1[2]}, {d1[0], d1[1], d1[2]}, {n[0], n[1], n[2]}};
    t = det3(m) / denom;
    q2 = p3 + t * d2;
    m[1][0] = d2[0];
    m[1][1] = d2[1];
    m[1][2] = d2[2];
    s = det3(m) / denom;
    q1 = p1 + s * d1;
    s /= len1;
    t /= len2;
    return true;
}

// Intersection of the segment a-b with the plane n.x + d = 0 (with SIMM's slack at the ends).
bool segment_meets_plane(const Vec3 &a, const Vec3 &b, const Vec3 &n, double d, Vec3 &hit) {
    const Vec3 ab = b - a;
    const double along = dot3(ab, n);
    if (std::fabs(along) < kLineEpsilon) return false;
    const double t = (-d - n[0] * a[0] - n[1] * a[1] - n[2] * a[2]) / along;
    if (t < -kLineEpsilon || t > 1.0 + kLineEpsilon) return false;
    hit = Vec3(a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]);
    return true;
}

// ---------------------------------------------------------------------------------------------
// Cylinder (axis = local z, centred at the origin)

const Vec3 kAxisPoint(0, 0, -1);
const Vec3 kAxisDir(0, 0, 1);

// OpenSim's refinement of the helical path slides each tangent point r along its generator,
// r += 1.5 (q - r), where q is the generator's point nearest the line from the path point p to
// the helix's first 2 mm sample w past r, until the segment p-r and the piece r-w meet the axis
// at angles within 0.1 degree of each other. Only the heights of the tangent points change, so
// this works on heights: the angle turned is computed once, and the samples' directions again
// only when the number of pieces changes.

// One tangent point's refinement. Its position around the axis, its path point p and, while
// the number of 2 mm pieces stays the same, the helix sample w's position around the axis are
// fixed; so the horizontal parts of both angles' vectors, and where the line p-w passes the
// generator, are computed once per piece count and only the heights move. The arithmetic is
// the same, operation for operation, as evaluating the full vectors every step.
struct RefinedTangent {
    Vec3 p;
    double rx = 0, ry = 0;
    double h_in = 0;               // |(r - p) horizontal|^2
    double h_out = 0;              // |(w - r) horizontal|^2
    double horizontal = 0, s = 0;  // |(w - p) horizontal|^2; the foot parameter along p-w

    RefinedTangent(const Vec3 &path_point, double x, double y) : p(path_point), rx(x), ry(y) {
        const double x_in = rx - p[0], y_in = ry - p[1];
        h_in = x_in * x_in + y_in * y_in;
    }
    // The sample w's position around the axis (wx, wy).
    void set_sample(double wx, double wy) {
        const double x_out = wx - rx, y_out = wy - ry;
        h_out = x_out * x_out + y_out * y_out;
        const double dx = wx - p[0], dy = wy - p[1];
        horizontal = dx * dx + dy * dy;
        s = horizontal > 0.0 ? ((rx - p[0]) * dx + (ry - p[1]) * dy) / horizontal : 0.0;
    }
    // OpenSim's step r += 1.5 (q - r) for the tangent point at height rz with the sample at
    // height wz; returns false, leaving rz, when the path already meets the surface
    // tangentially there (or the step is undefined).
    bool step(double &rz, double wz) const {
        const double z_in = rz - p[2];
        const double mag_in = std::sqrt(h_in + z_in * z_in);
        const double cos_in = mag_in == 0.0 ? 0.0 : z_in / mag_in;
        const double z_out = wz - rz;
        const double mag_out = std::sqrt(h_out + z_out * z_out);
        const double cos_out = mag_out == 0.0 ? 0.0 : z_out / mag_out;
        const double threshold = 0.1 * kPi / 180.0;
        // |acos a - acos b| >= |a - b|: the arc cosines are needed only near the threshold.
        const bool clearly_off = std::fabs(cos_in) <= 1.0 && std::fabs(cos_out) <= 1.0 &&
                                 std::fabs(cos_in - cos_out) > threshold;
        if (!clearly_off && !(std::fabs(std::acos(cos_in) - std::acos(cos_out)) > threshold))
            return false;
        // The generator's point nearest the line p-w: where the line's horizontal projection
        // passes closest to the generator's foot.
        const double dz = wz - p[2];
        if (dz == 0.0 || !(horizontal > kRoundoff * (horizontal + dz * dz))) return false;
        rz += 1.5 * (p[2] + s * dz - rz);
        return true;
    }
};

// The helical surface path between tangent points r1 and r2 (refining them as OpenSim does).
double helix_path(double radius, const Vec3 &p1, const Vec3 &p2, bool long_way, bool refine,
                  Vec3 &r1, Vec3 &r2);

// The exact geodesic: unrolled, the cylinder is a plane and the path from p1 over the surface
// to p2 a straight line, so the tangent points' heights divide the height difference in
// proportion to the unrolled horizontal distances. r1 and r2 keep their positions around the
// axis (the tangent points of the projection normal to the axis); their heights are set here.
// Being a true shortest path, its length's gradient is the segments' unit vectors (envelope
// property), so tensions along the segments apply exactly the generalized forces -T dL/dq.
double geodesic_helix(double radius, const Vec3 &p1, const Vec3 &p2, bool long_way, Vec3 &r1,
                      Vec3 &r2) {
    const double d1 = std::hypot(p1[0] - r1[0], p1[1] - r1[1]);
    const double d2 = std::hypot(p2[0] - r2[0], p2[1] - r2[1]);
    const double c =
        (r1[0] * r2[0] + r1[1] * r2[1]) / (std::hypot(r1[0], r1[1]) * std::hypot(r2[0], r2[1]));
    double theta = std::acos(std::max(-1.0, std::min(1.0, c)));
    if (long_way) theta = 2.0 * kPi - theta;
    const double arc = radius * theta;
    const double horizontal = d1 + arc + d2;
    const double dz = p2[2] - p1[2];
    if (!(horizontal > 0)) return 0.0;
    r1[2] = p1[2] + dz * d1 / horizontal;
    r2[2] = p1[2] + dz * (d1 + arc) / horizontal;
    return std::hypot(arc, dz * arc / horizontal);
}

double helix_path(double radius, const Vec3 &p1, const Vec3 &p2, bool long_way, bool refine,
                  Vec3 &r1, Vec3 &r2) {
    // The tangent points' directions from the axis, and the angle turned between them.
    const double ux = r1[0] / radius, uy = r1[1] / radius;
    const double vx = r2[0] / radius, vy = r2[1] / radius;
    const double c = (ux * vx + uy * vy) / (std::hypot(ux, uy) * std::hypot(vx, vy));
    double theta = std::acos(std::max(-1.0, std::min(1.0, c)));
    if (long_way) theta = 2.0 * kPi - theta;
    const double arc = radius * theta;
    const double turn = ux * vy - uy * vx;  // > 0: from r1 to r2 anticlockwise about +z
    const double spin = (long_way ? -1.0 : 1.0) * (turn > 0.0 ? 1.0 : -1.0);
    RefinedTangent side1(p1, r1[0], r1[1]), side2(p2, r2[0], r2[1]);
    int pieces_sampled = -1;
    double t1 = 0;
    double length = 0;
    for (int iteration = 0;; ++iteration) {
        const double axial = r2[2] - r1[2];
        length = std::sqrt(arc * arc + axial * axial);
        if (!refine || iteration >= 100) break;
        // OpenSim samples the helix in 2 mm pieces and checks tangency at the second sample.
        const int pieces = static_cast<int>(length / 0.002);
        if (pieces < 2) break;
        if (turn == 0.0) break;  // OpenSim gets NaN: no refinement
        if (pieces != pieces_sampled) {
            t1 = 1.0 / pieces;
            const double cos1 = std::cos(spin * t1 * theta), sin1 = std::sin(spin * t1 * theta);
            const double cos2 = std::cos(spin * (1.0 - t1) * theta);
            const double sin2 = std::sin(spin * (1.0 - t1) * theta);
            side1.set_sample(radius * (cos1 * ux - sin1 * uy), radius * (sin1 * ux + cos1 * uy));
            side2.set_sample(radius * (cos2 * ux - sin2 * uy), radius * (sin2 * ux + cos2 * uy));
            pieces_sampled = pieces;
        }
        const double w1z = r1[2] + t1 * axial, w2z = r1[2] + (1.0 - t1) * axial;
        const bool moved1 = side1.step(r1[2], w1z);
        const bool moved2 = side2.step(r2[2], w2z);
        if (!moved1 && !moved2) break;
    }
    return length;
}

// Tangent point candidates from p (outside the cylinder) in the plane normal to the axis
// through p. Returns the distance from p to the axis.
double cylinder_tangents(double radius, const Vec3 &p, const Vec3 &foot, Vec3 &ta, Vec3 &tb) {
    Vec3 out;
    const double dist = unit_or_zero(p - foot, out);
    const double sin_theta = radius / dist;
    const double h = radius * sin_theta;
    const Vec3 base = foot + h * out;
    const double w = std::sqrt(radius * radius - h * h);
    const Vec3 side = cross3(kAxisDir, out);
    ta = base + w * side;
    tb = base - w * side;
    return dist;
}

// `screen`: decide the clear NoWrap cases early (below); false computes them in full, as
// OpenSim does (for the test that the two agree).
WrapStatus wrap_cylinder(const WrapSurface &cyl, const Vec3 &p1, const Vec3 &p2, bool refine,
                         bool exact_geodesic, WrapSegmentResult &out, bool screen = true) {
    const double radius = cyl.radius;
    const double rr = radius * radius;
    WrapStatus status = WrapStatus::Wrapped;
    const bool constrained = cyl.wrap_sign != 0;
    const int ax = cyl.wrap_axis;
    const int sg = cyl.wrap_sign;
    bool far_side = false, long_way = false;

    if (sq(p1[0]) + sq(p1[1]) < rr || sq(p2[0]) + sq(p2[1]) < rr) return WrapStatus::InsideRadius;

    if (screen && !constrained) {
        // Without a quadrant only a segment that cuts the cylinder wraps (the test below). The
        // segment's line passes the axis at the distance of its projection normal to the axis
        // from the origin, and its nearest point is at the projection's foot; when either
        // clearly rules out a cut (margins far above the rounding below), it is NoWrap already.
        const double dx = p2[0] - p1[0], dy = p2[1] - p1[1];
        const double dd = dx * dx + dy * dy;
        const double across = p1[0] * dy - p1[1] * dx;    // distance * sqrt(dd)
        const double along = -(p1[0] * dx + p1[1] * dy);  // foot parameter * dd
        const double slack =
            1e-9 * (dd + (std::fabs(p1[0]) + std::fabs(p1[1])) * (std::fabs(dx) + std::fabs(dy)));
        if (across * across >= rr * dd * (1.0 + 1e-9) || along <= -slack || along >= dd + slack)
            return WrapStatus::NoWrap;
    }

    // Closest approach of the segment to the cylinder's finite axis.
    const Vec3 axis_lo(0, 0, -0.5 * cyl.length), axis_hi(0, 0, 0.5 * cyl.length);
    Vec3 near_seg(kNaN, kNaN, kNaN), near_axis(kNaN, kNaN, kNaN);
    double t_seg = kNaN, t_axis = kNaN;
    closest_between_lines(p1, p2, axis_lo, axis_hi, near_seg, t_seg, near_axis, t_axis);
    const bool crosses = dist_sq(near_seg, near_axis) < rr && t_seg > 0.0 && t_seg < 1.0;

    if (!constrained) {
        if (crosses)
            status = WrapStatus::Mandatory;
        else
            return WrapStatus::NoWrap;
    }

    if (constrained && (sign_of(p1[ax]) == sg || sign_of(p2[ax]) == sg)) {
        // At least one end on the active side: wrap if the segment cuts the cylinder, or if it
        // passes the inactive side with its ends on opposite sides.
        if (crosses) {
            status = WrapStatus::Mandatory;
        } else if (sign_of(p1[ax]) != sign_of(p2[ax]) && sign_of(near_seg[ax]) != sg) {
            status = WrapStatus::Wrapped;
        } else {
            return WrapStatus::NoWrap;
        }
    }
    // (With both ends on the inactive side OpenSim goes on and wraps over the active side.)

    // OpenSim gives up when both tangent points end beyond the cylinder's ends (the check
    // below). Their heights are known to lie within the ends' heights widened by their
    // difference D on each side (each starts at its own end's height and slides only to within
    // D of the other's), so when that whole band is beyond one end the answer is already NoWrap,
    // without computing them. The margin covers the rounding of the full computation.
    const double half = cyl.length / 2.0;
    if (screen) {
        const double lo = std::min(p1[2], p2[2]), hi = std::max(p1[2], p2[2]);
        const double margin = 1e-9 * (1.0 + half + std::fabs(lo) + std::fabs(hi));
        if (2.0 * lo - hi > half + margin || 2.0 * hi - lo < -half - margin)
            return WrapStatus::NoWrap;
    }

    Vec3 foot1, foot2;
    double t;
    foot_on_line(p1, kAxisPoint, kAxisDir, foot1, t);
    foot_on_line(p2, kAxisPoint, kAxisDir, foot2, t);
    Vec3 r1a, r1b, r2a, r2b;
    const double d1 = cylinder_tangents(radius, p1, foot1, r1a, r1b);
    const double d2 = cylinder_tangents(radius, p2, foot2, r2a, r2b);

    Vec3 r1, r2;
    if (constrained) {
        const Vec3 r1am = r1a - foot1, r1bm = r1b - foot1, r2am = r2a - foot2, r2bm = r2b - foot2;
        // OpenSim compares the angles alpha = acos(cos_alpha) and beta = acos(cos_beta). The
        // arc cosine decreases with a slope of at least 1, so cosines more than 1e-12 apart
        // already decide it (its rounding is far smaller); closer ones take the arc cosines.
        const double cos_alpha = dot3(r1am, r2bm) / (r1am.norm() * r2bm.norm());
        const double cos_beta = dot3(r1bm, r2am) / (r1bm.norm() * r2am.norm());
        const bool decided = std::fabs(cos_alpha) <= 1.0 && std::fabs(cos_beta) <= 1.0 &&
                             std::fabs(cos_alpha - cos_beta) > 1e-12;
        const bool alpha_gt_beta =
            decided ? cos_alpha < cos_beta : std::acos(cos_alpha) > std::acos(cos_beta);
        const bool a1_on = sign_of(r1a[ax]) == sg, b1_on = sign_of(r1b[ax]) == sg;
        const bool a2_on = sign_of(r2a[ax]) == sg, b2_on = sign_of(r2b[ax]) == sg;
        // Two pairings are possible: (r1b, r2a) and (r1a, r2b). "far" tells whether the chosen
        // pairing goes round the side away from the segment.
        auto pick_ba = [&](bool far_if_alpha_gt_beta) {
            r1 = r1b;
            r2 = r2a;
            far_side = alpha_gt_beta == far_if_alpha_gt_beta;
        };
        auto pick_ab = [&](bool far_if_alpha_gt_beta) {
            r1 = r1a;
            r2 = r2b;
            far_side = alpha_gt_beta == far_if_alpha_gt_beta;
        };
        if (a1_on && b1_on) {
            if (a2_on)
                pick_ba(false);
            else
                pick_ab(true);
        } else if (a1_on && !b1_on) {
            pick_ab(true);
        } else if (!a1_on && b1_on) {
            pick_ba(false);
        } else {
            if (a2_on) {
                pick_ba(false);
            } else if (b2_on) {
                pick_ab(true);
            } else if (alpha_gt_beta) {  // no candidate on the active side
                r1 = r1a;
                r2 = r2b;
                far_side = true;
            } else {
                r1 = r1b;
                r2 = r2a;
                far_side = true;
            }
        }
        const Vec3 along_path = (r1 - p1) + (r2 - p2);
        const Vec3 along_radii = (r1 - foot1) + (r2 - foot2);
        if (dot3(along_radii, along_path) < 0.0) long_way = true;
    } else {
        Vec3 u1a, u1b, u2a, u2b;
        unit_or_zero(r1a - foot1, u1a);
        unit_or_zero(r1b - foot1, u1b);
        unit_or_zero(r2a - foot2, u2a);
        unit_or_zero(r2b - foot2, u2b);
        const double c_aa = dot3(u1a, u2a), c_ab = dot3(u1a, u2b), c_ba = dot3(u1b, u2a),
                     c_bb = dot3(u1b, u2b);
        // The pairing with the smallest angle between the radii (the short way round).
        if (c_aa > c_ab && c_aa > c_ba && c_aa > c_bb) {
            r1 = r1a;
            r2 = r2a;
        } else if (c_ab > c_ba && c_ab > c_bb) {
            r1 = r1a;
            r2 = r2b;
        } else if (c_ba > c_bb) {
            r1 = r1b;
            r2 = r2a;
        } else {
            r1 = r1b;
            r2 = r2b;
        }
    }

    // The apex: where the path crosses the cylinder's "top" edge. A point on the segment split
    // in the ratio of the ends' distances to the axis, lifted to the surface.
    const double split = d1 / (d1 + d2);
    const Vec3 mid = p1 + split * (p2 - p1);
    Vec3 mid_foot;
    foot_on_line(mid, kAxisPoint, kAxisDir, mid_foot, t);
    Vec3 l1, l2, plane_n;
    unit_or_zero(p1 - mid_foot, l1);
    unit_or_zero(p2 - mid_foot, l2);
    unit_or_zero(cross3(l1, l2), plane_n);
    Vec3 up1, up2;
    unit_or_zero(cross3(kAxisDir, plane_n), up1);
    unit_or_zero(cross3(plane_n, kAxisDir), up2);
    const Vec3 apex1 = mid_foot + radius * up1;
    const Vec3 apex2 = mid_foot + radius * up2;
    const bool first_nearer = dist_sq(mid, apex1) < dist_sq(mid, apex2);
    const Vec3 apex = (first_nearer != far_side) ? apex1 : apex2;

    // Slide the preliminary tangent points along their generators onto the plane through p1,
    // p2 and the apex.
    Vec3 e1, e2, n;
    unit_or_zero(p1 - apex, e1);
    unit_or_zero(p2 - apex, e2);
    unit_or_zero(cross3(e1, e2), n);
    const double d = -(p1[0] * n[0] + p1[1] * n[1] + p1[2] * n[2]);
    Vec3 hit1, hit2;
    const bool slide1 = segment_meets_plane(r1 - 10.0 * kAxisDir, r1 + 10.0 * kAxisDir, n, d, hit1);
    const bool slide2 = segment_meets_plane(r2 - 10.0 * kAxisDir, r2 + 10.0 * kAxisDir, n, d, hit2);
    // OpenSim projects onto the line through foot1 with direction foot2 (a position used as a
    // direction; along the axis unless foot2 is at the origin). Kept as is.
    if (slide1) {
        Vec3 proj;
        foot_on_line(hit1, foot1, foot2, proj, t);
        if (dist_sq(proj, foot2) < dist_sq(foot1, foot2)) r1 = hit1;
    }
    if (slide2) {
        Vec3 proj;
        foot_on_line(hit2, foot1, foot2, proj, t);
        if (dist_sq(proj, foot1) < dist_sq(foot2, foot1)) r2 = hit2;
    }

    double geodesic_arc = 0;
    if (exact_geodesic) geodesic_arc = geodesic_helix(radius, p1, p2, long_way, r1, r2);
    // Tangent points both beyond the cylinder's ends: no wrap.
    if ((r1[2] < -half || r1[2] > half) && (r2[2] < -half || r2[2] > half))
        return WrapStatus::NoWrap;

    out.arc_length =
        exact_geodesic ? geodesic_arc : helix_path(radius, p1, p2, long_way, refine, r1, r2);
    out.r1 = r1;
    out.r2 = r2;
    return status;
}

// ---------------------------------------------------------------------------------------------
// Sphere (centred at the origin)

WrapStatus wrap_sphere(const WrapSurface &sph, const Vec3 &p1, const Vec3 &p2,
                       WrapSegmentResult &out) {
    const double R = sph.radius;
    WrapStatus status = WrapStatus::Wrapped;
    bool far_side = false;
    const double d1 = p1.norm(), d2 = p2.norm();
    if (d1 < R || d2 < R) return WrapStatus::InsideRadius;

    // The sphere wraps only a segment that cuts it (also when a quadrant is set).
    const Vec3 ri = p1 - p2;
    const Vec3 mp = -p2;
    const double a = dot3(ri, ri);
    const double b = -2.0 * dot3(mp, ri);
    const double c = dot3(mp, mp) - R * R;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return WrapStatus::NoWrap;
    const double l1 = (-b + std::sqrt(disc)) / (2.0 * a);
    const double l2 = (-b - std::sqrt(disc)) / (2.0 * a);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return WrapStatus::NoWrap;
    if (l1 < l2) return WrapStatus::NoWrap;

    Vec3 dir21, n2;
    unit_or_zero(ri, dir21);  // from p2 towards p1
    unit_or_zero(p2, n2);
    Vec3 plane_normal = cross3(dir21, n2);
    if (plane_normal.norm() < 1e-5) {
        // The segment passes (almost) through the centre. OpenSim reuses the previous call's
        // tangent points here; this code has no history, so it picks a fixed plane containing
        // the segment instead.
        const Vec3 trial = std::fabs(dir21[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
        plane_normal = cross3(dir21, trial);
    }
    Vec3 nrm;
    unit_or_zero(plane_normal, nrm);

    // Tangent candidates from each end, in the plane through the segment and the centre.
    auto tangents = [&](const Vec3 &p, double dist, Vec3 &ta, Vec3 &tb) {
        Vec3 y;
        unit_or_zero(-p, y);
        const Vec3 z = cross3(nrm, y);
        const double ang = std::asin(R / dist);
        const double reach = dist * std::cos(ang);
        ta = p + reach * (std::cos(ang) * y - std::sin(ang) * z);
        tb = p + reach * (std::cos(ang) * y + std::sin(ang) * z);
    };
    Vec3 r1a, r1b, r2a, r2b;
    tangents(p1, d1, r1a, r1b);
    tangents(p2, d2, r2a, r2b);
    Vec3 u1a, u1b, u2a, u2b;
    unit_or_zero(r1a, u1a);
    unit_or_zero(r1b, u1b);
    unit_or_zero(r2a, u2a);
    unit_or_zero(r2b, u2b);

    Vec3 r1, r2, r1_other, r2_other;
    {
        const double j1 = dot3(u1a, u2a), j2 = dot3(u1a, u2b), j3 = dot3(u1b, u2a),
                     j4 = dot3(u1b, u2b);
        if (j1 > j2 && j1 > j3 && j1 > j4) {
            r1 = r1a, r2 = r2a, r1_other = r1b, r2_other = r2b;
        } else if (j2 > j3 && j2 > j4) {
            r1 = r1a, r2 = r2b, r1_other = r1b, r2_other = r2a;
        } else if (j3 > j4) {
            r1 = r1b, r2 = r2a, r1_other = r1a, r2_other = r2b;
        } else {
            r1 = r1b, r2 = r2b, r1_other = r1a, r2_other = r2a;
        }
    }

    if (sph.wrap_sign != 0) {
        const int ax = sph.wrap_axis, sg = sph.wrap_sign;
        if (sign_of(p1[ax]) == sg || sign_of(p2[ax]) == sg) {
            Vec3 foot;
            double tt;
            foot_on_line(Vec3(0, 0, 0), p1, dir21, foot, tt);
            tt = -tt;  // OpenSim: a distance along the unit direction, compared with (0, 1)
            if (dot3(foot, foot) < R * R && tt > 0.0 && tt < 1.0) {
                status = WrapStatus::Mandatory;
            } else if (sign_of(p1[ax]) != sign_of(p2[ax]) && sign_of(foot[ax]) != sg) {
                status = WrapStatus::Wrapped;
            } else {
                return WrapStatus::NoWrap;
            }
        }
        if (sign_of(p1[ax]) != sg || sign_of(p2[ax]) != sg) {
            Vec3 wrap_dir(0, 0, 0);
            wrap_dir[ax] = sg;
            Vec3 inward;
            unit_or_zero(-p1 - p2, inward);
            if (dot3(u1a, inward) > dot3(u1b, inward)) {
                r1 = r1a, r1_other = r1b;
            } else {
                r1 = r1b, r1_other = r1a;
            }
            if (dot3(u2a, inward) > dot3(u2b, inward)) {
                r2 = r2a, r2_other = r2b;
            } else {
                r2 = r2b, r2_other = r2a;
            }
            Vec3 along;
            unit_or_zero((r1 - p1) + (r2 - p2), along);
            if (dot3(along, wrap_dir) < 0.0) {
                r1 = r1_other;
                r2 = r2_other;
            }
            const Vec3 along_path = (r1 - p1) + (r2 - p2);
            const Vec3 along_radii = r1 + r2;
            if (dot3(along_radii, along_path) < 0.0) far_side = true;
        }
    }

    Vec3 n1, nn2;
    unit_or_zero(r1, n1);
    unit_or_zero(r2, nn2);
    double angle = std::acos(dot3(n1, nn2));
    // OpenSim 4.x negates the far-side angle, so a far-side arc has a negative length. Kept to
    // match OpenSim's numbers (it only arises with a quadrant and an end on the inactive side).
    if (far_side) angle = -(2.0 * kPi - angle);
    out.r1 = r1;
    out.r2 = r2;
    out.arc_length = R * angle;
    return status;
}

// ---------------------------------------------------------------------------------------------
// Ellipsoid (centred at the origin, semi-axes along x, y, z). All work is done in coordinates
// scaled by 3 / (a + b + c), as OpenSim does.

constexpr double kMuBlendMin = 0.7073;  // below: the fan estimate only
constexpr double kMuBlendMax = 0.9;     // above: the axis-plane estimate only
constexpr int kFanSamples = 300;
constexpr double kSvBoundaryBlend = 0.3;
constexpr double kEllipsoidTiny = 1e-8;

// Closest point on the ellipse (x/a)^2 + (y/b)^2 = 1 to (u, v) (Eberly, Graphics Gems IV).
void nearest_on_ellipse(double a, double b, double u, double v, double &x, double &y) {
    const double a2 = a * a, b2 = b * b;
    const double a2u2 = a2 * u * u, b2v2 = b2 * v * v;
    const bool on_x0 = std::fabs(u) <= kRoundoff;
    const bool on_y0 = std::fabs(v) <= kRoundoff;
    if (on_x0 && on_y0) {
        if (a < b) {
            x = (u < 0.0 ? -a : a);
            y = v;
        } else {
            x = u;
            y = (v < 0.0 ? -b : b);
        }
        return;
    }
    if (on_x0) {
        if (a >= b || std::fabs(v) >= b - a2 / b) {
            x = u;
            y = (v >= 0 ? b : -b);
        } else {
            y = b2 * v / (b2 - a2);
            const double ydb = y / b;
            x = a * std::sqrt(std::fabs(1 - ydb * ydb));
        }
        return;
    }
    if (on_y0) {
        if (b >= a || std::fabs(u) >= a - b2 / a) {
            x = (u >= 0 ? a : -a);
            y = v;
        } else {
            x = a2 * u / (a2 - b2);
            const double xda = x / a;
            y = b * std::sqrt(std::fabs(1 - xda * xda));
        }
        return;
    }
    double t;
    if (sq(u / a) + sq(v / b) < 1.0)
        t = 0.0;
    else
        t = std::max(a, b) * std::sqrt(u * u + v * v);
    double P = 0, Q = 0;
    for (int i = 0; i < 64; ++i) {
        P = t + a2;
        Q = t + b2;
        const double f = P * P * Q * Q - a2u2 * Q * Q - b2v2 * P * P;
        if (std::fabs(f) < 1e-9) break;
        const double fp = 2.0 * (P * Q * (P + Q) - a2u2 * Q - b2v2 * P);
        t -= f / fp;
    }
    x = a2 * u / P;
    y = b2 * v / Q;
}

// The closest-point polynomial in the Lagrange multiplier t for a point with weighted squares
// w = (a^2 u^2, b^2 v^2, c^2 w^2): f(t) = P^2 Q^2 R^2 - w_0 Q^2 R^2 - w_1 P^2 R^2 - w_2 P^2 Q^2
// with P = t + a^2 etc. (degree 6); f_of gives f, slope_of its derivative.
struct MultiplierPolynomial {
    double P, Q, R, P2, Q2, R2;
    MultiplierPolynomial(const double a2[3], double t)
        : P(t + a2[0]), Q(t + a2[1]), R(t + a2[2]), P2(P * P), Q2(Q * Q), R2(R * R) {}
    double f_of(double w0, double w1, double w2) const {
        return P2 * Q2 * R2 - w0 * Q2 * R2 - w1 * P2 * R2 - w2 * P2 * Q2;
    }
    double slope_of(double w0, double w1, double w2) const {
        return 2.0 * (P * Q * R * (Q * R + P * R + P * Q) - w0 * Q * R * (Q + R) -
                      w1 * P * R * (P + R) - w2 * P * Q * (P + Q));
    }
};

// OpenSim's Newton iteration for the closest point on the ellipsoid with squared semi-axes a2 to
// points p[k] off the coordinate planes: on the degree-6 polynomial f in the Lagrange multiplier
// t, stopping at |f| < 1e-9, for count <= K points side by side from the starts in t (running K
// independent iterations together keeps the processor busy while each waits on its division).
// The closest point is a2 p / (t + a2). found[k] tells whether point k converged to the root
// that gives it (t + min(a2) > 0).
template <int K, bool kTrustSmallSteps = false>
void closest_point_multipliers(const double a2[3], const Vec3 *p, double *t, bool *found,
                               int count) {
    double a2u2[K], b2v2[K], c2w2[K];
    bool done[K];
    for (int k = 0; k < count; ++k) {
        a2u2[k] = a2[0] * p[k][0] * p[k][0];
        b2v2[k] = a2[1] * p[k][1] * p[k][1];
        c2w2[k] = a2[2] * p[k][2] * p[k][2];
        done[k] = false;
    }
    int running = count;
    for (int i = 0; i < 64 && running > 0; ++i) {
        for (int k = 0; k < count; ++k) {
            if (done[k]) continue;
            const MultiplierPolynomial poly(a2, t[k]);
            const double f = poly.f_of(a2u2[k], b2v2[k], c2w2[k]);
            if (std::fabs(f) < 1e-9) {
                done[k] = true;
                --running;
                continue;
            }
            const double step = f / poly.slope_of(a2u2[k], b2v2[k], c2w2[k]);
            t[k] -= step;
            // A step this small leaves |f| near f'' step^2 / 2, far below the tolerance that the
            // next evaluation would confirm; the iteration stops where OpenSim's would.
            if (kTrustSmallSteps && std::fabs(step) < 1e-7) {
                done[k] = true;
                --running;
            }
        }
    }
    const double least = std::min(a2[0], std::min(a2[1], a2[2]));
    for (int k = 0; k < count; ++k) found[k] = done[k] && t[k] + least > 0.0;
}

// OpenSim's start for the multiplier: 0 inside the ellipsoid, an upper bound outside.
double closest_point_start(const Vec3 &ax, const Vec3 &p) {
    if (sq(p[0] / ax[0]) + sq(p[1] / ax[1]) + sq(p[2] / ax[2]) < 1.0) return 0.0;
    return std::max(ax[0], std::max(ax[1], ax[2])) * p.norm();
}

// Closest point on the ellipsoid with semi-axes `ax` to p, off the coordinate planes. (OpenSim
// leaves the output untouched if 64 iterations do not converge; this returns the last iterate.)
Vec3 nearest_off_planes(const Vec3 &ax, const Vec3 &p) {
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    double t = closest_point_start(ax, p);
    bool found;
    closest_point_multipliers<1>(a2, &p, &t, &found, 1);
    return Vec3(a2[0] * p[0] / (t + a2[0]), a2[1] * p[1] / (t + a2[1]), a2[2] * p[2] / (t + a2[2]));
}

bool on_a_coordinate_plane(const Vec3 &p) {
    return std::fabs(p[0]) <= kRoundoff || std::fabs(p[1]) <= kRoundoff ||
           std::fabs(p[2]) <= kRoundoff;
}

// Closest point on the ellipsoid with semi-axes `ax` to p. Points on a coordinate plane (or
// `plane` >= 0, which forces one) reduce to the ellipse in that plane.
Vec3 nearest_on_ellipsoid(const Vec3 &ax, const Vec3 &p, int plane = -1) {
    if (plane < 0) {
        double narrowest = kInf;
        for (int i = 0; i < 3; ++i) {
            if (std::fabs(p[i]) <= kRoundoff) {
                double sum = 0;
                for (int j = 0; j < 3; ++j)
                    if (j != i) sum += ax[j];
                if (narrowest > sum) {
                    plane = i;
                    narrowest = sum;
                }
            }
        }
    }
    Vec3 q;
    if (plane == 0) {
        q[0] = p[0];
        nearest_on_ellipse(ax[1], ax[2], p[1], p[2], q[1], q[2]);
        return q;
    }
    if (plane == 1) {
        q[1] = p[1];
        nearest_on_ellipse(ax[2], ax[0], p[2], p[0], q[2], q[0]);
        return q;
    }
    if (plane == 2) {
        q[2] = p[2];
        nearest_on_ellipse(ax[0], ax[1], p[0], p[1], q[0], q[1]);
        return q;
    }
    return nearest_off_planes(ax, p);
}

// The fan's sample fractions (j + 1) / 300, computed once at compile time.
struct FanFractions {
    double at[kFanSamples - 2];
    constexpr FanFractions() : at() {
        for (int j = 0; j < kFanSamples - 2; ++j) at[j] = static_cast<double>(j + 1) / kFanSamples;
    }
};
constexpr FanFractions kFanFractions;

// The hybrid fan's estimate: the sum, in sample order, of the unit vectors from the samples
// r1 + (j / 300) r12 (j = 1..298) on the chord to their closest surface points. The chord lies
// inside, where the closest point q of p satisfies q - p = -t (p_x / P, p_y / Q, p_z / R) with
// P = t + a^2 etc., so the direction needs no division. Each of four lanes walks a contiguous
// run of samples and starts Newton's iteration from a cubic extrapolation of the run's last four
// multipliers (OpenSim starts every one afresh): the multipliers vary smoothly along the chord,
// and a sample then takes about two evaluations instead of ~7. Both stop at the same
// |f| < 1e-9, so the directions agree to about 1e-10. A warm start that misses the right root
// is redone from OpenSim's start.
Vec3 fan_direction_sum(const Vec3 &ax, const Vec3 &r1, const Vec3 &r12) {
    constexpr int kSamples = kFanSamples - 2, kLanes = 4;
    constexpr int kRun = (kSamples + kLanes - 1) / kLanes;
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    Vec3 dir[kSamples];
    double history[kLanes][4];
    int known[kLanes] = {0, 0, 0, 0};  // multipliers in the lane's history
    for (int step = 0; step < kRun; ++step) {
        Vec3 p[kLanes];
        double t[kLanes];
        bool found[kLanes], warm[kLanes];
        int lane_of[kLanes], n = 0;
        for (int lane = 0; lane < kLanes; ++lane) {
            const int j = lane * kRun + step;
            if (j >= kSamples) continue;
            const Vec3 sample = r1 + kFanFractions.at[j] * r12;
            if (on_a_coordinate_plane(sample)) {
                unit_or_zero(nearest_on_ellipsoid(ax, sample) - sample, dir[j]);
                known[lane] = 0;
                continue;
            }
            const double *h = history[lane];
            const int m = known[lane];
            p[n] = sample;
            t[n] = m >= 4   ? 4.0 * h[0] - 6.0 * h[1] + 4.0 * h[2] - h[3]
                   : m == 3 ? 3.0 * h[0] - 3.0 * h[1] + h[2]
                   : m == 2 ? 2.0 * h[0] - h[1]
                   : m == 1 ? h[0]
                            : closest_point_start(ax, sample);
            warm[n] = m > 0;
            lane_of[n++] = lane;
        }
        if (n == 0) continue;
        closest_point_multipliers<kLanes, true>(a2, p, t, found, n);
        for (int k = 0; k < n; ++k) {
            if (!found[k] && warm[k]) {
                t[k] = closest_point_start(ax, p[k]);
                closest_point_multipliers<1>(a2, &p[k], &t[k], &found[k], 1);
            }
            const double P = t[k] + a2[0], Q = t[k] + a2[1], R = t[k] + a2[2];
            const Vec3 towards(-t[k] * p[k][0] * Q * R, -t[k] * p[k][1] * P * R,
                               -t[k] * p[k][2] * P * Q);
            const int lane = lane_of[k];
            unit_or_zero(towards, dir[lane * kRun + step]);
            double *h = history[lane];
            h[3] = h[2];
            h[2] = h[1];
            h[1] = h[0];
            h[0] = t[k];
            if (known[lane] < 4) ++known[lane];
        }
    }
    Vec3 sum(0, 0, 0);
    for (int j = 0; j < kSamples; ++j) sum += dir[j];
    return sum;
}

// The fan's sum from a few of its directions. Along the chord, the direction from a sample to
// its closest surface point is the surface normal there, an analytic function of the position
// on the chord as long as the closest point moves smoothly (it does unless the chord passes the
// ellipsoid's medial region). So it is interpolated by a polynomial through the Chebyshev-Lobatto
// nodes, and the 298 samples' sum becomes a fixed weighted sum of the node directions. First 33
// nodes; if the interpolant's last Chebyshev coefficients are not below kFanTail (the function
// is not resolved), 32 more in between (65 nodes, nested); if still not, the caller sums all
// 298 samples.
constexpr int kFanNodes = 64;     // the finer set; the coarser one is every other node
constexpr int kFanTailTerms = 4;  // the coefficients of degree n - 3 .. n
// Their largest size that counts as resolved. The sum's error runs at about 1e-3 of it (checked
// against the 298 samples each solved to full precision: within 2e-13 of the sum's size wherever
// accepted), far below the up to 7e-10 that OpenSim's own stopping rule leaves in the sum
// (docs/design_notes.md item 12). (1e-9 sent most fans along arm26's flexion to 65 nodes for
// sums within 5e-14.)
constexpr double kFanTail = 1e-8;

// One node set: n + 1 Chebyshev-Lobatto nodes.
template <int n>
struct FanNodeSet {
    double node[n + 1];  // positions on the chord, 0..1
    double sum[n + 1];   // the 298 samples' sum of each node's Lagrange basis polynomial
    // The Chebyshev coefficients of degree n - 3 .. n from the node values: c = tail . g.
    double tail[kFanTailTerms][n + 1];
};

struct FanQuadrature {
    FanNodeSet<kFanNodes / 2> coarse;
    FanNodeSet<kFanNodes> fine;
    // Coarse node i's multiplier extrapolated from nodes i - 1 .. i - 4 (a cubic; fewer near the
    // start, where the chord meets the surface and t = 0). The nodes are symmetric about the
    // middle, so the same weights serve the sweep from the other end.
    double extrapolation[kFanNodes / 4 + 1][4];
    // Fine node 2i + 1's multiplier interpolated from the coarse nodes first_of[i] .. + 3.
    double between[kFanNodes / 2][4];
    int first_of[kFanNodes / 2];
};

// Weights of the cubic (or lower, m < 4 points) through (x[k], .) evaluated at x0.
void lagrange_weights(double x0, const double *x, int m, double *w) {
    for (int k = 0; k < 4; ++k) {
        w[k] = k < m ? 1.0 : 0.0;
        for (int l = 0; l < m && k < m; ++l)
            if (l != k) w[k] *= (x0 - x[l]) / (x[k] - x[l]);
    }
}

template <int n>
void make_node_set(FanNodeSet<n> &set) {
    for (int i = 0; i <= n; ++i)
        set.node[i] = 0.5 * (1.0 - std::cos(kPi * static_cast<double>(i) / n));
    // Sum over the samples x_j = j / 300 (j = 1..298) of each Lagrange basis polynomial
    // (barycentric weights (-1)^i, halved at the ends).
    for (int i = 0; i <= n; ++i) set.sum[i] = 0.0;
    for (int j = 1; j < kFanSamples - 1; ++j) {
        const double xj = static_cast<double>(j) / kFanSamples;
        double b[n + 1], total = 0.0;
        int exact = -1;
        for (int i = 0; i <= n && exact < 0; ++i) {
            if (xj == set.node[i]) exact = i;
            const double w = ((i % 2) ? -1.0 : 1.0) * ((i == 0 || i == n) ? 0.5 : 1.0);
            b[i] = w / (xj - set.node[i]);
            total += b[i];
        }
        if (exact >= 0) {
            set.sum[exact] += 1.0;
            continue;
        }
        for (int i = 0; i <= n; ++i) set.sum[i] += b[i] / total;
    }
    // c_k = (2 / n) sum'' g_i cos(pi k i / n), the end terms halved (up to a sign per k).
    for (int r = 0; r < kFanTailTerms; ++r) {
        const int k = n - kFanTailTerms + 1 + r;
        for (int i = 0; i <= n; ++i)
            set.tail[r][i] = (2.0 / n) * ((i == 0 || i == n) ? 0.5 : 1.0) *
                             std::cos(kPi * static_cast<double>(k) * i / n);
    }
}

FanQuadrature make_fan_quadrature() {
    FanQuadrature q{};
    make_node_set(q.coarse);
    make_node_set(q.fine);
    const double *x = q.coarse.node;
    for (int i = 0; i <= kFanNodes / 4; ++i) {
        const int m = std::min(i, 4);
        const double before[4] = {x[std::max(i - 1, 0)], x[std::max(i - 2, 0)],
                                  x[std::max(i - 3, 0)], x[std::max(i - 4, 0)]};
        lagrange_weights(x[i], before, m, q.extrapolation[i]);
    }
    for (int i = 0; i < kFanNodes / 2; ++i) {
        const int first = std::min(std::max(i - 1, 0), kFanNodes / 2 - 3);
        q.first_of[i] = first;
        lagrange_weights(q.fine.node[2 * i + 1], x + first, 4, q.between[i]);
    }
    return q;
}

const FanQuadrature &fan_quadrature() {
    static const FanQuadrature q = make_fan_quadrature();  // immutable once built
    return q;
}

// The size of the largest of the interpolant's last Chebyshev coefficients (node i's value at
// g[stride * i]).
template <int n>
double fan_tail(const FanNodeSet<n> &set, const Vec3 *g, int stride) {
    double largest = 0.0;
    for (int r = 0; r < kFanTailTerms; ++r) {
        Vec3 c(0, 0, 0);
        for (int i = 0; i <= n; ++i) c += set.tail[r][i] * g[stride * i];
        largest = std::max(largest, c.norm());
    }
    return largest;
}

// The outward normal at the closest surface point to p (inside), with its multiplier t solved
// to full precision from the start in t; false if it does not reach the root that gives the
// closest point. Newton stops after a step below 1e-9 of the multiplier's scale (the error
// left is near that step's square), or once two steps show quadratic convergence that leaves
// less than 1e-16 of the scale: the next step would be about |s1|^3 / s0^2, at rounding level.
bool closest_normal(const double a2[3], const Vec3 &p, double &t, Vec3 &normal) {
    const double a2u2 = a2[0] * p[0] * p[0], b2v2 = a2[1] * p[1] * p[1], c2w2 = a2[2] * p[2] * p[2];
    const double least = std::min(a2[0], std::min(a2[1], a2[2]));
    bool converged = false;
    double previous = 0.0;  // the last step's size
    for (int i = 0; i < 40 && !converged; ++i) {
        const MultiplierPolynomial poly(a2, t);
        const double fp = poly.slope_of(a2u2, b2v2, c2w2);
        if (fp == 0.0) return false;
        const double step = poly.f_of(a2u2, b2v2, c2w2) / fp;
        t -= step;
        const double size = std::fabs(step), scale = std::fabs(t) + least;
        converged =
            size <= 1e-9 * scale ||
            (size <= 1e-3 * previous && size * size * size <= 1e-16 * scale * previous * previous);
        previous = size;
    }
    if (!converged || !(t + least > 0.0)) return false;
    const double P = t + a2[0], Q = t + a2[1], R = t + a2[2];
    return unit_or_zero(Vec3(p[0] * Q * R, p[1] * P * R, p[2] * P * Q), normal) > 0.0;
}

}  // namespace

namespace detail {

WrapStatus wrap_cylinder_unscreened(const WrapSurface &cylinder, const Vec3 &p1, const Vec3 &p2,
                                    bool refine, bool exact_geodesic, WrapSegmentResult &out) {
    return wrap_cylinder(cylinder, p1, p2, refine, exact_geodesic, out, false);
}

// The fan's sum by interpolation (see above).
bool fan_direction_sum_interpolated(const Vec3 &ax, const Vec3 &r1, const Vec3 &r12, Vec3 &sum) {
    const FanQuadrature &fq = fan_quadrature();
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    constexpr int kCoarse = kFanNodes / 2;
    Vec3 g[kFanNodes + 1];  // directions at the fine nodes (coarse node i is fine node 2i)
    double t_at[kCoarse + 1];
    // The normal at chord position s, Newton starting from t; false if it fails.
    auto solve = [&](double s, double &t, Vec3 &normal) {
        const Vec3 p = r1 + s * r12;
        if (on_a_coordinate_plane(p)) return false;
        if (closest_normal(a2, p, t, normal)) return true;
        t = closest_point_start(ax, p);
        return closest_normal(a2, p, t, normal);
    };
    // The coarse nodes in two sweeps, from each end of the chord to its middle, side by side, so
    // the processor works on one sweep's Newton iteration while the other waits on a division.
    double t_prev[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    for (int i = 0; i <= kCoarse / 2; ++i) {
        const int sweeps = i < kCoarse / 2 ? 2 : 1;  // the middle node once
        for (int w = 0; w < sweeps; ++w) {
            const int node = w == 0 ? i : kCoarse - i;
            double t = 0.0;
            for (int k = 0; k < 4; ++k) t += fq.extrapolation[i][k] * t_prev[w][k];
            if (!solve(fq.coarse.node[node], t, g[2 * node])) return false;
            t_at[node] = t;
            for (int k = 3; k > 0; --k) t_prev[w][k] = t_prev[w][k - 1];
            t_prev[w][0] = t;
        }
    }
    if (fan_tail(fq.coarse, g, 2) <= kFanTail) {
        sum = Vec3(0, 0, 0);
        for (int i = 0; i <= kCoarse; ++i) sum += fq.coarse.sum[i] * g[2 * i];
        return true;
    }
    // The nodes in between, each started from the cubic through its coarse neighbours.
    for (int i = 0; i < kCoarse; ++i) {
        double t = 0.0;
        for (int k = 0; k < 4; ++k) t += fq.between[i][k] * t_at[fq.first_of[i] + k];
        if (!solve(fq.fine.node[2 * i + 1], t, g[2 * i + 1])) return false;
    }
    if (!(fan_tail(fq.fine, g, 1) <= kFanTail)) return false;
    sum = Vec3(0, 0, 0);
    for (int i = 0; i <= kFanNodes; ++i) sum += fq.fine.sum[i] * g[i];
    return true;
}

}  // namespace detail

namespace {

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

    // The ellipsoid wraps only a segment that cuts it.
    Vec3 f1, f2;
    for (int i = 0; i < 3; ++i) {
        f1[i] = p21[i] / a[i];
        f2[i] = (p2[i] - m[i]) / a[i];
    }
    const double aa = dot3(f1, f1), bb = 2.0 * dot3(f1, f2), cc = dot3(f2, f2) - 1.0;
    const double disc = sq(bb) - 4.0 * aa * cc;
    if (disc < 0.0) return WrapStatus::NoWrap;
    const double l1 = (-bb + std::sqrt(disc)) / (2.0 * aa);
    const double l2 = (-bb - std::sqrt(disc)) / (2.0 * aa);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return WrapStatus::NoWrap;

    Vec3 r1 = p2 + l1 * p21;  // entry and exit points of the segment
    Vec3 r2 = p2 + l2 * p21;
    const Vec3 r12 = r2 - r1;
    const Vec3 chord_mid = r1 + 0.5 * r12;

    // ---- The wrap plane: a surface point c1 that, with p1 and p2, fixes the plane. ----
    // (1) Axis-plane estimate: where the chord crosses the coordinate plane normal to the axis
    // most parallel to the segment.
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

    Vec3 c1(0, 0, 0), sv(0, 0, 0);
    double fan_weight = -kInf;
    if (method == WrapMethod::Hybrid || method == WrapMethod::Axial) {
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
        if (method == WrapMethod::Axial || mu[best] > kMuBlendMin) {
            c1 = nearest_on_ellipsoid(a, t_sv[best], best);  // only the chosen plane's
            sv = t_sv[best];
        }
        if (method == WrapMethod::Hybrid && mu[best] < kMuBlendMax) {
            // (2) Fan estimate: average direction from chord samples to their nearest surface
            // points.
            const Vec3 sv_mid = r1 + 0.5 * r12;
            Vec3 v_sum;
            if (!detail::fan_direction_sum_interpolated(a, r1, r12, v_sum))
                v_sum = fan_direction_sum(a, r1, r12);
            unit_or_zero(v_sum, v_sum);
            const Vec3 fan_c1 = sv_mid + v_sum;
            if (mu[best] <= kMuBlendMin) {
                c1 = nearest_on_ellipsoid(a, fan_c1);
                sv = sv_mid;
                fan_weight = 1.0;
            } else {
                const double tt = (mu[best] - kMuBlendMin) / (kMuBlendMax - kMuBlendMin);
                const double one_minus = 1.0 - tt;
                const Vec3 fan_surface = nearest_on_ellipsoid(a, fan_c1);
                const Vec3 blend = tt * c1 + one_minus * fan_surface;
                sv = tt * sv + one_minus * sv_mid;
                c1 = nearest_on_ellipsoid(a, blend);
                fan_weight = one_minus;
            }
        }
    } else {  // midpoint
        sv = r1 + 0.5 * (r2 - r1);
        c1 = nearest_on_ellipsoid(a, sv);
    }

    // Start the tangent searches from c1 (keeps the path on c1's side).
    {
        bool from_c1 = true;
        if (method == WrapMethod::Axial) from_c1 = t[best] > 0.0 && t[best] < 1.0;
        if (from_c1) r1 = r2 = c1;
    }

    // Quadrant: flip c1 to the active side if needed.
    if (ell.wrap_sign != 0) {
        const int ax = ell.wrap_axis;
        if (sign_of(c1[ax] - m[ax]) != ell.wrap_sign) {
            const Vec3 orig_c1 = c1;
            c1[ax] = -c1[ax];
            r1 = r2 = c1;
            // OpenSim compares fan_weight with -infinity using a difference, which is never
            // "equal"; so an axis-plane-only estimate is never blended here.
            if (fan_weight > 1.0) fan_weight = 1.0;
            if (fan_weight > 0.0) {
                const double bisection = (orig_c1[ax] + c1[ax]) / 2.0;
                c1[ax] = c1[ax] + fan_weight * (bisection - c1[ax]);
                c1 = nearest_on_ellipsoid(a, c1);
            }
        }
    }

    Vec3 vs;
    unit_or_zero(cross3(p21, p1 - c1), vs);
    const double vs4 = -dot3(vs, c1);

    ellipsoid_tangent(p1e, r1, p1, a, vs, vs4);
    ellipsoid_tangent(p2e, r2, p2, a, vs, vs4);

    bool far_side = false;
    double length = 0;
    for (;;) {
        Vec3 w1, w2;
        const int npts =
            ellipsoid_surface_path(r1, r2, m, a, vs, vs4, far_side, factor, length, w1, w2);
        if (ell.wrap_sign != 0 && npts > 2 && !far_side) {
            // Wrong-way wrap: the first or last surface piece doubles back along its straight
            // segment. Go round the other way.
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

    out.arc_length = length / factor;
    out.r1 = r1 / factor;
    out.r2 = r2 / factor;
    if (geodesic) {
        // The true shortest path, from OpenSim's; from other starts where that fails. If none
        // converges (not seen on arm26), OpenSim's path stays, and the result says so.
        WrapSegmentResult g = out;
        if (ellipsoid_geodesic_path(dims, P1, P2, g.r1, g.r2, g.arc_length) ||
            shortest_geodesic_from_planes(dims, factor, P1, P2, a, p1e, p2e, chord_mid, vs, g))
            out = g;
        else
            out.geodesic_missed = true;
    }
    return WrapStatus::Mandatory;
}

// ---------------------------------------------------------------------------------------------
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

}  // namespace

bool parse_quadrant(const std::string &q, int &wrap_axis, int &wrap_sign) {
    if (q == "-x" || q == "-X") {
        wrap_axis = 0, wrap_sign = -1;
    } else if (q == "x" || q == "+x" || q == "X" || q == "+X") {
        wrap_axis = 0, wrap_sign = 1;
    } else if (q == "-y" || q == "-Y") {
        wrap_axis = 1, wrap_sign = -1;
    } else if (q == "y" || q == "+y" || q == "Y" || q == "+Y") {
        wrap_axis = 1, wrap_sign = 1;
    } else if (q == "-z" || q == "-Z") {
        wrap_axis = 2, wrap_sign = -1;
    } else if (q == "z" || q == "+z" || q == "Z" || q == "+Z") {
        wrap_axis = 2, wrap_sign = 1;
    } else if (q == "all" || q == "ALL" || q == "All" || q == "Unassigned" || q.empty()) {
        wrap_axis = 0, wrap_sign = 0;
    } else {
        return false;
    }
    return true;
}

WrapStatus wrap_segment(const WrapSurface &surface, WrapMethod method, const Vec3 &p1,
                        const Vec3 &p2, bool single_wrap, const WrapOptions &options,
                        WrapSegmentResult &out) {
    const bool refine = !(options.skip_cylinder_refinement && single_wrap);
    switch (surface.type) {
        case WrapType::Cylinder:
            return wrap_cylinder(surface, p1, p2, refine, options.cylinder_geodesic, out);
        case WrapType::Sphere:
            return wrap_sphere(surface, p1, p2, out);
        case WrapType::Ellipsoid:
            return wrap_ellipsoid(surface, method, p1, p2, options.ellipsoid_geodesic, out);
        case WrapType::Torus:
            return wrap_torus(surface, p1, p2, true, options.cylinder_geodesic, out);
    }
    return WrapStatus::NoWrap;
}

}  // namespace sinew::path
