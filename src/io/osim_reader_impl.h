// The .osim reader's internals, shared by its files: osim_reader.cpp (documents, layouts and
// scalar properties), osim_frames.cpp (placements and socket frames), osim_bodies_joints.cpp,
// osim_functions.cpp, osim_forces.cpp (forces, markers, controllers, contact geometry, paths)
// and osim_constraints.cpp. Internal to the io module.
//
// Two layouts share most of the element readers:
//  - 4.0 (Version >= 40000): Ground, BodySet, JointSet whose joints name their frames through
//    sockets (offset frames in the joint's <frames>, or bodies by path), MarkerSet and path
//    points with socket_parent_frame, constraints with socket_* bodies or frames.
//  - 2.x/3.x (20302..30516): each Body holds its <Joint> (parent_body, location_in_parent,
//    orientation_in_parent, location, orientation) and the joint's CoordinateSet; path points
//    and markers name their <body>.
// Values absent from the file take OpenSim's class defaults. Visual-only elements are skipped;
// anything unknown that would change the dynamics is an error.
#pragma once
#include <tinyxml2.h>

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "io/io_text.h"
#include "model/model_spec.h"

namespace sinew::osim {

using Element = tinyxml2::XMLElement;
using iotext::lower;
using iotext::split_words;
using iotext::squeeze;

constexpr int kFirstOldVersion = 20302;
constexpr int kLastOldVersion = 30516;
constexpr int kFirstNewVersion = 40000;

// OpenSim's Coordinate default range.
constexpr double kDefaultRangeMin = -10.0;
constexpr double kDefaultRangeMax = 10.0;

// ---- socket paths and placements (osim_frames.cpp) ----

std::string last_path_component(const std::string &path);

// Joins a socket path to the path of the component that owns the socket and removes "." and
// ".." steps; absolute paths (leading '/') ignore the context.
std::string resolve_path(const std::string &context, const std::string &path);

bool is_identity(const Placement &p);
// outer * inner: the placement of a frame given in `outer`'s frame, expressed in outer's base.
Placement compose(const Placement &outer, const Placement &inner);
Vec3d transform_point(const Placement &p, const Vec3d &v);

// Whether `name` is an OpenSim function type the reader supports (osim_functions.cpp).
bool is_function_type(const std::string &name);

// A frame a socket can name: a body (placement identity) or an offset frame on another frame.
struct FrameEntry {
    int body = -1;              // >= 0 for bodies and ground
    std::string parent_socket;  // offset frames: their socket_parent text
    std::string owner_path;     // offset frames: the path their socket_parent is relative to
    Placement offset;           // offset frames: placement in the parent frame
    const Element *element = nullptr;
};

struct ResolvedFrame {
    int body = -1;
    Placement placement;  // of the frame in the body
};

class Reader {
  public:
    Reader(std::string file, bool strict) : file_(std::move(file)), strict_(strict) {}

    // The sets of a muscle sidecar (see read_osim_component_sets): `spec` already holds the
    // bodies, joints and coordinates; frames are bodies named by /bodyset/NAME, NAME, /ground.
    ModelSpec read_sets(const Element *holder, ModelSpec spec);
    // A whole .osim document.
    ModelSpec read(const std::string &xml);

  private:
    // ---- unknown elements (osim_known_names.h), errors, scalar properties (osim_reader.cpp) ----

    // Warns of every unknown child element under `e`; with strict, they are an error.
    void report_unknown_children(const Element *e);
    // An error's message followed by the unknown elements met before it, which may explain
    // it (a misspelt <mass> makes the mass missing).
    std::string with_unknown_elements(const std::string &what) const;
    static std::string attr_name(const Element *e);
    std::string where(const Element *e) const;
    // "file:line: Element 'name': what"
    [[noreturn]] void fail(const Element *e, const std::string &what) const;
    SourceLocation location(const Element *e) const { return {file_, e->GetLineNum()}; }
    static std::string text_of(const Element *e);
    // All numbers in `e`'s text; `owner` is the object named in messages.
    std::vector<double> numbers(const Element *owner, const Element *e) const;
    std::vector<double> numbers(const Element *owner, const Element *e, std::size_t count) const;
    double number(const Element *owner, const Element *e) const { return numbers(owner, e, 1)[0]; }
    Vec3d vec3(const Element *owner, const Element *e) const;
    double opt_number(const Element *owner, const char *tag, double fallback) const;
    Vec3d opt_vec3(const Element *owner, const char *tag, const Vec3d &fallback) const;
    bool opt_bool(const Element *owner, const char *tag, bool fallback) const;
    std::string opt_text(const Element *owner, const char *tag, const std::string &fallback) const;
    static const Element *objects_of(const Element *set);

    // ---- functions (osim_functions.cpp) ----

    // A function element (Constant, LinearFunction, ...). `unit_linear` is set when it is a
    // LinearFunction of slope +-1 (OpenSim then calls the coordinate purely rotational or
    // translational).
    FunctionPtr function(const Element *e, bool *unit_linear = nullptr) const;
    // The function element held by property `tag` of `owner`: <tag><Type/></tag> (older files)
    // or <Type name="tag"/> (4.0).
    const Element *function_child(const Element *owner, const char *tag) const;

    // ---- bodies, wrap objects, coordinates and joints (osim_bodies_joints.cpp) ----

