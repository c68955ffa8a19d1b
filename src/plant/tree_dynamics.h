// Forward dynamics of an unconstrained tree from a State realized to Velocity, without
// Simbody's Dynamics and Acceleration stages. Internal to src/plant.
//
// Simbody's realize(Acceleration) spends most of its time in its stage machinery (cache
// lookups, per-stage bookkeeping), and its operators (multiplyByMInv and the like) allocate
// temporaries, which the hot path must not. This class runs the articulated-body recursion
// itself (Featherstone's algorithm, in Simbody's spatial conventions) on quantities Simbody
// exposes after realize(Velocity): each body's articulated body inertia P, hinge matrix H (in
// Ground), mobilizer Coriolis acceleration a and gyroscopic force b. With the applied body
// forces F and mobility forces f:
//   inward, tips to base:  z = P a + b - F + sum over children of shift(z_c + G_c eps_c),
//                          eps = f - H^T z,  D = H^T P H,  G = P H D^-1;
//   outward, base to tip:  A_P = parent's acceleration shifted to this body's origin,
//                          udot = D^-1 (eps - (P H)^T A_P),  A = A_P + H udot + a.
// The results equal Simbody's to rounding (tests compare them on every bundled model).
#pragma once
#include <Simbody.h>

#include <vector>

namespace sinew {

class TreeDynamics {
  public:
    // Records the tree's shape (parents, mobilities) from a State realized to Model stage.
    TreeDynamics(const SimTK::SimbodyMatterSubsystem &matter, const SimTK::State &model_state);

    // Per-evaluation scratch, sized by make_scratch (one per instance: evaluations allocate
    // nothing).
    struct Scratch {
        std::vector<SimTK::SpatialVec> z, coriolis, acceleration;  // per body
        std::vector<SimTK::Transform> pose;                        // per body: X_GB
        std::vector<SimTK::SpatialVec> H, PH;                      // per mobility
        std::vector<double> eps, rhs;                              // per mobility
        std::vector<double> D;                                     // per body, dof x dof
    };
    void make_scratch(Scratch &w) const;

    // Each body's pose X_GB at s (realized to Position) into w.pose, for the caller's forces
    // and for accelerations().
    void load_poses(const SimTK::State &s, Scratch &w) const;

    // udot (one per mobility) from applied body forces (one per body, Ground first, at the body
    // origins, in Ground) and mobility forces, at s realized to Velocity, after load_poses(s, w).
    // Returns 0, or the index of the first body whose D = H^T P H is not positive definite (a
    // massless, inertia-free body on a moving joint: the mass matrix is singular).
    int accelerations(const SimTK::State &s, const SimTK::SpatialVec *body_forces,
                      const double *mobility_forces, Scratch &w, double *udot) const;

  private:
    struct Node {
        SimTK::MobilizedBodyIndex index;
        int parent = 0;  // node number of the parent (0: Ground)
        int first_u = 0, num_u = 0;
        int first_d = 0;  // offset of its D in Scratch::D
    };
    const SimTK::SimbodyMatterSubsystem &matter_;
    std::vector<Node> nodes_;  // by MobilizedBodyIndex; parents come before their children
    int num_u_ = 0, num_d_ = 0;
};

}  // namespace sinew
