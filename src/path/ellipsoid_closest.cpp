// Closest points on an ellipsoid. See ellipsoid_closest.h.
#include "path/ellipsoid_closest.h"

namespace sinew::path::internal {

namespace {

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

// Closest point on the ellipsoid with semi-axes `ax` to p, off the coordinate planes. (OpenSim
// leaves the output untouched if 64 iterations do not converge; this returns the last iterate.)
Vec3 nearest_off_planes(const Vec3 &ax, const Vec3 &p) {
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    double t = closest_point_start(ax, p);
    bool found;
    closest_point_multipliers<1>(a2, &p, &t, &found, 1);
    return Vec3(a2[0] * p[0] / (t + a2[0]), a2[1] * p[1] / (t + a2[1]), a2[2] * p[2] / (t + a2[2]));
}

}  // namespace

double closest_point_start(const Vec3 &ax, const Vec3 &p) {
    if (sq(p[0] / ax[0]) + sq(p[1] / ax[1]) + sq(p[2] / ax[2]) < 1.0) return 0.0;
    return std::max(ax[0], std::max(ax[1], ax[2])) * p.norm();
}

Vec3 nearest_on_ellipsoid(const Vec3 &ax, const Vec3 &p, int plane) {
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

}  // namespace sinew::path::internal
