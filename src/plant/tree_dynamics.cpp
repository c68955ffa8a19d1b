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

using Block = double[3][3];

// The rotational block of P (an inertia about the body's origin) times w.
inline Vec3 rotational_times(const SpatialInertia66 &P, const Vec3 &w) {
    const Block &I = P.b[0][0];
    return Vec3(I[0][0] * w[0] + I[0][1] * w[1] + I[0][2] * w[2],
                I[1][0] * w[0] + I[1][1] * w[1] + I[1][2] * w[2],
                I[2][0] * w[0] + I[2][1] * w[1] + I[2][2] * w[2]);
}

// P v for a spatial vector v (angular; linear).
inline SpatialVec times(const SpatialInertia66 &P, const SpatialVec &v) {
    SpatialVec out;
    for (int i = 0; i < 2; ++i)
        for (int r = 0; r < 3; ++r) {
            double sum = 0.0;
            for (int j = 0; j < 2; ++j) {
                const double *row = P.b[i][j][r];
                sum += row[0] * v[j][0] + row[1] * v[j][1] + row[2] * v[j][2];
            }
            out[i][r] = sum;
        }
    return out;
}

// out = [p]x M (each column of M crossed with p).
inline void cross_times(const Vec3 &p, const Block &M, Block &out) {
    for (int c = 0; c < 3; ++c) {
        out[0][c] = p[1] * M[2][c] - p[2] * M[1][c];
        out[1][c] = p[2] * M[0][c] - p[0] * M[2][c];
        out[2][c] = p[0] * M[1][c] - p[1] * M[0][c];
    }
}

// out = M [p]x (each row r of M becomes r x p).
inline void times_cross(const Block &M, const Vec3 &p, Block &out) {
    for (int r = 0; r < 3; ++r) {
        out[r][0] = M[r][1] * p[2] - M[r][2] * p[1];
        out[r][1] = M[r][2] * p[0] - M[r][0] * p[2];
        out[r][2] = M[r][0] * p[1] - M[r][1] * p[0];
    }
}

// to += X P X^T with X = [1 [p]x; 0 1]: an articulated inertia about a body's origin moved to a
// point at -p from it (its parent's origin), as the recursion shifts forces, and added there.
void add_shifted(const SpatialInertia66 &P, const Vec3 &p, SpatialInertia66 &to) {
    Block top_right, a, b;
    cross_times(p, P.b[1][1], a);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) top_right[r][c] = P.b[0][1][r][c] + a[r][c];
    cross_times(p, P.b[1][0], a);
    times_cross(top_right, p, b);
    Block lower_left;
    times_cross(P.b[1][1], p, lower_left);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            to.b[0][0][r][c] += P.b[0][0][r][c] + a[r][c] - b[r][c];
            to.b[0][1][r][c] += top_right[r][c];
            to.b[1][0][r][c] += P.b[1][0][r][c] - lower_left[r][c];
            to.b[1][1][r][c] += P.b[1][1][r][c];
        }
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
                           const SimTK::State &model_state,
                           const std::vector<FunctionJoint> &function_joints,
                           const std::vector<SimTK::MobilizedBodyIndex> &prescribed_bodies)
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
        for (const FunctionJoint &f : function_joints)
            if (f.body == b && node.joint == Joint::Other && f.kinematics.num_u() == node.num_u &&
                node.num_u <= 6) {
                node.joint = Joint::Function;
                node.function_joint = static_cast<int>(function_joints_.size());
                function_joints_.push_back(f.kinematics);
            }
        if (node.joint == Joint::Other) own_kinematics_ = false;
        for (SimTK::MobilizedBodyIndex p : prescribed_bodies)
            if (p == b) node.prescribed = true;
        node.fixed = node.joint == Joint::Weld && (node.parent == 0 || nodes_[node.parent].fixed);
        const SimTK::Transform X_PF = mobod.getDefaultInboardFrame();
        const SimTK::Transform X_MB = ~mobod.getDefaultOutboardFrame();
        const SimTK::MassProperties &mp = mobod.getDefaultMassProperties();
        const Mat33 inertia = mp.getInertia().toMat33();
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                node.R_PF[r][c] = X_PF.R().asMat33()(r, c);
                node.R_MB[r][c] = X_MB.R().asMat33()(r, c);
                node.origin_inertia[r][c] = inertia(r, c);
            }
            node.p_PF[r] = X_PF.p()[r];
            node.p_MB[r] = X_MB.p()[r];
            node.mass_center[r] = mp.getMassCenter()[r];
        }
        node.mass = mp.getMass();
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
    w.inertia.assign(nb, SpatialInertia66{});
    w.rigid_inertia.assign(nb, SpatialInertia66{});
    w.fixed_ready = false;
    w.mass_center.assign(nb, Vec3(0));
    w.H.assign(num_u_, zero);
    w.PH.assign(num_u_, zero);
    w.eps.assign(num_u_, 0.0);
    w.rhs.assign(num_u_, 0.0);
    w.prescribed_udot.assign(num_u_, 0.0);
    w.D.assign(num_d_, 0.0);
    w.function_joint.assign(function_joints_.size(), Scratch::FunctionJointState{});
}

