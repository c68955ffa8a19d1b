#include "plant/plant.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "model/error.h"
#include "muscle/smooth_curves.h"
#include "plant/muscle_force.h"
#include "plant/simbody_build.h"
#include "plant/spec_geometry.h"

namespace sinew {

using SimTK::Real;
using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

// Adapts a sinew::Function of one coordinate (or a constant) to SimTK::Function.
class FunctionAdapter : public SimTK::Function {
  public:
    FunctionAdapter(FunctionPtr f, int nargs) : f_(std::move(f)), nargs_(nargs) {}
    Real calcValue(const SimTK::Vector &x) const override {
        if (!f_) return 0.0;
        return f_->value(nargs_ > 0 ? x[0] : 0.0);
    }
    Real calcDerivative(const SimTK::Array_<int> &components,
                        const SimTK::Vector &x) const override {
        if (!f_ || nargs_ == 0) return 0.0;
        return f_->derivative(x[0], static_cast<int>(components.size()));
    }
    int getArgumentSize() const override { return nargs_; }
    int getMaxDerivativeOrder() const override { return 2; }

  private:
    FunctionPtr f_;
    int nargs_;
};

// f(q_independent) - q_dependent, the residual a CoordinateCouplerConstraint keeps at zero.
class CouplerResidual : public SimTK::Function {
  public:
    explicit CouplerResidual(FunctionPtr f) : f_(std::move(f)) {}
    Real calcValue(const SimTK::Vector &x) const override { return f_->value(x[0]) - x[1]; }
    Real calcDerivative(const SimTK::Array_<int> &components,
                        const SimTK::Vector &x) const override {
        for (int c : components)
            if (c == 1) return components.size() == 1 ? -1.0 : 0.0;
        return f_->derivative(x[0], static_cast<int>(components.size()));
    }
    int getArgumentSize() const override { return 2; }
    int getMaxDerivativeOrder() const override { return 2; }

  private:
    FunctionPtr f_;
};

// A joint's coordinates as functions of time (locked: constants), for a Motion on its
// mobilizer: q = f(t), qdot = f'(t), qdotdot = f''(t). Only for mobilizers whose q are the
// joint's coordinates in order with qdot = u (joint_takes_motion).
class CoordinateMotion : public SimTK::Motion::Custom::Implementation {
  public:
    explicit CoordinateMotion(std::vector<FunctionPtr> q_of_time) : f_(std::move(q_of_time)) {}
    Implementation *clone() const override { return new CoordinateMotion(*this); }
    SimTK::Motion::Level getLevel(const SimTK::State &) const override {
        return SimTK::Motion::Position;
    }
    void calcPrescribedPosition(const SimTK::State &s, int nq, Real *q) const override {
        fill(s.getTime(), 0, nq, q);
    }
    void calcPrescribedPositionDot(const SimTK::State &s, int nq, Real *qdot) const override {
        fill(s.getTime(), 1, nq, qdot);
    }
    void calcPrescribedPositionDotDot(const SimTK::State &s, int nq, Real *qdotdot) const override {
        fill(s.getTime(), 2, nq, qdotdot);
    }

  private:
    void fill(double t, int order, int nq, Real *out) const {
        for (int i = 0; i < nq; ++i) {
            const Function &f = *f_[static_cast<size_t>(i) < f_.size() ? i : 0];
            out[i] = order == 0 ? f.value(t) : f.derivative(t, order);
        }
    }
    std::vector<FunctionPtr> f_;
};

// Mobilizers whose q are their joint's coordinates, one each, with qdot = u.
bool joint_takes_motion(JointType type) {
    return type == JointType::Pin || type == JointType::Slider || type == JointType::Custom ||
           type == JointType::Universal || type == JointType::Planar;
}

bool is_constant_zero(const TransformAxisSpec &axis) {
    if (!axis.function) return true;
    if (!axis.coordinates.empty()) return false;
    return axis.function->value(0.0) == 0.0;
}

// A CustomJoint that is a plain rotation about one axis by its one coordinate (f(q) = q), its
// other two rotations constant zero, and constant translations is built as a Pin, which
// Simbody evaluates much faster than the general function-based mobilizer (and which Sinew's
// own kinematics cover). The coordinate may drive any of the three rotations (arm26 as
// OpenSim 4 writes it: the first; OpenSim's Forward test model: the third); with the other two
// zero, the joint is that one rotation either way. Returns the unit axis, or false if not
// that simple case.
bool custom_joint_is_pin(const JointSpec &j, Vec3 &axis, Vec3 &translation) {
    if (j.coordinates.size() != 1) return false;
    int turning = -1;
    for (int r = 0; r < 3; ++r)
        if (!is_constant_zero(j.spatial_transform[r])) {
            if (turning >= 0) return false;  // two rotations that are not zero
            turning = r;
        }
    if (turning < 0) return false;
    const auto &r1 = j.spatial_transform[turning];
    if (r1.coordinates.size() != 1 || r1.coordinates[0] != j.coordinates[0] || !r1.function)
        return false;
    // f(q) must be exactly q: check value and slope at two points.
    if (r1.function->value(0.0) != 0.0 || r1.function->value(1.0) != 1.0 ||
        r1.function->derivative(0.3, 1) != 1.0 || r1.function->derivative(0.7, 2) != 0.0)
        return false;
    for (int i = 3; i < 6; ++i) {
        const auto &t = j.spatial_transform[i];
        if (!t.coordinates.empty()) return false;
        double v = t.function ? t.function->value(0.0) : 0.0;
        translation += v * to_vec3(t.axis).normalize();
    }
    Vec3 a = to_vec3(r1.axis);
    if (a.norm() == 0) return false;
    axis = a / a.norm();
    return true;
}

}  // namespace

// ---- Plant ----------------------------------------------------------------------------------

std::shared_ptr<const Plant> Plant::build(const ModelSpec &spec, const LoadOptions &options) {
    require_matching_simbody();  // before any Simbody object: a mismatched one crashes
    std::shared_ptr<Plant> plant(new Plant(spec, options));
    return plant;
}

Plant::Plant(const ModelSpec &spec, const LoadOptions &options)
    : spec_(spec), options_(options), matter_(system_), forces_(system_) {
    if (options_.override_gravity) spec_.gravity = options_.gravity;
    build_bodies_and_joints();
    build_muscles();
    build_controllers();
    build_layout();
    build_outputs();
}

