#include "plant/plant.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "model/error.h"
#include "muscle/smooth_curves.h"
#include "plant/evaluation_stages.h"
#include "plant/load_options.h"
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
    apply_property_overrides(spec_, options_);  // set=... (plant/load_options.h)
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

SimTK::Body::Rigid rigid_body(const BodySpec &b) {
    SimTK::Inertia central(Vec3(b.inertia[0], b.inertia[1], b.inertia[2]),
                           Vec3(b.inertia[3], b.inertia[4], b.inertia[5]));
    Vec3 com = to_vec3(b.mass_center);
    return SimTK::Body::Rigid(
        SimTK::MassProperties(b.mass, com, central.shiftFromMassCenter(-com, b.mass)));
}

// A CustomJoint that is one plain rotation (custom_joint_is_pin): a Pin whose joint frames are
// rotated so that their z axis is the rotation axis.
SimTK::MobilizedBody custom_pin(SimTK::MobilizedBody &parent, const Transform &X_PF,
                                const SimTK::Body::Rigid &body, const Transform &X_BM,
                                const Vec3 &axis, const Vec3 &translation) {
    Rotation R_axis(SimTK::UnitVec3(axis), SimTK::ZAxis);
    return SimTK::MobilizedBody::Pin(parent, X_PF * Transform(R_axis, translation), body,
                                     X_BM * Transform(R_axis, Vec3(0)));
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

// Any other CustomJoint: Simbody's function-based mobilizer, each TransformAxis a function of
// at most one of the joint's own coordinates; the same joint into own_joints for TreeDynamics'
// own kinematics.
SimTK::MobilizedBody function_based(const ModelSpec &spec, const JointSpec &j,
                                    SimTK::MobilizedBody &parent, const Transform &X_PF,
                                    const SimTK::Body::Rigid &body, const Transform &X_BM,
                                    std::vector<TreeDynamics::FunctionJoint> &own_joints) {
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
                            "': a TransformAxis names coordinate '" + spec.coordinates[c].name +
                            "' that belongs to another joint");
            idx.push_back(static_cast<int>(it - j.coordinates.begin()));
        }
        if (idx.size() > 1)
            throw Error(where_text(j.where) + "CustomJoint '" + j.name +
                        "': a TransformAxis function of several coordinates is not supported");
        functions.push_back(new FunctionAdapter(axis.function, static_cast<int>(idx.size())));
        indices.push_back(idx);
        Vec3 a = to_vec3(axis.axis);
        axes.push_back(a.norm() > 0 ? a / a.norm() : a);
    }
    const SimTK::MobilizedBody mobod = SimTK::MobilizedBody::FunctionBased(
        parent, X_PF, body, X_BM, static_cast<int>(j.coordinates.size()), functions, indices, axes);
    own_joints.push_back(
        {mobod.getMobilizedBodyIndex(), function_joint_kinematics(j, indices, axes)});
    return mobod;
}

// The mobilizer of joint j, by its kind, between `parent` and the new `body`; function-based
// and universal joints also into own_joints.
SimTK::MobilizedBody make_mobilizer(const ModelSpec &spec, const JointSpec &j,
                                    SimTK::MobilizedBody &parent, const SimTK::Body::Rigid &body,
                                    std::vector<TreeDynamics::FunctionJoint> &own_joints) {
    using MB = SimTK::MobilizedBody;
    const Transform X_PF = to_transform(j.parent_frame), X_BM = to_transform(j.child_frame);
    switch (j.type) {
        case JointType::Weld:
            return MB::Weld(parent, X_PF, body, X_BM);
        case JointType::Pin:
            return MB::Pin(parent, X_PF, body, X_BM);
        case JointType::Slider:
            return MB::Slider(parent, X_PF, body, X_BM);
        case JointType::Ball:
            return MB::Ball(parent, X_PF, body, X_BM);
        case JointType::Free:
            return MB::Free(parent, X_PF, body, X_BM);
        case JointType::Planar:
            return MB::Planar(parent, X_PF, body, X_BM);
        case JointType::Universal: {
            // Own kinematics: about F's x by q0, then the new y by q1.
            const MB mobod = MB::Universal(parent, X_PF, body, X_BM);
            own_joints.push_back({mobod.getMobilizedBodyIndex(), universal_joint_kinematics()});
            return mobod;
        }
        case JointType::Gimbal:
            return MB::Gimbal(parent, X_PF, body, X_BM);
        case JointType::Custom: {
            Vec3 axis, translation(0);
            if (custom_joint_is_pin(j, axis, translation))
                return custom_pin(parent, X_PF, body, X_BM, axis, translation);
            return function_based(spec, j, parent, X_PF, body, X_BM, own_joints);
        }
    }
    throw Error(where_text(j.where) + "joint '" + j.name + "': unknown joint type");
}

}  // namespace

