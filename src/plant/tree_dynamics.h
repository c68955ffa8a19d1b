// Forward dynamics of a tree without Simbody's Dynamics and Acceleration stages, and, for trees
// of pins, sliders, welds and function-based CustomJoints, without its Position and Velocity
// stages too. Constraints are OwnConstraints' (own_constraints.h), on response(). Internal to
// src/plant.
//
// Simbody's realize() spends most of its time in its stage machinery (cache lookups, per-stage
// bookkeeping), and its operators (multiplyByMInv and the like) allocate temporaries, which the
// hot path must not. This class runs the articulated-body recursion itself (Featherstone's
// algorithm, in Simbody's spatial conventions) on each body's articulated body inertia P, hinge
// matrix H (in Ground), mobilizer Coriolis acceleration a and gyroscopic force b. With the
// applied body forces F and mobility forces f:
//   inward, tips to base:  z = P a + b - F + sum over children of shift(z_c + G_c eps_c),
//                          eps = f - H^T z,  D = H^T P H,  G = P H D^-1;
//   outward, base to tip:  A_P = parent's acceleration shifted to this body's origin,
//                          udot = D^-1 (eps - (P H)^T A_P),  A = A_P + H udot + a.
// Those quantities come from one of two sources:
//  - Simbody's, after realize(Velocity) (load_poses, accelerations(State...)): any mobilizer;
//  - its own kinematics (positions(), velocities(), accelerations(Scratch...)), when every
//    mobilizer is a Pin, Slider, Weld or a function-based CustomJoint whose
//    FunctionJointKinematics the plant passes in (own_kinematics()): poses, velocities and
//    articulated inertias from q and u directly, with Simbody's conventions (velocities of the
//    body origins; Pin rotates about the inboard frame's z, Slider moves along its x; a
//    function-based joint's velocity terms are Simbody's HDot u plus the parent's rotation),
//    and qdot = u.
// The results equal Simbody's to rounding (tests compare them on every bundled model).
#pragma once
#include <Simbody.h>

#include <vector>

#include "plant/function_joint_kinematics.h"

namespace sinew {

// A 6x6 spatial matrix (articulated inertia) as four 3x3 blocks of plain doubles, row-major,
// angular before linear: the recursion's arithmetic written out, which costs a fraction of
// SimTK's composite matrix types' temporaries here.
struct SpatialInertia66 {
    double b[2][2][3][3];
};

class TreeDynamics {
  public:
    // A function-based mobilizer's own kinematics (the functions Simbody does not give back).
    struct FunctionJoint {
        SimTK::MobilizedBodyIndex body;
        FunctionJointKinematics kinematics;
    };
    // Records the tree's shape (parents, mobilities, joint frames, mass properties) from a
    // State realized to Model stage.
    // Mobilizers with a Motion (every mobility locked or prescribed) have a known udot, which
    // the caller sets in Scratch::prescribed_udot before each evaluation.
    TreeDynamics(const SimTK::SimbodyMatterSubsystem &matter, const SimTK::State &model_state,
                 const std::vector<FunctionJoint> &function_joints = {},
                 const std::vector<SimTK::MobilizedBodyIndex> &prescribed_bodies = {});

    // True when every mobilizer is a Pin, Slider, Weld or a given function-based joint, so
    // positions() and velocities() can stand in for Simbody's Position and Velocity stages.
    bool own_kinematics() const { return own_kinematics_; }

    // Per-evaluation scratch, sized by make_scratch (one per instance: evaluations allocate
    // nothing).
    struct Scratch {
        std::vector<SimTK::SpatialVec> z, coriolis, gyroscopic, acceleration;  // per body
        std::vector<SimTK::Transform> pose;                                    // per body: X_GB
        std::vector<SimTK::SpatialVec> velocity;  // per body: V_GB (own kinematics)
        std::vector<SpatialInertia66> inertia;    // per body: articulated, at its origin, in G
        std::vector<SimTK::Vec3> mass_center;     // per body: from its origin, in G
        std::vector<SimTK::SpatialVec> H, PH;     // per mobility
        std::vector<double> eps, rhs;             // per mobility
        std::vector<double> prescribed_udot;      // per mobility: the Motions' udot at t
        std::vector<double> D;                    // per body, dof x dof
        // Per body: its own spatial inertia about its origin, in G (inertia starts from it).
        std::vector<SpatialInertia66> rigid_inertia;
        // Per function-based joint: what positions() leaves for velocities().
        struct FunctionJointState {
            FunctionJointKinematics::Cache cache;
            SimTK::Rotation R_GF;
            SimTK::Vec3 arm;  // from M's origin to B's, in G
            SimTK::SpatialVec H_FM[6], HDot_FM[6];
        };
        std::vector<FunctionJointState> function_joint;
        // Bodies welded to Ground (directly or through welds) have a constant pose, velocity 0
        // and a constant rigid inertia: kept from the first positions() (fixed_ready).
        bool fixed_ready = false;
    };
    void make_scratch(Scratch &w) const;

