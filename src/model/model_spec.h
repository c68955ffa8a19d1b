// ModelSpec: a musculoskeletal model as plain data, independent of the file format it came
// from (.osim 4.0, .osim 2.x/3.x, URDF + sidecar) and of Simbody. The readers fill it; the
// plant builds from it. Lengths in m, masses in kg, angles in rad, forces in N.
#pragma once
#include <array>
#include <map>
#include <string>
#include <vector>

#include "model/function.h"

namespace sinew {

using Vec3d = std::array<double, 3>;

// Where an element came from, for error messages.
struct SourceLocation {
    std::string file;
    int line = 0;
};
// "file:line: " (or "file: ", or "" when the element has no file), to prefix a message.
std::string where_text(const SourceLocation &w);

// A rigid placement: translation, then body-fixed X-Y-Z rotation angles (OpenSim's
// convention for `orientation`, `orientation_in_parent` and `xyz_body_rotation`).
struct Placement {
    Vec3d translation{0, 0, 0};
    Vec3d xyz_body_rotation{0, 0, 0};
};

struct BodySpec {
    std::string name;  // "ground" for body index 0
    double mass = 0;
    Vec3d mass_center{0, 0, 0};
    // Ixx Iyy Izz Ixy Ixz Iyz about the mass centre, in body axes.
    std::array<double, 6> inertia{0, 0, 0, 0, 0, 0};
    SourceLocation where;
};

enum class JointType { Custom, Pin, Weld, Slider, Ball, Free, Planar, Universal, Gimbal };
const char *joint_type_name(JointType type);

enum class MotionType { Rotational, Translational, Coupled };

struct CoordinateSpec {
    std::string name;
    MotionType motion = MotionType::Rotational;
    double default_value = 0;
    double default_speed = 0;
    double range_min = -10, range_max = 10;  // OpenSim's Coordinate default range
    // OpenSim's rules (docs/models.md): clamped refuses a default value outside the range and
    // does not act during a simulation; locked holds the coordinate at default_value with speed
    // 0; prescribed (with a prescribed_function of time, and not locked) makes q = f(t).
    bool clamped = false;
    bool locked = false;
    bool prescribed = false;
    FunctionPtr prescribed_function;
    // URDF <dynamics>: viscous damping (N m s/rad or N s/m) and Coulomb friction (N m or N) of
    // this coordinate's joint. Recorded by the URDF reader; the plant does not apply them yet.
    double damping = 0, friction = 0;
    int joint = -1;  // index into ModelSpec::joints
    SourceLocation where;
};

// One of a CustomJoint's six transform axes: rotation1..3, translation1..3.
struct TransformAxisSpec {
    Vec3d axis{0, 0, 1};
    std::vector<int> coordinates;  // indices into ModelSpec::coordinates (0 or 1 supported)
    FunctionPtr function;          // of the coordinate; nullptr means constant 0
};

struct JointSpec {
    std::string name;
    JointType type = JointType::Weld;
    int parent_body = -1;  // index into ModelSpec::bodies
    int child_body = -1;
    // Joint frames: F fixed on the parent, M fixed on the child, as placements in each body.
    Placement parent_frame;
    Placement child_frame;
    std::vector<int> coordinates;  // indices into ModelSpec::coordinates, in the joint's order
    std::array<TransformAxisSpec, 6> spatial_transform;  // CustomJoint only
    SourceLocation where;
};

// A point on the muscle path.
enum class PathPointType { Fixed, Conditional, Moving };
struct PathPointSpec {
    std::string name;
    PathPointType type = PathPointType::Fixed;
    int body = -1;
    Vec3d location{0, 0, 0};
    // Conditional: active when range_min <= q <= range_max of `coordinate`.
    int coordinate = -1;
    double range_min = 0, range_max = 0;
    // Moving: location[i] = functions[i](q of moving_coordinates[i]) when present.
    std::array<int, 3> moving_coordinates{-1, -1, -1};
    std::array<FunctionPtr, 3> moving_functions;
    SourceLocation where;
};

enum class WrapType { Cylinder, Ellipsoid, Sphere, Torus };
struct WrapObjectSpec {
    std::string name;
    WrapType type = WrapType::Cylinder;
    int body = -1;
    Placement placement;           // xyz_body_rotation and translation in the body
    std::string quadrant = "all";  // all, x, -x, y, -y, z, -z
    bool active = true;
    // OpenSim's defaults when absent: WrapCylinder radius 1, length 1; WrapSphere radius 0.05;
    // WrapEllipsoid dimensions 0.05 each; WrapTorus inner 0.01, outer 0.05 (the reader sets
    // the radius default per type). Quadrant absent or "Unassigned" means "all"; "+x" is "x".
    double radius = 0.05;                             // cylinder, sphere
    double length = 1.0;                              // cylinder
    Vec3d dimensions{0.05, 0.05, 0.05};               // ellipsoid semi-axes
    double inner_radius = 0.01, outer_radius = 0.05;  // torus
    SourceLocation where;
};

enum class WrapMethod { Hybrid, Midpoint, Axial };
struct PathWrapSpec {
    int wrap_object = -1;  // index into ModelSpec::wrap_objects
    WrapMethod method = WrapMethod::Hybrid;
    int range_begin = -1, range_end = -1;  // 1-based path point indices; -1 means all
};

struct GeometryPathSpec {
    std::vector<PathPointSpec> points;
    std::vector<PathWrapSpec> wraps;
};

// Any force element: muscles, actuators, springs, contacts. `properties` holds the element's
// scalar children by name as text (nested objects flattened with '.', e.g.
// "ActiveForceLengthCurve.min_norm_active_fiber_length"); each force model reads what it knows
// and applies OpenSim's class defaults for the rest.
// A body or frame a force element is attached to, resolved by the reader. `socket` is the
// property that named it, without a "socket_" prefix and in the 4.0 spelling: "body1",
// "body2" (PointToPointSpring), "bodyA", "bodyB" (TorqueActuator), "body" (PointActuator),
// "frame1", "frame2" (BushingForce; 3.x body_1 + location_body_1 + orientation_body_1).
struct ForceAttachmentSpec {
    std::string socket;
    int body = -1;
    Placement placement;  // of the frame in the body
};

// One HuntCrossleyForce::ContactParameters: the material of the named contact geometry.
struct ContactParametersSpec {
    std::vector<std::string> geometry;  // names in ModelSpec::contact_geometry
    double stiffness = 0, dissipation = 0;
    double static_friction = 0, dynamic_friction = 0, viscous_friction = 0;
};

struct ForceSpec {
    std::string type;  // OpenSim class name, e.g. "Thelen2003Muscle"
    std::string name;
    bool applies_force = true;
    bool is_muscle = false;
    bool has_path = false;
    GeometryPathSpec path;
    std::map<std::string, std::string> properties;
    // Function-valued properties by property name (Schutte1993Muscle_Deprecated's curves).
    std::map<std::string, FunctionPtr> functions;
    std::vector<ForceAttachmentSpec> attachments;
    std::vector<ContactParametersSpec> contact_parameters;  // HuntCrossleyForce
    SourceLocation where;
};

// Contact geometry (ContactGeometrySet). Spheres, half spaces and meshes are built; other
// shapes are kept by type name so a force that uses one can say so.
enum class ContactGeometryType { Sphere, HalfSpace, Mesh, Other };
struct ContactGeometrySpec {
    std::string name;
    std::string type_name;  // OpenSim class, e.g. "ContactSphere"
    ContactGeometryType type = ContactGeometryType::Other;
    int body = -1;
    Placement placement;    // location and orientation in the body (frame offsets composed)
    double radius = 0;      // sphere
    std::string mesh_file;  // mesh: the file (.obj, .vtp, .stl), resolved against the model's
    SourceLocation where;
};

enum class ConstraintType { PointOnLine, Point, Weld, CoordinateCoupler, ConstantDistance };
struct ConstraintSpec {
    std::string name;
    ConstraintType type = ConstraintType::Weld;
    bool enabled = true;
    int body1 = -1, body2 = -1;  // PointOnLine: body1 holds the line, body2 the follower point
    Vec3d point1{0, 0, 0}, point2{0, 0, 0};
    Vec3d line_direction{1, 0, 0};
    Placement frame1, frame2;  // Weld
    double distance = 0;       // ConstantDistance
    int dependent_coordinate = -1;
    std::vector<int> independent_coordinates;
    FunctionPtr coupler_function;
    SourceLocation where;
};

// A controller of the model file (ControllerSet). PrescribedController: actuator k's control
// is functions[k] of time; other types are kept by name so the plant can refuse or drop them.
struct ControllerSpec {
    std::string type;  // OpenSim class, e.g. "PrescribedController"
    std::string name;
    bool enabled = true;
    std::vector<std::string> actuators;  // ForceSet names
    std::vector<FunctionPtr> functions;  // PrescribedController: one per actuator
    SourceLocation where;
};

struct MarkerSpec {
    std::string name;
    int body = -1;
    Vec3d location{0, 0, 0};
};

struct ModelSpec {
    std::string name;
    std::string source_file;
    int file_version = 0;  // OpenSimDocument Version
    Vec3d gravity{0, -9.80665, 0};
    std::vector<BodySpec> bodies;  // bodies[0] is ground
    std::vector<JointSpec> joints;
    std::vector<CoordinateSpec> coordinates;
    std::vector<WrapObjectSpec> wrap_objects;
    std::vector<ForceSpec> forces;
    std::vector<ConstraintSpec> constraints;
    std::vector<MarkerSpec> markers;
    std::vector<ContactGeometrySpec> contact_geometry;
    std::vector<ControllerSpec> controllers;
    // Things the reader repaired as OpenSim does (e.g. an invalid inertia), one line each with
    // file:line; the loader may print them.
    std::vector<std::string> warnings;

    int find_body(const std::string &name) const;        // -1 if absent
    int find_coordinate(const std::string &name) const;  // -1 if absent
    int find_force(const std::string &name) const;       // -1 if absent
};

// An external load on a body, driven by block inputs (or, in the forward tool, by an OpenSim
// ExternalLoads file): a force, optionally with a moving point of application and a torque.
struct ExternalLoadSpec {
    std::string name;              // input names are "<name>.force_x", ".point_x", ".torque_x", ...
    std::string body;              // body the load acts on
    bool force_in_ground = true;   // else in the body frame
    bool point_in_ground = false;  // else in the body frame
    bool point_is_input = false;   // the point comes from inputs (else the fixed `point`)
    Vec3d point{0, 0, 0};
    bool has_torque = false;
    bool torque_in_ground = true;
    int num_inputs() const { return 3 + (point_is_input ? 3 : 0) + (has_torque ? 3 : 0); }
};

}  // namespace sinew
