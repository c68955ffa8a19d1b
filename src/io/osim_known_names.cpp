#include "io/osim_known_names.h"

#include <tinyxml2.h>

#include <map>
#include <set>

#include "io/io_text.h"

namespace sinew::osimnames {

namespace {

using Element = tinyxml2::XMLElement;
using Names = std::vector<const char *>;

struct KnownChildren {
    std::set<std::string> read;     // read by Sinew (entered by the check)
    std::set<std::string> ignored;  // OpenSim's, deliberately not read (not entered)
};

Names operator+(Names a, const Names &b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

// ---- groups of names shared by several types (OpenSim's base classes) -------------------

// Visual-only properties: they change nothing Sinew computes.
const Names kVisual = {"attached_geometry",
                       "FrameGeometry",
                       "Appearance",
                       "VisibleObject",
                       "geometry",
                       "display_preference",
                       "color",
                       "opacity",
                       "show_axes",
                       "GeometrySet",
                       "DisplayGeometry",
                       "mesh_file",
                       "geometry_file",
                       "texture_file",
                       "SurfaceProperties",
                       "visible",
                       "input_transform",
                       "default_color",
                       "scale_factors"};
// Every 4.x component may hold subcomponents; Sinew reads only those of bodies (frames).
const Names kComponent = {"components"};
const Names kSet = {"objects"};
const Names kSetIgnored = {"groups"};
const Names kFunctionTypes = {"Constant",
                              "LinearFunction",
                              "SimmSpline",
                              "NaturalCubicSpline",
                              "PiecewiseLinearFunction",
                              "PiecewiseConstantFunction",
                              "PolynomialFunction",
                              "Polynomial",
                              "MultiplierFunction",
                              "Sine",
                              "StepFunction"};

const Names kJoint = {
    "socket_parent_frame", "socket_child_frame", "coordinates",           "frames",   "reverse",
    "parent_body",         "location_in_parent", "orientation_in_parent", "location", "orientation",
    "CoordinateSet"};
const Names kWrapObject = {"xyz_body_rotation", "translation", "active", "quadrant",
                           "socket_frame"};
const Names kPathPoint = {"location", "socket_parent_frame", "body"};
const Names kConstraint = {"isEnforced", "isDisabled", "frames"};
const Names kContactGeometry = {"location", "orientation", "socket_frame", "body_name"};
const Names kForce = {"appliesForce", "isDisabled", "frames"};
const Names kActuator = kForce + Names{"min_control", "max_control", "optimal_force"};
const Names kMuscle = kActuator + Names{"GeometryPath",
                                        "max_isometric_force",
                                        "optimal_fiber_length",
                                        "tendon_slack_length",
                                        "pennation_angle_at_optimal",
                                        "max_contraction_velocity",
                                        "ignore_tendon_compliance",
                                        "ignore_activation_dynamics",
                                        "default_activation",
                                        "default_fiber_length",
                                        "activation_time_constant",
                                        "deactivation_time_constant"};
// The 2.x Thelen properties: read by Thelen2003Muscle_Deprecated (and by Thelen2003Muscle
// under thelen=deprecated); the modern model uses max_contraction_velocity instead of Vmax.
const Names kThelenDeprecated = {
    "Vmax",          "Vmax0", "damping", "FmaxTendonStrain", "FmaxMuscleStrain", "KshapeActive",
    "KshapePassive", "Af",    "Flen"};

// ---- the table ----------------------------------------------------------------------------

void add(std::map<std::string, KnownChildren> &t, const char *type, const Names &read,
         const Names &ignored = {}) {
    KnownChildren &k = t[type];
    k.read.insert(read.begin(), read.end());
    k.ignored.insert(ignored.begin(), ignored.end());
    k.ignored.insert(kVisual.begin(), kVisual.end());
}

void add_model_and_bodies(std::map<std::string, KnownChildren> &t) {
    add(t, "Model",
        {"gravity", "Ground", "BodySet", "JointSet", "ConstraintSet", "ForceSet", "MarkerSet",
         "ContactGeometrySet", "ControllerSet", "ComponentSet"},
        // Documentation and tool defaults; units are taken as OpenSim's m, kg, s, N.
        {"credits", "publications", "length_units", "force_units", "assembly_accuracy", "defaults",
         "ProbeSet", "ModelVisualPreferences", "components"});
    for (const char *set :
         {"BodySet", "JointSet", "ConstraintSet", "ForceSet", "MarkerSet", "ContactGeometrySet",
          "ControllerSet", "ComponentSet", "WrapObjectSet", "PathPointSet", "PathWrapSet",
          "CoordinateSet", "HuntCrossleyForce::ContactParametersSet"})
        add(t, set, kSet, kSetIgnored);
    add(t, "Ground", Names{"WrapObjectSet"} + kComponent);
    add(t, "Body",
        Names{"mass", "mass_center", "inertia", "inertia_xx", "inertia_yy", "inertia_zz",
              "inertia_xy", "inertia_xz", "inertia_yz", "Joint", "WrapObjectSet"} +
            kComponent);
    add(t, "PhysicalOffsetFrame", {"socket_parent", "translation", "orientation"}, kComponent);
}

void add_joints_and_coordinates(std::map<std::string, KnownChildren> &t) {
    for (const char *type : {"PinJoint", "WeldJoint", "SliderJoint", "BallJoint", "FreeJoint",
                             "PlanarJoint", "UniversalJoint", "GimbalJoint"})
        add(t, type, kJoint, kComponent);
    add(t, "CustomJoint", kJoint + Names{"SpatialTransform"}, kComponent);
    add(t, "SpatialTransform", {"TransformAxis"});
    add(t, "TransformAxis", Names{"axis", "coordinates", "function"} + kFunctionTypes);
    add(t, "Coordinate",
        Names{"default_value", "default_speed_value", "range", "clamped", "locked", "prescribed",
              "motion_type", "prescribed_function"} +
            kFunctionTypes,
        // 2.x/3.x bookkeeping and solver hints that do not change the dynamics.
        Names{"is_free_to_satisfy_constraints", "initial_value", "tolerance", "stiffness", "keys",
              "restraint_function", "min_restraint_function", "max_restraint_function",
              "restraint_active"} +
            kComponent);
}

void add_functions(std::map<std::string, KnownChildren> &t) {
    add(t, "Constant", {"value"});
    add(t, "LinearFunction", {"coefficients"});
    for (const char *type : {"SimmSpline", "NaturalCubicSpline", "PiecewiseLinearFunction",
                             "PiecewiseConstantFunction"})
        add(t, type, {"x", "y"});
    add(t, "Sine", {"amplitude", "omega", "phase", "offset"});
    add(t, "StepFunction",
        {"transition_start_time", "transition_end_time", "start_value", "end_value"});
    add(t, "PolynomialFunction", {"coefficients"});
    add(t, "MultiplierFunction", Names{"function", "scale"} + kFunctionTypes);
}

void add_paths_and_wraps(std::map<std::string, KnownChildren> &t) {
    add(t, "WrapCylinder", kWrapObject + Names{"radius", "length"}, kComponent);
    add(t, "WrapSphere", kWrapObject + Names{"radius"}, kComponent);
    add(t, "WrapEllipsoid", kWrapObject + Names{"dimensions"}, kComponent);
    add(t, "WrapTorus", kWrapObject + Names{"inner_radius", "outer_radius"}, kComponent);
    add(t, "GeometryPath", {"PathPointSet", "PathWrapSet"}, kComponent);
    add(t, "PathPoint", kPathPoint, kComponent);
    add(t, "ConditionalPathPoint", kPathPoint + Names{"range", "coordinate", "socket_coordinate"},
        kComponent);
    add(t, "MovingPathPoint",
        kPathPoint + kFunctionTypes +
            Names{"x_location", "y_location", "z_location", "x_coordinate", "y_coordinate",
                  "z_coordinate", "socket_x_coordinate", "socket_y_coordinate",
                  "socket_z_coordinate"},
        kComponent);
    add(t, "PathWrap", {"wrap_object", "method", "range"}, kComponent);
    // A marker's <fixed> only matters to the marker placer.
    add(t, "Marker", {"location", "socket_parent_frame", "body"}, Names{"fixed"} + kComponent);
}

void add_constraints_and_contact(std::map<std::string, KnownChildren> &t) {
    add(t, "PointOnLineConstraint",
        kConstraint + Names{"line_body", "socket_line_body", "line_direction_vec", "point_on_line",
                            "follower_body", "socket_follower_body", "point_on_follower"},
        kComponent);
    const Names two_bodies = {"body_1",        "body_2",          "socket_body_1",
                              "socket_body_2", "location_body_1", "location_body_2"};
    add(t, "PointConstraint", kConstraint + two_bodies, kComponent);
    add(t, "ConstantDistanceConstraint", kConstraint + two_bodies + Names{"constant_distance"},
        kComponent);
    add(t, "WeldConstraint",
        kConstraint + two_bodies +
            Names{"orientation_body_1", "orientation_body_2", "socket_frame1", "socket_frame2"},
        kComponent);
    add(t, "CoordinateCouplerConstraint",
        kConstraint + kFunctionTypes +
            Names{"coupled_coordinates_function", "independent_coordinate_names",
                  "dependent_coordinate_name", "scale_factor"},
        kComponent);
    add(t, "ContactHalfSpace", kContactGeometry, kComponent);
    add(t, "ContactSphere", kContactGeometry + Names{"radius"}, kComponent);
    add(t, "ContactMesh", kContactGeometry + Names{"filename"}, kComponent);
    add(t, "ContactEllipsoid", kContactGeometry + Names{"radii"}, kComponent);
}

void add_muscles(std::map<std::string, KnownChildren> &t) {
    const Names thelen = {"FmaxTendonStrain",
                          "FmaxMuscleStrain",
                          "KshapeActive",
                          "KshapePassive",
                          "Af",
                          "Flen",
                          "fv_linear_extrap_threshold",
                          "maximum_pennation_angle",
                          "minimum_activation"};
    add(t, "Thelen2003Muscle", kMuscle + thelen + kThelenDeprecated, kComponent);
    add(t, "Thelen2003Muscle_Deprecated", kMuscle + kThelenDeprecated, kComponent);
    add(t, "Millard2012EquilibriumMuscle",
        kMuscle + Names{"minimum_activation", "maximum_pennation_angle", "fiber_damping",
                        "ActiveForceLengthCurve", "ForceVelocityCurve", "FiberForceLengthCurve",
                        "TendonForceLengthCurve"},
        kComponent);
    add(t, "ActiveForceLengthCurve",
        {"min_norm_active_fiber_length", "transition_norm_fiber_length",
         "max_norm_active_fiber_length", "shallow_ascending_slope", "minimum_value"});
    add(t, "ForceVelocityCurve",
        {"concentric_slope_at_vmax", "concentric_slope_near_vmax", "isometric_slope",
         "eccentric_slope_at_vmax", "eccentric_slope_near_vmax",
         "max_eccentric_velocity_force_multiplier", "concentric_curviness", "eccentric_curviness"});
    add(t, "FiberForceLengthCurve",
        {"strain_at_zero_force", "strain_at_one_norm_force", "stiffness_at_low_force",
         "stiffness_at_one_norm_force", "curviness"});
    add(t, "TendonForceLengthCurve",
        {"strain_at_one_norm_force", "stiffness_at_one_norm_force", "norm_force_at_toe_end",
         "curviness"});
    add(t, "DeGrooteFregly2016Muscle",
        kMuscle + Names{"activation_dynamics_smoothing", "default_normalized_tendon_force",
                        "active_force_width_scale", "fiber_damping",
                        "passive_fiber_strain_at_one_norm_force", "tendon_strain_at_one_norm_force",
                        "ignore_passive_fiber_force", "tendon_compliance_dynamics_mode"},
        kComponent);
}

void add_other_forces(std::map<std::string, KnownChildren> &t) {
    add(t, "CoordinateActuator", kActuator + Names{"coordinate", "socket_coordinate"}, kComponent);
    add(t, "PointActuator",
        kActuator + Names{"body", "socket_body", "point", "point_is_global", "direction",
                          "force_is_global"},
        kComponent);
    add(t, "TorqueActuator",
        kActuator +
            Names{"bodyA", "bodyB", "socket_bodyA", "socket_bodyB", "axis", "torque_is_global"},
        kComponent);
    add(t, "SpringGeneralizedForce",
        kForce + Names{"coordinate", "stiffness", "rest_length", "viscosity"}, kComponent);
    add(t, "CoordinateLimitForce",
        kForce + Names{"coordinate", "upper_stiffness", "upper_limit", "lower_stiffness",
                       "lower_limit", "damping", "transition"},
        Names{"compute_dissipation_energy"} + kComponent);
    add(t, "ExpressionBasedCoordinateForce", kForce + Names{"coordinate", "expression"},
        kComponent);
    add(t, "PointToPointSpring",
        kForce + Names{"body1", "body2", "socket_body1", "socket_body2", "point1", "point2",
                       "stiffness", "rest_length"},
        kComponent);
    add(t, "BushingForce",
        kForce + Names{"socket_frame1", "socket_frame2", "body_1", "body_2", "location_body_1",
                       "orientation_body_1", "location_body_2", "orientation_body_2",
                       "rotational_stiffness", "translational_stiffness", "rotational_damping",
                       "translational_damping"},
        kComponent);
    add(t, "HuntCrossleyForce",
        kForce + Names{"contact_parameters", "HuntCrossleyForce::ContactParametersSet",
                       "transition_velocity"},
        kComponent);
    add(t, "HuntCrossleyForce::ContactParameters",
        {"geometry", "stiffness", "dissipation", "static_friction", "dynamic_friction",
         "viscous_friction"});
}

const std::map<std::string, KnownChildren> &table() {
    static const std::map<std::string, KnownChildren> t = [] {
        std::map<std::string, KnownChildren> m;
        add_model_and_bodies(m);
        add_joints_and_coordinates(m);
        add_functions(m);
        add_paths_and_wraps(m);
        add_constraints_and_contact(m);
        add_muscles(m);
        add_other_forces(m);
        return m;
    }();
    return t;
}

std::string describe(const Element *e) {
    std::string s = e->Name();
    if (const char *name = e->Attribute("name")) s += " '" + std::string(name) + "'";
    return s;
}

std::string unknown_child_message(const Element *parent, const Element *child,
                                  const KnownChildren &known, const std::string &file) {
    std::vector<std::string> names(known.read.begin(), known.read.end());
    names.insert(names.end(), known.ignored.begin(), known.ignored.end());
    return file + ":" + std::to_string(child->GetLineNum()) + ": " + describe(parent) +
           ": unknown element <" + child->Name() + ">" + iotext::did_you_mean(child->Name(), names);
}

}  // namespace

std::size_t find_unknown_children(const Element *e, const std::string &file,
                                  std::vector<std::string> &messages) {
    const std::size_t before = messages.size();
    const auto it = table().find(e->Name());
    const KnownChildren *known = it == table().end() ? nullptr : &it->second;
    for (const Element *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (known && known->ignored.count(c->Name())) continue;
        if (known && !known->read.count(c->Name())) {
            messages.push_back(unknown_child_message(e, c, *known, file));
            continue;
        }
        find_unknown_children(c, file, messages);
    }
    return messages.size() - before;
}

bool is_visual_element(const std::string &name) {
    for (const char *v : kVisual)
        if (name == v) return true;
    return false;
}

bool has_known_children(const std::string &type) {
    return table().count(type) > 0;
}

std::vector<std::string> read_children(const std::string &type) {
    const auto it = table().find(type);
    if (it == table().end()) return {};
    return {it->second.read.begin(), it->second.read.end()};
}

}  // namespace sinew::osimnames
