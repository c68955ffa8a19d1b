// The evaluation stages on Sinew's articulated-body pass (TreeDynamics, tree_dynamics.h), with
// the constraints' multipliers on it (OwnConstraints, own_constraints.h): Simbody's realize()
// spends most of its time in its stage machinery, and its operators allocate. Internal to
// src/plant.
#pragma once
#include <memory>
#include <vector>

#include "plant/evaluation_stages.h"

namespace sinew {

// Positions and velocities by Simbody (realize), then the forces summed here and the
// accelerations by TreeDynamics on Simbody's kinematics, with the Motions' prescribed udot
// and the constraints (null: none) around them.
class TreeStages : public SimbodyStages {
  public:
    TreeStages(const Plant &plant, std::unique_ptr<TreeDynamics> tree,
               std::unique_ptr<const OwnConstraints> constraints, const SimTK::State &model_state);
    Kind kind() const override { return Kind::TreeOnSimbodyKinematics; }
    void make_data(StageData &d) const override;
    // Every force element, as Simbody's Dynamics stage would sum them, in ForceIndex order.
    void muscles_and_forces(const EvaluationCache &point, StageData &d) const override;
    void accelerations(const EvaluationCache &point, StageData &d) const override;

  protected:
    // Zeroes d's body and mobility forces.
    static void clear_forces(StageData &d);
    // m g at each body's mass centre, as Force::UniformGravity, at the poses X_GB.
    void add_gravity(const SimTK::Transform *X_GB, StageData &d) const;
    // Throws DiscardError naming the body whose joint makes the mass matrix singular.
    [[noreturn]] void throw_singular(int mobilized_body, double t) const;
    // The Motions' udot at t, before the tree's accelerations (tree_stages_constraints.cpp).
    void prescribe_accelerations(double t, StageData &d) const;
    // The constraints' correction of d.udot, after them (q and u in Simbody's order).
    void constrain_accelerations(double t, const double *q, const double *u, StageData &d) const;

    std::unique_ptr<TreeDynamics> tree_;
    std::unique_ptr<const OwnConstraints> constraints_;
    std::vector<SimTK::Vec3> body_weight_;  // m g, by MobilizedBodyIndex
    std::vector<SimTK::Vec3> body_mass_center_;
};

// Sinew's own kinematics too (every mobilizer a Pin, Slider, Weld, Universal or function-based
// CustomJoint; the forces gravity and the muscle force): the stages read t, x and u straight
// from the loaded point, and the State only holds the muscle workspace (realized to Instance)
// until realize_state brings it up to the point. The accelerations are the tree solve and the
// constrained one on it.
class OwnTreeStages : public TreeStages {
  public:
    using TreeStages::TreeStages;
    Kind kind() const override { return Kind::OwnTree; }
    // Marks the State as lagging; sets nothing.
    void load(const EvaluationCache &point, unsigned changed, StageData &d) const override;
    void positions(const EvaluationCache &point, StageData &d) const override;
    void velocities(const EvaluationCache &point, StageData &d) const override;
    void muscles_and_forces(const EvaluationCache &point, StageData &d) const override;
    void accelerations(const EvaluationCache &point, StageData &d) const override;
    void realize_state(const EvaluationCache &point, SimTK::Stage stage,
                       StageData &d) const override;
};

// The constraint equations of `plant` for the tree stages into `constraints` (null when it has
// none); false when a constraint is one they do not cover (a Weld), which leaves the plant on
// Simbody's stages (tree_stages_constraints.cpp).
bool make_own_constraints(const Plant &plant, std::unique_ptr<const OwnConstraints> &constraints);

}  // namespace sinew
