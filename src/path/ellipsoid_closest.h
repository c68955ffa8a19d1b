// Closest points on an ellipsoid (centred at the origin, semi-axes along x, y, z), by OpenSim's
// Newton iteration on the Lagrange multiplier of the closest-point problem, for the ellipsoid
// wrap (wrap_ellipsoid.cpp, ellipsoid_fan.cpp).
#pragma once
#include <algorithm>
#include <cmath>

#include "path/wrap_math.h"

namespace sinew::path::internal {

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
double closest_point_start(const Vec3 &ax, const Vec3 &p);

// Whether p lies on a coordinate plane (within SIMM's round-off). Inline, as closest_normal:
// the fan calls both once per node.
inline bool on_a_coordinate_plane(const Vec3 &p) {
    return std::fabs(p[0]) <= kRoundoff || std::fabs(p[1]) <= kRoundoff ||
           std::fabs(p[2]) <= kRoundoff;
}

// Closest point on the ellipsoid with semi-axes `ax` to p. Points on a coordinate plane (or
// `plane` >= 0, which forces one) reduce to the ellipse in that plane.
Vec3 nearest_on_ellipsoid(const Vec3 &ax, const Vec3 &p, int plane = -1);

// The outward normal at the closest surface point to p (inside), with its multiplier t solved
// to full precision from the start in t; false if it does not reach the root that gives the
// closest point. Newton stops after a step below 1e-9 of the multiplier's scale (the error
// left is near that step's square), or once two steps show quadratic convergence that leaves
// less than 1e-16 of the scale: the next step would be about |s1|^3 / s0^2, at rounding level.
inline bool closest_normal(const double a2[3], const Vec3 &p, double &t, Vec3 &normal) {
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

}  // namespace sinew::path::internal
