// The .osim reader: bodies, wrap objects, coordinates and joints, in both layouts. See
// osim_reader_impl.h.
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "io/osim_known_names.h"
#include "io/osim_reader_impl.h"

namespace sinew::osim {

BodySpec Reader::body(const Element *e, bool old_layout) {
    BodySpec b;
    b.name = attr_name(e);
    b.where = location(e);
    const Element *m = e->FirstChildElement("mass");
    if (!m) fail(e, "mass is missing");
    b.mass = number(e, m);
    if (b.mass < 0) fail(e, "mass must be >= 0, got " + text_of(m));
    b.mass_center = opt_vec3(e, "mass_center", {0, 0, 0});
    if (const Element *in = e->FirstChildElement("inertia")) {
        const auto v = numbers(e, in, 6);
        for (int i = 0; i < 6; ++i) b.inertia[i] = v[i];
    } else if (old_layout) {
        const char *tags[6] = {"inertia_xx", "inertia_yy", "inertia_zz",
                               "inertia_xy", "inertia_xz", "inertia_yz"};
        for (int i = 0; i < 6; ++i) b.inertia[i] = opt_number(e, tags[i], 0.0);
    }
    check_inertia(e, b);
    return b;
}

void Reader::check_inertia(const Element *e, BodySpec &b) {
    std::array<double, 6> &in = b.inertia;
    const double xx = in[0], yy = in[1], zz = in[2];
    const double slack = std::max(std::max(xx, yy), zz) * std::pow(2.220446049250313e-16, 0.875);
    std::ostringstream values;
    values.precision(17);
    values << "(" << xx << ", " << yy << ", " << zz << ")";
    if (xx < -slack || yy < -slack || zz < -slack)
        fail(e, "inertia moments must be >= 0, got " + values.str());
    if (std::fabs(b.mass) <= std::pow(2.220446049250313e-16, 0.875)) {
        in = {0, 0, 0, 0, 0, 0};
        return;
    }
    if (xx + yy + slack < zz || yy + zz + slack < xx || xx + zz + slack < yy) {
        const double moment = std::sqrt(xx * xx + yy * yy + zz * zz) / std::sqrt(3.0);
        spec_.warnings.push_back(where(e) + ": Body '" + b.name + "': inertia moments " +
                                 values.str() + " violate the triangle inequality; replaced by " +
                                 fmt(moment) + " about each axis, as OpenSim does");
        in = {moment, moment, moment, 0, 0, 0};
        return;
    }
    check_inertia_products(e, in, slack);
}

void Reader::check_inertia_products(const Element *e, const std::array<double, 6> &in,
                                    double slack) const {
    const double xx = in[0], yy = in[1], zz = in[2], xy = in[3], xz = in[4], yz = in[5];
    if (zz + slack >= std::fabs(2 * xy) && yy + slack >= std::fabs(2 * xz) &&
        xx + slack >= std::fabs(2 * yz))
        return;
    std::ostringstream values;
    values.precision(10);
    values << "(" << xx << ", " << yy << ", " << zz << ", " << xy << ", " << xz << ", " << yz
           << ")";
    fail(e, "inertia (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) = " + values.str() +
                " is not physical: each product must be at most half the moment about the "
                "third axis (|2 Ixy| <= Izz, |2 Ixz| <= Iyy, |2 Iyz| <= Ixx)");
}

void Reader::add_wrap_objects(const Element *holder, int body_index) {
    const Element *objs = objects_of(holder->FirstChildElement("WrapObjectSet"));
    if (!objs) return;
    for (const Element *w = objs->FirstChildElement(); w; w = w->NextSiblingElement())
        spec_.wrap_objects.push_back(wrap_object(w, body_index));
}

WrapObjectSpec Reader::wrap_object(const Element *w, int body_index) const {
    WrapObjectSpec s;
    s.name = attr_name(w);
    s.body = body_index;
    s.where = location(w);
    const std::string type = w->Name();
    if (type == "WrapCylinder") {
        s.type = WrapType::Cylinder;
        s.radius = opt_number(w, "radius", 1.0);
        s.length = opt_number(w, "length", 1.0);
        if (!(s.radius > 0)) fail(w, "radius must be > 0, got " + fmt(s.radius));
        if (!(s.length > 0)) fail(w, "length must be > 0, got " + fmt(s.length));
    } else if (type == "WrapSphere") {
        s.type = WrapType::Sphere;
        s.radius = opt_number(w, "radius", 0.05);
        if (!(s.radius > 0)) fail(w, "radius must be > 0, got " + fmt(s.radius));
    } else if (type == "WrapEllipsoid") {
        s.type = WrapType::Ellipsoid;
        s.dimensions = opt_vec3(w, "dimensions", {0.05, 0.05, 0.05});
        for (double d : s.dimensions)
            if (!(d > 0)) fail(w, "dimensions must be > 0, got " + fmt(d));
    } else if (type == "WrapTorus") {
        s.type = WrapType::Torus;
        s.inner_radius = opt_number(w, "inner_radius", 0.01);
        s.outer_radius = opt_number(w, "outer_radius", 0.05);
        if (!(s.inner_radius > 0)) fail(w, "inner_radius must be > 0, got " + fmt(s.inner_radius));
        if (!(s.outer_radius > s.inner_radius))
            fail(w, "outer_radius must be > inner_radius, got " + fmt(s.outer_radius));
    } else {
        fail(w, "unsupported wrap object type '" + type + "'");
    }
    s.active = opt_bool(w, "active", true);
    s.placement.xyz_body_rotation = opt_vec3(w, "xyz_body_rotation", {0, 0, 0});
    s.placement.translation = opt_vec3(w, "translation", {0, 0, 0});
    std::string q = lower(opt_text(w, "quadrant", "all"));
    if (!q.empty() && q[0] == '+') q = q.substr(1);
    if (q.empty() || q == "unassigned") q = "all";
    static const std::set<std::string> quadrants = {"all", "x", "-x", "y", "-y", "z", "-z"};
    if (!quadrants.count(q))
        fail(w, "quadrant must be all, x, -x, y, -y, z or -z, got '" + opt_text(w, "quadrant", "") +
                    "'");
    s.quadrant = q;
    return s;
}

void Reader::read_new(const Element *model) {
    BodySpec ground;
    ground.name = "ground";
    std::string ground_path = "/ground";
    if (const Element *g = model->FirstChildElement("Ground")) {
        if (!attr_name(g).empty()) ground.name = attr_name(g);
        ground_path = "/" + ground.name;
        ground.where = location(g);
    }
    spec_.bodies.push_back(ground);
    FrameEntry gf;
    gf.body = 0;
    frames_[ground_path] = gf;

    std::vector<const Element *> body_elements;
    if (const Element *objs = objects_of(model->FirstChildElement("BodySet"))) {
        for (const Element *b = objs->FirstChildElement(); b; b = b->NextSiblingElement()) {
            if (std::string(b->Name()) != "Body") fail(b, "unsupported element in BodySet");
            BodySpec bs = body(b, false);
            if (spec_.find_body(bs.name) >= 0) fail(b, "body name is used twice");
            FrameEntry bf;
            bf.body = static_cast<int>(spec_.bodies.size());
            frames_["/bodyset/" + bs.name] = bf;
            spec_.bodies.push_back(bs);
            body_elements.push_back(b);
        }
    }
    // Wrap objects on ground and bodies; offset frames inside bodies.
    if (const Element *g = model->FirstChildElement("Ground")) add_wrap_objects(g, 0);
    for (std::size_t i = 0; i < body_elements.size(); ++i) {
        const Element *b = body_elements[i];
        add_wrap_objects(b, static_cast<int>(i) + 1);
        const std::string path = "/bodyset/" + attr_name(b);
        if (const Element *comps = b->FirstChildElement("components")) {
            for (const Element *c = comps->FirstChildElement(); c; c = c->NextSiblingElement())
                register_offset_frame(c, path);
        }
    }
    if (const Element *objs = objects_of(model->FirstChildElement("ComponentSet"))) {
        for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement())
            register_offset_frame(c, "/componentset");
    }
    const Element *joints = objects_of(model->FirstChildElement("JointSet"));
    if (joints) {
        for (const Element *j = joints->FirstChildElement(); j; j = j->NextSiblingElement())
            register_frames_in(j, "frames", "/jointset/" + attr_name(j));
    }
    if (const Element *objs = objects_of(model->FirstChildElement("ConstraintSet"))) {
        for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement())
            register_frames_in(c, "frames", "/constraintset/" + attr_name(c));
    }
    if (!joints) return;
    for (const Element *j = joints->FirstChildElement(); j; j = j->NextSiblingElement()) {
        JointSpec js;
        if (!joint_type(j->Name(), js.type))
            fail(j, "unsupported joint type '" + std::string(j->Name()) + "'");
        js.name = attr_name(j);
        js.where = location(j);
        const std::string path = "/jointset/" + js.name;
        const ResolvedFrame parent = socket_frame(j, "socket_parent_frame", path);
        const ResolvedFrame child = socket_frame(j, "socket_child_frame", path);
        js.parent_body = parent.body;
        js.parent_frame = parent.placement;
        js.child_body = child.body;
        js.child_frame = child.placement;
        if (js.child_body == 0) fail(j, "child frame must not be on ground");
        if (js.child_body == js.parent_body) fail(j, "parent and child are the same body");
        if (opt_bool(j, "reverse", false)) fail(j, "reversed joints are unsupported");
        std::vector<const Element *> coords;
        if (const Element *cl = j->FirstChildElement("coordinates"))
            for (const Element *c = cl->FirstChildElement("Coordinate"); c;
                 c = c->NextSiblingElement("Coordinate"))
                coords.push_back(c);
        finish_joint(j, js, coords);
    }
}