Plant::~Plant() = default;

namespace {

// Simbody's function-based mobilizer asserts that no two of the three rotation axes, nor two of
// the three translation axes, are parallel (|a x b| > 1e-5 for the unit axes): refused first.
void check_transform_axes(const JointSpec &j) {
    if (j.spatial_transform.size() != 6)
        throw Error(where_text(j.where) + "CustomJoint '" + j.name +
                    "': its SpatialTransform has " + std::to_string(j.spatial_transform.size()) +
                    " TransformAxes, not 6");
    static const int kPairs[6][2] = {{0, 1}, {0, 2}, {1, 2}, {3, 4}, {3, 5}, {4, 5}};
    for (const auto &pair : kPairs) {
        Vec3 a = to_vec3(j.spatial_transform[pair[0]].axis);
        Vec3 b = to_vec3(j.spatial_transform[pair[1]].axis);
        if (a.norm() > 0) a /= a.norm();
        if (b.norm() > 0) b /= b.norm();
        if ((a % b).norm() <= 1e-5)
            throw Error(where_text(j.where) + "CustomJoint '" + j.name + "': TransformAxes " +
                        std::to_string(pair[0] + 1) + " and " + std::to_string(pair[1] + 1) +
                        " have parallel or zero axes (" + std::to_string(a[0]) + " " +
                        std::to_string(a[1]) + " " + std::to_string(a[2]) + " and " +
                        std::to_string(b[0]) + " " + std::to_string(b[1]) + " " +
                        std::to_string(b[2]) + "); " +
                        (pair[0] < 3 ? "the three rotation" : "the three translation") +
                        " axes must be independent");
    }
}

// A function-based CustomJoint's functions and axes for TreeDynamics' own kinematics, as
// build_bodies_and_joints gives them to Simbody (mobility indices, unit or zero axes).
FunctionJointKinematics function_joint_kinematics(const JointSpec &j,
                                                  const std::vector<std::vector<int>> &indices,
                                                  const std::vector<Vec3> &axes) {
    std::array<FunctionJointKinematics::Axis, 6> own;
    for (int i = 0; i < 6; ++i) {
        own[i].function = j.spatial_transform[i].function;
        own[i].coordinate = indices[i].empty() ? -1 : indices[i][0];
        own[i].direction = axes[i];
    }
    return FunctionJointKinematics(own, static_cast<int>(j.coordinates.size()));
}

// Simbody's Universal mobilizer as a function-based joint: rotations about x by q0 and about
// the turned y by q1 (its H and HDot are the function-based ones for these two axes).
FunctionJointKinematics universal_joint_kinematics() {
    std::array<FunctionJointKinematics::Axis, 6> axes;
    for (int i = 0; i < 6; ++i) axes[i].direction = Vec3(i % 3 == 0, i % 3 == 1, i % 3 == 2);
    for (int i = 0; i < 2; ++i) {
        axes[i].function = make_linear(1.0, 0.0);
        axes[i].coordinate = i;
    }
    return FunctionJointKinematics(axes, 2);
}

}  // namespace