    BodySpec body(const Element *e, bool old_layout);
    // Simbody needs moments >= 0 that obey the triangle inequality (with a slack of
    // max moment * eps^(7/8)). Negative moments are an error here. A triangle-inequality
    // violation is what OpenSim repairs with a warning (released models have one, e.g. the
    // toes of leg6dof9musc): it substitutes a sphere-like inertia with every moment equal to
    // |(Ixx, Iyy, Izz)| / sqrt(3) and no products; so does this reader, recording a warning.
    // A massless body gets zero inertia, as in OpenSim.
    void check_inertia(const Element *e, BodySpec &b);
    // Simbody refuses a product of inertia larger than half the moment about the third axis
    // (|2 Ixy| <= Izz, |2 Ixz| <= Iyy, |2 Iyz| <= Ixx): no rigid body has one.
    void check_inertia_products(const Element *e, const std::array<double, 6> &in,
                                double slack) const;
    void add_wrap_objects(const Element *holder, int body_index);
    WrapObjectSpec wrap_object(const Element *w, int body_index) const;
    static std::string fmt(double v);
    CoordinateSpec coordinate(const Element *e);
    // OpenSim refuses a clamped coordinate whose default value lies outside its range by more
    // than sqrt(eps) (Coordinate::extendFinalizeFromProperties).
    void check_clamped_default(const Element *e, const CoordinateSpec &c) const;
    // prescribed_function (of time) and the prescribed flag. As in OpenSim, the flag without a
    // function prescribes nothing (recorded as a warning), and a locked coordinate is not
    // prescribed (the lock takes precedence).
    void read_prescribed(const Element *e, CoordinateSpec &c);
    static bool joint_type(const std::string &name, JointType &out);
    // Motion of each coordinate of a non-custom joint, in order.
    static std::vector<MotionType> fixed_motions(JointType t);
    // Adds the joint's coordinates (declared as `coords`) and its spatial transform. The joint's
    // type, bodies and frames are already set.
    void finish_joint(const Element *e, JointSpec &j, const std::vector<const Element *> &coords);
    // Reads a CustomJoint's SpatialTransform. Coordinates end up in the order they first appear
    // in the transform axes (as OpenSim 4 reorders them), followed by any unused ones; motion
    // types follow OpenSim's rule (a LinearFunction of slope +-1 on a rotation axis makes the
    // coordinate rotational, on a translation axis translational; otherwise coupled).
    void custom_transform(const Element *e, JointSpec &j, std::vector<CoordinateSpec> &declared,
                          std::vector<CoordinateSpec> &ordered);

    // ---- frames (osim_frames.cpp) ----

    void register_offset_frame(const Element *f, const std::string &owner_path);
    void register_frames_in(const Element *holder, const char *list, const std::string &path);
    // Resolves `socket` (as written in element `user`, relative to `context`) to a body and
    // the placement of the named frame in that body.
    ResolvedFrame resolve_frame(const Element *user, const char *socket_tag,
                                const std::string &socket, const std::string &context,
                                int depth = 0) const;
    ResolvedFrame socket_frame(const Element *user, const char *tag, const std::string &context,
                               bool required = true) const;

    // ---- the 4.0 and the 2.x / 3.x layouts (osim_bodies_joints.cpp) ----

    void read_new(const Element *model);
    void read_old(const Element *model);

    // ---- sets common to both layouts (osim_forces.cpp, osim_constraints.cpp) ----

    int coordinate_by_reference(const Element *user, const char *tag, const std::string &ref) const;
    // The body (and placement) an element is attached to: 4.0 socket_parent_frame or a
    // legacy <body>/<tag>.
    ResolvedFrame attachment(const Element *e, bool new_layout, const char *new_tag,
                             const char *old_tag, const std::string &context) const;
    void read_common_sets(const Element *model, bool new_layout);
    // Controllers as OpenSim 4 reads them: actuators named by actuator_list (before 4.6, "ALL"
    // for every actuator) or socket_actuators (paths); a PrescribedController's i-th function
    // drives its i-th actuator. The plant builds PrescribedControllers and refuses (or, with
    // controllers=off, drops) the rest.
    void read_controllers(const Element *objs);
    void read_markers(const Element *model, bool new_layout);
    void read_constraints(const Element *model, bool new_layout);
    void read_forces(const Element *model, bool new_layout);
    // The bodies and frames of the force elements the plant builds (see ForceAttachmentSpec).
    void read_force_attachments(const Element *f, bool new_layout, const std::string &path,
                                ForceSpec &fs) const;
    // HuntCrossleyForce::ContactParametersSet, ElasticFoundationForce::ContactParametersSet.
    static bool is_contact_parameters_set(const Element *e);
    // A force property that holds a function: 4.0 <SimmSpline name="tendon_force_length_curve">,
    // or 3.x <tendon_force_length_curve><SimmSpline>; stored under the property's name.
    bool read_function_property(const Element *c, ForceSpec &fs) const;
    void read_contact_parameters(const Element *holder, ForceSpec &fs) const;
    void read_contact_parameter_objects(const Element *set, ForceSpec &fs) const;
    void read_contact_geometry(const Element *objs, bool new_layout);
    static void flatten(const Element *e, const std::string &prefix,
                        std::map<std::string, std::string> &out);
    GeometryPathSpec geometry_path(const Element *gp, bool new_layout, const std::string &owner);
    PathPointSpec path_point(const Element *p, bool new_layout, const std::string &context);

    std::string file_;
    bool strict_ = false;
    std::vector<std::string> unknown_elements_;
    ModelSpec spec_;
    std::map<std::string, FrameEntry> frames_;
};

}  // namespace sinew::osim
