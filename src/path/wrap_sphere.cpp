// The sphere (centred at the origin), as OpenSim 4.1's WrapSphere decides and measures it. See
// wrap_kinds.h.
#include <cmath>

#include "path/wrap_kinds.h"
#include "path/wrap_math.h"

namespace sinew::path::internal {

namespace {

// The sphere wraps only a segment that cuts it (also when a quadrant is set).
bool segment_cuts_sphere(const Vec3 &p1, const Vec3 &p2, double R) {
    const Vec3 ri = p1 - p2;
    const Vec3 mp = -p2;
    const double a = dot3(ri, ri);
    const double b = -2.0 * dot3(mp, ri);
    const double c = dot3(mp, mp) - R * R;
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return false;
    const double l1 = (-b + std::sqrt(disc)) / (2.0 * a);
    const double l2 = (-b - std::sqrt(disc)) / (2.0 * a);
    if (!(0.0 < l1 && l1 < 1.0) || !(0.0 < l2 && l2 < 1.0)) return false;
    return !(l1 < l2);
}

// The unit normal of the wrap plane through the segment and the centre; dir21 is the segment's
// direction from p2 towards p1.
Vec3 wrap_plane_normal(const Vec3 &p1, const Vec3 &p2, Vec3 &dir21) {
    Vec3 n2;
    unit_or_zero(p1 - p2, dir21);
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
    return nrm;
}

// Tangent candidates from each end in the wrap plane, and their unit radii.
struct SphereCandidates {
    Vec3 r1a, r1b, r2a, r2b;
    Vec3 u1a, u1b, u2a, u2b;
};

void sphere_tangents(double R, const Vec3 &nrm, const Vec3 &p, double dist, Vec3 &ta, Vec3 &tb) {
    Vec3 y;
    unit_or_zero(-p, y);
    const Vec3 z = cross3(nrm, y);
    const double ang = std::asin(R / dist);
    const double reach = dist * std::cos(ang);
    ta = p + reach * (std::cos(ang) * y - std::sin(ang) * z);
    tb = p + reach * (std::cos(ang) * y + std::sin(ang) * z);
}

SphereCandidates sphere_candidates(double R, const Vec3 &nrm, const Vec3 &p1, double d1,
                                   const Vec3 &p2, double d2) {
    SphereCandidates c;
    sphere_tangents(R, nrm, p1, d1, c.r1a, c.r1b);
    sphere_tangents(R, nrm, p2, d2, c.r2a, c.r2b);
    unit_or_zero(c.r1a, c.u1a);
    unit_or_zero(c.r1b, c.u1b);
    unit_or_zero(c.r2a, c.u2a);
    unit_or_zero(c.r2b, c.u2b);
    return c;
}

// The chosen tangent points and the other candidate at each end.
struct SpherePair {
    Vec3 r1, r2, r1_other, r2_other;
    bool far_side = false;
};

// The pairing with the smallest angle between the radii.
SpherePair nearest_pair(const SphereCandidates &c) {
    const double j1 = dot3(c.u1a, c.u2a), j2 = dot3(c.u1a, c.u2b), j3 = dot3(c.u1b, c.u2a),
                 j4 = dot3(c.u1b, c.u2b);
    SpherePair s;
    if (j1 > j2 && j1 > j3 && j1 > j4) {
        s.r1 = c.r1a, s.r2 = c.r2a, s.r1_other = c.r1b, s.r2_other = c.r2b;
    } else if (j2 > j3 && j2 > j4) {
        s.r1 = c.r1a, s.r2 = c.r2b, s.r1_other = c.r1b, s.r2_other = c.r2a;
    } else if (j3 > j4) {
        s.r1 = c.r1b, s.r2 = c.r2a, s.r1_other = c.r1a, s.r2_other = c.r2b;
    } else {
        s.r1 = c.r1b, s.r2 = c.r2b, s.r1_other = c.r1a, s.r2_other = c.r2a;
    }
    return s;
}

// With an end on the inactive side: the candidates that face the centre at each end, swapped
// for the others if the path then heads away from the active side.
void turn_to_active_side(int ax, int sg, const Vec3 &p1, const Vec3 &p2, const SphereCandidates &c,
                         SpherePair &s) {
    Vec3 wrap_dir(0, 0, 0);
    wrap_dir[ax] = sg;
    Vec3 inward;
    unit_or_zero(-p1 - p2, inward);
    if (dot3(c.u1a, inward) > dot3(c.u1b, inward)) {
        s.r1 = c.r1a, s.r1_other = c.r1b;
    } else {
        s.r1 = c.r1b, s.r1_other = c.r1a;
    }
    if (dot3(c.u2a, inward) > dot3(c.u2b, inward)) {
        s.r2 = c.r2a, s.r2_other = c.r2b;
    } else {
        s.r2 = c.r2b, s.r2_other = c.r2a;
    }
    Vec3 along;
    unit_or_zero((s.r1 - p1) + (s.r2 - p2), along);
    if (dot3(along, wrap_dir) < 0.0) {
        s.r1 = s.r1_other;
        s.r2 = s.r2_other;
    }
    const Vec3 along_path = (s.r1 - p1) + (s.r2 - p2);
    const Vec3 along_radii = s.r1 + s.r2;
    if (dot3(along_radii, along_path) < 0.0) s.far_side = true;
}

// The quadrant's decision (status) and its choice of tangent points; false: NoWrap.
bool apply_quadrant(const WrapSurface &sph, const Vec3 &p1, const Vec3 &p2, const Vec3 &dir21,
                    const SphereCandidates &c, SpherePair &s, WrapStatus &status) {
    const double R = sph.radius;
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
            return false;
        }
    }
    if (sign_of(p1[ax]) != sg || sign_of(p2[ax]) != sg) turn_to_active_side(ax, sg, p1, p2, c, s);
    return true;
}

}  // namespace

WrapStatus wrap_sphere(const WrapSurface &sph, const Vec3 &p1, const Vec3 &p2,
                       WrapSegmentResult &out) {
    const double R = sph.radius;
    WrapStatus status = WrapStatus::Wrapped;
    const double d1 = p1.norm(), d2 = p2.norm();
    if (d1 < R || d2 < R) return WrapStatus::InsideRadius;
    if (!segment_cuts_sphere(p1, p2, R)) return WrapStatus::NoWrap;

    Vec3 dir21;
    const Vec3 nrm = wrap_plane_normal(p1, p2, dir21);
    const SphereCandidates candidates = sphere_candidates(R, nrm, p1, d1, p2, d2);
    SpherePair s = nearest_pair(candidates);
    if (sph.wrap_sign != 0 && !apply_quadrant(sph, p1, p2, dir21, candidates, s, status))
        return WrapStatus::NoWrap;

    Vec3 n1, n2;
    unit_or_zero(s.r1, n1);
    unit_or_zero(s.r2, n2);
    double angle = std::acos(dot3(n1, n2));
    // OpenSim 4.x negates the far-side angle, so a far-side arc has a negative length. Kept to
    // match OpenSim's numbers (it only arises with a quadrant and an end on the inactive side).
    if (s.far_side) angle = -(2.0 * kPi - angle);
    out.r1 = s.r1;
    out.r2 = s.r2;
    out.arc_length = R * angle;
    return status;
}

}  // namespace sinew::path::internal