void Reader::read_old(const Element *model) {
    const Element *objs = objects_of(model->FirstChildElement("BodySet"));
    if (!objs) fail(model, "has no BodySet objects");
    // Ground first: the body without a joint.
    std::vector<const Element *> elements, joint_of;
    const Element *ground = nullptr;
    for (const Element *b = objs->FirstChildElement(); b; b = b->NextSiblingElement()) {
        if (std::string(b->Name()) != "Body") fail(b, "unsupported element in BodySet");
        const Element *holder = b->FirstChildElement("Joint");
        const Element *j = holder ? holder->FirstChildElement() : nullptr;
        if (j && opt_text(j, "parent_body", "").empty()) j = nullptr;
        if (!j) {
            if (ground) fail(b, "body has no joint (only ground may lack one)");
            ground = b;
            continue;
        }
        elements.push_back(b);
        joint_of.push_back(j);
    }
    if (!ground) fail(objs, "no ground body (a Body without a Joint)");
    BodySpec g;
    g.name = attr_name(ground);
    g.where = location(ground);
    spec_.bodies.push_back(g);
    for (const Element *b : elements) {
        BodySpec bs = body(b, true);
        if (spec_.find_body(bs.name) >= 0) fail(b, "body name is used twice");
        spec_.bodies.push_back(bs);
    }
    add_wrap_objects(ground, 0);
    for (std::size_t i = 0; i < elements.size(); ++i)
        add_wrap_objects(elements[i], static_cast<int>(i) + 1);
    for (std::size_t i = 0; i < elements.size(); ++i) {
        const Element *j = joint_of[i];
        JointSpec js;
        if (!joint_type(j->Name(), js.type))
            fail(j, "unsupported joint type '" + std::string(j->Name()) + "'");
        js.name = attr_name(j);
        js.where = location(j);
        const std::string parent = opt_text(j, "parent_body", "");
        js.parent_body = spec_.find_body(parent);
        if (js.parent_body < 0) fail(j, "parent_body '" + parent + "' names no body");
        js.child_body = static_cast<int>(i) + 1;
        if (js.child_body == js.parent_body) fail(j, "parent and child are the same body");
        js.parent_frame.translation = opt_vec3(j, "location_in_parent", {0, 0, 0});
        js.parent_frame.xyz_body_rotation = opt_vec3(j, "orientation_in_parent", {0, 0, 0});
        js.child_frame.translation = opt_vec3(j, "location", {0, 0, 0});
        js.child_frame.xyz_body_rotation = opt_vec3(j, "orientation", {0, 0, 0});
        if (opt_bool(j, "reverse", false)) fail(j, "reversed joints are unsupported");
        std::vector<const Element *> coords;
        if (const Element *co = objects_of(j->FirstChildElement("CoordinateSet")))
            for (const Element *c = co->FirstChildElement("Coordinate"); c;
                 c = c->NextSiblingElement("Coordinate"))
                coords.push_back(c);
        finish_joint(j, js, coords);
    }
}