void Plant::build_bodies_and_joints() {
    const size_t nb = spec_.bodies.size();
    if (nb == 0 || spec_.bodies[0].name != "ground")
        throw Error(spec_.source_file + ": the model has no ground body");
    body_mobod_.assign(nb, SimTK::MobilizedBodyIndex());
    body_mobod_[0] = SimTK::GroundIndex;
    coordinate_q_.assign(spec_.coordinates.size(), -1);
    coordinate_u_.assign(spec_.coordinates.size(), -1);

    // Mobilizer-local index of each coordinate, to map onto Simbody's Q and U after topology.
    std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> coord_mobility(spec_.coordinates.size());

    // Build joints in tree order: a joint can be built once its parent body exists.
    std::vector<bool> built(spec_.joints.size(), false);
    size_t remaining = spec_.joints.size();
    while (remaining > 0) {
        bool progress = false;
        for (size_t ji = 0; ji < spec_.joints.size(); ++ji) {
            if (built[ji]) continue;
            const JointSpec &j = spec_.joints[ji];
            if (j.parent_body < 0 || j.child_body < 0)
                throw Error(where_text(j.where) + joint_type_name(j.type) + " '" + j.name +
                            "': missing parent or child body");
            if (!body_mobod_[j.parent_body].isValid()) continue;
            if (body_mobod_[j.child_body].isValid())
                throw Error(where_text(j.where) + joint_type_name(j.type) + " '" + j.name +
                            "': body '" + spec_.bodies[j.child_body].name +
                            "' already has a joint (closed loops need a constraint)");
            const BodySpec &b = spec_.bodies[j.child_body];
            SimTK::Inertia central(Vec3(b.inertia[0], b.inertia[1], b.inertia[2]),
                                   Vec3(b.inertia[3], b.inertia[4], b.inertia[5]));
            Vec3 com = to_vec3(b.mass_center);
            SimTK::MassProperties mp(b.mass, com, central.shiftFromMassCenter(-com, b.mass));
            SimTK::Body::Rigid body(mp);
            SimTK::MobilizedBody &parent = matter_.updMobilizedBody(body_mobod_[j.parent_body]);
            Transform X_PF = to_transform(j.parent_frame);
            Transform X_BM = to_transform(j.child_frame);
            SimTK::MobilizedBody mobod;
            Vec3 pin_axis, pin_translation(0);
            switch (j.type) {
                case JointType::Weld:
                    mobod = SimTK::MobilizedBody::Weld(parent, X_PF, body, X_BM);
                    break;
                case JointType::Pin:
                    mobod = SimTK::MobilizedBody::Pin(parent, X_PF, body, X_BM);
                    break;
                case JointType::Slider:
                    mobod = SimTK::MobilizedBody::Slider(parent, X_PF, body, X_BM);
                    break;
                case JointType::Ball:
                    mobod = SimTK::MobilizedBody::Ball(parent, X_PF, body, X_BM);
                    break;
                case JointType::Free:
                    mobod = SimTK::MobilizedBody::Free(parent, X_PF, body, X_BM);
                    break;
                case JointType::Planar:
                    mobod = SimTK::MobilizedBody::Planar(parent, X_PF, body, X_BM);
                    break;
                case JointType::Universal:
                    mobod = SimTK::MobilizedBody::Universal(parent, X_PF, body, X_BM);
                    // Own dynamics: about F's x by q0, then the new y by q1.
                    function_joints_.push_back(
                        {mobod.getMobilizedBodyIndex(), universal_joint_kinematics()});
                    break;
                case JointType::Gimbal:
                    mobod = SimTK::MobilizedBody::Gimbal(parent, X_PF, body, X_BM);
                    break;
                case JointType::Custom:
                    if (custom_joint_is_pin(j, pin_axis, pin_translation)) {
                        // Rotate both joint frames so that their z axis is the rotation axis.
                        Rotation R_axis(SimTK::UnitVec3(pin_axis), SimTK::ZAxis);
                        Transform X_PF2 = X_PF * Transform(R_axis, pin_translation);
                        Transform X_BM2 = X_BM * Transform(R_axis, Vec3(0));
                        mobod = SimTK::MobilizedBody::Pin(parent, X_PF2, body, X_BM2);
                    } else {
                        check_transform_axes(j);
                        std::vector<const SimTK::Function *> functions;
                        std::vector<std::vector<int>> indices;
                        std::vector<Vec3> axes;
                        for (const auto &axis : j.spatial_transform) {
                            std::vector<int> idx;
                            for (int c : axis.coordinates) {
                                auto it = std::find(j.coordinates.begin(), j.coordinates.end(), c);
                                if (it == j.coordinates.end())
                                    throw Error(where_text(j.where) + "CustomJoint '" + j.name +
                                                "': a TransformAxis names coordinate '" +
                                                spec_.coordinates[c].name +
                                                "' that belongs to another joint");
                                idx.push_back(static_cast<int>(it - j.coordinates.begin()));
                            }
                            if (idx.size() > 1)
                                throw Error(where_text(j.where) + "CustomJoint '" + j.name +
                                            "': a TransformAxis function of several coordinates "
                                            "is not supported");
                            functions.push_back(
                                new FunctionAdapter(axis.function, static_cast<int>(idx.size())));
                            indices.push_back(idx);
                            Vec3 a = to_vec3(axis.axis);
                            axes.push_back(a.norm() > 0 ? a / a.norm() : a);
                        }
                        mobod = SimTK::MobilizedBody::FunctionBased(
                            parent, X_PF, body, X_BM, static_cast<int>(j.coordinates.size()),
                            functions, indices, axes);
                        // Own dynamics: the same joint for TreeDynamics' own kinematics.
                        function_joints_.push_back({mobod.getMobilizedBodyIndex(),
                                                    function_joint_kinematics(j, indices, axes)});
                    }
                    break;
            }
            body_mobod_[j.child_body] = mobod.getMobilizedBodyIndex();
            for (size_t k = 0; k < j.coordinates.size(); ++k)
                coord_mobility[j.coordinates[k]] = {mobod.getMobilizedBodyIndex(),
                                                    static_cast<int>(k)};
            built[ji] = true;
            --remaining;
            progress = true;
        }
        if (!progress) {
            for (size_t ji = 0; ji < spec_.joints.size(); ++ji)
                if (!built[ji])
                    throw Error(where_text(spec_.joints[ji].where) + "joint '" +
                                spec_.joints[ji].name + "' is not connected to ground");
        }
    }
    for (size_t b = 1; b < nb; ++b)
        if (!body_mobod_[b].isValid())
            throw Error(where_text(spec_.bodies[b].where) + "Body '" + spec_.bodies[b].name +
                        "' has no joint connecting it to the model");
    for (size_t c = 0; c < spec_.coordinates.size(); ++c)
        if (!coord_mobility[c].first.isValid())
            throw Error(where_text(spec_.coordinates[c].where) + "Coordinate '" +
                        spec_.coordinates[c].name + "' belongs to no joint");

    build_coordinate_motions(coord_mobility);
    build_constraints(coord_mobility);
    if (spec_.gravity != Vec3d{0, 0, 0})
        gravity_index_ =
            SimTK::Force::UniformGravity(forces_, matter_, to_vec3(spec_.gravity)).getForceIndex();

    // Map coordinates onto the state's Q and U after building the topology.
    system_.realizeTopology();
    SimTK::State s = system_.getDefaultState();
    matter_.setUseEulerAngles(s, true);
    system_.realizeModel(s);
    for (size_t c = 0; c < spec_.coordinates.size(); ++c) {
        const auto &mobod = matter_.getMobilizedBody(coord_mobility[c].first);
        coordinate_q_[c] = mobod.getFirstQIndex(s) + coord_mobility[c].second;
        coordinate_u_[c] = mobod.getFirstUIndex(s) + coord_mobility[c].second;
    }
}

// Locked and prescribed coordinates (OpenSim: a PrescribedMotion constraint on the coordinate,
// of a constant or of the prescribed function of time). A joint whose coordinates are all
// locked or prescribed gets a Motion instead: Simbody then takes its mobilities out of the
// dynamics, so a locked coordinate's rates are exactly 0 and a prescribed one's acceleration is
// exactly f''(t). Each counts as one constraint equation.
void Plant::build_coordinate_motions(
    const std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> &coord_mobility) {
    coordinate_motion_.assign(spec_.coordinates.size(), nullptr);
    for (size_t c = 0; c < spec_.coordinates.size(); ++c) {
        const CoordinateSpec &cs = spec_.coordinates[c];
        if (cs.locked)
            coordinate_motion_[c] = make_constant(cs.default_value);
        else if (cs.prescribed)
            coordinate_motion_[c] = cs.prescribed_function;
    }
    for (const JointSpec &j : spec_.joints) {
        bool all_driven = !j.coordinates.empty() && joint_takes_motion(j.type);
        std::vector<FunctionPtr> functions;
        for (int c : j.coordinates) {
            all_driven = all_driven && coordinate_motion_[c] != nullptr;
            functions.push_back(coordinate_motion_[c]);
        }
        if (all_driven) {
            SimTK::MobilizedBody &mobod = matter_.updMobilizedBody(body_mobod_[j.child_body]);
            SimTK::Motion::Custom(mobod, new CoordinateMotion(functions));
            num_constraints_ += static_cast<int>(j.coordinates.size());
            motion_bodies_.push_back(mobod.getMobilizedBodyIndex());  // own dynamics
            motion_coordinates_.insert(motion_coordinates_.end(), j.coordinates.begin(),
                                       j.coordinates.end());
            continue;
        }
        for (int c : j.coordinates) {
            if (!coordinate_motion_[c]) continue;
            SimTK::Constraint::PrescribedMotion(
                matter_, new FunctionAdapter(coordinate_motion_[c], 1), coord_mobility[c].first,
                SimTK::MobilizerQIndex(coord_mobility[c].second));
            ++num_constraints_;
        }
    }
}