void TreeDynamics::load_poses(const SimTK::State &s, Scratch &w) const {
    for (size_t b = 1; b < nodes_.size(); ++b)
        w.pose[b] = matter_.getMobilizedBody(nodes_[b].index).getBodyTransform(s);
}

void TreeDynamics::load_velocities(const SimTK::State &s, Scratch &w) const {
    for (size_t b = 1; b < nodes_.size(); ++b)
        w.velocity[b] = matter_.getMobilizedBody(nodes_[b].index).getBodyVelocity(s);
}

int TreeDynamics::accelerations(const SimTK::State &s, const SpatialVec *body_forces,
                                const double *mobility_forces, Scratch &w, double *udot) const {
    matter_.realizeArticulatedBodyInertias(s);  // once per q; kept in the State's cache
    for (size_t b = 1; b < nodes_.size(); ++b) {
        const Node &node = nodes_[b];
        const SimTK::MobilizedBody &mobod = matter_.getMobilizedBody(node.index);
        const SpatialMat P = matter_.getArticulatedBodyInertia(s, node.index).toSpatialMat();
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c) w.inertia[b].b[i][j][r][c] = P(i, j)(r, c);
        w.coriolis[b] = matter_.getMobilizerCoriolisAcceleration(s, node.index);
        w.gyroscopic[b] = matter_.getGyroscopicForce(s, node.index);
        for (int k = 0; k < node.num_u; ++k)
            w.H[node.first_u + k] = mobod.getHCol(s, SimTK::MobilizerUIndex(k));
    }
    return recursion(body_forces, mobility_forces, w, udot);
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
        if (node.fixed && w.fixed_ready) {  // pose and the rest as computed the first time
            w.inertia[b] = w.rigid_inertia[b];
            continue;
        }
        double R_GB[3][3];
        body_pose(node, b, q, w, R_GB);
        body_inertia(node, b, R_GB, w);
        w.inertia[b] = w.rigid_inertia[b];  // the inward pass adds the children's to it
    }
    w.fixed_ready = true;
    articulated_inertias(w);
}

