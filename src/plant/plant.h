// The plant: a ModelSpec built once into a Simbody MultibodySystem with its muscles, paths and
// state layout. Immutable after build. Several Instances may share a plant in one thread; a
// plant must not be realized from two threads at once (Simbody 3.7's System keeps a pointer to
// the State being realized), so the C ABI builds one plant per instance.
//
// State vector x, in this order: coordinate values (ModelSpec coordinate order), coordinate
// speeds (same order), then each muscle's states (Thelen: activation, fiber_length). Inputs u:
// one control per actuator (muscle excitations and other actuators' controls, in ForceSet
// order), then the external loads' components. Muscle states are Simbody z
// variables, so Simbody's own integrators (the forward tool) see the same system as the hosts.
#pragma once
#include <Simbody.h>

#include <memory>
#include <string>
#include <vector>

#include "model/model_spec.h"
#include "muscle/muscle_model.h"
#include "path/geometry_path.h"
#include "plant/force_elements.h"
#include "plant/own_constraints.h"
#include "plant/tree_dynamics.h"

namespace sinew {

// Supplies excitations as a function of time (the forward tool's ControlSet controller). When
// an instance has one, it is used instead of the input vector.
class ExcitationProvider {
  public:
    virtual ~ExcitationProvider() = default;
    virtual void excitations(double t, double *u) const = 0;
};

// What one output of the block is.
enum class OutputKind {
    State,            // x[index]
    Excitation,       // u[index] (after clamping)
    MuscleQuantity,   // muscle `index`, field `field`
    CoordinateAccel,  // coordinate `index`'s acceleration
    MarkerPosition,   // marker `index`, component `field` (ground frame)
};
enum class MuscleField {
    TendonForce,
    Activation,
    FiberLength,
    FiberVelocity,
    NormalizedFiberLength,
    PennationAngle,
    TendonLength,
    ActiveFiberForce,
    PassiveFiberForce,
    Length,
    LengtheningSpeed
};
struct OutputSpec {
    std::string name;
    OutputKind kind = OutputKind::State;
    int index = 0;
    int field = 0;
    bool feedthrough = false;  // depends directly on u
};

class MuscleForceImpl;  // the Force::Custom implementation (plant.cpp)

class Plant {
  public:
    // Builds the plant. Throws sinew::Error naming the element for anything unsupported.
    static std::shared_ptr<const Plant> build(const ModelSpec &spec, const LoadOptions &options);
    ~Plant();
    Plant(const Plant &) = delete;
    Plant &operator=(const Plant &) = delete;

    const ModelSpec &spec() const { return spec_; }
    const LoadOptions &options() const { return options_; }
    const SimTK::MultibodySystem &system() const { return system_; }
    const SimTK::SimbodyMatterSubsystem &matter() const { return matter_; }

    int num_states() const { return static_cast<int>(state_names_.size()); }
    int num_inputs() const { return static_cast<int>(input_names_.size()); }
    int num_coordinates() const { return static_cast<int>(spec_.coordinates.size()); }
    int num_muscles() const { return static_cast<int>(muscles_.size()); }
    int num_actuators() const { return static_cast<int>(actuators_.size()); }
    // Inputs 0 .. num_excitations()-1 are the controls of the actuators (muscles and others) in
    // ForceSet order; the external loads' inputs follow. Muscle excitations are bounded to
    // [0, 1] (input_is_excitation); other actuators' controls are not bounded, as in OpenSim.
    int num_excitations() const { return num_controls_; }
    bool input_is_excitation(int i) const {
        return i >= 0 && i < static_cast<int>(input_is_excitation_.size()) &&
               input_is_excitation_[i];
    }
    const std::vector<std::string> &state_names() const { return state_names_; }
    // The same states as OpenSim 4 names them (/jointset/J/C/value, /forceset/M/activation).
    const std::vector<std::string> &state_path_names() const { return state_alias_names_; }
    const std::vector<std::string> &input_names() const { return input_names_; }
    const std::vector<OutputSpec> &outputs() const { return outputs_; }
    const std::vector<OutputSpec> &available_outputs() const { return available_outputs_; }
    bool output_feedthrough() const;
    int num_constraints() const { return num_constraints_; }
    // The function of time a locked (constant) or prescribed coordinate follows; null if free.
    const FunctionPtr &coordinate_motion(int c) const { return coordinate_motion_[c]; }
    // Why the dynamics are undefined at (t, x): the free coordinates whose mass-matrix diagonal
    // is zero and the massless bodies their joints carry; empty if every coordinate has mass.
    std::string massless_motion(double t, const double *x) const;
    // Sets the values and speeds in x of the locked and prescribed coordinates to those at t.
    void apply_coordinate_motions(double t, double *x) const;

    // Index of a state by name; accepts OpenSim 4.x paths (/jointset/J/C/value, .../speed,
    // /forceset/M/activation) as well as the 3.x names. -1 if absent.
    int state_index(const std::string &name) const;
    int input_index(const std::string &name) const;