void Plant::apply_coordinate_motions(double t, double *x) const {
    const int nc = num_coordinates();
    for (int c = 0; c < nc; ++c) {
        if (!coordinate_motion_[c]) continue;
        x[c] = coordinate_motion_[c]->value(t);
        x[nc + c] = coordinate_motion_[c]->derivative(t, 1);
    }
}

std::string Plant::massless_motion(double t, const double *x) const {
    SimTK::State s = default_state_;
    s.setTime(t);
    x_to_state(x, s);
    system_.realize(s, SimTK::Stage::Position);
    SimTK::Matrix mass;
    matter_.calcM(s, mass);
    double largest = 0;
    for (int i = 0; i < mass.nrow(); ++i) largest = std::max(largest, mass(i, i));
    std::string coordinates, bodies;
    std::vector<int> named;
    for (int c = 0; c < num_coordinates(); ++c) {
        if (coordinate_motion_[c]) continue;  // held or driven: no mass needed
        const double m = mass(coordinate_u_[c], coordinate_u_[c]);
        if (m > 1e-13 * largest) continue;
        coordinates += (coordinates.empty() ? "" : ", ") + spec_.coordinates[c].name;
        const int body = spec_.joints[spec_.coordinates[c].joint].child_body;
        if (std::find(named.begin(), named.end(), body) != named.end()) continue;
        named.push_back(body);
        bodies += (bodies.empty() ? "'" : ", '") + spec_.bodies[body].name + "'";
    }
    if (coordinates.empty()) return "";
    return "the mass matrix is singular: no mass resists coordinate(s) " + coordinates +
           " (massless bodies " + bodies +
           ", with nothing of mass beyond them); such a model is for kinematics (sinew analyze)";
}

void Plant::build_constraints(
    const std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> &coord_mobility) {
    for (const ConstraintSpec &c : spec_.constraints) {
        if (!c.enabled) continue;
        auto body = [&](int b) -> SimTK::MobilizedBody & {
            if (b < 0 || b >= static_cast<int>(body_mobod_.size()))
                throw Error(where_text(c.where) + "constraint '" + c.name + "': missing body");
            return matter_.updMobilizedBody(body_mobod_[b]);
        };
        switch (c.type) {
            case ConstraintType::PointOnLine: {
                Vec3 d = to_vec3(c.line_direction);
                if (d.norm() == 0)
                    throw Error(where_text(c.where) + "PointOnLineConstraint '" + c.name +
                                "': line_direction_vec is zero");
                SimTK::Constraint::PointOnLine(body(c.body1), SimTK::UnitVec3(d), to_vec3(c.point1),
                                               body(c.body2), to_vec3(c.point2));
                num_constraints_ += 2;
                break;
            }
            case ConstraintType::Point:
                SimTK::Constraint::Ball(body(c.body1), to_vec3(c.point1), body(c.body2),
                                        to_vec3(c.point2));
                num_constraints_ += 3;
                break;
            case ConstraintType::Weld:
                SimTK::Constraint::Weld(body(c.body1), to_transform(c.frame1), body(c.body2),
                                        to_transform(c.frame2));
                num_constraints_ += 6;
                break;
            case ConstraintType::ConstantDistance:
                if (!(c.distance > 0))
                    throw Error(where_text(c.where) + "ConstantDistanceConstraint '" + c.name +
                                "': constant_distance must be > 0, got " +
                                std::to_string(c.distance));
                SimTK::Constraint::Rod(body(c.body1), to_vec3(c.point1), body(c.body2),
                                       to_vec3(c.point2), c.distance);
                num_constraints_ += 1;
                break;
            case ConstraintType::CoordinateCoupler: {
                if (c.independent_coordinates.size() != 1 || c.dependent_coordinate < 0 ||
                    !c.coupler_function)
                    throw Error(where_text(c.where) + "CoordinateCouplerConstraint '" + c.name +
                                "': exactly one independent coordinate and a function are "
                                "supported");
                // f(q) - q has a zero Jacobian when f's slope is 1: a singular constraint.
                if (c.independent_coordinates[0] == c.dependent_coordinate)
                    throw Error(where_text(c.where) + "CoordinateCouplerConstraint '" + c.name +
                                "': coordinate '" + spec_.coordinates[c.dependent_coordinate].name +
                                "' is both the dependent and the independent coordinate");
                SimTK::Array_<SimTK::MobilizedBodyIndex> bodies;
                SimTK::Array_<SimTK::MobilizerQIndex> qs;
                for (int q : {c.independent_coordinates[0], c.dependent_coordinate}) {
                    bodies.push_back(coord_mobility[q].first);
                    qs.push_back(SimTK::MobilizerQIndex(coord_mobility[q].second));
                }
                SimTK::Constraint::CoordinateCoupler(
                    matter_, new CouplerResidual(c.coupler_function), bodies, qs);
                num_constraints_ += 1;
                break;
            }
        }
    }
}