void TreeDynamics::body_pose(const Node &node, int b, const double *q, Scratch &w,
                             double R_GB[3][3]) const {
    const SimTK::Transform &X_GP = w.pose[node.parent];
    const SimTK::Mat33 &R_GP = X_GP.R().asMat33();
    const Vec3 &p_GP = X_GP.p();
    double R_GF[3][3], p_GF[3];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            R_GF[r][c] = R_GP(r, 0) * node.R_PF[0][c] + R_GP(r, 1) * node.R_PF[1][c] +
                         R_GP(r, 2) * node.R_PF[2][c];
        p_GF[r] = p_GP[r] + R_GP(r, 0) * node.p_PF[0] + R_GP(r, 1) * node.p_PF[1] +
                  R_GP(r, 2) * node.p_PF[2];
    }
    // The mobilizer: Pin turns about F's z by q, Slider moves along F's x by q.
    double R_GM[3][3], p_GM[3];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) R_GM[r][c] = R_GF[r][c];
        p_GM[r] = p_GF[r];
    }
    if (node.joint == Joint::Pin) {
        const double cq = std::cos(q[node.first_q]), sq = std::sin(q[node.first_q]);
        for (int r = 0; r < 3; ++r) {
            R_GM[r][0] = R_GF[r][0] * cq + R_GF[r][1] * sq;
            R_GM[r][1] = R_GF[r][1] * cq - R_GF[r][0] * sq;
        }
    } else if (node.joint == Joint::Slider) {
        for (int r = 0; r < 3; ++r) p_GM[r] += R_GF[r][0] * q[node.first_q];
    } else if (node.joint == Joint::Function) {
        function_joint_positions(node, q, R_GF, p_GF, R_GM, p_GM, w);
    }
    double p_GB[3];
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            R_GB[r][c] = R_GM[r][0] * node.R_MB[0][c] + R_GM[r][1] * node.R_MB[1][c] +
                         R_GM[r][2] * node.R_MB[2][c];
        p_GB[r] = p_GM[r] + R_GM[r][0] * node.p_MB[0] + R_GM[r][1] * node.p_MB[1] +
                  R_GM[r][2] * node.p_MB[2];
    }
    w.pose[b] = SimTK::Transform(
        SimTK::Rotation(Mat33(R_GB[0][0], R_GB[0][1], R_GB[0][2], R_GB[1][0], R_GB[1][1],
                              R_GB[1][2], R_GB[2][0], R_GB[2][1], R_GB[2][2]),
                        true),
        Vec3(p_GB[0], p_GB[1], p_GB[2]));
    if (node.joint == Joint::Pin) {
        const Vec3 axis(R_GF[0][2], R_GF[1][2], R_GF[2][2]);
        const Vec3 arm(p_GB[0] - p_GM[0], p_GB[1] - p_GM[1], p_GB[2] - p_GM[2]);
        w.H[node.first_u] = SpatialVec(axis, axis % arm);
    } else if (node.joint == Joint::Slider) {
        w.H[node.first_u] = SpatialVec(Vec3(0), Vec3(R_GF[0][0], R_GF[1][0], R_GF[2][0]));
    } else if (node.joint == Joint::Function) {
        Scratch::FunctionJointState &f = w.function_joint[node.function_joint];
        f.arm = Vec3(p_GB[0] - p_GM[0], p_GB[1] - p_GM[1], p_GB[2] - p_GM[2]);
        for (int k = 0; k < node.num_u; ++k) {
            const Vec3 angular = f.R_GF * f.H_FM[k][0];
            w.H[node.first_u + k] = SpatialVec(angular, f.R_GF * f.H_FM[k][1] + angular % f.arm);
        }
    }
}

void TreeDynamics::body_inertia(const Node &node, int b, const double R_GB[3][3],
                                Scratch &w) const {
    // The body's mass centre offset and inertia about its origin, in G: c = R com,
    // I = R I_B R^T.
    Vec3 &c = w.mass_center[b];
    for (int r = 0; r < 3; ++r)
        c[r] = R_GB[r][0] * node.mass_center[0] + R_GB[r][1] * node.mass_center[1] +
               R_GB[r][2] * node.mass_center[2];
    double T[3][3];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
            T[r][k] = R_GB[r][0] * node.origin_inertia[0][k] +
                      R_GB[r][1] * node.origin_inertia[1][k] +
                      R_GB[r][2] * node.origin_inertia[2][k];
    SpatialInertia66 &M = w.rigid_inertia[b];
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) {
            M.b[0][0][r][k] = T[r][0] * R_GB[k][0] + T[r][1] * R_GB[k][1] + T[r][2] * R_GB[k][2];
            M.b[1][1][r][k] = r == k ? node.mass : 0.0;
        }
    // m [c]x and its negative.
    const double mc[3] = {node.mass * c[0], node.mass * c[1], node.mass * c[2]};
    const double cross[3][3] = {{0, -mc[2], mc[1]}, {mc[2], 0, -mc[0]}, {-mc[1], mc[0], 0}};
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) {
            M.b[0][1][r][k] = cross[r][k];
            M.b[1][0][r][k] = -cross[r][k];
        }
}

void TreeDynamics::articulated_inertias(Scratch &w) const {
    const int nb = static_cast<int>(nodes_.size());
    // Inward: each body's articulated inertia, less what its free mobility passes on, added to
    // its parent's (Pin and Slider have one mobility, Weld none).
    for (int b = nb - 1; b >= 1; --b) {
        const Node &node = nodes_[b];
        if (node.parent == 0) continue;
        SpatialInertia66 passed = w.inertia[b];
        if (node.prescribed) {
            // known udot: nothing is taken out
        } else if (node.num_u > 1) {
            reduce_across(node, w, passed);
        } else if (node.num_u == 1) {
            const SpatialVec PH = times(passed, w.H[node.first_u]);
            const double D = spatial_dot(w.H[node.first_u], PH);
            // A singular D is reported by the recursion; nothing is passed on across it.
            if (D > 0.0) {
                for (int i = 0; i < 2; ++i)
                    for (int j = 0; j < 2; ++j)
                        for (int r = 0; r < 3; ++r)
                            for (int k = 0; k < 3; ++k)
                                passed.b[i][j][r][k] -= PH[i][r] * PH[j][k] / D;
            }
        }
        add_shifted(passed, w.pose[b].p() - w.pose[node.parent].p(), w.inertia[node.parent]);
    }
}

