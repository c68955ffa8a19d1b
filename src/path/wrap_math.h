// Vector helpers and SIMM's tolerances shared by the wrap surfaces (wrap_*.cpp). Each is written
// out component by component, in the order OpenSim evaluates it, so that lengths agree with
// OpenSim to rounding.
#pragma once
#include <SimTKcommon.h>

#include <cmath>
#include <limits>

#include "model/constants.h"

namespace sinew::path::internal {

using SimTK::Vec3;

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
inline double unit_or_zero(const Vec3 &v, Vec3 &out) {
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
inline void foot_on_line(const Vec3 &pt, const Vec3 &line_pt, const Vec3 &line_dir, Vec3 &foot,
                         double &t) {
    Vec3 to_pt, dir;
    const double mag = unit_or_zero(pt - line_pt, to_pt);
    const double dir_mag = unit_or_zero(line_dir, dir);
    t = dot3(to_pt, dir) * mag;
    foot = line_pt + t * dir;
    t = t / dir_mag;
}

inline double det3(const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Closest points between the lines p1-p2 and p3-p4: q1 = p1 + s (p2 - p1) and q2 = p3 + t (p4 -
// p3). Returns false (and NaN parameters) for parallel lines.
inline bool closest_between_lines(const Vec3 &p1, const Vec3 &p2, const Vec3 &p3, const Vec3 &p4,
                                  Vec3 &q1, double &s, Vec3 &q2, double &t) {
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
inline bool segment_meets_plane(const Vec3 &a, const Vec3 &b, const Vec3 &n, double d, Vec3 &hit) {
    const Vec3 ab = b - a;
    const double along = dot3(ab, n);
    if (std::fabs(along) < kLineEpsilon) return false;
    const double t = (-d - n[0] * a[0] - n[1] * a[1] - n[2] * a[2]) / along;
    if (t < -kLineEpsilon || t > 1.0 + kLineEpsilon) return false;
    hit = Vec3(a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]);
    return true;
}

}  // namespace sinew::path::internal