void Plant::build_muscles() {
    muscle::CurvePool curves;  // identical muscle curves are built once and shared
    path::PathOptions path_options;
    path_options.wrap.cylinder_geodesic = options_.cylinder_geodesic;
    path_options.wrap.ellipsoid_geodesic = options_.ellipsoid_geodesic;
    if (options_.cylinder_geodesic && options_.ellipsoid_geodesic) {
        path_options.pass_tolerance = 1e-14;
        path_options.max_passes = 100;
    }
    for (size_t f = 0; f < spec_.forces.size(); ++f) {
        const ForceSpec &fs = spec_.forces[f];
        if (fs.is_muscle && !options_.muscles) continue;
        if (!fs.applies_force) continue;
        if (!fs.is_muscle && (is_actuator_type(fs.type) || is_passive_force_type(fs.type))) {
            ForceBuildContext ctx{spec_,       system_,       matter_,      forces_,
                                  body_mobod_, coordinate_q_, coordinate_u_};
            if (is_actuator_type(fs.type)) {
                actuators_.push_back({make_actuator(fs, ctx), static_cast<int>(f), num_inputs()});
                input_names_.push_back(fs.name);
                input_is_excitation_.push_back(0);
            } else {
                add_passive_force(fs, ctx);
            }
            continue;
        }
        if (is_path_force_type(fs.type)) {
            const bool actuator = fs.type == "PathActuator";
            path_forces_.push_back({make_path_force_law(fs),
                                    path::GeometryPath(spec_, fs, path_options),
                                    static_cast<int>(f), actuator ? num_inputs() : -1});
            if (actuator) {
                input_names_.push_back(fs.name);
                input_is_excitation_.push_back(0);
            }
            continue;
        }
        if (!fs.is_muscle || !muscle::is_supported_muscle_type(fs.type)) {
            throw Error(
                where_text(fs.where) + fs.type + " '" + fs.name +
                "': this force type is not supported" +
                (fs.is_muscle ? " (load with muscles=off to build the skeleton alone)" : ""));
        }
        MuscleEntry entry{muscle::make_muscle(fs, options_, &curves),
                          path::GeometryPath(spec_, fs, path_options), static_cast<int>(f), 0,
                          num_inputs()};
        muscles_.push_back(std::move(entry));
        input_names_.push_back(fs.name);
        input_is_excitation_.push_back(1);
    }
    num_controls_ = num_inputs();
    for (const ExternalLoadSpec &load : options_.external_loads) {
        int b = spec_.find_body(load.body);
        if (b < 0)
            throw Error("load options: external_force names body '" + load.body + "', which " +
                        spec_.source_file + " does not have");
        ExternalLoadEntry entry{load, b, num_inputs()};
        static const char *axes[] = {"x", "y", "z"};
        for (int i = 0; i < 3; ++i) input_names_.push_back(load.name + ".force_" + axes[i]);
        if (load.point_is_input)
            for (int i = 0; i < 3; ++i) input_names_.push_back(load.name + ".point_" + axes[i]);
        if (load.has_torque)
            for (int i = 0; i < 3; ++i) input_names_.push_back(load.name + ".torque_" + axes[i]);
        external_loads_.push_back(entry);
    }
    if (!muscles_.empty() || !actuators_.empty() || !path_forces_.empty() ||
        !external_loads_.empty()) {
        auto impl = new MuscleForceImpl(*this, forces_.getMySubsystemIndex());
        muscle_force_index_ = SimTK::Force::Custom(forces_, impl).getForceIndex();
        muscle_force_ = impl;
    }
}

void Plant::build_controllers() {
    warnings_ = spec_.warnings;
    for (const ControllerSpec &c : spec_.controllers) {
        const std::string who = where_text(c.where) + c.type + " '" + c.name + "'";
        if (!c.enabled) continue;  // OpenSim skips a disabled controller too
        const bool prescribed = c.type == "PrescribedController";
        if (options_.controllers == LoadOptions::Controllers::Off) {
            warnings_.push_back(who + ": dropped (load option controllers=off)");
            continue;
        }
        if (!prescribed && options_.controllers == LoadOptions::Controllers::PrescribedOnly) {
            warnings_.push_back(who + ": dropped (load option controllers=prescribed)");
            continue;
        }
        if (!prescribed)
            throw Error(who +
                        ": this controller type is not supported (PrescribedController is); load "
                        "with controllers=off to drop the model's controllers and run the rest "
                        "(controllers=prescribed keeps its PrescribedControllers)");
        for (size_t k = 0; k < c.actuators.size(); ++k) {
            const int f = spec_.find_force(c.actuators[k]);
            int input = -1;
            for (const auto &m : muscles_)
                if (m.force_index == f) input = m.input;
            for (const auto &a : actuators_)
                if (a.force_index == f) input = a.input;
            for (const auto &p : path_forces_)
                if (p.force_index == f) input = p.input;
            if (input < 0) {
                const ForceSpec *fs = f >= 0 ? &spec_.forces[f] : nullptr;
                // A muscle left out by muscles=off, or a force that applies none: nothing to drive.
                if (fs && ((fs->is_muscle && !options_.muscles) || !fs->applies_force)) continue;
                throw Error(who + ": '" + c.actuators[k] +
                            "' is not an actuator of the model (nothing takes a control)");
            }
            controller_controls_.push_back({input, c.functions[k]});
        }
    }
}

void Plant::add_controller_controls(double t, double *u) const {
    for (const ControllerControl &c : controller_controls_) {
        double v = u[c.input] + c.function->value(t);
        if (input_is_excitation_[c.input]) v = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
        u[c.input] = v;
    }
}

