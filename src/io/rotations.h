// Small rotation helpers shared by the .osim and URDF readers and the URDF writer: 3x3 matrices,
// OpenSim's body-fixed X-Y-Z angles (R = Rx(a) Ry(b) Rz(c)) and URDF's roll-pitch-yaw about fixed
// axes (R = Rz(yaw) Ry(pitch) Rx(roll)), and rigid placements composed from them.
#pragma once
#include <array>
#include <cmath>

#include "model/model_spec.h"

namespace sinew::rotations {

using Mat3 = std::array<std::array<double, 3>, 3>;

inline Mat3 identity() {
    return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
}

inline Mat3 multiply(const Mat3 &a, const Mat3 &b) {
    Mat3 c{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
    return c;
}

inline Mat3 transpose(const Mat3 &a) {
    Mat3 t{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) t[i][j] = a[j][i];
    return t;
}

inline Vec3d rotate(const Mat3 &r, const Vec3d &v) {
    return {r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2]};
}

inline bool is_identity(const Mat3 &r) {
    return r == identity();
}

// Body-fixed X-Y-Z: R = Rx(a0) Ry(a1) Rz(a2).
inline Mat3 from_body_xyz(const Vec3d &a) {
    if (a[0] == 0 && a[1] == 0 && a[2] == 0) return identity();
    const double cx = std::cos(a[0]), sx = std::sin(a[0]);
    const double cy = std::cos(a[1]), sy = std::sin(a[1]);
    const double cz = std::cos(a[2]), sz = std::sin(a[2]);
    Mat3 r;
    r[0] = {cy * cz, -cy * sz, sy};
    r[1] = {cx * sz + sx * sy * cz, cx * cz - sx * sy * sz, -sx * cy};
    r[2] = {sx * sz - cx * sy * cz, sx * cz + cx * sy * sz, cx * cy};
    return r;
}

inline Vec3d to_body_xyz(const Mat3 &r) {
    if (is_identity(r)) return {0, 0, 0};
    const double cy = std::sqrt(r[0][0] * r[0][0] + r[0][1] * r[0][1]);
    const double y = std::atan2(r[0][2], cy);
    if (cy < 1e-12) return {std::atan2(r[2][1], r[1][1]), y, 0.0};  // gimbal lock
    return {std::atan2(-r[1][2], r[2][2]), y, std::atan2(-r[0][1], r[0][0])};
}

// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
inline Mat3 from_rpy(const Vec3d &rpy) {
    if (rpy[0] == 0 && rpy[1] == 0 && rpy[2] == 0) return identity();
    const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]);
    const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);
    const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
    Mat3 r;
    r[0] = {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr};
    r[1] = {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr};
    r[2] = {-sp, cp * sr, cp * cr};
    return r;
}

inline Vec3d to_rpy(const Mat3 &r) {
    if (is_identity(r)) return {0, 0, 0};
    const double cp = std::sqrt(r[0][0] * r[0][0] + r[1][0] * r[1][0]);
    const double pitch = std::atan2(-r[2][0], cp);
    if (cp < 1e-12) return {std::atan2(-r[1][2], r[1][1]), pitch, 0.0};  // gimbal lock
    return {std::atan2(r[2][1], r[2][2]), pitch, std::atan2(r[1][0], r[0][0])};
}

// A rigid transform (rotation, then translation expressed in the outer frame).
struct Frame {
    Mat3 R = identity();
    Vec3d p{0, 0, 0};
};

inline Frame from_placement(const Placement &pl) {
    return {from_body_xyz(pl.xyz_body_rotation), pl.translation};
}

inline Placement to_placement(const Frame &f) {
    return {f.p, to_body_xyz(f.R)};
}

inline Frame compose(const Frame &a, const Frame &b) {
    Frame c;
    c.R = multiply(a.R, b.R);
    const Vec3d m = rotate(a.R, b.p);
    for (int i = 0; i < 3; ++i) c.p[i] = a.p[i] + m[i];
    return c;
}

inline Frame inverse(const Frame &a) {
    Frame i;
    i.R = transpose(a.R);
    const Vec3d m = rotate(i.R, a.p);
    for (int k = 0; k < 3; ++k) i.p[k] = -m[k];
    return i;
}

inline bool is_identity(const Frame &f) {
    return is_identity(f.R) && f.p[0] == 0 && f.p[1] == 0 && f.p[2] == 0;
}

inline Vec3d transform_point(const Frame &f, const Vec3d &v) {
    const Vec3d m = rotate(f.R, v);
    return {f.p[0] + m[0], f.p[1] + m[1], f.p[2] + m[2]};
}

// A rotation whose `column` axis (0 = x, 2 = z) is the unit vector `axis` (any such; the one
// taking the coordinate axis onto `axis` by the shortest arc).
inline Mat3 axis_frame(Vec3d axis, int column) {
    const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (double &v : axis) v /= n;
    Vec3d e{0, 0, 0};
    e[column] = 1;
    // Rodrigues' formula for the rotation taking e onto axis.
    const Vec3d k{e[1] * axis[2] - e[2] * axis[1], e[2] * axis[0] - e[0] * axis[2],
                  e[0] * axis[1] - e[1] * axis[0]};
    const double c = e[0] * axis[0] + e[1] * axis[1] + e[2] * axis[2];
    const double s = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
    if (s < 1e-15) {
        if (c > 0) return identity();
        // Opposite: a half turn about an axis perpendicular to e.
        Mat3 r = identity();
        const int other = (column + 1) % 3;
        for (int i = 0; i < 3; ++i)
            if (i != other) r[i][i] = -1;
        return r;
    }
    const Vec3d u{k[0] / s, k[1] / s, k[2] / s};
    const double t = 1 - c;
    Mat3 r;
    r[0] = {c + u[0] * u[0] * t, u[0] * u[1] * t - u[2] * s, u[0] * u[2] * t + u[1] * s};
    r[1] = {u[1] * u[0] * t + u[2] * s, c + u[1] * u[1] * t, u[1] * u[2] * t - u[0] * s};
    r[2] = {u[2] * u[0] * t - u[1] * s, u[2] * u[1] * t + u[0] * s, c + u[2] * u[2] * t};
    return r;
}

// Inertia (Ixx Iyy Izz Ixy Ixz Iyz) given in frame A, expressed in frame B where R = R_BA.
inline std::array<double, 6> rotate_inertia(const Mat3 &R, const std::array<double, 6> &in) {
    if (is_identity(R)) return in;
    const Mat3 I = {{{in[0], in[3], in[4]}, {in[3], in[1], in[5]}, {in[4], in[5], in[2]}}};
    const Mat3 J = multiply(multiply(R, I), transpose(R));
    return {J[0][0],
            J[1][1],
            J[2][2],
            0.5 * (J[0][1] + J[1][0]),
            0.5 * (J[0][2] + J[2][0]),
            0.5 * (J[1][2] + J[2][1])};
}

}  // namespace sinew::rotations
