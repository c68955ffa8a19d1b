// Geodesic wrapping over an ellipsoid; see ellipsoid_geodesic.h.
#include "path/ellipsoid_geodesic.h"

#include <cmath>

namespace sinew::path {

using SimTK::Vec3;

namespace {

// Fixed, so that the computed path is a smooth function of the ends (a step count chosen per
// call would make the length jump by the integration error where it changes). 64 RK4 steps keep
// that error, relative, near 1e-9 for arcs up to a radian of the surface.
constexpr int kSteps = 64;
constexpr int kMaxIterations = 40;
constexpr double kConverged = 1e-14;  // residuals are sines of angles
constexpr double kAcceptable = 1e-10;
constexpr double kDifference = 1e-7;  // finite-difference step, in units of the mean semi-axis

Vec3 scaled(const Vec3 &E, const Vec3 &x) {
    return Vec3(E[0] * x[0], E[1] * x[1], E[2] * x[2]);
}

Vec3 unit(const Vec3 &v) {
    const double n = v.norm();
    return n > 0 ? v / n : Vec3(0);
}

// Outward unit normal at surface point x of the ellipsoid x' E x = 1.
Vec3 normal(const Vec3 &E, const Vec3 &x) {
    return unit(scaled(E, x));
}

// Back onto the surface along the ray from the centre.
Vec3 retract(const Vec3 &E, const Vec3 &x) {
    return x / std::sqrt(SimTK::dot(x, scaled(E, x)));
}

// A unit-speed curve on x' E x = 1 is a geodesic when its acceleration is normal to the surface:
// x'' = -(x'' E x') / |E x|^2 E x (differentiate x' E x = 1 twice).
void geodesic_rate(const Vec3 &E, const Vec3 &x, const Vec3 &v, Vec3 &dx, Vec3 &dv) {
    const Vec3 Ex = scaled(E, x);
    dx = v;
    dv = -(SimTK::dot(v, scaled(E, v)) / SimTK::dot(Ex, Ex)) * Ex;
}

// Integrates the geodesic from x with unit direction v over arc length `length` (RK4).
void shoot(const Vec3 &E, Vec3 x, Vec3 v, double length, Vec3 &x_end, Vec3 &v_end) {
    const double h = length / kSteps;
    for (int k = 0; k < kSteps; ++k) {
        Vec3 k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
        geodesic_rate(E, x, v, k1x, k1v);
        geodesic_rate(E, x + 0.5 * h * k1x, v + 0.5 * h * k1v, k2x, k2v);
        geodesic_rate(E, x + 0.5 * h * k2x, v + 0.5 * h * k2v, k3x, k3v);
        geodesic_rate(E, x + h * k3x, v + h * k3v, k4x, k4v);
        x += (h / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    x_end = x;
    v_end = unit(v);
}

// The three conditions of a shortest path, zero at the solution: the segment from p1 is
// tangent at t1; at the geodesic's end t2 the line to p2 is tangent to the surface and runs
// along the geodesic's direction. False where the path makes no sense (p2 behind t2).
bool residuals(const Vec3 &E, const Vec3 &p1, const Vec3 &p2, const Vec3 &t1, double length,
               double r[3], Vec3 &t2) {
    const Vec3 n1 = normal(E, t1);
    const Vec3 u1 = unit(t1 - p1);
    r[0] = SimTK::dot(n1, u1);
    const Vec3 d1 = unit(u1 - r[0] * n1);
    Vec3 d2;
    shoot(E, t1, d1, length, t2, d2);
    const Vec3 n2 = normal(E, t2);
    const Vec3 u2 = unit(p2 - t2);
    if (SimTK::dot(d2, u2) <= 0.0) return false;
    r[1] = SimTK::dot(n2, u2);
    r[2] = SimTK::dot(unit(SimTK::cross(d2, n2)), u2);
    return std::isfinite(r[0] + r[1] + r[2]);
}

double norm3(const double r[3]) {
    return std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
}

// Solves J s = -r for 3x3 J by Cramer's rule; false if J is singular.
bool newton_step(const double J[3][3], const double r[3], double s[3]) {
    auto det = [](const double m[3][3]) {
        return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double d = det(J);
    if (!(std::fabs(d) > 1e-300)) return false;
    for (int c = 0; c < 3; ++c) {
        double m[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) m[i][j] = (j == c) ? -r[i] : J[i][j];
        s[c] = det(m) / d;
    }
    return true;
}

}  // namespace

bool ellipsoid_geodesic_path(const Vec3 &semi_axes, const Vec3 &P1, const Vec3 &P2, Vec3 &R1,
                             Vec3 &R2, double &arc_length) {
    // Work in units of the mean semi-axis.
    const double factor = 3.0 / (semi_axes[0] + semi_axes[1] + semi_axes[2]);
    const Vec3 a = semi_axes * factor;
    const Vec3 E(1.0 / (a[0] * a[0]), 1.0 / (a[1] * a[1]), 1.0 / (a[2] * a[2]));
    const Vec3 p1 = P1 * factor, p2 = P2 * factor;
    Vec3 t1 = retract(E, R1 * factor);
    double length = arc_length * factor;
    if (!(length > 0)) return false;

    Vec3 t2;
    double r[3];
    if (!residuals(E, p1, p2, t1, length, r, t2)) return false;
    double size = norm3(r);
    // Newton's method with its Jacobian (three extra shots) reused while a full step at least
    // halves the residuals: from OpenSim's path, the usual start, that is most steps, and each
    // then costs one shot instead of four. A fresh Jacobian's step is damped (halved until the
    // residuals shrink); a stale one that stops helping is recomputed first.
    double J[3][3];
    bool have_jacobian = false, fresh = false;
    Vec3 e1, e2;  // the tangent directions the Jacobian's columns move t1 along
    for (int iteration = 0; iteration < kMaxIterations && size > kConverged; ++iteration) {
        auto moved = [&](const double s[3], Vec3 &t, double &l) {
            t = retract(E, t1 + s[0] * e1 + s[1] * e2);
            l = length + s[2];
        };
        if (!have_jacobian) {
            // Unknowns: t1 moved in its tangent plane (then back onto the surface), the length.
            const Vec3 n = normal(E, t1);
            e1 = unit(SimTK::cross(n, std::fabs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
            e2 = SimTK::cross(n, e1);
            bool ok = true;
            for (int c = 0; c < 3 && ok; ++c) {
                double s[3] = {0, 0, 0}, rc[3];
                s[c] = kDifference;
                Vec3 t, t2c;
                double l;
                moved(s, t, l);
                ok = residuals(E, p1, p2, t, l, rc, t2c);
                for (int i = 0; i < 3 && ok; ++i) J[i][c] = (rc[i] - r[i]) / kDifference;
            }
            if (!ok) break;
            have_jacobian = fresh = true;
        }
        double step[3];
        if (!newton_step(J, r, step)) break;
        bool improved = false;
        for (int halving = 0; halving < (fresh ? 12 : 1) && !improved; ++halving) {
            Vec3 t, t2n;
            double l, rn[3];
            moved(step, t, l);
            if (l > 0 && residuals(E, p1, p2, t, l, rn, t2n) && norm3(rn) < size) {
                // A stale Jacobian is kept while its steps halve the residuals at least.
                if (!fresh && !(norm3(rn) < 0.5 * size)) have_jacobian = false;
                t1 = t;
                length = l;
                t2 = t2n;
                for (int i = 0; i < 3; ++i) r[i] = rn[i];
                size = norm3(rn);
                improved = true;
            } else {
                for (double &v : step) v *= 0.5;
            }
        }
        if (improved) {
            fresh = false;
        } else if (fresh) {
            break;  // at the limit of the arithmetic
        } else {
            have_jacobian = false;  // stale: recompute and try again
        }
    }
    if (!(size <= kAcceptable)) return false;
    R1 = t1 / factor;
    R2 = t2 / factor;
    arc_length = length / factor;
    return true;
}

}  // namespace sinew::path
