// The plant: a ModelSpec built once into a Simbody MultibodySystem with its muscles, paths, state
// layout (state_layout.h), output selection (output_selection.h) and the implementation of its
// evaluation's stages (evaluation_stages.h). Immutable after build. Several Instances may share a
// plant in one thread; a plant must not be realized from two threads at once (Simbody 3.7's System
// keeps a pointer to the State being realized), so the C ABI builds one plant per instance.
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
#include "plant/load_options.h"
#include "muscle/muscle_model.h"
#include "path/geometry_path.h"
#include "plant/force_elements.h"
#include "plant/output_selection.h"
#include "plant/state_layout.h"
#include "plant/tree_dynamics.h"

namespace sinew {

// Supplies excitations as a function of time (the forward tool's ControlSet controller). When
// an instance has one, it is used instead of the input vector.
class ExcitationProvider {
  public:
    virtual ~ExcitationProvider() = default;
    virtual void excitations(double t, double *u) const = 0;
};

class MuscleForceImpl;   // the Force::Custom implementation (muscle_force.h)
class EvaluationStages;  // evaluation_stages.h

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

    int num_states() const { return layout_.size(); }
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
    // The state vector's names and its mapping onto Simbody's State (state_layout.h); the
    // accessors below it are its most used parts.
    const StateLayout &layout() const { return layout_; }
    const std::vector<std::string> &state_names() const { return layout_.names(); }
    const std::vector<std::string> &state_path_names() const { return layout_.path_names(); }
    const std::vector<std::string> &input_names() const { return input_names_; }
    // The outputs offered and selected (output_selection.h).
    const OutputSelection &output_selection() const { return outputs_; }
    const std::vector<OutputSpec> &outputs() const { return outputs_.selected(); }
    const std::vector<OutputSpec> &available_outputs() const { return outputs_.available(); }
    bool output_feedthrough() const { return outputs_.feedthrough(); }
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
    int state_index(const std::string &name) const { return layout_.index(name); }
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
    void x_to_state(const double *x, SimTK::State &s) const { layout_.x_to_state(x, s); }
    void state_to_x(const SimTK::State &s, double *x) const { layout_.state_to_x(s, x); }

    // How the evaluation's stages are computed (evaluation_stages.h), chosen at build: direct
    // dynamics are Sinew's articulated-body pass rather than Simbody's Dynamics and Acceleration
    // stages (models without contact or Weld constraints, unless the load option
    // dynamics=simbody); own kinematics are Sinew's too (pins, sliders, welds, universal joints
    // and function-based CustomJoints, with gravity, muscles, actuators and external loads;
    // unless kinematics=simbody).
    const EvaluationStages &stages() const { return *stages_; }
    bool has_direct_dynamics() const;
    bool has_own_kinematics() const;
    // The parts of the force subsystem the stages sum themselves (internal to src/plant).
    const SimTK::GeneralForceSubsystem &force_subsystem() const { return forces_; }
    const MuscleForceImpl *muscle_force() const { return muscle_force_; }  // null if none
    int muscle_force_index() const { return muscle_force_index_; }         // -1 if none
    int gravity_force_index() const { return gravity_index_; }             // -1 if none
    // For the own stages: the function-based joints (and universal ones) with their own
    // kinematics, and the mobilizers with a Motion (every mobility locked or prescribed) and
    // their coordinates.
    const std::vector<TreeDynamics::FunctionJoint> &function_joints() const {
        return function_joints_;
    }
    const std::vector<SimTK::MobilizedBodyIndex> &motion_bodies() const { return motion_bodies_; }
    const std::vector<int> &motion_coordinates() const { return motion_coordinates_; }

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
    // Per-muscle results of the last evaluation of s: its muscles stage (the muscle force's
    // workspace, whichever implementation of the stages computed it).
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
    // Each coordinate's mobilizer and its index among that mobilizer's coordinates.
    using CoordinateMobility = std::vector<std::pair<SimTK::MobilizedBodyIndex, int>>;
    void build_bodies_and_joints();
    void build_joints_in_tree_order(CoordinateMobility &coord_mobility);
    void map_coordinates(const CoordinateMobility &coord_mobility);
    void build_coordinate_motions(const CoordinateMobility &coord_mobility);
    void build_constraints(const CoordinateMobility &coord_mobility);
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
    int gravity_index_ = -1;                   // the UniformGravity's index in forces_
    std::unique_ptr<const EvaluationStages> stages_;
    // Own dynamics: the function-based joints (for TreeDynamics' own kinematics), the
    // mobilizers with a Motion and their coordinates.
    std::vector<TreeDynamics::FunctionJoint> function_joints_;
    std::vector<SimTK::MobilizedBodyIndex> motion_bodies_;
    std::vector<int> motion_coordinates_;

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

    std::vector<std::string> input_names_;
    StateLayout layout_;
    OutputSelection outputs_;
    SimTK::State default_state_;
};

}  // namespace sinew