void Plant::build_layout() {
    system_.realizeTopology();
    default_state_ = system_.getDefaultState();
    matter_.setUseEulerAngles(default_state_, true);
    system_.realizeModel(default_state_);
    // Contact forces read the contact subsystem's Dynamics-stage cache: those plants take
    // Simbody's realize.
    if (options_.direct_dynamics && !system_.hasContactSubsystem() &&
        (num_constraints_ == 0 || build_own_constraints())) {
        tree_ = std::make_unique<TreeDynamics>(matter_, default_state_, function_joints_,
                                               motion_bodies_);
        body_weight_.assign(matter_.getNumBodies(), Vec3(0));
        body_mass_center_.assign(matter_.getNumBodies(), Vec3(0));
        for (int b = 1; b < matter_.getNumBodies(); ++b) {
            const SimTK::MassProperties &mp = matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(b))
                                                  .getBodyMassProperties(default_state_);
            body_weight_[b] = mp.getMass() * to_vec3(spec_.gravity);
            body_mass_center_[b] = mp.getMassCenter();
        }
        // Own kinematics need every force to be one that takes poses and velocities from them:
        // gravity, and the muscle force (external loads, actuators).
        int own_forces = (gravity_index_ >= 0 ? 1 : 0) + (muscle_force_index_ >= 0 ? 1 : 0);
        own_kinematics_ = options_.own_kinematics && tree_->own_kinematics() &&
                          forces_.getNumForces() == own_forces;
    }
    const int nq = default_state_.getNQ();
    const int nu = default_state_.getNU();
    for (size_t c = 0; c < spec_.coordinates.size(); ++c) {
        const CoordinateSpec &cs = spec_.coordinates[c];
        const FunctionPtr &driver = coordinate_motion_[c];
        default_state_.updQ()[coordinate_q_[c]] = driver ? driver->value(0.0) : cs.default_value;
        default_state_.updU()[coordinate_u_[c]] =
            driver ? driver->derivative(0.0, 1) : cs.default_speed;
    }
    // With Euler angles a Ball or Free mobilizer leaves its fourth rotation q unused, so nq may
    // exceed the number of coordinates; every coordinate still has its own q and u.
    if (nq < num_coordinates() || nu != num_coordinates())
        throw Error(spec_.source_file + ": internal: " + std::to_string(nq) + " q and " +
                    std::to_string(nu) + " u for " + std::to_string(num_coordinates()) +
                    " coordinates");
    auto joint_name = [&](int c) { return spec_.joints[spec_.coordinates[c].joint].name; };
    for (int c = 0; c < num_coordinates(); ++c) {
        state_names_.push_back(spec_.coordinates[c].name);
        state_alias_names_.push_back("/jointset/" + joint_name(c) + "/" +
                                     spec_.coordinates[c].name + "/value");
        x_to_y_.push_back(coordinate_q_[c]);
    }
    for (int c = 0; c < num_coordinates(); ++c) {
        state_names_.push_back(spec_.coordinates[c].name + "_u");
        state_alias_names_.push_back("/jointset/" + joint_name(c) + "/" +
                                     spec_.coordinates[c].name + "/speed");
        x_to_y_.push_back(nq + coordinate_u_[c]);
    }
    if (muscle_force_) {
        const int z0 = nq + nu + default_state_.getZStart(muscle_force_->subsystem()) +
                       muscle_force_->first_z();
        int k = 0;
        for (auto &m : muscles_) {
            m.first_state = num_states();
            for (int i = 0; i < m.model->num_states(); ++i) {
                state_names_.push_back(m.model->name() + "." + m.model->state_suffix(i));
                state_alias_names_.push_back("/forceset/" + m.model->name() + "/" +
                                             m.model->state_suffix(i));
                x_to_y_.push_back(z0 + k++);
            }
        }
    }
}

void Plant::build_outputs() {
    for (int i = 0; i < num_states(); ++i)
        available_outputs_.push_back({state_names_[i], OutputKind::State, i, 0, false});
    for (int c = 0; c < num_coordinates(); ++c)
        available_outputs_.push_back({spec_.coordinates[c].name + ".acceleration",
                                      OutputKind::CoordinateAccel, c, 0, false});
    static const struct {
        const char *suffix;
        MuscleField field;
    } fields[] = {{"tendon_force", MuscleField::TendonForce},
                  {"fiber_velocity", MuscleField::FiberVelocity},
                  {"normalized_fiber_length", MuscleField::NormalizedFiberLength},
                  {"pennation_angle", MuscleField::PennationAngle},
                  {"tendon_length", MuscleField::TendonLength},
                  {"active_fiber_force", MuscleField::ActiveFiberForce},
                  {"passive_fiber_force", MuscleField::PassiveFiberForce},
                  {"length", MuscleField::Length},
                  {"lengthening_speed", MuscleField::LengtheningSpeed}};
    for (int m = 0; m < num_muscles(); ++m) {
        available_outputs_.push_back({muscles_[m].model->name() + ".excitation",
                                      OutputKind::Excitation, muscles_[m].input, 0, true});
        for (const auto &f : fields)
            available_outputs_.push_back({muscles_[m].model->name() + "." + f.suffix,
                                          OutputKind::MuscleQuantity, m, static_cast<int>(f.field),
                                          false});
    }
    for (const auto &a : actuators_)
        available_outputs_.push_back(
            {a.model->name() + ".control", OutputKind::Excitation, a.input, 0, true});
    for (int j = 0; j < num_path_forces(); ++j) {
        const PathForceEntry &p = path_forces_[j];
        const std::string &name = spec_.forces[p.force_index].name;
        const int k = num_muscles() + j;  // its workspace index
        if (p.input >= 0)
            available_outputs_.push_back(
                {name + ".control", OutputKind::Excitation, p.input, 0, true});
        available_outputs_.push_back({name + ".tension", OutputKind::MuscleQuantity, k,
                                      static_cast<int>(MuscleField::TendonForce), p.input >= 0});
        available_outputs_.push_back({name + ".length", OutputKind::MuscleQuantity, k,
                                      static_cast<int>(MuscleField::Length), false});
        available_outputs_.push_back({name + ".lengthening_speed", OutputKind::MuscleQuantity, k,
                                      static_cast<int>(MuscleField::LengtheningSpeed), false});
    }
    for (size_t k = 0; k < spec_.markers.size(); ++k)
        for (int axis = 0; axis < 3; ++axis)
            available_outputs_.push_back({spec_.markers[k].name + "." + "xyz"[axis],
                                          OutputKind::MarkerPosition, static_cast<int>(k), axis,
                                          false});

    // Selection: comma-separated groups or names.
    std::stringstream list(options_.outputs.empty() ? "states" : options_.outputs);
    std::string item;
    auto add_suffix = [&](const std::string &suffix) {
        for (const auto &o : available_outputs_)
            if (o.name.size() > suffix.size() &&
                o.name.compare(o.name.size() - suffix.size(), suffix.size(), suffix) == 0)
                outputs_.push_back(o);
    };
    while (std::getline(list, item, ',')) {
        while (!item.empty() && item.front() == ' ') item.erase(item.begin());
        while (!item.empty() && item.back() == ' ') item.pop_back();
        if (item.empty()) continue;
        if (item == "states") {
            for (int i = 0; i < num_states(); ++i) outputs_.push_back(available_outputs_[i]);
        } else if (item == "coordinates") {
            for (int i = 0; i < num_coordinates(); ++i) outputs_.push_back(available_outputs_[i]);
        } else if (item == "speeds") {
            for (int i = 0; i < num_coordinates(); ++i)
                outputs_.push_back(available_outputs_[num_coordinates() + i]);
        } else if (item == "activations") {
            add_suffix(".activation");
        } else if (item == "fiber_lengths") {
            add_suffix(".fiber_length");
        } else if (item == "muscle_forces") {
            add_suffix(".tendon_force");
        } else if (item == "excitations") {
            add_suffix(".excitation");
        } else if (item == "accelerations") {
            add_suffix(".acceleration");
        } else {
            bool found = false;
            for (const auto &o : available_outputs_)
                if (o.name == item) {
                    outputs_.push_back(o);
                    found = true;
                }
            if (!found)
                throw Error(spec_.source_file + ": output '" + item +
                            "' is not an output of this model (see `sinew info`)");
        }
    }
}

