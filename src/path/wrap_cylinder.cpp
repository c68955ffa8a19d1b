// The cylinder (axis = local z, centred at the origin), as OpenSim 4.1's WrapCylinder decides
// and measures it. See wrap_kinds.h.
#include <algorithm>
#include <cmath>

#include "path/wrap_kinds.h"
#include "path/wrap_math.h"

namespace sinew::path {
namespace detail {

// OpenSim's test |acos a - acos b| <= 0.1 degree, for cosines a and b. The arc cosine's slope
// is at least 1, and at most 1 / sqrt(1 - m^2) between a and b (m the larger of |a|, |b|), so
// |a - b| decides the test where it exceeds the threshold, and |a - b| / sqrt(1 - m^2) where it
// stays below the threshold by far more than the arc cosines' rounding; only the cases in
// between take the arc cosines.
bool cylinder_tangency_within(double a, double b) {
    constexpr double threshold = 0.1 * kPi / 180.0;
    const double m = std::max(std::fabs(a), std::fabs(b));
    if (m <= 1.0) {
        const double gap = std::fabs(a - b);
        if (gap > threshold) return false;
        if (m < 1.0 && gap < threshold * (1.0 - 1e-9) * std::sqrt(1.0 - m * m)) return true;
    }
    return !(std::fabs(std::acos(a) - std::acos(b)) > threshold);
}

}  // namespace detail
}  // namespace sinew::path