CoordinateSpec Reader::coordinate(const Element *e) {
    CoordinateSpec c;
    c.name = attr_name(e);
    c.where = location(e);
    c.range_min = kDefaultRangeMin;
    c.range_max = kDefaultRangeMax;
    c.default_value = opt_number(e, "default_value", 0.0);
    c.default_speed = opt_number(e, "default_speed_value", 0.0);
    if (const Element *r = e->FirstChildElement("range")) {
        const auto v = numbers(e, r, 2);
        if (v[0] > v[1]) fail(e, "range min > max: '" + text_of(r) + "'");
        c.range_min = v[0];
        c.range_max = v[1];
    }
    c.clamped = opt_bool(e, "clamped", false);
    c.locked = opt_bool(e, "locked", false);
    if (c.clamped) check_clamped_default(e, c);
    read_prescribed(e, c);
    const std::string mt = lower(opt_text(e, "motion_type", "rotational"));
    if (mt == "translational") {
        c.motion = MotionType::Translational;
    } else if (mt == "coupled") {
        c.motion = MotionType::Coupled;
    } else {
        c.motion = MotionType::Rotational;
    }
    return c;
}

void Reader::check_clamped_default(const Element *e, const CoordinateSpec &c) const {
    const double slack = 1.4901161193847656e-08;  // SimTK::SqrtEps
    if (c.default_value > c.range_min - slack && c.default_value < c.range_max + slack) return;
    std::ostringstream msg;
    msg.precision(15);
    msg << "clamped, but default_value " << c.default_value << " is outside its range ["
        << c.range_min << ", " << c.range_max << "]";
    fail(e, msg.str());
}