bool Plant::output_feedthrough() const {
    for (const auto &o : outputs_)
        if (o.feedthrough) return true;
    return false;
}

int Plant::state_index(const std::string &name) const {
    for (int i = 0; i < num_states(); ++i)
        if (state_names_[i] == name || state_alias_names_[i] == name) return i;
    return -1;
}

int Plant::input_index(const std::string &name) const {
    for (int i = 0; i < num_inputs(); ++i)
        if (input_names_[i] == name || input_names_[i] + ".excitation" == name) return i;
    return -1;
}

// The state's Y is one contiguous vector; its elements are written through a pointer because
// each Vector element access is an out-of-line call.
void Plant::x_to_state(const double *x, SimTK::State &s) const {
    SimTK::Vector &y = s.updY();
    if (!y.hasContiguousData() || y.size() == 0) {
        for (size_t i = 0; i < x_to_y_.size(); ++i) y[x_to_y_[i]] = x[i];
        return;
    }
    double *yp = &y[0];
    for (size_t i = 0; i < x_to_y_.size(); ++i) yp[x_to_y_[i]] = x[i];
}

void Plant::x_tail_to_state(const double *x, int first, SimTK::State &s) const {
    const int nx = num_states(), nc = num_coordinates(), nq = s.getNQ(), nu = s.getNU();
    if (first <= nc && nu > 0) {
        SimTK::Vector &u = s.updU();  // invalidates Velocity
        for (int i = nc; i < 2 * nc; ++i) u[x_to_y_[i] - nq] = x[i];
    }
    if (nx > 2 * nc) {
        SimTK::Vector &z = s.updZ();  // invalidates Dynamics
        double *zp = z.hasContiguousData() ? &z[0] : nullptr;
        for (int i = 2 * nc; i < nx; ++i) {
            const int k = x_to_y_[i] - nq - nu;
            if (zp)
                zp[k] = x[i];
            else
                z[k] = x[i];
        }
    }
}

void Plant::state_to_x(const SimTK::State &s, double *x) const {
    const SimTK::Vector &y = s.getY();
    for (size_t i = 0; i < x_to_y_.size(); ++i) x[i] = y[x_to_y_[i]];
}

void Plant::ydot_to_xdot(const SimTK::State &s, double *xdot) const {
    const SimTK::Vector &ydot = s.getYDot();
    if (!ydot.hasContiguousData() || ydot.size() == 0) {
        for (size_t i = 0; i < x_to_y_.size(); ++i) xdot[i] = ydot[x_to_y_[i]];
        return;
    }
    const double *yp = &ydot[0];
    for (size_t i = 0; i < x_to_y_.size(); ++i) xdot[i] = yp[x_to_y_[i]];
}

void Plant::make_direct_scratch(DirectScratch &w) const {
    if (!tree_) return;
    const int nb = matter_.getNumBodies(), nu = default_state_.getNU();
    w.body_forces.resize(nb);
    w.body_one.resize(nb);
    w.particles.resize(matter_.getNumParticles());
    w.mobility_forces.resize(nu);
    w.mobility_one.resize(nu);
    w.udot.assign(nu, 0.0);
    w.q.assign(default_state_.getNQ(), 0.0);
    w.u.assign(nu, 0.0);
    tree_->make_scratch(w.tree);
    if (own_constraints_) own_constraints_->make_scratch(*tree_, nu, w.constraints);
}

void Plant::throw_singular(int mobilized_body, double t) const {
    std::string name = "#" + std::to_string(mobilized_body);
    for (size_t b = 0; b < body_mobod_.size(); ++b)
        if (body_mobod_[b] == mobilized_body) name = "'" + spec_.bodies[b].name + "'";
    throw DiscardError("body " + name +
                       " makes the mass matrix singular at t = " + std::to_string(t) +
                       " (it has no mass or inertia for its joint to move): the model cannot "
                       "be evaluated here");
}

void Plant::direct_derivatives(const SimTK::State &s, DirectScratch &w, double *xdot) const {
    const int nb = w.body_forces.size(), nu = w.mobility_forces.size();
    // Contiguous data through pointers: each Vector element access is an out-of-line call.
    SimTK::SpatialVec *body = nb > 0 ? &w.body_forces[0] : nullptr;
    double *mobility = nu > 0 ? &w.mobility_forces[0] : nullptr;
    for (int b = 0; b < nb; ++b) body[b] = SimTK::SpatialVec(Vec3(0), Vec3(0));
    for (int i = 0; i < nu; ++i) mobility[i] = 0.0;
    tree_->load_poses(s, w.tree);
    // Every force element, as Simbody's Dynamics stage would sum them. The muscle force adds
    // to what is there; the others write their own arrays.
    const int nf = forces_.getNumForces();
    for (int f = 0; f < nf; ++f) {
        const SimTK::Force &force = forces_.getForce(SimTK::ForceIndex(f));
        if (force.isDisabled(s)) continue;
        if (f == muscle_force_index_) {
            muscle_force_->calcForce(s, w.body_forces, w.particles, w.mobility_forces);
            continue;
        }
        if (f == gravity_index_) {  // m g at each body's mass centre, as Force::UniformGravity
            for (int b = 1; b < nb; ++b) {
                const Vec3 r = w.tree.pose[b].R() * body_mass_center_[b];
                body[b] += SimTK::SpatialVec(r % body_weight_[b], body_weight_[b]);
            }
            continue;
        }
        force.calcForceContribution(s, w.body_one, w.particles, w.mobility_one);
        const SimTK::SpatialVec *body_one = nb > 0 ? &w.body_one[0] : nullptr;
        const double *mobility_one = nu > 0 ? &w.mobility_one[0] : nullptr;
        for (int b = 0; b < nb; ++b) body[b] += body_one[b];
        for (int i = 0; i < nu; ++i) mobility[i] += mobility_one[i];
    }
    set_prescribed_accelerations(s.getTime(), w);  // own dynamics: Motions, constraints
    const int singular = tree_->accelerations(s, body, mobility, w.tree, w.udot.data());
    if (singular) throw_singular(singular, s.getTime());
    if (own_constraints_) {
        tree_->load_velocities(s, w.tree);
        const double *q = s.getNQ() > 0 ? &s.getQ()[0] : nullptr;
        const double *u = s.getNU() > 0 ? &s.getU()[0] : nullptr;
        constrain_accelerations(s.getTime(), q, u, w);
    }
    const int nq = s.getNQ();
    const SimTK::Vector &qdot_v = s.getQDot();
    const SimTK::Vector &zdot_v = s.updZDot();  // written by the muscle force
    const double *qdot = qdot_v.size() > 0 ? &qdot_v[0] : nullptr;
    const double *zdot = zdot_v.size() > 0 ? &zdot_v[0] : nullptr;
    for (size_t i = 0; i < x_to_y_.size(); ++i) {
        const int y = x_to_y_[i];
        xdot[i] = y < nq ? qdot[y] : y < nq + nu ? w.udot[y - nq] : zdot[y - nq - nu];
    }
}