    // Simbody's source: each body's pose X_GB at s (realized to Position) into w.pose, for the
    // caller's forces and for accelerations(s, ...).
    void load_poses(const SimTK::State &s, Scratch &w) const;
    // And their velocities V_GB (for constraints on Simbody's source).
    void load_velocities(const SimTK::State &s, Scratch &w) const;

    // udot (one per mobility) from applied body forces (one per body, Ground first, at the body
    // origins, in Ground) and mobility forces, at s realized to Velocity, after load_poses(s, w).
    // Returns 0, or the index of the first body whose D = H^T P H is not positive definite (a
    // massless, inertia-free body on a moving joint: the mass matrix is singular).
    int accelerations(const SimTK::State &s, const SimTK::SpatialVec *body_forces,
                      const double *mobility_forces, Scratch &w, double *udot) const;

    // Own source (own_kinematics()): poses, hinges and articulated inertias from q (Simbody's
    // Q vector); then, after positions(), velocities, Coriolis accelerations and gyroscopic
    // forces from u (its U vector; q the one positions() had). The caller knows which of them
    // its q and u changed.
    void positions(const double *q, Scratch &w) const;
    void velocities(const double *q, const double *u, Scratch &w) const;
    // As accelerations(s, ...), after positions() and velocities().
    int accelerations(const SimTK::SpatialVec *body_forces, const double *mobility_forces,
                      Scratch &w, double *udot) const;

    // After accelerations() (either source): udot = M^-1 f and the body accelerations J udot
    // for generalized forces f given as body forces and mobility forces (either may be null),
    // without velocity terms and with the prescribed mobilities held (their udot 0): how the
    // tree answers a constraint's force. Reuses the factored D of accelerations().
    int response(const SimTK::SpatialVec *body_forces, const double *mobility_forces, Scratch &w,
                 double *udot, SimTK::SpatialVec *accelerations) const;

    // The tree's shape, for constraints: a body's parent and the nearest common ancestor.
    int num_bodies() const { return static_cast<int>(nodes_.size()); }
    int common_ancestor(int a, int b) const;

  private:
    enum class Joint { Other, Weld, Pin, Slider, Function };
    struct Node {
        SimTK::MobilizedBodyIndex index;
        int parent = 0;  // node number of the parent (0: Ground)
        int first_q = 0, first_u = 0, num_u = 0;
        int first_d = 0;  // offset of its D in Scratch::D
        // Own kinematics: the joint, its frames and the body's mass properties.
        Joint joint = Joint::Other;
        bool fixed = false;       // welded to Ground, directly or through welds
        int function_joint = -1;  // Joint::Function: its index in function_joints_
        bool prescribed = false;  // a Motion gives its udot
        // The inboard frame F on the parent (X_PF) and the body frame on the outboard M (X_MB).
        double R_PF[3][3] = {}, p_PF[3] = {}, R_MB[3][3] = {}, p_MB[3] = {};
        double mass = 0;
        double mass_center[3] = {};        // in B
        double origin_inertia[3][3] = {};  // about B's origin, in B
    };
    // positions(), body by body outward: the pose X_GB (and its rotation into R_GB) and the
    // hinges; then the body's own spatial inertia about its origin, in G (w.rigid_inertia).
    void body_pose(const Node &node, int b, const double *q, Scratch &w, double R_GB[3][3]) const;
    void body_inertia(const Node &node, int b, const double R_GB[3][3], Scratch &w) const;
    // Then inward: each body's articulated inertia, added to its parent's.
    void articulated_inertias(Scratch &w) const;
    // A function-based joint's part of positions(): X_GM from the parent's frame, and H.
    void function_joint_positions(const Node &node, const double *q, const double R_GF[3][3],
                                  const double p_GF[3], double R_GM[3][3], double p_GM[3],
                                  Scratch &w) const;
    // Its velocity, Coriolis acceleration (HDot u and the parent's rotation), given the parent's.
    void function_joint_velocities(int b, const double *q, const double *u, Scratch &w) const;
    // Body b's gyroscopic force from its velocity.
    void gyroscopic(int b, Scratch &w) const;
    // The articulated inertia a body passes to its parent across n free mobilities.
    void reduce_across(const Node &node, Scratch &w, SpatialInertia66 &passed) const;
    // The recursion on w's inertia, hinges, Coriolis accelerations and gyroscopic forces.
    int recursion(const SimTK::SpatialVec *body_forces, const double *mobility_forces, Scratch &w,
                  double *udot) const;
    // The recursion itself: with velocity terms and prescribed udot (recursion, into
    // w.acceleration, factoring D) or without (response, D as factored).
    int pass(const SimTK::SpatialVec *body_forces, const double *mobility_forces,
             bool velocity_terms, Scratch &w, double *udot, SimTK::SpatialVec *accelerations) const;

    const SimTK::SimbodyMatterSubsystem &matter_;
    std::vector<FunctionJointKinematics> function_joints_;
    std::vector<Node> nodes_;  // by MobilizedBodyIndex; parents come before their children
    int num_u_ = 0, num_d_ = 0;
    bool own_kinematics_ = false;
};

}  // namespace sinew