    struct MuscleEntry {
        muscle::MusclePtr model;
        path::GeometryPath path;
        int force_index = -1;  // in ModelSpec::forces
        int first_state = 0;   // index in x of its first state
        int input = -1;        // index in u of its excitation
    };
    const std::vector<MuscleEntry> &muscles() const { return muscles_; }

    // Actuators other than muscles (CoordinateActuator, PointActuator, TorqueActuator).
    struct ActuatorEntry {
        ActuatorPtr model;
        int force_index = -1;  // in ModelSpec::forces
        int input = -1;        // index in u of its control
    };
    const std::vector<ActuatorEntry> &actuators() const { return actuators_; }

    // Path forces other than muscles (PathActuator, PathSpring): a tension along a
    // GeometryPath. Their workspace index (muscle_outputs, muscle_path_length, ...) is
    // num_muscles() + their index here; tendon_force there is their tension.
    struct PathForceEntry {
        PathForceLaw law;
        path::GeometryPath path;
        int force_index = -1;  // in ModelSpec::forces
        int input = -1;        // index in u of its control (PathActuator); -1 for PathSpring
    };
    const std::vector<PathForceEntry> &path_forces() const { return path_forces_; }
    int num_path_forces() const { return static_cast<int>(path_forces_.size()); }
    // The path of workspace index k: muscle k, or path force k - num_muscles().
    const path::GeometryPath &force_path(int k) const {
        return k < num_muscles() ? muscles_[k].path : path_forces_[k - num_muscles()].path;
    }

    // The model file's PrescribedControllers: their functions of time added to the inputs of
    // their actuators (muscle excitations then bounded to [0, 1] again). No allocation.
    void add_controller_controls(double t, double *u) const;
    bool has_controller_controls() const { return !controller_controls_.empty(); }
    // What the load left out or repaired (ignored probes, dropped controllers, inertias), one
    // line each naming file and element; empty if nothing.
    const std::vector<std::string> &warnings() const { return warnings_; }

    struct ExternalLoadEntry {
        ExternalLoadSpec spec;
        int body = -1;        // ModelSpec body index
        int first_input = 0;  // index in u of its first component
    };
    const std::vector<ExternalLoadEntry> &external_loads() const { return external_loads_; }

    // The default state (realized to Model stage, default pose and muscle states).
    const SimTK::State &default_state() const { return default_state_; }

    // x <-> Simbody State.
    void x_to_state(const double *x, SimTK::State &s) const;
    // Writes only x[first..]: first = num_coordinates() sets the speeds and muscle states (the
    // Position stage stays valid), 2 num_coordinates() the muscle states alone (Velocity stays
    // valid). x's other entries must already be in s.
    void x_tail_to_state(const double *x, int first, SimTK::State &s) const;
    void state_to_x(const SimTK::State &s, double *x) const;
    void ydot_to_xdot(const SimTK::State &s, double *xdot) const;

    // Derivatives without Simbody's Dynamics and Acceleration stages (models without contact
    // or Weld constraints, unless the load option dynamics=simbody): the forces summed here,
    // TreeDynamics and OwnConstraints.
    bool has_direct_dynamics() const { return tree_ != nullptr; }
    // Direct dynamics on Sinew's own kinematics too (pins, sliders, welds, universal joints and
    // function-based CustomJoints, with gravity, muscles, actuators and external loads;
    // unless the load option kinematics=simbody): the derivatives need the State loaded only,
    // not realized.
    bool has_own_kinematics() const { return own_kinematics_; }
    // The stage the direct evaluation needs the State realized to (own_derivatives: Instance;
    // direct_derivatives: Velocity).
    SimTK::Stage direct_stage() const {
        return own_kinematics_ ? SimTK::Stage::Instance : SimTK::Stage::Velocity;
    }
    struct DirectScratch {
        SimTK::Vector_<SimTK::SpatialVec> body_forces, body_one;
        SimTK::Vector_<SimTK::Vec3> particles;
        SimTK::Vector mobility_forces, mobility_one;
        std::vector<double> udot;
        std::vector<double> q, u;  // Simbody's Q and U order (own kinematics from x)
        TreeDynamics::Scratch tree;
        OwnConstraints::Scratch constraints;  // own dynamics of constrained models
    };
    void make_direct_scratch(DirectScratch &w) const;
    // xdot at s realized to Velocity (has_direct_dynamics()), on Simbody's kinematics; throws
    // DiscardError where the mass matrix is singular.
    void direct_derivatives(const SimTK::State &s, DirectScratch &w, double *xdot) const;
    // The same on own kinematics (has_own_kinematics()) straight from t, x and the clamped
    // inputs u, which need not be in s: s (realized to Instance) only holds the muscle
    // workspace. w.tree.current as above, for x's coordinates and speeds.
    void own_derivatives(const SimTK::State &s, double t, const double *x, const double *u,
                         DirectScratch &w, double *xdot) const;

    // Inputs held in the state (a Dynamics-stage discrete variable).
    void set_excitations(SimTK::State &s, const double *u) const;
    void set_excitation_provider(SimTK::State &s, const ExcitationProvider *provider) const;