void Reader::read_prescribed(const Element *e, CoordinateSpec &c) {
    const bool flag = opt_bool(e, "prescribed", false);
    if (const Element *f = function_child(e, "prescribed_function"))
        c.prescribed_function = function(f);
    c.prescribed = flag && c.prescribed_function && !c.locked;
    if (flag && !c.prescribed_function)
        spec_.warnings.push_back(where(e) + ": Coordinate '" + c.name +
                                 "': prescribed is true but there is no "
                                 "prescribed_function; the coordinate is left free, as "
                                 "OpenSim does");
}

bool Reader::joint_type(const std::string &name, JointType &out) {
    static const std::map<std::string, JointType> types = {
        {"CustomJoint", JointType::Custom}, {"PinJoint", JointType::Pin},
        {"WeldJoint", JointType::Weld},     {"SliderJoint", JointType::Slider},
        {"BallJoint", JointType::Ball},     {"FreeJoint", JointType::Free},
        {"PlanarJoint", JointType::Planar}, {"UniversalJoint", JointType::Universal},
        {"GimbalJoint", JointType::Gimbal}};
    const auto it = types.find(name);
    if (it == types.end()) return false;
    out = it->second;
    return true;
}

std::vector<MotionType> Reader::fixed_motions(JointType t) {
    const MotionType R = MotionType::Rotational, T = MotionType::Translational;
    switch (t) {
        case JointType::Pin:
            return {R};
        case JointType::Slider:
            return {T};
        case JointType::Ball:
            return {R, R, R};
        case JointType::Gimbal:
            return {R, R, R};
        case JointType::Universal:
            return {R, R};
        case JointType::Planar:
            return {R, T, T};
        case JointType::Free:
            return {R, R, R, T, T, T};
        default:
            return {};
    }
}

void Reader::finish_joint(const Element *e, JointSpec &j,
                          const std::vector<const Element *> &coords) {
    const int joint_index = static_cast<int>(spec_.joints.size());
    std::vector<CoordinateSpec> declared;
    for (const Element *c : coords) {
        CoordinateSpec cs = coordinate(c);
        if (spec_.find_coordinate(cs.name) >= 0)
            fail(c, "coordinate name '" + cs.name + "' is used twice");
        for (const auto &d : declared)
            if (d.name == cs.name) fail(c, "coordinate name '" + cs.name + "' is used twice");
        declared.push_back(cs);
    }
    std::vector<CoordinateSpec> ordered;
    if (j.type == JointType::Custom) {
        custom_transform(e, j, declared, ordered);
    } else {
        const auto motions = fixed_motions(j.type);
        if (declared.size() > motions.size())
            fail(e, std::string(joint_type_name(j.type)) + " takes " +
                        std::to_string(motions.size()) + " coordinates, got " +
                        std::to_string(declared.size()));
        for (std::size_t i = 0; i < motions.size(); ++i) {
            CoordinateSpec c;
            if (i < declared.size()) {
                c = declared[i];
            } else {
                c.name = j.name + "_coord_" + std::to_string(i);
                c.range_min = kDefaultRangeMin;
                c.range_max = kDefaultRangeMax;
                c.where = location(e);
            }
            c.motion = motions[i];
            ordered.push_back(c);
        }
    }
    for (auto &c : ordered) {
        c.joint = joint_index;
        j.coordinates.push_back(static_cast<int>(spec_.coordinates.size()));
        spec_.coordinates.push_back(c);
    }
    spec_.joints.push_back(std::move(j));
}

