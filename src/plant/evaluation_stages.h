// The arithmetic of the evaluation pipeline's stages (evaluation.h), one implementation per
// way of computing them, chosen when the plant is built (make_evaluation_stages):
//  - SimbodyStages: Simbody's realize to Position, Velocity, Dynamics and Acceleration (any
//    model: Weld constraints, contact; or the load option dynamics=simbody);
//  - TreeStages (tree_stages.h): Simbody's kinematics, then the forces summed here and
//    Sinew's articulated-body pass (TreeDynamics) with its constraint multipliers
//    (OwnConstraints) for the accelerations (models without contact or Weld constraints);
//  - OwnTreeStages (tree_stages.h): Sinew's kinematics too (pins, sliders, welds, universal and
//    function-based joints, whose forces are gravity and the muscle force), so the State is
//    not realized at all.
// The implementations are immutable and shared by every instance of the plant; each
// instance's data is a StageData. Internal to src/plant.
#pragma once
#include <Simbody.h>

#include <memory>
#include <vector>

#include "plant/own_constraints.h"
#include "plant/tree_dynamics.h"

namespace sinew {

class Plant;
class EvaluationCache;

// One instance's data for the stages: its Simbody State, the derivatives, and the tree stages'
// scratch (sized by make_data: evaluations allocate nothing).
struct StageData {
    SimTK::State state;
    // False while the State lags behind the loaded point (own kinematics do not need it).
    bool state_holds_point = true;
    // True when the muscle workspace's paths may have been computed from the State's
    // kinematics (Simbody's) since the own stages last computed them: paths are reused for a
    // bitwise equal q, and Simbody's poses differ from Sinew's by rounding.
    bool paths_from_state = false;
    std::vector<double> xdot;
    // Forces, by body (Ground first, at the body origins, in Ground) and by mobility.
    SimTK::Vector_<SimTK::SpatialVec> body_forces, body_one;
    SimTK::Vector_<SimTK::Vec3> particles;
    SimTK::Vector mobility_forces, mobility_one;
    std::vector<double> udot;
    std::vector<double> q, u;  // Simbody's Q and U order (own kinematics from x)
    TreeDynamics::Scratch tree;
    OwnConstraints::Scratch constraints;  // constrained models on the tree stages
};

class EvaluationStages {
  public:
    enum class Kind { Simbody, TreeOnSimbodyKinematics, OwnTree };
    virtual ~EvaluationStages() = default;
    virtual Kind kind() const = 0;

    // Sizes d for this plant (d.state is already the plant's default State).
    virtual void make_data(StageData &d) const;
    // Carries the point's variables named in `changed` (PointVariable bits) into what the stages
    // read.
    virtual void load(const EvaluationCache &point, unsigned changed, StageData &d) const = 0;
    virtual void positions(const EvaluationCache &point, StageData &d) const = 0;
    virtual void velocities(const EvaluationCache &point, StageData &d) const = 0;
    // The muscles and paths stage and the forces stage in one step: the muscle force element
    // evaluates the paths and muscles and applies their tensions in one pass, in its place
    // among the force elements, so that the sums equal Simbody's bit for bit.
    virtual void muscles_and_forces(const EvaluationCache &point, StageData &d) const = 0;
    // d.xdot complete. Throws DiscardError where the mass matrix is singular.
    virtual void accelerations(const EvaluationCache &point, StageData &d) const = 0;
    // d.state holding the point, realized to `stage`.
    virtual void realize_state(const EvaluationCache &point, SimTK::Stage stage,
                               StageData &d) const = 0;

  protected:
    explicit EvaluationStages(const Plant &plant) : plant_(plant) {}
    const Plant &plant_;
};

// Simbody's realize, stage by stage.
class SimbodyStages : public EvaluationStages {
  public:
    explicit SimbodyStages(const Plant &plant) : EvaluationStages(plant) {}
    Kind kind() const override { return Kind::Simbody; }
    // Sets only what changed, so the Simbody stages before it stay realized (Simbody
    // invalidates a stage on any set, even of an equal value).
    void load(const EvaluationCache &point, unsigned changed, StageData &d) const override;
    void positions(const EvaluationCache &point, StageData &d) const override;
    void velocities(const EvaluationCache &point, StageData &d) const override;
    void muscles_and_forces(const EvaluationCache &point, StageData &d) const override;
    void accelerations(const EvaluationCache &point, StageData &d) const override;
    void realize_state(const EvaluationCache &point, SimTK::Stage stage,
                       StageData &d) const override;
};

// The implementation for `plant`, from its load options and what it has (constraints, contact,
// joint kinds, forces). model_state: the plant's State realized to Model.
std::unique_ptr<const EvaluationStages> make_evaluation_stages(const Plant &plant,
                                                               const SimTK::State &model_state);

}  // namespace sinew