void TreeDynamics::function_joint_positions(const Node &node, const double *q,
                                            const double R_GF[3][3], const double p_GF[3],
                                            double R_GM[3][3], double p_GM[3], Scratch &w) const {
    Scratch::FunctionJointState &f = w.function_joint[node.function_joint];
    SimTK::Transform X_FM;
    function_joints_[node.function_joint].positions(q + node.first_q, f.cache, X_FM, f.H_FM);
    f.R_GF = SimTK::Rotation(Mat33(R_GF[0][0], R_GF[0][1], R_GF[0][2], R_GF[1][0], R_GF[1][1],
                                   R_GF[1][2], R_GF[2][0], R_GF[2][1], R_GF[2][2]),
                             true);
    const Mat33 &R_FM = X_FM.R().asMat33();
    const Vec3 &p_FM = X_FM.p();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            R_GM[r][c] =
                R_GF[r][0] * R_FM(0, c) + R_GF[r][1] * R_FM(1, c) + R_GF[r][2] * R_FM(2, c);
        p_GM[r] = p_GF[r] + R_GF[r][0] * p_FM[0] + R_GF[r][1] * p_FM[1] + R_GF[r][2] * p_FM[2];
    }
}

void TreeDynamics::reduce_across(const Node &node, Scratch &w, SpatialInertia66 &passed) const {
    const int n = node.num_u, u0 = node.first_u;
    SpatialVec PH[6];
    double D[36];
    for (int k = 0; k < n; ++k) PH[k] = times(passed, w.H[u0 + k]);
    for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) D[j * n + k] = spatial_dot(w.H[u0 + j], PH[k]);
    // A singular D is reported by the recursion; nothing is passed on across it.
    if (!cholesky(D, n)) return;
    // P - PH D^-1 (PH)^T = P - Y^T Y with Y = L^-1 (PH)^T, one row per mobility.
    double Y[6][6];
    for (int k = 0; k < n; ++k) {
        for (int i = 0; i < 6; ++i) {
            double v = PH[k][i / 3][i % 3];
            for (int m = 0; m < k; ++m) v -= D[k * n + m] * Y[m][i];
            Y[k][i] = v / D[k * n + k];
        }
    }
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            double sum = 0.0;
            for (int k = 0; k < n; ++k) sum += Y[k][i] * Y[k][j];
            passed.b[i / 3][j / 3][i % 3][j % 3] -= sum;
        }
}

void TreeDynamics::function_joint_velocities(int b, const double *q, const double *u,
                                             Scratch &w) const {
    const Node &node = nodes_[b];
    Scratch::FunctionJointState &f = w.function_joint[node.function_joint];
    const int u0 = node.first_u, n = node.num_u;
    function_joints_[node.function_joint].velocities(q + node.first_q, u + u0, f.cache, f.H_FM,
                                                     f.HDot_FM);
    const SpatialVec &V_GP = w.velocity[node.parent];
    const Vec3 &w_P = V_GP[0];
    SpatialVec relative(Vec3(0), Vec3(0));  // V_PB_G = H u
    for (int k = 0; k < n; ++k) relative += w.H[u0 + k] * u[u0 + k];
    const Vec3 &w_rel = relative[0];
    // HDot u: the hinge's own change in F (HDot_FM, and its arm to B turning with w_rel), then
    // the parent's rotation carrying H along.
    SpatialVec hdot_u(Vec3(0), Vec3(0));
    for (int k = 0; k < n; ++k) {
        const Vec3 angular = f.R_GF * f.HDot_FM[k][0];
        const SpatialVec &H = w.H[u0 + k];
        hdot_u += SpatialVec(angular + w_P % H[0], f.R_GF * f.HDot_FM[k][1] + angular % f.arm +
                                                       H[0] % (w_rel % f.arm) + w_P % H[1]) *
                  u[u0 + k];
    }
    const Vec3 r = w.pose[b].p() - w.pose[node.parent].p();
    SpatialVec &V = w.velocity[b];
    V = SpatialVec(w_P + w_rel, V_GP[1] + w_P % r + relative[1]);
    w.coriolis[b] = SpatialVec(hdot_u[0], hdot_u[1] + w_P % (V[1] - V_GP[1]));
}