void Plant::own_derivatives(const SimTK::State &s, double t, const double *x, const double *u,
                            DirectScratch &w, double *xdot) const {
    const int nb = w.body_forces.size(), nu = w.mobility_forces.size(), nc = num_coordinates();
    SimTK::SpatialVec *body = nb > 0 ? &w.body_forces[0] : nullptr;
    double *mobility = nu > 0 ? &w.mobility_forces[0] : nullptr;
    for (int b = 0; b < nb; ++b) body[b] = SimTK::SpatialVec(Vec3(0), Vec3(0));
    for (int i = 0; i < nu; ++i) mobility[i] = 0.0;
    if (w.tree.current < 2) {  // what the kinematics will read
        for (int c = 0; c < nc; ++c) {
            w.q[coordinate_q_[c]] = x[c];
            w.u[coordinate_u_[c]] = x[nc + c];
        }
    }
    tree_->kinematics(w.q.data(), w.u.data(), w.tree);
    // The plant's only forces (build_layout allows own kinematics with no others); Sinew never
    // disables a force.
    if (gravity_index_ >= 0) {
        for (int b = 1; b < nb; ++b) {
            const Vec3 r = w.tree.pose[b].R() * body_mass_center_[b];
            body[b] += SimTK::SpatialVec(r % body_weight_[b], body_weight_[b]);
        }
    }
    if (muscle_force_) {
        MuscleForceImpl::Arguments args;
        args.time = t;
        args.q = x;
        args.qdot = x + nc;  // pins and sliders
        args.z = x + 2 * nc;
        args.zdot = xdot + 2 * nc;
        args.input = u;
        muscle_force_->calc_force_given(s, args, w.tree.pose.data(), w.tree.velocity.data(),
                                        w.body_forces, w.mobility_forces);
    }
    set_prescribed_accelerations(t, w);  // own dynamics: Motions, constraints
    if (const int singular = tree_->accelerations(body, mobility, w.tree, w.udot.data()))
        throw_singular(singular, t);
    constrain_accelerations(t, w.q.data(), w.u.data(), w);
    for (int c = 0; c < nc; ++c) {
        xdot[c] = x[nc + c];
        xdot[nc + c] = w.udot[coordinate_u_[c]];
    }
}

void Plant::set_excitations(SimTK::State &s, const double *u) const {
    if (!muscle_force_) return;
    PlantInputs &in = muscle_force_->upd_inputs(s);
    for (int i = 0; i < num_inputs(); ++i) in.excitation[i] = u[i];
}

void Plant::set_excitation_provider(SimTK::State &s, const ExcitationProvider *provider) const {
    if (!muscle_force_) return;
    muscle_force_->upd_inputs(s).provider = provider;
}

const std::string &Plant::path_notice(const SimTK::State &s) const {
    static const std::string none;
    return muscle_force_ ? muscle_force_->workspace(s).notice : none;
}

const muscle::MuscleOutputs &Plant::muscle_outputs(const SimTK::State &s, int m) const {
    return muscle_force_->workspace(s).outputs[m];
}
double Plant::muscle_path_length(const SimTK::State &s, int m) const {
    return muscle_force_->workspace(s).length[m];
}
const path::PathResult &Plant::muscle_path(const SimTK::State &s, int m) const {
    return muscle_force_->workspace(s).paths[m];
}
double Plant::muscle_path_speed(const SimTK::State &s, int m) const {
    return muscle_force_->workspace(s).speed[m];
}
const std::string &Plant::evaluation_failure(const SimTK::State &s) const {
    static const std::string none;
    return muscle_force_ ? muscle_force_->workspace(s).failure : none;
}

void Plant::path_length_and_speed(const SimTK::State &s, int m, double &length,
                                  double &speed) const {
    MuscleWorkspace &ws = muscle_force_->workspace(s);
    muscle_force_->update_kinematics(s, ws);
    length = ws.paths[m].length;
    muscle_force_->path_geometry(ws, m);
    speed = muscle_force_->path_speed(s, ws, m);
}

void Plant::moment_arms(const SimTK::State &s, int m, double *arms) const {
    MuscleWorkspace &ws = muscle_force_->workspace(s);
    muscle_force_->update_kinematics(s, ws);
    SimTK::Vector_<SimTK::SpatialVec> body_forces(matter_.getNumBodies(),
                                                  SimTK::SpatialVec(Vec3(0), Vec3(0)));
    SimTK::Vector mobility(s.getNU(), 0.0);
    muscle_force_->path_geometry(ws, m);
    muscle_force_->apply_tension(s, ws, m, 1.0, body_forces, mobility);
    SimTK::Vector generalized;
    matter_.multiplyBySystemJacobianTranspose(s, body_forces, generalized);
    generalized += mobility;
    for (int c = 0; c < num_coordinates(); ++c) arms[c] = generalized[coordinate_u_[c]];
}

}  // namespace sinew