void Reader::custom_transform(const Element *e, JointSpec &j, std::vector<CoordinateSpec> &declared,
                              std::vector<CoordinateSpec> &ordered) {
    static const char *axis_names[6] = {"rotation1",    "rotation2",    "rotation3",
                                        "translation1", "translation2", "translation3"};
    static const Vec3d default_axes[6] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                          {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int i = 0; i < 6; ++i) j.spatial_transform[i].axis = default_axes[i];
    const Element *st = e->FirstChildElement("SpatialTransform");
    if (!st) fail(e, "CustomJoint has no SpatialTransform");

    std::vector<std::string> order;           // coordinate names in first-use order
    std::map<std::string, int> motion_state;  // -1 undefined, else MotionType as int
    std::array<std::string, 6> axis_coordinate;
    std::array<bool, 6> seen{};
    for (const Element *ta = st->FirstChildElement(); ta; ta = ta->NextSiblingElement()) {
        if (std::string(ta->Name()) != "TransformAxis")
            fail(ta, "unexpected element in SpatialTransform");
        const std::string an = attr_name(ta);
        int idx = -1;
        for (int i = 0; i < 6; ++i)
            if (an == axis_names[i]) idx = i;
        if (idx < 0) fail(ta, "TransformAxis name must be rotation1..3 or translation1..3");
        if (seen[idx]) fail(ta, "TransformAxis given twice");
        seen[idx] = true;
        TransformAxisSpec &axis = j.spatial_transform[idx];
        if (const Element *ae = ta->FirstChildElement("axis")) {
            axis.axis = vec3(ta, ae);
            const double n = std::sqrt(axis.axis[0] * axis.axis[0] + axis.axis[1] * axis.axis[1] +
                                       axis.axis[2] * axis.axis[2]);
            if (!(n > 0)) fail(ta, "axis must be nonzero, got '" + text_of(ae) + "'");
        }
        const auto names = split_words(opt_text(ta, "coordinates", ""));
        if (names.size() > 1)
            fail(ta, "functions of more than one coordinate are unsupported ('" +
                         opt_text(ta, "coordinates", "") + "')");
        bool unit_linear = false;
        if (const Element *fe = function_child(ta, "function"))
            axis.function = function(fe, &unit_linear);
        if (names.empty()) continue;
        if (!axis.function) fail(ta, "has coordinate '" + names[0] + "' but no function");
        const std::string &cn = names[0];
        axis_coordinate[idx] = cn;
        if (!motion_state.count(cn)) {
            motion_state[cn] = -1;
            order.push_back(cn);
        }
        int &mt = motion_state[cn];
        if (unit_linear) {
            mt = static_cast<int>(idx < 3 ? MotionType::Rotational : MotionType::Translational);
        } else if (mt < 0) {
            mt = static_cast<int>(MotionType::Coupled);
        }
    }
    for (const auto &name : order) {
        CoordinateSpec c;
        bool found = false;
        for (const auto &d : declared) {
            if (d.name == name) {
                c = d;
                found = true;
            }
        }
        if (!found) {  // OpenSim creates a default coordinate for an undeclared name
            if (spec_.find_coordinate(name) >= 0)
                fail(e, "coordinate '" + name + "' belongs to another joint");
            c.name = name;
            c.range_min = kDefaultRangeMin;
            c.range_max = kDefaultRangeMax;
            c.where = location(e);
        }
        c.motion = static_cast<MotionType>(motion_state[name]);
        ordered.push_back(c);
    }
    for (const auto &d : declared) {
        bool used = false;
        for (const auto &n : order) used = used || n == d.name;
        if (!used) ordered.push_back(d);
    }
    // Axis coordinate indices, now that the global indices are known.
    const int base = static_cast<int>(spec_.coordinates.size());
    for (int i = 0; i < 6; ++i) {
        if (axis_coordinate[i].empty()) continue;
        for (std::size_t k = 0; k < ordered.size(); ++k)
            if (ordered[k].name == axis_coordinate[i])
                j.spatial_transform[i].coordinates.push_back(base + static_cast<int>(k));
    }
}

}  // namespace sinew::osim
