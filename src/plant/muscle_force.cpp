// The plant's force element; see muscle_force.h.
#include "plant/muscle_force.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "model/error.h"
#include "plant/spec_geometry.h"

namespace sinew {

namespace {

// The first axis of a moving path point whose location function depends on coordinate c (the
// axes often share one coordinate; its derivative is taken once).
int first_axis_of(const PathPointSpec &pt, int c) {
    for (int axis = 0; axis < 3; ++axis)
        if (pt.moving_coordinates[axis] == c) return axis;
    return -1;
}

// PathActuators and PathSprings: each tension along its path (workspace entries after the
// muscles'), with its length, speed and tension kept for the outputs.
void apply_path_forces(const MuscleForceImpl &impl, const Plant &plant, const SimTK::State &s,
                       double t, MuscleWorkspace &ws,
                       SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                       SimTK::Vector &mobility_forces) {
    for (int j = 0; j < plant.num_path_forces(); ++j) {
        const auto &entry = plant.path_forces()[j];
        const int p = plant.num_muscles() + j;
        impl.path_geometry(ws, p);
        const double speed = impl.path_speed(s, ws, p);
        ws.length[p] = ws.paths[p].length;
        ws.speed[p] = speed;
        const double control = entry.input >= 0 ? ws.excitation[entry.input] : 0.0;
        const double tension = entry.law.tension(ws.length[p], speed, control);
        if (!std::isfinite(tension)) {
            const ForceSpec &fs = plant.spec().forces[entry.force_index];
            ws.failure = fs.type + " '" + fs.name +
                         "': non-finite tension at t = " + std::to_string(t) + " (path length " +
                         std::to_string(ws.length[p]) + " m)";
            throw DiscardError(ws.failure);
        }
        ws.outputs[p].tendon_force = tension;
        ws.outputs[p].excitation = control;
        impl.apply_tension(s, ws, p, tension, body_forces, mobility_forces);
    }
}

}  // namespace

void MuscleForceImpl::realizeTopology(SimTK::State &s) const {
    int nz = 0;
    for (const auto &m : plant_.muscles()) nz += m.model->num_states();
    SimTK::Vector z(nz, 0.0);
    int k = 0;
    for (const auto &m : plant_.muscles()) {
        m.model->default_states(&z[k]);
        k += m.model->num_states();
    }
    first_z_ = nz > 0 ? s.allocateZ(subsystem_, z) : SimTK::ZIndex(0);
    PlantInputs inputs;
    inputs.excitation.resize(plant_.num_inputs());
    inputs.excitation = 0.0;
    inputs_index_ = s.allocateDiscreteVariable(subsystem_, SimTK::Stage::Dynamics,
                                               new SimTK::Value<PlantInputs>(inputs));
    MuscleWorkspace ws;
    ws.X_GB.resize(plant_.spec().bodies.size());
    ws.V_GB.resize(plant_.spec().bodies.size());
    ws.q.resize(plant_.spec().coordinates.size());
    ws.qdot.resize(plant_.spec().coordinates.size());
    ws.path_q.resize(plant_.spec().coordinates.size());
    ws.excitation.resize(plant_.num_inputs());
    const int num_paths = plant_.num_muscles() + plant_.num_path_forces();
    for (int k = 0; k < num_paths; ++k) ws.paths.push_back(plant_.force_path(k).make_result());
    ws.outputs.resize(num_paths);
    ws.length.resize(num_paths);
    ws.speed.resize(num_paths);
    ws.failure.reserve(256);
    ws.notice.reserve(256);
    size_t most_nodes = 0;
    for (const auto &p : ws.paths) most_nodes = std::max(most_nodes, p.nodes.capacity());
    ws.station.resize(most_nodes);
    ws.velocity.resize(most_nodes);
    workspace_index_ = s.allocateLazyCacheEntry(subsystem_, SimTK::Stage::Topology,
                                                new SimTK::Value<MuscleWorkspace>(ws));
}

void MuscleForceImpl::begin_evaluation(const SimTK::State &s, MuscleWorkspace &ws) const {
    ws.failure.clear();
    ws.notice.clear();
    const PlantInputs &in = inputs(s);
    if (in.provider) {
        in.provider->excitations(s.getTime(), ws.excitation.data());
    } else {
        for (int i = 0; i < plant_.num_inputs(); ++i) ws.excitation[i] = in.excitation[i];
    }
    plant_.add_controller_controls(s.getTime(), ws.excitation.data());
}

void MuscleForceImpl::calcForce(const SimTK::State &s,
                                SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                                SimTK::Vector_<Vec3> &, SimTK::Vector &mobility_forces) const {
    MuscleWorkspace &ws = workspace(s);
    begin_evaluation(s, ws);
    update_kinematics(s, ws);
    const SimTK::Vector &z = s.getZ(subsystem_);
    SimTK::Vector &zdot = s.updZDot(subsystem_);
    // Element pointers fetched once: each Vector element access is an out-of-line call.
    const double *zp = z.size() > 0 ? &z[0] : nullptr;
    double *zdotp = zdot.size() > 0 ? &zdot[0] : nullptr;
    apply_forces(s, s.getTime(), zp ? zp + first_z_ : nullptr, zdotp ? zdotp + first_z_ : nullptr,
                 ws, body_forces, mobility_forces);
}

void MuscleForceImpl::calc_force_given(const SimTK::State &s, const Arguments &args,
                                       const Transform *X_GB, const SimTK::SpatialVec *V_GB,
                                       SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                                       SimTK::Vector &mobility_forces) const {
    MuscleWorkspace &ws = workspace(s);
    ws.failure.clear();
    ws.notice.clear();
    std::copy(args.input, args.input + plant_.num_inputs(), ws.excitation.begin());
    plant_.add_controller_controls(args.time, ws.excitation.data());
    for (size_t b = 0; b < ws.X_GB.size(); ++b) {
        const int mobod = plant_.body_mobod(static_cast<int>(b));
        ws.X_GB[b] = X_GB[mobod];
        ws.V_GB[b] = V_GB[mobod];
    }
    std::copy(args.q, args.q + ws.q.size(), ws.q.begin());
    std::copy(args.qdot, args.qdot + ws.qdot.size(), ws.qdot.begin());
    update_paths(ws);
    apply_forces(s, args.time, args.z, args.zdot, ws, body_forces, mobility_forces);
}

void MuscleForceImpl::apply_forces(const SimTK::State &s, double t, const double *zp, double *zdotp,
                                   MuscleWorkspace &ws,
                                   SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                                   SimTK::Vector &mobility_forces) const {
    int k = 0;
    for (int m = 0; m < plant_.num_muscles(); ++m) {
        const auto &entry = plant_.muscles()[m];
        path::PathResult &path = ws.paths[m];
        if (path.geodesic_missed_wrap >= 0 && ws.notice.empty()) note_geodesic_miss(t, ws, m);
        path_geometry(ws, m);
        double speed = path_speed(s, ws, m);
        ws.length[m] = path.length;
        ws.speed[m] = speed;
        muscle::MuscleOutputs &out = ws.outputs[m];
        muscle::EvalStatus status = muscle::EvalStatus::Ok;
        if (!std::isfinite(path.length) || !std::isfinite(speed)) {
            status = muscle::EvalStatus::NotFinite;
        } else {
            status = entry.model->evaluate(zp + k, ws.excitation[entry.input], path.length, speed,
                                           out, zdotp + k);
        }
        if (status != muscle::EvalStatus::Ok) {
            ws.failure = entry.model->describe_failure(status, zp + k, path.length);
            throw DiscardError(ws.failure);
        }
        apply_tension(s, ws, m, out.tendon_force, body_forces, mobility_forces);
        k += entry.model->num_states();
    }
    apply_path_forces(*this, plant_, s, t, ws, body_forces, mobility_forces);
    for (const auto &a : plant_.actuators())
        a.model->apply(ws.X_GB.data(), ws.excitation[a.input], body_forces, mobility_forces);
    apply_external_loads(ws, body_forces);
}

void MuscleForceImpl::apply_external_loads(const MuscleWorkspace &ws,
                                           SimTK::Vector_<SimTK::SpatialVec> &body_forces) const {
    for (const auto &load : plant_.external_loads()) {
        const double *v = &ws.excitation[load.first_input];
        const Transform &X_GB = ws.X_GB[load.body];
        SimTK::SpatialVec &applied = body_forces[plant_.body_mobod(load.body)];
        Vec3 force(v[0], v[1], v[2]);
        if (!load.spec.force_in_ground) force = X_GB.R() * force;
        int k = 3;
        Vec3 point = to_vec3(load.spec.point);
        if (load.spec.point_is_input) {
            point = Vec3(v[k], v[k + 1], v[k + 2]);
            k += 3;
        }
        if (load.spec.point_in_ground) point = ~X_GB * point;
        // As MobilizedBody::applyForceToBodyPoint and applyBodyTorque, with the pose at hand.
        applied += SimTK::SpatialVec((X_GB.R() * point) % force, force);
        if (load.spec.has_torque) {
            Vec3 torque(v[k], v[k + 1], v[k + 2]);
            if (!load.spec.torque_in_ground) torque = X_GB.R() * torque;
            applied[0] += torque;
        }
    }
}

void MuscleForceImpl::note_geodesic_miss(double t, MuscleWorkspace &ws, int m) const {
    const auto &entry = plant_.muscles()[m];
    const ForceSpec &force = plant_.spec().forces[entry.force_index];
    const int object = force.path.wraps[ws.paths[m].geodesic_missed_wrap].wrap_object;
    ws.notice = force.type + " '" + force.name +
                "': ellipsoid_wrap=geodesic found no geodesic over '" +
                plant_.spec().wrap_objects[object].name + "' at t = " + std::to_string(t) +
                "; OpenSim's path stands in there";
}

void MuscleForceImpl::update_kinematics(const SimTK::State &s, MuscleWorkspace &ws) const {
    const auto &matter = plant_.matter();
    // Each body's pose and velocity fetched once (a Simbody cache lookup each), not per path
    // node.
    const bool velocity = s.getSystemStage() >= SimTK::Stage::Velocity;
    for (size_t b = 0; b < ws.X_GB.size(); ++b) {
        const auto &mobod = matter.getMobilizedBody(plant_.body_mobod(static_cast<int>(b)));
        ws.X_GB[b] = mobod.getBodyTransform(s);
        if (velocity) ws.V_GB[b] = mobod.getBodyVelocity(s);
    }
    const SimTK::Vector &q = s.getQ();
    for (size_t c = 0; c < ws.q.size(); ++c)
        ws.q[c] = q[plant_.coordinate_q_index(static_cast<int>(c))];
    if (velocity) {
        const SimTK::Vector &qdot = s.getQDot();
        for (size_t c = 0; c < ws.q.size(); ++c)
            ws.qdot[c] = qdot[plant_.coordinate_q_index(static_cast<int>(c))];
    }
    update_paths(ws);
}

void MuscleForceImpl::update_paths(MuscleWorkspace &ws) const {
    // Bitwise equality: the same q gives the same paths, bit for bit. Most columns of a
    // host's difference-quotient Jacobian (speeds, muscle states) then skip the wrapping.
    const size_t q_bytes = ws.q.size() * sizeof(double);
    if (ws.paths_current &&
        (q_bytes == 0 || std::memcmp(ws.q.data(), ws.path_q.data(), q_bytes) == 0))
        return;
    for (size_t k = 0; k < ws.paths.size(); ++k)
        plant_.force_path(static_cast<int>(k)).compute(ws.X_GB.data(), ws.q.data(), ws.paths[k]);
    std::copy(ws.q.begin(), ws.q.end(), ws.path_q.begin());
    ws.paths_current = true;
}

void MuscleForceImpl::path_geometry(MuscleWorkspace &ws, int m) const {
    // The nodes never outgrow their reserve, which sized station and velocity at topology time.
    const auto &nodes = ws.paths[m].nodes;
    for (size_t i = 0; i < nodes.size(); ++i)
        ws.station[i] = ws.X_GB[nodes[i].body].R() * nodes[i].location_in_body;
}

Vec3 MuscleForceImpl::node_velocity(const SimTK::State &, const MuscleWorkspace &ws, int m,
                                    size_t i) const {
    const path::PathNode &node = ws.paths[m].nodes[i];
    const SimTK::SpatialVec &V = ws.V_GB[node.body];  // angular, linear (of the origin)
    Vec3 v = V[1] + V[0] % ws.station[i];
    if (node.path_point >= 0) {
        const path::GeometryPath &path = plant_.force_path(m);
        const auto &pt = path.spec().points[node.path_point];
        if (pt.type == PathPointType::Moving) {
            Vec3 dp(0);
            for (int axis = 0; axis < 3; ++axis) {
                int c = pt.moving_coordinates[axis];
                // point_location_derivative already covers every axis driven by c.
                if (c < 0 || first_axis_of(pt, c) != axis) continue;
                dp += path.point_location_derivative(node.path_point, ws.q.data(), c) * ws.qdot[c];
            }
            v += ws.X_GB[node.body].R() * dp;
        }
    }
    return v;
}

double MuscleForceImpl::path_speed(const SimTK::State &s, MuscleWorkspace &ws, int m) const {
    const auto &nodes = ws.paths[m].nodes;
    // Each node's velocity once (inner nodes end one segment and start the next).
    for (size_t i = 0; i < nodes.size(); ++i) ws.velocity[i] = node_velocity(s, ws, m, i);
    // Relative velocity along each straight segment (arcs and null segments have direction 0).
    double speed = 0;
    for (size_t i = 0; i + 1 < nodes.size(); ++i)
        speed += SimTK::dot(ws.velocity[i + 1] - ws.velocity[i], nodes[i].direction);
    return speed;
}

void MuscleForceImpl::apply_tension(const SimTK::State &, const MuscleWorkspace &ws, int m,
                                    double tension, SimTK::Vector_<SimTK::SpatialVec> &body_forces,
                                    SimTK::Vector &mobility_forces) const {
    const auto &nodes = ws.paths[m].nodes;
    // The contiguous data fetched once: each element access of a Vector_ is an out-of-line call.
    SimTK::SpatialVec *forces = body_forces.hasContiguousData() ? &body_forces[0] : nullptr;
    const path::GeometryPath &path = plant_.force_path(m);
    Vec3 previous_direction(0);  // unit vector of the segment ending at node i
    for (size_t i = 0; i < nodes.size(); ++i) {
        const Vec3 &next_direction = nodes[i].direction;
        // A node is pulled toward its neighbours along the straight segments.
        Vec3 force = tension * (next_direction - previous_direction);
        if (force != Vec3(0)) {
            // As applyForceToBodyPoint, with the pose already at hand.
            const Vec3 &r = ws.station[i];
            const int b = plant_.body_mobod(nodes[i].body);
            (forces ? forces[b] : body_forces[b]) += SimTK::SpatialVec(r % force, force);
            if (nodes[i].path_point >= 0) {
                const auto &pt = path.spec().points[nodes[i].path_point];
                if (pt.type == PathPointType::Moving) {
                    for (int axis = 0; axis < 3; ++axis) {
                        int c = pt.moving_coordinates[axis];
                        if (c < 0 || first_axis_of(pt, c) != axis) continue;
                        Vec3 dp =
                            ws.X_GB[nodes[i].body].R() *
                            path.point_location_derivative(nodes[i].path_point, ws.q.data(), c);
                        mobility_forces[plant_.coordinate_u_index(c)] += SimTK::dot(force, dp);
                    }
                }
            }
        }
        previous_direction =
            (i + 1 < nodes.size() && nodes[i].arc_to_next) ? Vec3(0) : next_direction;
    }
}

}  // namespace sinew