void Plant::build_bodies_and_joints() {
    const size_t nb = spec_.bodies.size();
    if (nb == 0 || spec_.bodies[0].name != "ground")
        throw Error(spec_.source_file + ": the model has no ground body");
    body_mobod_.assign(nb, SimTK::MobilizedBodyIndex());
    body_mobod_[0] = SimTK::GroundIndex;
    // Mobilizer-local index of each coordinate, to map onto Simbody's Q and U after topology.
    CoordinateMobility coord_mobility(spec_.coordinates.size());
    build_joints_in_tree_order(coord_mobility);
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
    map_coordinates(coord_mobility);
}

// A joint is built once its parent body exists.
void Plant::build_joints_in_tree_order(CoordinateMobility &coord_mobility) {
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
            SimTK::MobilizedBody &parent = matter_.updMobilizedBody(body_mobod_[j.parent_body]);
            const SimTK::MobilizedBody mobod = make_mobilizer(
                spec_, j, parent, rigid_body(spec_.bodies[j.child_body]), function_joints_);
            body_mobod_[j.child_body] = mobod.getMobilizedBodyIndex();
            for (size_t k = 0; k < j.coordinates.size(); ++k)
                coord_mobility[j.coordinates[k]] = {mobod.getMobilizedBodyIndex(),
                                                    static_cast<int>(k)};
            built[ji] = true;
            --remaining;
            progress = true;
        }
        if (progress) continue;
        for (size_t ji = 0; ji < spec_.joints.size(); ++ji)
            if (!built[ji])
                throw Error(where_text(spec_.joints[ji].where) + "joint '" + spec_.joints[ji].name +
                            "' is not connected to ground");
    }
}

// Each coordinate's Q and U index in the State, known once the topology is.
void Plant::map_coordinates(const CoordinateMobility &coord_mobility) {
    coordinate_q_.assign(spec_.coordinates.size(), -1);
    coordinate_u_.assign(spec_.coordinates.size(), -1);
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
void Plant::build_coordinate_motions(const CoordinateMobility &coord_mobility) {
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

void Plant::build_constraints(const CoordinateMobility &coord_mobility) {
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
        MuscleEntry entry{muscle::make_muscle(fs, {options_.thelen_deprecated}, &curves),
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
    stages_ = make_evaluation_stages(*this, default_state_);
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
    layout_ = StateLayout(spec_, coordinate_q_, coordinate_u_, nq);
    if (muscle_force_) {
        const int z0 = nq + nu + default_state_.getZStart(muscle_force_->subsystem()) +
                       muscle_force_->first_z();
        int k = 0;
        for (auto &m : muscles_) {
            m.first_state = num_states();
            for (int i = 0; i < m.model->num_states(); ++i)
                layout_.add_muscle_state(m.model->name(), m.model->state_suffix(i), z0 + k++);
        }
    }
}

void Plant::build_outputs() {
    outputs_ = OutputSelection(*this, options_.outputs);
}

int Plant::input_index(const std::string &name) const {
    for (int i = 0; i < num_inputs(); ++i)
        if (input_names_[i] == name || input_names_[i] + ".excitation" == name) return i;
    return -1;
}

bool Plant::has_direct_dynamics() const {
    return stages_->kind() != EvaluationStages::Kind::Simbody;
}

bool Plant::has_own_kinematics() const {
    return stages_->kind() == EvaluationStages::Kind::OwnTree;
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
