// The articulated-body recursion; see tree_dynamics.h.
#include "plant/tree_dynamics.h"

#include <cmath>

namespace sinew {

using SimTK::SpatialVec;
using SimTK::Vec3;

namespace {

// The spatial dot product ~H * F of a mobility column (angular; linear) with a spatial force
// (moment; force) or with another spatial vector of the dual kind.
inline double spatial_dot(const SpatialVec &a, const SpatialVec &b) {
    return SimTK::dot(a[0], b[0]) + SimTK::dot(a[1], b[1]);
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
    for (int b = 1; b < nb; ++b) {
        const SimTK::MobilizedBody &mobod = matter.getMobilizedBody(SimTK::MobilizedBodyIndex(b));
        Node &node = nodes_[b];
        node.index = SimTK::MobilizedBodyIndex(b);
        node.parent = mobod.getParentMobilizedBody().getMobilizedBodyIndex();
        node.first_u = mobod.getFirstUIndex(model_state);
        node.num_u = mobod.getNumU(model_state);
        node.first_d = num_d_;
        num_d_ += node.num_u * node.num_u;
    }
    num_u_ = model_state.getNU();
}

void TreeDynamics::make_scratch(Scratch &w) const {
    const size_t nb = nodes_.size();
    w.z.assign(nb, SpatialVec(Vec3(0), Vec3(0)));
    w.coriolis.assign(nb, SpatialVec(Vec3(0), Vec3(0)));
    w.acceleration.assign(nb, SpatialVec(Vec3(0), Vec3(0)));
    w.pose.assign(nb, SimTK::Transform());
    w.H.assign(num_u_, SpatialVec(Vec3(0), Vec3(0)));
    w.PH.assign(num_u_, SpatialVec(Vec3(0), Vec3(0)));
    w.eps.assign(num_u_, 0.0);
    w.rhs.assign(num_u_, 0.0);
    w.D.assign(num_d_, 0.0);
}

void TreeDynamics::load_poses(const SimTK::State &s, Scratch &w) const {
    for (size_t b = 1; b < nodes_.size(); ++b)
        w.pose[b] = matter_.getMobilizedBody(nodes_[b].index).getBodyTransform(s);
}

int TreeDynamics::accelerations(const SimTK::State &s, const SpatialVec *body_forces,
                                const double *mobility_forces, Scratch &w, double *udot) const {
    const int nb = static_cast<int>(nodes_.size());
    for (int b = 1; b < nb; ++b) w.z[b] = SpatialVec(Vec3(0), Vec3(0));
    matter_.realizeArticulatedBodyInertias(s);  // once per q; kept in the State's cache

    // Inward: each body's residual force z, reduced to its parent across its free mobilities.
    for (int b = nb - 1; b >= 1; --b) {
        const Node &node = nodes_[b];
        const SimTK::MobilizedBody &mobod = matter_.getMobilizedBody(node.index);
        const SimTK::ArticulatedInertia &P = matter_.getArticulatedBodyInertia(s, node.index);
        const SpatialVec &a = matter_.getMobilizerCoriolisAcceleration(s, node.index);
        w.coriolis[b] = a;
        SpatialVec &z = w.z[b];
        z += P * a + matter_.getGyroscopicForce(s, node.index) - body_forces[b];
        const int u0 = node.first_u, n = node.num_u;
        double *D = w.D.data() + node.first_d;
        for (int k = 0; k < n; ++k) {
            w.H[u0 + k] = mobod.getHCol(s, SimTK::MobilizerUIndex(k));
            w.PH[u0 + k] = P * w.H[u0 + k];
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