    // Mobility (u) index in the Simbody state of coordinate c.
    int coordinate_u_index(int c) const { return coordinate_u_[c]; }
    int coordinate_q_index(int c) const { return coordinate_q_[c]; }
    SimTK::MobilizedBodyIndex body_mobod(int body) const { return body_mobod_[body]; }

    // The last evaluation's warning about the muscle paths (a geodesic search that
    // failed, with ellipsoid_wrap=geodesic); empty if none.
    const std::string &path_notice(const SimTK::State &s) const;
    // Per-muscle results of the last evaluation of s: realize(Dynamics), or the direct
    // derivatives (the muscle force's workspace either way).
    const muscle::MuscleOutputs &muscle_outputs(const SimTK::State &s, int m) const;
    double muscle_path_length(const SimTK::State &s, int m) const;
    double muscle_path_speed(const SimTK::State &s, int m) const;
    // The path of muscle m as last computed for s (nodes, wrap tangent points).
    const path::PathResult &muscle_path(const SimTK::State &s, int m) const;
    // Status of the last evaluation of s: empty if all muscles evaluated, else the message.
    const std::string &evaluation_failure(const SimTK::State &s) const;

    // Computes path length and lengthening speed of muscle m at s (realized to Velocity).
    void path_length_and_speed(const SimTK::State &s, int m, double &length, double &speed) const;
    // Moment arms of muscle m about every coordinate at s (realized to Position): the
    // generalized force of a unit tension, equal to -dL/dq. arms has num_coordinates() entries.
    void moment_arms(const SimTK::State &s, int m, double *arms) const;

  private:
    Plant(const ModelSpec &spec, const LoadOptions &options);
    // Throws DiscardError naming the body whose joint makes the mass matrix singular.
    [[noreturn]] void throw_singular(int mobilized_body, double t) const;
    void build_bodies_and_joints();
    void build_coordinate_motions(
        const std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> &coord_mobility);
    void build_constraints(
        const std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> &coord_mobility);
    void build_muscles();
    void build_controllers();
    void build_layout();
    void build_outputs();

    ModelSpec spec_;
    LoadOptions options_;
    SimTK::MultibodySystem system_;
    SimTK::SimbodyMatterSubsystem matter_;
    SimTK::GeneralForceSubsystem forces_;
    MuscleForceImpl *muscle_force_ = nullptr;  // owned by the Force::Custom in forces_
    int muscle_force_index_ = -1;              // its index in forces_
    std::unique_ptr<TreeDynamics> tree_;       // null: Simbody's realize(Acceleration)
    bool own_kinematics_ = false;              // tree_ on its own kinematics
    int gravity_index_ = -1;                   // the UniformGravity's index in forces_
    std::vector<SimTK::Vec3> body_weight_;     // m g, by MobilizedBodyIndex (with tree_)
    std::vector<SimTK::Vec3> body_mass_center_;
    // Own dynamics: the function-based joints, for tree_'s own kinematics.
    std::vector<TreeDynamics::FunctionJoint> function_joints_;
    // Own dynamics of constrained models (plant_own_constraints.cpp): the mobilizers with a
    // Motion and their coordinates, and the constraint equations (null: none, or not covered).
    std::vector<SimTK::MobilizedBodyIndex> motion_bodies_;
    std::vector<int> motion_coordinates_;
    std::unique_ptr<OwnConstraints> own_constraints_;
    // Fills own_constraints_ from the spec; false if a constraint is one it does not cover.
    bool build_own_constraints();
    // The Motions' udot at t, before the tree's accelerations.
    void set_prescribed_accelerations(double t, DirectScratch &w) const;
    // The constraints' correction of w.udot, after them (q and u in Simbody's order).
    void constrain_accelerations(double t, const double *q, const double *u,
                                 DirectScratch &w) const;

    std::vector<SimTK::MobilizedBodyIndex> body_mobod_;  // by ModelSpec body
    std::vector<int> coordinate_q_, coordinate_u_;       // Simbody Q / U index by coordinate
    std::vector<FunctionPtr> coordinate_motion_;         // by coordinate (null: free)
    std::vector<MuscleEntry> muscles_;
    std::vector<ActuatorEntry> actuators_;
    std::vector<PathForceEntry> path_forces_;
    int num_controls_ = 0;  // inputs before the external loads'
    struct ControllerControl {
        int input = -1;
        FunctionPtr function;  // of time
    };
    std::vector<ControllerControl> controller_controls_;
    std::vector<std::string> warnings_;
    std::vector<char> input_is_excitation_;  // by input
    std::vector<ExternalLoadEntry> external_loads_;
    int num_constraints_ = 0;

    std::vector<std::string> state_names_, input_names_;
    std::vector<std::string> state_alias_names_;  // 4.x path names, same order as state_names_
    std::vector<int> x_to_y_;                     // x index -> Simbody Y index
    std::vector<OutputSpec> outputs_, available_outputs_;
    SimTK::State default_state_;
};

}  // namespace sinew
