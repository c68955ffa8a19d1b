// The articulated-body recursion and the kinematics of pin, slider and weld trees; see
// tree_dynamics.h.
#include "plant/tree_dynamics.h"

#include <cmath>

namespace sinew {

using SimTK::Mat33;
using SimTK::SpatialMat;
using SimTK::SpatialVec;
using SimTK::Vec3;

namespace {

// The spatial dot product ~H * F of a mobility column (angular; linear) with a spatial force
// (moment; force) or with another spatial vector of the dual kind.
inline double spatial_dot(const SpatialVec &a, const SpatialVec &b) {
    return SimTK::dot(a[0], b[0]) + SimTK::dot(a[1], b[1]);
}

// m times the identity, element by element (Mat33's scalar constructor sets a strided diagonal
// view, on which GCC 12's -Warray-bounds misfires).
inline Mat33 diagonal(double m) {
    return Mat33(m, 0, 0, 0, m, 0, 0, 0, m);
}

inline SpatialVec times(const SpatialMat &P, const SpatialVec &v) {
    return SpatialVec(P(0, 0) * v[0] + P(0, 1) * v[1], P(1, 0) * v[0] + P(1, 1) * v[1]);
}

// X P X^T with X = [1 [p]x; 0 1]: an articulated inertia about a body's origin moved to a point
// at -p from it (its parent's origin), for forces there as the recursion shifts them.
SpatialMat shifted(const SpatialMat &P, const Vec3 &p) {
    const Mat33 S = SimTK::crossMat(p);
    const Mat33 top_right = P(0, 1) + S * P(1, 1);
    SpatialMat out;
    out(0, 0) = P(0, 0) + S * P(1, 0) - top_right * S;
    out(0, 1) = top_right;
    out(1, 0) = P(1, 0) - P(1, 1) * S;
    out(1, 1) = P(1, 1);
    return out;
}

// In-place Cholesky factor (lower triangle, row-major n x n) of a symmetric positive definite
// matrix; false if a pivot is not positive.
bool cholesky(double *d, int n) {
    for (int j = 0; j < n; ++j) {
        double pivot = d[j * n + j];
        for (int k = 0; k < j; ++k) pivot -= d[j * n + k] * d[j * n + k];
        if (!(pivot > 0.0)) return false;
        const double l = std::sqrt(pivot);
        d[j * n + j] = l;
        for (int i = j + 1; i < n; ++i) {
            double v = d[i * n + j];
            for (int k = 0; k < j; ++k) v -= d[i * n + k] * d[j * n + k];
            d[i * n + j] = v / l;
        }
    }
    return true;
}

// Solves L L^T x = x in place with the factor from cholesky().
void cholesky_solve(const double *l, int n, double *x) {
    for (int i = 0; i < n; ++i) {
        for (int k = 0; k < i; ++k) x[i] -= l[i * n + k] * x[k];
        x[i] /= l[i * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {
        for (int k = i + 1; k < n; ++k) x[i] -= l[k * n + i] * x[k];
        x[i] /= l[i * n + i];
    }
}

}  // namespace

TreeDynamics::TreeDynamics(const SimTK::SimbodyMatterSubsystem &matter,
                           const SimTK::State &model_state)
    : matter_(matter) {
    const int nb = matter.getNumBodies();
    nodes_.resize(nb);
    own_kinematics_ = true;
    for (int b = 1; b < nb; ++b) {
        const SimTK::MobilizedBody &mobod = matter.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        Node &node = nodes_[b];
        node.index = SimTK::MobilizedBodyIndex(b);
        node.parent = mobod.getParentMobilizedBody().getMobilizedBodyIndex();
        node.first_q = mobod.getFirstQIndex(model_state);
        node.first_u = mobod.getFirstUIndex(model_state);
        node.num_u = mobod.getNumU(model_state);
        node.first_d = num_d_;
        num_d_ += node.num_u * node.num_u;
        if (SimTK::MobilizedBody::Pin::isInstanceOf(mobod))
            node.joint = Joint::Pin;
        else if (SimTK::MobilizedBody::Slider::isInstanceOf(mobod))
            node.joint = Joint::Slider;
        else if (SimTK::MobilizedBody::Weld::isInstanceOf(mobod))
            node.joint = Joint::Weld;
        else
            own_kinematics_ = false;
        node.X_PF = mobod.getDefaultInboardFrame();
        node.X_MB = ~mobod.getDefaultOutboardFrame();
        const SimTK::MassProperties &mp = mobod.getDefaultMassProperties();
        node.mass = mp.getMass();
        node.mass_center = mp.getMassCenter();
        node.origin_inertia = mp.getInertia().toMat33();
    }
    num_u_ = model_state.getNU();
    if (model_state.getNQ() != num_u_) own_kinematics_ = false;
}

void TreeDynamics::make_scratch(Scratch &w) const {
    const size_t nb = nodes_.size();
    const SpatialVec zero(Vec3(0), Vec3(0));
    w.z.assign(nb, zero);
    w.coriolis.assign(nb, zero);
    w.gyroscopic.assign(nb, zero);
    w.acceleration.assign(nb, zero);
    w.pose.assign(nb, SimTK::Transform());
    w.velocity.assign(nb, zero);
    w.inertia.assign(nb, SpatialMat(diagonal(0), diagonal(0), diagonal(0), diagonal(0)));
    w.body_inertia.assign(nb, diagonal(0));
    w.mass_center.assign(nb, Vec3(0));
    w.H.assign(num_u_, zero);
    w.PH.assign(num_u_, zero);
    w.eps.assign(num_u_, 0.0);
    w.rhs.assign(num_u_, 0.0);
    w.D.assign(num_d_, 0.0);
    w.current = 0;
}

void TreeDynamics::load_poses(const SimTK::State &s, Scratch &w) const {
    for (size_t b = 1; b < nodes_.size(); ++b)
        w.pose[b] = matter_.getMobilizedBody(nodes_[b].index).getBodyTransform(s);
}

int TreeDynamics::accelerations(const SimTK::State &s, const SpatialVec *body_forces,
                                const double *mobility_forces, Scratch &w, double *udot) const {
    matter_.realizeArticulatedBodyInertias(s);  // once per q; kept in the State's cache
    for (size_t b = 1; b < nodes_.size(); ++b) {
        const Node &node = nodes_[b];
        const SimTK::MobilizedBody &mobod = matter_.getMobilizedBody(node.index);
        w.inertia[b] = matter_.getArticulatedBodyInertia(s, node.index).toSpatialMat();
        w.coriolis[b] = matter_.getMobilizerCoriolisAcceleration(s, node.index);
        w.gyroscopic[b] = matter_.getGyroscopicForce(s, node.index);
        for (int k = 0; k < node.num_u; ++k)
            w.H[node.first_u + k] = mobod.getHCol(s, SimTK::MobilizerUIndex(k));
    }
    return recursion(body_forces, mobility_forces, w, udot);
}

void TreeDynamics::kinematics(const double *q, const double *u, Scratch &w) const {
    if (w.current < 1) positions(q, w);
    if (w.current < 2) velocities(u, w);
    w.current = 2;
}

int TreeDynamics::accelerations(const SpatialVec *body_forces, const double *mobility_forces,
                                Scratch &w, double *udot) const {
    return recursion(body_forces, mobility_forces, w, udot);
}

void TreeDynamics::positions(const double *q, Scratch &w) const {
    const int nb = static_cast<int>(nodes_.size());
    // Outward: poses, hinges, and each body's own spatial inertia about its origin, in Ground.
    for (int b = 1; b < nb; ++b) {
        const Node &node = nodes_[b];
        const SimTK::Transform &X_GP = w.pose[node.parent];
        const SimTK::Rotation R_GF = X_GP.R() * node.X_PF.R();
        const Vec3 p_GF = X_GP.p() + X_GP.R() * node.X_PF.p();
        SimTK::Rotation R_GM = R_GF;
        Vec3 p_GM = p_GF;
        if (node.joint == Joint::Pin) R_GM = R_GF * SimTK::Rotation(q[node.first_q], SimTK::ZAxis);
        if (node.joint == Joint::Slider) p_GM += R_GF.x() * q[node.first_q];
        SimTK::Transform &X_GB = w.pose[b];
        X_GB = SimTK::Transform(R_GM * node.X_MB.R(), p_GM + R_GM * node.X_MB.p());
        if (node.joint == Joint::Pin) {
            const Vec3 axis = R_GF.z();
            w.H[node.first_u] = SpatialVec(axis, axis % (X_GB.p() - p_GM));
        } else if (node.joint == Joint::Slider) {
            w.H[node.first_u] = SpatialVec(Vec3(0), Vec3(R_GF.x()));
        }
        const Vec3 c = X_GB.R() * node.mass_center;
        const Mat33 I = X_GB.R() * node.origin_inertia * ~X_GB.R();
        w.mass_center[b] = c;
        w.body_inertia[b] = I;
        const Mat33 mc = SimTK::crossMat(node.mass * c);
        w.inertia[b] = SpatialMat(I, mc, -mc, diagonal(node.mass));
    }
    // Inward: each body's articulated inertia, less what its free mobility passes on, added to
    // its parent's (Pin and Slider have one mobility, Weld none).
    for (int b = nb - 1; b >= 1; --b) {
        const Node &node = nodes_[b];
        if (node.parent == 0) continue;
        SpatialMat passed = w.inertia[b];
        if (node.num_u == 1) {
            const SpatialVec PH = times(passed, w.H[node.first_u]);
            const double D = spatial_dot(w.H[node.first_u], PH);
            // A singular D is reported by the recursion; nothing is passed on across it.
            if (D > 0.0) {
                for (int i = 0; i < 2; ++i)
                    for (int j = 0; j < 2; ++j) passed(i, j) -= (PH[i] * ~PH[j]) / D;
            }
        }
        w.inertia[node.parent] += shifted(passed, w.pose[b].p() - w.pose[node.parent].p());
    }
}

void TreeDynamics::velocities(const double *u, Scratch &w) const {
    const int nb = static_cast<int>(nodes_.size());
    for (int b = 1; b < nb; ++b) {
        const Node &node = nodes_[b];
        const SpatialVec &V_GP = w.velocity[node.parent];
        const Vec3 &w_P = V_GP[0];
        const Vec3 r = w.pose[b].p() - w.pose[node.parent].p();
        SpatialVec relative(Vec3(0), Vec3(0));  // V_PB_G = H u
        if (node.num_u == 1) relative = w.H[node.first_u] * u[node.first_u];
        const Vec3 &w_rel = relative[0], &v_rel = relative[1];
        SpatialVec &V = w.velocity[b];
        V = SpatialVec(w_P + w_rel, V_GP[1] + w_P % r + v_rel);
        // The velocity terms of this body's acceleration given its parent's: the parent's
        // rotation carrying the hinge along, and (Pin) the hinge's own turn, w_rel x v_rel.
        w.coriolis[b] =
            SpatialVec(w_P % w_rel, w_P % (w_P % r) + 2.0 * (w_P % v_rel) + w_rel % v_rel);
        const Vec3 &omega = V[0];
        const Vec3 &c = w.mass_center[b];
        w.gyroscopic[b] =
            SpatialVec(omega % (w.body_inertia[b] * omega), node.mass * (omega % (omega % c)));
    }
}

int TreeDynamics::recursion(const SpatialVec *body_forces, const double *mobility_forces,
                            Scratch &w, double *udot) const {
    const int nb = static_cast<int>(nodes_.size());
    for (int b = 1; b < nb; ++b) w.z[b] = SpatialVec(Vec3(0), Vec3(0));

    // Inward: each body's residual force z, reduced to its parent across its free mobilities.
    for (int b = nb - 1; b >= 1; --b) {
        const Node &node = nodes_[b];
        const SpatialMat &P = w.inertia[b];
        SpatialVec &z = w.z[b];
        z += times(P, w.coriolis[b]) + w.gyroscopic[b] - body_forces[b];
        const int u0 = node.first_u, n = node.num_u;
        double *D = w.D.data() + node.first_d;
        for (int k = 0; k < n; ++k) {
            w.PH[u0 + k] = times(P, w.H[u0 + k]);
            w.eps[u0 + k] = mobility_forces[u0 + k] - spatial_dot(w.H[u0 + k], z);
        }
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) D[j * n + k] = spatial_dot(w.H[u0 + j], w.PH[u0 + k]);
        if (!cholesky(D, n)) return b;
        if (node.parent == 0) continue;  // Ground takes no force
        double *y = w.rhs.data() + u0;
        for (int k = 0; k < n; ++k) y[k] = w.eps[u0 + k];
        cholesky_solve(D, n, y);
        SpatialVec reduced = z;
        for (int k = 0; k < n; ++k) reduced += w.PH[u0 + k] * y[k];
        const Vec3 p = w.pose[b].p() - w.pose[node.parent].p();
        w.z[node.parent] += SpatialVec(reduced[0] + p % reduced[1], reduced[1]);
    }

    // Outward: each body's acceleration from its parent's and its own udot.
    for (int b = 1; b < nb; ++b) {
        const Node &node = nodes_[b];
        const int u0 = node.first_u, n = node.num_u;
        SpatialVec A(Vec3(0), Vec3(0));
        if (node.parent != 0) {
            const SpatialVec &Ap = w.acceleration[node.parent];
            A = SpatialVec(Ap[0], Ap[1] + Ap[0] % (w.pose[b].p() - w.pose[node.parent].p()));
        }
        double *x = udot + u0;
        for (int k = 0; k < n; ++k) x[k] = w.eps[u0 + k] - spatial_dot(w.PH[u0 + k], A);
        cholesky_solve(w.D.data() + node.first_d, n, x);
        for (int k = 0; k < n; ++k) A += w.H[u0 + k] * x[k];
        w.acceleration[b] = A + w.coriolis[b];
    }
    return 0;
}

}  // namespace sinew