void TreeDynamics::velocities(const double *q, const double *u, Scratch &w) const {
    const int nb = static_cast<int>(nodes_.size());
    for (int b = 1; b < nb; ++b) {
        const Node &node = nodes_[b];
        if (node.fixed) continue;  // at rest: velocity, Coriolis and gyroscopic terms stay 0
        if (node.joint == Joint::Function) {
            function_joint_velocities(b, q, u, w);
            gyroscopic(b, w);
            continue;
        }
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
        gyroscopic(b, w);
    }
}

void TreeDynamics::gyroscopic(int b, Scratch &w) const {
    const Vec3 &omega = w.velocity[b][0];
    const Vec3 &c = w.mass_center[b];
    w.gyroscopic[b] = SpatialVec(omega % rotational_times(w.rigid_inertia[b], omega),
                                 nodes_[b].mass * (omega % (omega % c)));
}

int TreeDynamics::recursion(const SpatialVec *body_forces, const double *mobility_forces,
                            Scratch &w, double *udot) const {
    return pass(body_forces, mobility_forces, true, w, udot, w.acceleration.data());
}

int TreeDynamics::response(const SpatialVec *body_forces, const double *mobility_forces, Scratch &w,
                           double *udot, SpatialVec *accelerations) const {
    return pass(body_forces, mobility_forces, false, w, udot, accelerations);
}

int TreeDynamics::pass(const SpatialVec *body_forces, const double *mobility_forces,
                       bool velocity_terms, Scratch &w, double *udot,
                       SpatialVec *accelerations) const {
    const int nb = static_cast<int>(nodes_.size());
    const SpatialVec zero(Vec3(0), Vec3(0));
    for (int b = 1; b < nb; ++b) w.z[b] = zero;

    // Inward: each body's residual force z, reduced to its parent across its free mobilities.
    for (int b = nb - 1; b >= 1; --b) {
        const Node &node = nodes_[b];
        const SpatialInertia66 &P = w.inertia[b];
        SpatialVec &z = w.z[b];
        if (velocity_terms)  // as one sum: the same rounding as ever
            z += times(P, w.coriolis[b]) + w.gyroscopic[b] - body_forces[b];
        else if (body_forces)
            z -= body_forces[b];
        const int u0 = node.first_u, n = node.num_u;
        if (node.prescribed) {  // known udot: the whole inertia moves with the parent
            if (node.parent == 0) continue;
            SpatialVec reduced = z;
            if (velocity_terms)
                for (int k = 0; k < n; ++k)
                    reduced += times(P, w.H[u0 + k]) * w.prescribed_udot[u0 + k];
            const Vec3 p = w.pose[b].p() - w.pose[node.parent].p();
            w.z[node.parent] += SpatialVec(reduced[0] + p % reduced[1], reduced[1]);
            continue;
        }
        double *D = w.D.data() + node.first_d;
        for (int k = 0; k < n; ++k) {
            w.PH[u0 + k] = times(P, w.H[u0 + k]);
            const double f = mobility_forces ? mobility_forces[u0 + k] : 0.0;
            w.eps[u0 + k] = f - spatial_dot(w.H[u0 + k], z);
        }
        if (velocity_terms) {  // D depends on q alone: factored once, reused by responses
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k) D[j * n + k] = spatial_dot(w.H[u0 + j], w.PH[u0 + k]);
            if (!cholesky(D, n)) return b;
        }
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
        SpatialVec A = zero;
        if (node.parent != 0) {
            const SpatialVec &Ap = accelerations[node.parent];
            A = SpatialVec(Ap[0], Ap[1] + Ap[0] % (w.pose[b].p() - w.pose[node.parent].p()));
        }
        double *x = udot + u0;
        if (node.prescribed) {
            for (int k = 0; k < n; ++k) x[k] = velocity_terms ? w.prescribed_udot[u0 + k] : 0.0;
        } else {
            for (int k = 0; k < n; ++k) x[k] = w.eps[u0 + k] - spatial_dot(w.PH[u0 + k], A);
            cholesky_solve(w.D.data() + node.first_d, n, x);
        }
        for (int k = 0; k < n; ++k) A += w.H[u0 + k] * x[k];
        accelerations[b] = velocity_terms ? A + w.coriolis[b] : A;
    }
    return 0;
}

int TreeDynamics::common_ancestor(int a, int b) const {
    while (a != b) {
        if (a > b)
            a = nodes_[a].parent;
        else
            b = nodes_[b].parent;
    }
    return a;
}

}  // namespace sinew