namespace sinew::path::internal {

namespace {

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
        if (detail::cylinder_tangency_within(cos_in, cos_out)) return false;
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

// The segment's relation to the cylinder's axis, as OpenSim decides whether it wraps.
struct AxisApproach {
    WrapStatus status = WrapStatus::Wrapped;
    bool wraps = false;
};

// Without a quadrant only a segment that cuts the cylinder wraps. The segment's line passes the
// axis at the distance of its projection normal to the axis from the origin, and its nearest
// point is at the projection's foot; true when either clearly rules out a cut (margins far
// above the rounding of the full test).
bool clearly_misses_cylinder(const Vec3 &p1, const Vec3 &p2, double rr) {
    const double dx = p2[0] - p1[0], dy = p2[1] - p1[1];
    const double dd = dx * dx + dy * dy;
    const double across = p1[0] * dy - p1[1] * dx;    // distance * sqrt(dd)
    const double along = -(p1[0] * dx + p1[1] * dy);  // foot parameter * dd
    const double slack =
        1e-9 * (dd + (std::fabs(p1[0]) + std::fabs(p1[1])) * (std::fabs(dx) + std::fabs(dy)));
    return across * across >= rr * dd * (1.0 + 1e-9) || along <= -slack || along >= dd + slack;
}

// Whether the segment wraps, from its closest approach to the cylinder's finite axis and (with
// a quadrant) the sides its ends are on.
AxisApproach approach_axis(const WrapSurface &cyl, const Vec3 &p1, const Vec3 &p2, double rr) {
    const bool constrained = cyl.wrap_sign != 0;
    const int ax = cyl.wrap_axis;
    const int sg = cyl.wrap_sign;
    const Vec3 axis_lo(0, 0, -0.5 * cyl.length), axis_hi(0, 0, 0.5 * cyl.length);
    Vec3 near_seg(kNaN, kNaN, kNaN), near_axis(kNaN, kNaN, kNaN);
    double t_seg = kNaN, t_axis = kNaN;
    closest_between_lines(p1, p2, axis_lo, axis_hi, near_seg, t_seg, near_axis, t_axis);
    const bool crosses = dist_sq(near_seg, near_axis) < rr && t_seg > 0.0 && t_seg < 1.0;

    AxisApproach approach;
    if (!constrained) {
        if (!crosses) return approach;
        approach.status = WrapStatus::Mandatory;
    }
    if (constrained && (sign_of(p1[ax]) == sg || sign_of(p2[ax]) == sg)) {
        // At least one end on the active side: wrap if the segment cuts the cylinder, or if it
        // passes the inactive side with its ends on opposite sides.
        if (crosses) {
            approach.status = WrapStatus::Mandatory;
        } else if (sign_of(p1[ax]) != sign_of(p2[ax]) && sign_of(near_seg[ax]) != sg) {
            approach.status = WrapStatus::Wrapped;
        } else {
            return approach;
        }
    }
    // (With both ends on the inactive side OpenSim goes on and wraps over the active side.)
    approach.wraps = true;
    return approach;
}

// OpenSim gives up when both tangent points end beyond the cylinder's ends. Their heights are
// known to lie within the ends' heights widened by their difference D on each side (each starts
// at its own end's height and slides only to within D of the other's), so when that whole band
// is beyond one end the answer is already NoWrap, without computing them. The margin covers the
// rounding of the full computation.
bool tangents_surely_beyond_ends(const Vec3 &p1, const Vec3 &p2, double half) {
    const double lo = std::min(p1[2], p2[2]), hi = std::max(p1[2], p2[2]);
    const double margin = 1e-9 * (1.0 + half + std::fabs(lo) + std::fabs(hi));
    return 2.0 * lo - hi > half + margin || 2.0 * hi - lo < -half - margin;
}

// The two tangent point candidates from each end, with the ends' feet on the axis.
struct TangentCandidates {
    Vec3 foot1, foot2;
    Vec3 r1a, r1b, r2a, r2b;
    double d1 = 0, d2 = 0;  // the ends' distances to the axis
};

TangentCandidates tangent_candidates(double radius, const Vec3 &p1, const Vec3 &p2) {
    TangentCandidates c;
    double t;
    foot_on_line(p1, kAxisPoint, kAxisDir, c.foot1, t);
    foot_on_line(p2, kAxisPoint, kAxisDir, c.foot2, t);
    c.d1 = cylinder_tangents(radius, p1, c.foot1, c.r1a, c.r1b);
    c.d2 = cylinder_tangents(radius, p2, c.foot2, c.r2a, c.r2b);
    return c;
}

// The chosen tangent points; far_side: the path goes round the side away from the segment;
// long_way: the arc between them is the longer one.
struct TangentPair {
    Vec3 r1, r2;
    bool far_side = false, long_way = false;
};

// With a quadrant: the pairing that keeps the path on the active side.
TangentPair quadrant_pair(const WrapSurface &cyl, const Vec3 &p1, const Vec3 &p2,
                          const TangentCandidates &c) {
    const int ax = cyl.wrap_axis;
    const int sg = cyl.wrap_sign;
    const Vec3 r1am = c.r1a - c.foot1, r1bm = c.r1b - c.foot1;
    const Vec3 r2am = c.r2a - c.foot2, r2bm = c.r2b - c.foot2;
    // OpenSim compares the angles alpha = acos(cos_alpha) and beta = acos(cos_beta). The arc
    // cosine decreases with a slope of at least 1, so cosines more than 1e-12 apart already
    // decide it (its rounding is far smaller); closer ones take the arc cosines.
    const double cos_alpha = dot3(r1am, r2bm) / (r1am.norm() * r2bm.norm());
    const double cos_beta = dot3(r1bm, r2am) / (r1bm.norm() * r2am.norm());
    const bool decided = std::fabs(cos_alpha) <= 1.0 && std::fabs(cos_beta) <= 1.0 &&
                         std::fabs(cos_alpha - cos_beta) > 1e-12;
    const bool alpha_gt_beta =
        decided ? cos_alpha < cos_beta : std::acos(cos_alpha) > std::acos(cos_beta);
    const bool a1_on = sign_of(c.r1a[ax]) == sg, b1_on = sign_of(c.r1b[ax]) == sg;
    const bool a2_on = sign_of(c.r2a[ax]) == sg, b2_on = sign_of(c.r2b[ax]) == sg;
    // Two pairings are possible: (r1b, r2a) and (r1a, r2b).
    TangentPair pair;
    auto pick = [&](const Vec3 &r1, const Vec3 &r2, bool far) {
        pair.r1 = r1;
        pair.r2 = r2;
        pair.far_side = far;
    };
    const bool ba_far = !alpha_gt_beta, ab_far = alpha_gt_beta;
    if (a1_on && b1_on) {
        if (a2_on)
            pick(c.r1b, c.r2a, ba_far);
        else
            pick(c.r1a, c.r2b, ab_far);
    } else if (a1_on && !b1_on) {
        pick(c.r1a, c.r2b, ab_far);
    } else if (!a1_on && b1_on) {
        pick(c.r1b, c.r2a, ba_far);
    } else if (a2_on) {
        pick(c.r1b, c.r2a, ba_far);
    } else if (b2_on) {
        pick(c.r1a, c.r2b, ab_far);
    } else if (alpha_gt_beta) {  // no candidate on the active side
        pick(c.r1a, c.r2b, true);
    } else {
        pick(c.r1b, c.r2a, true);
    }
    const Vec3 along_path = (pair.r1 - p1) + (pair.r2 - p2);
    const Vec3 along_radii = (pair.r1 - c.foot1) + (pair.r2 - c.foot2);
    if (dot3(along_radii, along_path) < 0.0) pair.long_way = true;
    return pair;
}

// Without a quadrant: the pairing with the smallest angle between the radii (the short way).
TangentPair short_way_pair(const TangentCandidates &c) {
    Vec3 u1a, u1b, u2a, u2b;
    unit_or_zero(c.r1a - c.foot1, u1a);
    unit_or_zero(c.r1b - c.foot1, u1b);
    unit_or_zero(c.r2a - c.foot2, u2a);
    unit_or_zero(c.r2b - c.foot2, u2b);
    const double c_aa = dot3(u1a, u2a), c_ab = dot3(u1a, u2b), c_ba = dot3(u1b, u2a),
                 c_bb = dot3(u1b, u2b);
    TangentPair pair;
    if (c_aa > c_ab && c_aa > c_ba && c_aa > c_bb) {
        pair.r1 = c.r1a;
        pair.r2 = c.r2a;
    } else if (c_ab > c_ba && c_ab > c_bb) {
        pair.r1 = c.r1a;
        pair.r2 = c.r2b;
    } else if (c_ba > c_bb) {
        pair.r1 = c.r1b;
        pair.r2 = c.r2a;
    } else {
        pair.r1 = c.r1b;
        pair.r2 = c.r2b;
    }
    return pair;
}

// The apex: where the path crosses the cylinder's "top" edge. A point on the segment split in
// the ratio of the ends' distances to the axis, lifted to the surface (on the far side if the
// path goes round it).
Vec3 path_apex(double radius, const Vec3 &p1, const Vec3 &p2, const TangentCandidates &c,
               bool far_side) {
    const double split = c.d1 / (c.d1 + c.d2);
    const Vec3 mid = p1 + split * (p2 - p1);
    Vec3 mid_foot;
    double t;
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
    return (first_nearer != far_side) ? apex1 : apex2;
}

// Slides the preliminary tangent points along their generators onto the plane through p1, p2
// and the apex.
void slide_to_apex_plane(const Vec3 &p1, const Vec3 &p2, const Vec3 &apex,
                         const TangentCandidates &c, TangentPair &pair) {
    Vec3 e1, e2, n;
    unit_or_zero(p1 - apex, e1);
    unit_or_zero(p2 - apex, e2);
    unit_or_zero(cross3(e1, e2), n);
    const double d = -(p1[0] * n[0] + p1[1] * n[1] + p1[2] * n[2]);
    Vec3 hit1, hit2;
    const Vec3 &r1 = pair.r1, &r2 = pair.r2;
    const bool slide1 = segment_meets_plane(r1 - 10.0 * kAxisDir, r1 + 10.0 * kAxisDir, n, d, hit1);
    const bool slide2 = segment_meets_plane(r2 - 10.0 * kAxisDir, r2 + 10.0 * kAxisDir, n, d, hit2);
    // OpenSim projects onto the line through foot1 with direction foot2 (a position used as a
    // direction; along the axis unless foot2 is at the origin). Kept as is.
    double t;
    if (slide1) {
        Vec3 proj;
        foot_on_line(hit1, c.foot1, c.foot2, proj, t);
        if (dist_sq(proj, c.foot2) < dist_sq(c.foot1, c.foot2)) pair.r1 = hit1;
    }
    if (slide2) {
        Vec3 proj;
        foot_on_line(hit2, c.foot1, c.foot2, proj, t);
        if (dist_sq(proj, c.foot1) < dist_sq(c.foot2, c.foot1)) pair.r2 = hit2;
    }
}

}  // namespace

WrapStatus wrap_cylinder(const WrapSurface &cyl, const Vec3 &p1, const Vec3 &p2, bool refine,
                         bool exact_geodesic, WrapSegmentResult &out, bool screen) {
    const double radius = cyl.radius;
    const double rr = radius * radius;
    const bool constrained = cyl.wrap_sign != 0;
    if (sq(p1[0]) + sq(p1[1]) < rr || sq(p2[0]) + sq(p2[1]) < rr) return WrapStatus::InsideRadius;
    if (screen && !constrained && clearly_misses_cylinder(p1, p2, rr)) return WrapStatus::NoWrap;
    const AxisApproach approach = approach_axis(cyl, p1, p2, rr);
    if (!approach.wraps) return WrapStatus::NoWrap;
    const double half = cyl.length / 2.0;
    if (screen && tangents_surely_beyond_ends(p1, p2, half)) return WrapStatus::NoWrap;

    const TangentCandidates candidates = tangent_candidates(radius, p1, p2);
    TangentPair pair =
        constrained ? quadrant_pair(cyl, p1, p2, candidates) : short_way_pair(candidates);
    const Vec3 apex = path_apex(radius, p1, p2, candidates, pair.far_side);
    slide_to_apex_plane(p1, p2, apex, candidates, pair);

    Vec3 &r1 = pair.r1, &r2 = pair.r2;
    double geodesic_arc = 0;
    if (exact_geodesic) geodesic_arc = geodesic_helix(radius, p1, p2, pair.long_way, r1, r2);
    // Tangent points both beyond the cylinder's ends: no wrap.
    if ((r1[2] < -half || r1[2] > half) && (r2[2] < -half || r2[2] > half))
        return WrapStatus::NoWrap;

    out.arc_length =
        exact_geodesic ? geodesic_arc : helix_path(radius, p1, p2, pair.long_way, refine, r1, r2);
    out.r1 = r1;
    out.r2 = r2;
    return approach.status;
}

}  // namespace sinew::path::internal
