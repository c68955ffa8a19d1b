// The plant's force element (a Simbody Force::Custom): muscle states as z variables, the
// instance's inputs as a discrete variable, a lazy workspace cache entry; evaluates paths and
// muscles and applies tensions, actuators and external loads. Internal to src/plant.
#pragma once
#include <ostream>
#include <string>
#include <vector>

#include "plant/plant.h"

namespace sinew {

using SimTK::Real;
using SimTK::Transform;
using SimTK::Vec3;

// Inputs of one instance, held in its State as a discrete variable (invalidates Dynamics).
struct PlantInputs {
    SimTK::Vector excitation;
    const ExcitationProvider *provider = nullptr;
};
inline std::ostream &operator<<(std::ostream &o, const PlantInputs &) {
    return o << "PlantInputs";
}

// Scratch and results of one State's last muscle evaluation (a cache entry: every State copy,
// hence every instance and integrator, has its own).
struct MuscleWorkspace {
    std::vector<Transform> X_GB;
    std::vector<SimTK::SpatialVec> V_GB;  // body velocities in ground (at Velocity stage)
    std::vector<double> q, qdot, excitation;
    std::vector<path::PathResult> paths;
    // The coordinates the paths were computed at (paths_current: they were). Paths depend on
    // q alone, so a call that changes only speeds, muscle states or inputs reuses them.
    std::vector<double> path_q;
    bool paths_current = false;
    std::vector<muscle::MuscleOutputs> outputs;
    std::vector<double> length, speed;
    std::string failure;
    // Set by an evaluation in which some path's geodesic search failed (ellipsoid_wrap=geodesic),
    // so OpenSim's path stood in; empty otherwise. Read by the Instance as a warning.
    std::string notice;
    // One path's node stations R_GB * location_in_body (path_geometry) and velocities
    // (path_speed), shared with apply_tension; the segments' lengths and directions are in the
    // path's nodes. Sized for the longest path.
    std::vector<Vec3> station, velocity;
};
inline std::ostream &operator<<(std::ostream &o, const MuscleWorkspace &) {
    return o << "MuscleWorkspace";
}

class MuscleForceImpl : public SimTK::Force::Custom::Implementation {
  public:
    MuscleForceImpl(const Plant &plant, SimTK::SubsystemIndex subsystem)
        : plant_(plant), subsystem_(subsystem) {}

    void realizeTopology(SimTK::State &s) const override;

    // With the bodies' poses and velocities of s's realized Position and Velocity stages.
    void calcForce(const SimTK::State &s, SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                   SimTK::Vector_<Vec3> &, SimTK::Vector &mobility_forces) const override;
    // With given poses X_GB and velocities V_GB (by MobilizedBodyIndex, Ground first) instead
    // (Sinew's own kinematics, tree_dynamics.h), and the evaluation's variables from arrays
    // rather than from a State: coordinates and their rates in model order, the muscle states
    // and their derivatives in the State's z order, the inputs (clamped). s only holds the
    // workspace; it need not hold these values.
    struct Arguments {
        double time = 0;
        const double *q = nullptr, *qdot = nullptr, *z = nullptr, *input = nullptr;
        double *zdot = nullptr;
    };
    void calc_force_given(const SimTK::State &s, const Arguments &args, const Transform *X_GB,
                          const SimTK::SpatialVec *V_GB,
                          SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                          SimTK::Vector &mobility_forces) const;

    // External loads: force (and torque) inputs on a body, at a fixed or input point.
    void apply_external_loads(const MuscleWorkspace &ws,
                              SimTK::Vector_<SimTK::SpatialVec> &body_forces) const;

    Real calcPotentialEnergy(const SimTK::State &) const override { return 0; }

    MuscleWorkspace &workspace(const SimTK::State &s) const {
        return SimTK::Value<MuscleWorkspace>::updDowncast(
                   s.updCacheEntry(subsystem_, workspace_index_))
            .upd();
    }
    const PlantInputs &inputs(const SimTK::State &s) const {
        return SimTK::Value<PlantInputs>::downcast(s.getDiscreteVariable(subsystem_, inputs_index_))
            .get();
    }
    PlantInputs &upd_inputs(SimTK::State &s) const {
        return SimTK::Value<PlantInputs>::updDowncast(
                   s.updDiscreteVariable(subsystem_, inputs_index_))
            .upd();
    }
    SimTK::SubsystemIndex subsystem() const { return subsystem_; }
    int first_z() const { return first_z_; }

    // Writes ws.notice for muscle m, whose path's geodesic search failed at time t.
    void note_geodesic_miss(double t, MuscleWorkspace &ws, int m) const;
    // Body poses, coordinate values and rates of s into the workspace; paths computed.
    void update_kinematics(const SimTK::State &s, MuscleWorkspace &ws) const;
    // The paths at the workspace's poses and coordinates, unless computed there already.
    void update_paths(MuscleWorkspace &ws) const;

    // Stations of muscle m's current path's nodes into the workspace (computed once per
    // evaluation rather than by each user).
    void path_geometry(MuscleWorkspace &ws, int m) const;

    // Velocity in ground of path node i (station from path_geometry): the body-fixed station's
    // velocity, plus the motion of a moving path point over its body.
    Vec3 node_velocity(const SimTK::State &, const MuscleWorkspace &ws, int m, size_t i) const;

    // Lengthening speed of muscle m's path (after path_geometry).
    double path_speed(const SimTK::State &s, MuscleWorkspace &ws, int m) const;

    // Applies tension T along the straight segments of muscle m's current path (after
    // path_geometry).
    void apply_tension(const SimTK::State &, const MuscleWorkspace &ws, int m, double tension,
                       SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                       SimTK::Vector &mobility_forces) const;

  private:
    // The excitations of s's inputs into ws, before anything else of an evaluation.
    void begin_evaluation(const SimTK::State &s, MuscleWorkspace &ws) const;
    // The muscles (states z, derivatives into zdot), actuators and external loads at the
    // workspace's kinematics and excitations, at time t.
    void apply_forces(const SimTK::State &s, double t, const double *z, double *zdot,
                      MuscleWorkspace &ws, SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                      SimTK::Vector &mobility_forces) const;

    const Plant &plant_;
    SimTK::SubsystemIndex subsystem_;
    mutable SimTK::ZIndex first_z_;
    mutable SimTK::DiscreteVariableIndex inputs_index_;
    mutable SimTK::CacheEntryIndex workspace_index_;
};

}  // namespace sinew
