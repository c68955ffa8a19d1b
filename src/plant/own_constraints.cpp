// Constraint equations and the multiplier solve on TreeDynamics; see own_constraints.h.
#include "plant/own_constraints.h"

#include <algorithm>
#include <cmath>

namespace sinew {

using SimTK::SpatialVec;
using SimTK::Vec3;

namespace {

// A point S fixed on body 2 and, on body 1, either its own station (Distance) or the material
// point C that coincides with S: their positions, velocities and accelerations in G.
struct PointPair {
    Vec3 p1, p2;  // positions
    Vec3 r1, r2;  // from each body's origin
    Vec3 v1, v2;  // velocities
    Vec3 a1, a2;  // accelerations (velocity terms as asked)
};

PointPair point_pair(int body1, const Vec3 &point1, bool coincident, int body2, const Vec3 &point2,
                     const TreeDynamics::Scratch &w, const SpatialVec *A, bool velocity_terms) {
    PointPair pp;
    const SimTK::Transform &X1 = w.pose[body1], &X2 = w.pose[body2];
    pp.p2 = X2 * point2;
    pp.r2 = pp.p2 - X2.p();
    pp.p1 = coincident ? pp.p2 : X1 * point1;
    pp.r1 = pp.p1 - X1.p();
    const SpatialVec &V1 = w.velocity[body1], &V2 = w.velocity[body2];
    pp.v1 = V1[1] + V1[0] % pp.r1;
    pp.v2 = V2[1] + V2[0] % pp.r2;
    pp.a1 = A[body1][1] + A[body1][0] % pp.r1;
    pp.a2 = A[body2][1] + A[body2][0] % pp.r2;
    if (velocity_terms) {
        pp.a1 += V1[0] % (V1[0] % pp.r1);
        pp.a2 += V2[0] % (V2[0] % pp.r2);
    }
    return pp;
}

// Adds a force f at a point r from a body's origin (in G) to its spatial force there.
void add_station_force(int body, const Vec3 &r, const Vec3 &f, SpatialVec *forces) {
    forces[body] += SpatialVec(r % f, f);
}

// In-place Cholesky factor (lower, row-major) of the symmetric positive semidefinite S; an
// equation whose pivot falls below `tiny` is dependent on the earlier ones and is dropped
// (keep[j] = 0: its row and column of the factor are zero).
void factor_dropping(double *S, int n, double tiny, std::vector<double> &keep) {
    for (int j = 0; j < n; ++j) {
        double pivot = S[j * n + j];
        for (int k = 0; k < j; ++k) pivot -= S[j * n + k] * S[j * n + k];
        keep[j] = pivot > tiny ? 1.0 : 0.0;
        const double l = keep[j] != 0.0 ? std::sqrt(pivot) : 0.0;
        S[j * n + j] = l;
        for (int i = j + 1; i < n; ++i) {
            double v = S[i * n + j];
            for (int k = 0; k < j; ++k) v -= S[i * n + k] * S[j * n + k];
            S[i * n + j] = keep[j] != 0.0 ? v / l : 0.0;
        }
    }
}

void solve_factored(const double *L, int n, const std::vector<double> &keep, double *x) {
    for (int i = 0; i < n; ++i) {
        if (keep[i] == 0.0) {
            x[i] = 0.0;
            continue;
        }
        for (int k = 0; k < i; ++k) x[i] -= L[i * n + k] * x[k];
        x[i] /= L[i * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {
        if (keep[i] == 0.0) continue;
        for (int k = i + 1; k < n; ++k) x[i] -= L[k * n + i] * x[k];
        x[i] /= L[i * n + i];
    }
}

}  // namespace

void OwnConstraints::add(Constraint k, int equations) {
    k.first_equation = num_equations_;
    k.num_equations = equations;
    num_equations_ += equations;
    constraints_.push_back(std::move(k));
}

void OwnConstraints::add_point_on_line(int line_body, const Vec3 &direction,
                                       const Vec3 &point_on_line, int follower_body,
                                       const Vec3 &follower_point) {
    Constraint k;
    k.kind = Kind::PointOnLine;
    k.body1 = line_body;
    k.body2 = follower_body;
    k.point1 = point_on_line;
    k.point2 = follower_point;
    const SimTK::UnitVec3 z(direction);
    const SimTK::UnitVec3 x = z.perp();
    k.normal[0] = Vec3(x);
    k.normal[1] = Vec3(SimTK::UnitVec3(z % x));
    add(k, 2);
}

void OwnConstraints::add_point(int body1, const Vec3 &point1, int body2, const Vec3 &point2) {
    Constraint k;
    k.kind = Kind::Point;
    k.body1 = body1;
    k.body2 = body2;
    k.point1 = point1;
    k.point2 = point2;
    add(k, 3);
}

void OwnConstraints::add_distance(int body1, const Vec3 &point1, int body2, const Vec3 &point2) {
    Constraint k;
    k.kind = Kind::Distance;
    k.body1 = body1;
    k.body2 = body2;
    k.point1 = point1;
    k.point2 = point2;
    add(k, 1);
}

void OwnConstraints::add_coupler(FunctionPtr f, int independent_q, int independent_u,
                                 int dependent_u) {
    Constraint k;
    k.kind = Kind::Coupler;
    k.function = std::move(f);
    k.q1 = independent_q;
    k.u1 = independent_u;
    k.u2 = dependent_u;
    add(k, 1);
}

void OwnConstraints::add_prescribed(FunctionPtr f, int u) {
    Constraint k;
    k.kind = Kind::Prescribed;
    k.function = std::move(f);
    k.u1 = u;
    add(k, 1);
}

void OwnConstraints::make_scratch(const TreeDynamics &tree, int num_u, Scratch &c) const {
    const int m = num_equations_, nb = tree.num_bodies();
    const SpatialVec zero(Vec3(0), Vec3(0));
    c.mu.assign(m, 0.0);
    c.rhs.assign(m, 0.0);
    c.keep.assign(m, 0.0);
    c.S.assign(static_cast<size_t>(m) * m, 0.0);
    c.udot.assign(static_cast<size_t>(m) * num_u, 0.0);
    c.accelerations.assign(static_cast<size_t>(m) * nb, zero);
    c.body_forces.assign(nb, zero);
    c.mobility_forces.assign(num_u, 0.0);
    c.num_u = num_u;
}

void OwnConstraints::errors(const TreeDynamics &tree, const Constraint &k,
                            const TreeDynamics::Scratch &w, double t, const double *q,
                            const double *u, const SpatialVec *A, const double *udot,
                            bool velocity_terms, double *out) const {
    switch (k.kind) {
        case Kind::PointOnLine: {
            const PointPair pp =
                point_pair(k.body1, k.point1, true, k.body2, k.point2, w, A, velocity_terms);
            Vec3 relative = pp.a2 - pp.a1;
            if (velocity_terms) relative -= 2.0 * (w.velocity[k.body1][0] % (pp.v2 - pp.v1));
            const SimTK::Rotation &R = w.pose[k.body1].R();
            for (int e = 0; e < 2; ++e) out[e] = SimTK::dot(R * k.normal[e], relative);
            return;
        }
        case Kind::Point: {
            const PointPair pp =
                point_pair(k.body1, k.point1, true, k.body2, k.point2, w, A, velocity_terms);
            Vec3 relative = pp.a2 - pp.a1;
            if (velocity_terms) {
                const int ancestor = tree.common_ancestor(k.body1, k.body2);
                relative -= 2.0 * (w.velocity[ancestor][0] % (pp.v2 - pp.v1));
            }
            for (int e = 0; e < 3; ++e) out[e] = relative[e];
            return;
        }
        case Kind::Distance: {
            const PointPair pp =
                point_pair(k.body1, k.point1, false, k.body2, k.point2, w, A, velocity_terms);
            const Vec3 r = pp.p2 - pp.p1;
            const double length = r.norm();
            const Vec3 along = length > 0 ? r / length : Vec3(0);
            out[0] = SimTK::dot(pp.a2 - pp.a1, along);
            if (velocity_terms && length > 0) {
                const Vec3 v = pp.v2 - pp.v1;
                out[0] += (SimTK::dot(v, v) - SimTK::square(SimTK::dot(v, along))) / length;
            }
            return;
        }
        case Kind::Coupler: {
            const double x = q[k.q1];
            out[0] = k.function->derivative(x, 1) * udot[k.u1] - udot[k.u2];
            if (velocity_terms) out[0] += k.function->derivative(x, 2) * u[k.u1] * u[k.u1];
            return;
        }
        case Kind::Prescribed:
            out[0] = udot[k.u1];
            if (velocity_terms) out[0] -= k.function->derivative(t, 2);
            return;
    }
}

void OwnConstraints::unit_force(const Constraint &k, int e, const TreeDynamics::Scratch &w,
                                const double *q, Scratch &c) const {
    const SpatialVec zero(Vec3(0), Vec3(0));
    std::fill(c.body_forces.begin(), c.body_forces.end(), zero);
    std::fill(c.mobility_forces.begin(), c.mobility_forces.end(), 0.0);
    SpatialVec *F = c.body_forces.data();
    switch (k.kind) {
        case Kind::PointOnLine:
        case Kind::Point:
        case Kind::Distance: {
            const bool coincident = k.kind != Kind::Distance;
            const PointPair pp = point_pair(k.body1, k.point1, coincident, k.body2, k.point2, w,
                                            w.acceleration.data(), false);
            Vec3 f(0);
            if (k.kind == Kind::PointOnLine) {
                f = w.pose[k.body1].R() * k.normal[e];
            } else if (k.kind == Kind::Point) {
                f[e] = 1.0;
            } else {
                const Vec3 r = pp.p2 - pp.p1;
                const double length = r.norm();
                if (length > 0) f = r / length;
            }
            add_station_force(k.body2, pp.r2, f, F);
            add_station_force(k.body1, pp.r1, -f, F);
            F[0] = zero;  // Ground takes no force
            return;
        }
        case Kind::Coupler:
            c.mobility_forces[k.u1] += k.function->derivative(q[k.q1], 1);
            c.mobility_forces[k.u2] -= 1.0;
            return;
        case Kind::Prescribed:
            c.mobility_forces[k.u1] = 1.0;
            return;
    }
}

void OwnConstraints::solve(const TreeDynamics &tree, TreeDynamics::Scratch &w, double t,
                           const double *q, const double *u, Scratch &c, double *udot) const {
    const int m = num_equations_, nu = c.num_u, nb = tree.num_bodies();
    if (m == 0) return;
    // The errors of the unconstrained accelerations, and each multiplier's response.
    for (const Constraint &k : constraints_)
        errors(tree, k, w, t, q, u, w.acceleration.data(), udot, true,
               c.rhs.data() + k.first_equation);
    for (const Constraint &k : constraints_)
        for (int e = 0; e < k.num_equations; ++e) {
            const int col = k.first_equation + e;
            unit_force(k, e, w, q, c);
            double *udot_col = c.udot.data() + static_cast<size_t>(col) * nu;
            SpatialVec *A_col = c.accelerations.data() + static_cast<size_t>(col) * nb;
            tree.response(c.body_forces.data(), c.mobility_forces.data(), w, udot_col, A_col);
            double row[6];
            for (const Constraint &j : constraints_) {
                errors(tree, j, w, t, q, u, A_col, udot_col, false, row);
                for (int r = 0; r < j.num_equations; ++r)
                    c.S[static_cast<size_t>(j.first_equation + r) * m + col] = row[r];
            }
        }
    double largest = 0;
    for (int i = 0; i < m; ++i) largest = std::max(largest, std::fabs(c.S[i * m + i]));
    factor_dropping(c.S.data(), m, 1e-13 * largest, c.keep);
    for (int i = 0; i < m; ++i) c.mu[i] = -c.rhs[i];
    solve_factored(c.S.data(), m, c.keep, c.mu.data());
    for (int col = 0; col < m; ++col) {
        const double *udot_col = c.udot.data() + static_cast<size_t>(col) * nu;
        for (int i = 0; i < nu; ++i) udot[i] += c.mu[col] * udot_col[i];
    }
}

}  // namespace sinew
