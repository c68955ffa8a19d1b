// URDF reader and muscle sidecar reader. The URDF is read twice: first with tinyxml2, to check
// every element that matters for the dynamics (names, tree structure, numbers, inertias) with
// its line number, so that errors name the link or joint and the line; then with urdfdom, whose
// model supplies the values. Visual and collision elements are left to urdfdom and not used.
#include "io/urdf_reader.h"

#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "io/osim_reader.h"
#include "io/rotations.h"
#include "model/error.h"

namespace sinew {
namespace {

using Element = tinyxml2::XMLElement;
using namespace rotations;

constexpr double kStandardGravity = 9.80665;
// OpenSim's Coordinate default range, for joints without limits.
constexpr double kDefaultRangeMin = -10.0, kDefaultRangeMax = 10.0;

std::string read_text_file(const std::string &path, const char *what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open " + what);
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path + ": cannot read " + what);
    return text.str();
}

std::string fmt(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

// All whitespace-separated numbers of `text`; false if a word is not a finite number.
bool parse_numbers(const char *text, std::vector<double> &out) {
    out.clear();
    std::istringstream in(text ? text : "");
    std::string w;
    while (in >> w) {
        double v = 0;
        const char *b = w.data(), *e = w.data() + w.size();
        if (b != e && *b == '+') ++b;
        auto [p, ec] = std::from_chars(b, e, v);
        if (ec != std::errc() || p != e || !std::isfinite(v)) return false;
        out.push_back(v);
    }
    return true;
}

void parse_document(tinyxml2::XMLDocument &doc, const std::string &xml, const std::string &file) {
    const tinyxml2::XMLError rc = doc.Parse(xml.data(), xml.size());
    if (rc != tinyxml2::XML_SUCCESS) {
        std::ostringstream msg;
        msg << file << ":" << doc.ErrorLineNum() << ": not a readable XML document ("
            << tinyxml2::XMLDocument::ErrorIDToName(rc);
        const char *detail = doc.ErrorStr();
        if (detail && *detail) msg << ": " << detail;
        msg << ")";
        throw Error(msg.str());
    }
}

Mat3 from_quaternion(const urdf::Rotation &q) {
    const double x = q.x, y = q.y, z = q.z, w = q.w;
    if (x == 0 && y == 0 && z == 0) return identity();
    Mat3 r;
    r[0] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)};
    r[1] = {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)};
    r[2] = {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
    return r;
}

Frame from_pose(const urdf::Pose &pose) {
    Frame f;
    f.R = from_quaternion(pose.rotation);
    f.p = {pose.position.x, pose.position.y, pose.position.z};
    return f;
}

class UrdfReader {
  public:
    explicit UrdfReader(std::string file) : file_(std::move(file)) {}

    ModelSpec read(const std::string &xml) {
        tinyxml2::XMLDocument doc;
        parse_document(doc, xml, file_);
        const Element *robot = doc.RootElement();
        if (!robot || std::string(robot->Name()) != "robot")
            throw Error(file_ + ":" + std::to_string(robot ? robot->GetLineNum() : 1) +
                        ": root element must be <robot>, got <" + (robot ? robot->Name() : "") +
                        ">");
        check_structure(robot);

        urdf::ModelInterfaceSharedPtr model;
        try {
            model = urdf::parseURDF(xml);
        } catch (const std::exception &e) {
            throw Error(file_ + ": urdfdom rejected the robot: " + e.what());
        }
        if (!model)
            throw Error(file_ +
                        ": urdfdom rejected the robot (its message is printed above; the links "
                        "and joints passed Sinew's checks, so look at visual, collision or "
                        "material elements)");
        return build(*model);
    }

  private:
    // ---- checks on the XML, with lines ----

    [[noreturn]] void fail(const Element *e, const std::string &owner,
                           const std::string &what) const {
        throw Error(file_ + ":" + std::to_string(e->GetLineNum()) + ": " + owner + ": " + what);
    }

    static std::string name_of(const Element *e) {
        const char *n = e->Attribute("name");
        return n ? n : "";
    }

    // Numbers of attribute `attr` of e: `count` of them, or none if absent and not required.
    std::vector<double> numbers(const Element *e, const char *attr, std::size_t count,
                                bool required, const std::string &owner) const {
        const char *text = e->Attribute(attr);
        std::vector<double> v;
        if (!text) {
            if (required)
                fail(e, owner, std::string("<") + e->Name() + "> needs attribute " + attr);
            return v;
        }
        if (!parse_numbers(text, v) || v.size() != count)
            fail(e, owner,
                 std::string("<") + e->Name() + " " + attr + "> must be " + std::to_string(count) +
                     " finite number" + (count > 1 ? "s" : "") + ", got '" + text + "'");
        return v;
    }

    void check_origin(const Element *parent, const std::string &owner) const {
        if (const Element *o = parent->FirstChildElement("origin")) {
            numbers(o, "xyz", 3, false, owner);
            numbers(o, "rpy", 3, false, owner);
        }
    }

    void check_link(const Element *link, const std::string &owner) const {
        const Element *in = link->FirstChildElement("inertial");
        if (!in) return;
        if (in->NextSiblingElement("inertial")) fail(in, owner, "has more than one <inertial>");
        check_origin(in, owner);
        const Element *m = in->FirstChildElement("mass");
        if (!m) fail(in, owner, "<inertial> has no <mass>");
        const double mass = numbers(m, "value", 1, true, owner)[0];
        if (mass < 0) fail(m, owner, "mass must be >= 0, got " + fmt(mass));
        const Element *ie = in->FirstChildElement("inertia");
        if (!ie) fail(in, owner, "<inertial> has no <inertia>");
        static const char *names[6] = {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"};
        double v[6];
        for (int i = 0; i < 6; ++i) v[i] = numbers(ie, names[i], 1, true, owner)[0];
        std::ostringstream values;
        values.precision(17);
        values << "ixx " << v[0] << ", iyy " << v[1] << ", izz " << v[2] << ", ixy " << v[3]
               << ", ixz " << v[4] << ", iyz " << v[5];
        if (mass == 0) {
            for (double x : v)
                if (x != 0)
                    fail(ie, owner, "zero mass with non-zero inertia (" + values.str() + ")");
            return;
        }
        const double slack = std::max(std::max(v[0], v[1]), v[2]) * 1e-14;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0)
            fail(ie, owner, "inertia moments must be >= 0 (" + values.str() + ")");
        if (v[0] + v[1] + slack < v[2] || v[1] + v[2] + slack < v[0] || v[0] + v[2] + slack < v[1])
            fail(ie, owner,
                 "inertia moments violate the triangle inequality (" + values.str() + ")");
    }

    void check_joint(const Element *j, const std::string &owner,
                     const std::map<std::string, const Element *> &links) {
        const char *type_text = j->Attribute("type");
        const std::string type = type_text ? type_text : "";
        static const std::set<std::string> types = {"revolute", "continuous", "prismatic",
                                                    "fixed",    "floating",   "planar"};
        if (!types.count(type))
            fail(j, owner,
                 "type must be revolute, continuous, prismatic, fixed, floating or planar, "
                 "got '" +
                     type + "'");
        check_origin(j, owner);
        for (const char *side : {"parent", "child"}) {
            const Element *e = j->FirstChildElement(side);
            if (!e || !e->Attribute("link") || !*e->Attribute("link"))
                fail(j, owner, std::string("has no <") + side + " link=\"...\">");
            const std::string link = e->Attribute("link");
            if (!links.count(link))
                fail(e, owner,
                     std::string(side) + " link '" + link + "' is not a link of the robot");
        }
        if (const Element *a = j->FirstChildElement("axis")) {
            const auto v = numbers(a, "xyz", 3, false, owner);
            if (!v.empty() && v[0] == 0 && v[1] == 0 && v[2] == 0)
                fail(a, owner, "axis must be nonzero");
        }
        const Element *lim = j->FirstChildElement("limit");
        if ((type == "revolute" || type == "prismatic") && !lim)
            fail(j, owner, "a " + type + " joint needs a <limit>");
        if (lim) {
            const auto lo = numbers(lim, "lower", 1, false, owner);
            const auto hi = numbers(lim, "upper", 1, false, owner);
            numbers(lim, "effort", 1, true, owner);
            numbers(lim, "velocity", 1, true, owner);
            const double l = lo.empty() ? 0 : lo[0], u = hi.empty() ? 0 : hi[0];
            if ((type == "revolute" || type == "prismatic") && l > u)
                fail(lim, owner, "limit lower " + fmt(l) + " > upper " + fmt(u));
        }
        if (const Element *d = j->FirstChildElement("dynamics")) {
            for (const char *attr : {"damping", "friction"}) {
                const auto v = numbers(d, attr, 1, false, owner);
                if (!v.empty() && v[0] < 0)
                    fail(d, owner, std::string(attr) + " must be >= 0, got " + fmt(v[0]));
            }
        }
        if (const Element *m = j->FirstChildElement("mimic")) {
            const char *other = m->Attribute("joint");
            if (!other || !*other) fail(m, owner, "<mimic> needs attribute joint");
            numbers(m, "multiplier", 1, false, owner);
            numbers(m, "offset", 1, false, owner);
            mimics_[name_of(j)] = {other, m};
        }
    }

    void check_structure(const Element *robot) {
        std::map<std::string, const Element *> links, joints;
        for (const Element *e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
            const std::string tag = e->Name();
            if (tag != "link" && tag != "joint") continue;
            const std::string name = name_of(e);
            if (name.empty()) fail(e, "<" + tag + ">", "has no name");
            auto &set = tag == "link" ? links : joints;
            if (set.count(name))
                fail(e, tag + " '" + name + "'",
                     "name is used twice (first at line " +
                         std::to_string(set[name]->GetLineNum()) + ")");
            set[name] = e;
            (tag == "link" ? link_order_ : joint_order_).push_back(name);
            lines_[tag + ":" + name] = e->GetLineNum();
        }
        if (links.empty()) fail(robot, "robot '" + name_of(robot) + "'", "has no links");
        for (const auto &[name, e] : links) check_link(e, "link '" + name + "'");
        std::map<std::string, std::string> parent_joint;  // child link -> joint
        for (const auto &name : joint_order_) {
            const Element *j = joints[name];
            const std::string owner = "joint '" + name + "'";
            check_joint(j, owner, links);
            const std::string parent = j->FirstChildElement("parent")->Attribute("link");
            const std::string child = j->FirstChildElement("child")->Attribute("link");
            if (parent == child)
                fail(j, owner, "parent and child are the same link '" + child + "'");
            if (parent_joint.count(child))
                fail(j, owner,
                     "link '" + child + "' is already the child of joint '" + parent_joint[child] +
                         "' (a URDF is a tree; closed loops need "
                         "constraints)");
            parent_joint[child] = name;
            parent_of_[child] = parent;
        }
        // Cycles: walk up from each link; a walk longer than the number of links loops.
        for (const auto &link : link_order_) {
            std::string at = link;
            std::vector<std::string> walk;
            std::set<std::string> seen;
            while (parent_of_.count(at)) {
                if (!seen.insert(at).second) {
                    std::string loop;
                    bool in_loop = false;
                    for (const auto &l : walk) {
                        in_loop = in_loop || l == at;
                        if (in_loop) loop += "joint '" + parent_joint[l] + "' -> ";
                    }
                    const Element *j = joints[parent_joint[at]];
                    fail(j, "joint '" + parent_joint[at] + "'",
                         "the joints form a cycle (" + loop + "back); a URDF must be a tree");
                }
                walk.push_back(at);
                at = parent_of_[at];
            }
        }
        for (const auto &link : link_order_)
            if (!parent_of_.count(link)) roots_.push_back(link);
        if (roots_.size() != 1) {
            std::string list;
            for (const auto &r : roots_) list += (list.empty() ? "'" : ", '") + r + "'";
            fail(links[roots_[1]], "link '" + roots_[1] + "'",
                 "the robot has " + std::to_string(roots_.size()) +
                     " links without a parent joint (" + list +
                     "); a URDF must be one tree with one root link");
        }
        for (const auto &link : link_order_)
            if (link == "ground" && link != roots_[0])
                fail(links[link], "link 'ground'",
                     "the name 'ground' is reserved for the ground body; only the root link "
                     "may have it");
        for (const auto &[joint, mimic] : mimics_) {
            if (!joints.count(mimic.first))
                fail(mimic.second, "joint '" + joint + "'",
                     "mimic joint '" + mimic.first + "' is not a joint of the robot");
            if (mimic.first == joint) fail(mimic.second, "joint '" + joint + "'", "mimics itself");
        }
    }

    // ---- building the ModelSpec from urdfdom's model ----

    SourceLocation where(const std::string &kind, const std::string &name) const {
        auto it = lines_.find(kind + ":" + name);
        return {file_, it == lines_.end() ? 0 : it->second};
    }

    std::string at(const std::string &kind, const std::string &name) const {
        const SourceLocation w = where(kind, name);
        return w.file + ":" + std::to_string(w.line) + ": " + kind + " '" + name + "'";
    }

    BodySpec body(const urdf::Link &link) const {
        BodySpec b;
        b.name = link.name;
        b.where = where("link", link.name);
        if (!link.inertial) return b;
        const urdf::Inertial &in = *link.inertial;
        const Frame f = from_pose(in.origin);
        b.mass = in.mass;
        b.mass_center = f.p;
        if (b.mass > 0)
            b.inertia = rotate_inertia(f.R, {in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz});
        return b;
    }

    int add_coordinate(ModelSpec &spec, JointSpec &j, const std::string &name, MotionType motion,
                       const urdf::Joint &uj) const {
        CoordinateSpec c;
        c.name = name;
        c.motion = motion;
        c.range_min = kDefaultRangeMin;
        c.range_max = kDefaultRangeMax;
        if (uj.limits && (uj.type == urdf::Joint::REVOLUTE || uj.type == urdf::Joint::PRISMATIC)) {
            c.range_min = uj.limits->lower;
            c.range_max = uj.limits->upper;
        }
        if (uj.dynamics) {
            c.damping = uj.dynamics->damping;
            c.friction = uj.dynamics->friction;
        }
        c.joint = static_cast<int>(spec.joints.size());
        c.where = j.where;
        if (spec.find_coordinate(name) >= 0)
            throw Error(at("joint", uj.name) + ": coordinate name '" + name + "' is used twice");
        j.coordinates.push_back(static_cast<int>(spec.coordinates.size()));
        spec.coordinates.push_back(c);
        return j.coordinates.back();
    }

    // Ground, then a body per link (the root link is ground when it is named world or ground,
    // else welded to it). Returns each link's body index.
    std::map<std::string, int> add_bodies(const urdf::ModelInterface &model, ModelSpec &spec) {
        BodySpec ground;
        ground.name = "ground";
        spec.bodies.push_back(ground);
        const std::string &root = roots_[0];
        const bool root_is_ground = root == "world" || root == "ground";
        std::map<std::string, int> body_of;
        if (root_is_ground) {
            body_of[root] = 0;
            const auto link = model.getLink(root);
            if (link && link->inertial && link->inertial->mass > 0)
                spec.warnings.push_back(at("link", root) +
                                        ": the root link is ground; its inertial is ignored");
        }
        for (const auto &name : link_order_) {
            if (root_is_ground && name == root) continue;
            const auto link = model.getLink(name);
            if (!link) throw Error(at("link", name) + ": urdfdom lost this link");
            body_of[name] = static_cast<int>(spec.bodies.size());
            spec.bodies.push_back(body(*link));
        }
        if (!root_is_ground) {
            JointSpec weld;
            weld.name = "ground_" + root;
            weld.type = JointType::Weld;
            weld.parent_body = 0;
            weld.child_body = body_of[root];
            weld.where = where("link", root);
            spec.joints.push_back(weld);
        }
        return body_of;
    }

    // A CustomJoint with one rotation q about the axis (the plant builds a pin); the two unused
    // rotation axes complete an orthogonal triad. Returns the coordinate.
    int make_revolute(ModelSpec &spec, JointSpec &j, const urdf::Joint &uj, const Frame &origin,
                      const Vec3d &axis) {
        j.type = JointType::Custom;
        j.parent_frame = to_placement(origin);
        const int c = add_coordinate(spec, j, j.name, MotionType::Rotational, uj);
        const Mat3 triad = axis_frame(axis, 0);
        j.spatial_transform[0].axis = axis;
        j.spatial_transform[0].coordinates = {c};
        j.spatial_transform[0].function = make_linear(1.0, 0.0);
        j.spatial_transform[1].axis = {triad[0][1], triad[1][1], triad[2][1]};
        j.spatial_transform[2].axis = {triad[0][2], triad[1][2], triad[2][2]};
        j.spatial_transform[3].axis = {1, 0, 0};
        j.spatial_transform[4].axis = {0, 1, 0};
        j.spatial_transform[5].axis = {0, 0, 1};
        return c;
    }

    // The joint's type, frames and coordinates from the URDF joint; returns its one coordinate
    // (revolute, continuous, prismatic), else -1.
    int set_joint_motion(ModelSpec &spec, JointSpec &j, const urdf::Joint &uj) {
        const std::string &name = j.name;
        const Frame origin = from_pose(uj.parent_to_joint_origin_transform);
        const Vec3d axis{uj.axis.x, uj.axis.y, uj.axis.z};
        switch (uj.type) {
            case urdf::Joint::FIXED:
                j.type = JointType::Weld;
                j.parent_frame = to_placement(origin);
                return -1;
            case urdf::Joint::REVOLUTE:
            case urdf::Joint::CONTINUOUS:
                return make_revolute(spec, j, uj, origin, axis);
            case urdf::Joint::PRISMATIC: {
                // A slider moves along its frames' x axis: turn both frames so x = axis.
                j.type = JointType::Slider;
                Frame turn;
                turn.R = axis_frame(axis, 0);
                j.parent_frame = to_placement(compose(origin, turn));
                j.child_frame = to_placement(turn);
                return add_coordinate(spec, j, name, MotionType::Translational, uj);
            }
            case urdf::Joint::FLOATING:
                j.type = JointType::Free;
                j.parent_frame = to_placement(origin);
                for (const char *s : {"_rx", "_ry", "_rz"})
                    add_coordinate(spec, j, name + s, MotionType::Rotational, uj);
                for (const char *s : {"_tx", "_ty", "_tz"})
                    add_coordinate(spec, j, name + s, MotionType::Translational, uj);
                return -1;
            case urdf::Joint::PLANAR: {
                // A planar joint turns about its frames' z axis: turn both frames so z = axis.
                j.type = JointType::Planar;
                Frame turn;
                turn.R = axis_frame(axis, 2);
                j.parent_frame = to_placement(compose(origin, turn));
                j.child_frame = to_placement(turn);
                add_coordinate(spec, j, name + "_rz", MotionType::Rotational, uj);
                add_coordinate(spec, j, name + "_tx", MotionType::Translational, uj);
                add_coordinate(spec, j, name + "_ty", MotionType::Translational, uj);
                return -1;
            }
            default:
                throw Error(at("joint", name) + ": unsupported joint type");
        }
    }

    // The joints, in order; returns the coordinate of each one-coordinate joint.
    std::map<std::string, int> add_joints(const urdf::ModelInterface &model, ModelSpec &spec,
                                          const std::map<std::string, int> &body_of) {
        std::map<std::string, int> coordinate_of_joint;
        for (const auto &name : joint_order_) {
            const auto uj_ptr = model.getJoint(name);
            if (!uj_ptr) throw Error(at("joint", name) + ": urdfdom lost this joint");
            const urdf::Joint &uj = *uj_ptr;
            JointSpec j;
            j.name = name;
            j.where = where("joint", name);
            j.parent_body = body_of.at(uj.parent_link_name);
            j.child_body = body_of.at(uj.child_link_name);
            const int c = set_joint_motion(spec, j, uj);
            if (c >= 0) coordinate_of_joint[name] = c;
            if (uj.dynamics && (uj.dynamics->damping != 0 || uj.dynamics->friction != 0))
                spec.warnings.push_back(at("joint", name) + ": dynamics damping " +
                                        fmt(uj.dynamics->damping) + ", friction " +
                                        fmt(uj.dynamics->friction) +
                                        " are recorded but not applied yet");
            spec.joints.push_back(std::move(j));
        }
        return coordinate_of_joint;
    }

    // A coordinate coupler for each mimic joint.
    void add_mimic_constraints(const urdf::ModelInterface &model, ModelSpec &spec,
                               std::map<std::string, int> &coordinate_of_joint) {
        for (const auto &name : joint_order_) {
            const auto uj = model.getJoint(name);
            if (!uj->mimic) continue;
            const std::string owner = at("joint", name);
            if (!coordinate_of_joint.count(name))
                throw Error(owner + ": only a revolute, continuous or prismatic joint can mimic");
            if (!coordinate_of_joint.count(uj->mimic->joint_name))
                throw Error(owner + ": mimicked joint '" + uj->mimic->joint_name +
                            "' must be revolute, continuous or prismatic");
            ConstraintSpec cs;
            cs.name = name + "_mimic";
            cs.type = ConstraintType::CoordinateCoupler;
            cs.dependent_coordinate = coordinate_of_joint[name];
            cs.independent_coordinates = {coordinate_of_joint[uj->mimic->joint_name]};
            cs.coupler_function = make_linear(uj->mimic->multiplier, uj->mimic->offset);
            cs.where = where("joint", name);
            spec.constraints.push_back(std::move(cs));
        }
    }

    ModelSpec build(const urdf::ModelInterface &model) {
        ModelSpec spec;
        spec.name = model.getName();
        spec.source_file = file_;
        spec.gravity = {0, 0, -kStandardGravity};
        const std::map<std::string, int> body_of = add_bodies(model, spec);
        std::map<std::string, int> coordinate_of_joint = add_joints(model, spec, body_of);
        add_mimic_constraints(model, spec, coordinate_of_joint);
        return spec;
    }

    std::string file_;
    std::vector<std::string> link_order_, joint_order_, roots_;
    std::map<std::string, std::string> parent_of_;  // link -> parent link
    std::map<std::string, int> lines_;              // "link:NAME" / "joint:NAME" -> line
    std::map<std::string, std::pair<std::string, const Element *>> mimics_;
};

}  // namespace

ModelSpec read_urdf_string(const std::string &xml, const std::string &name_for_messages) {
    UrdfReader reader(name_for_messages);
    return reader.read(xml);
}

ModelSpec read_urdf_file(const std::string &path) {
    return read_urdf_string(read_text_file(path, "URDF file"), path);
}

bool is_muscle_sidecar(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    // The root element's name: the first '<' not starting a declaration, comment or DOCTYPE.
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t i = 0;
    while ((i = text.find('<', i)) != std::string::npos) {
        if (text.compare(i, 4, "<!--") == 0) {
            i = text.find("-->", i);
            if (i == std::string::npos) return false;
            continue;
        }
        if (text.compare(i, 2, "<?") == 0 || text.compare(i, 2, "<!") == 0) {
            ++i;
            continue;
        }
        return text.compare(i, 13, "<SinewMuscles") == 0 &&
               (i + 13 >= text.size() || !std::isalnum(static_cast<unsigned char>(text[i + 13])));
    }
    return false;
}

ModelSpec read_sidecar_file(const std::string &path) {
    const std::string xml = read_text_file(path, "muscle sidecar");
    tinyxml2::XMLDocument doc;
    parse_document(doc, xml, path);
    const Element *root = doc.RootElement();
    auto fail = [&](const Element *e, const std::string &what) -> void {
        throw Error(path + ":" + std::to_string(e->GetLineNum()) + ": " + e->Name() + ": " + what);
    };
    if (!root || std::string(root->Name()) != "SinewMuscles")
        throw Error(path + ": root element must be <SinewMuscles>, got <" +
                    (root ? root->Name() : "") + ">");
    if (const char *v = root->Attribute("Version"); v && std::string(v) != "1")
        fail(root, std::string("unsupported Version '") + v + "' (this reader knows 1)");
    static const std::set<std::string> known = {"urdf_file", "gravity", "WrapObjectSet", "ForceSet",
                                                "MarkerSet", "credits", "publications"};
    for (const Element *c = root->FirstChildElement(); c; c = c->NextSiblingElement())
        if (!known.count(c->Name()))
            fail(c,
                 "unexpected element (a sidecar holds urdf_file, gravity, WrapObjectSet, "
                 "ForceSet, MarkerSet, credits, publications)");
    const Element *uf = root->FirstChildElement("urdf_file");
    const char *uf_text = uf ? uf->GetText() : nullptr;
    std::string urdf_name = uf_text ? uf_text : "";
    urdf_name.erase(0, urdf_name.find_first_not_of(" \t\r\n"));
    urdf_name.erase(urdf_name.find_last_not_of(" \t\r\n") + 1);
    if (urdf_name.empty()) fail(uf ? uf : root, "urdf_file is missing or empty");
    std::filesystem::path urdf_path(urdf_name);
    if (urdf_path.is_relative()) urdf_path = std::filesystem::path(path).parent_path() / urdf_path;
    if (!std::filesystem::exists(urdf_path))
        fail(uf, "urdf_file '" + urdf_name + "' does not exist (looked for " + urdf_path.string() +
                     ")");
    ModelSpec spec = read_urdf_file(urdf_path.string());
    if (const Element *g = root->FirstChildElement("gravity")) {
        std::vector<double> v;
        if (!parse_numbers(g->GetText(), v) || v.size() != 3)
            fail(g, std::string("must be 3 finite numbers, got '") +
                        (g->GetText() ? g->GetText() : "") + "'");
        spec.gravity = {v[0], v[1], v[2]};
    }
    spec = read_osim_component_sets(root, path, std::move(spec));
    spec.source_file = path;
    if (const char *n = root->Attribute("name"); n && *n) spec.name = n;
    return spec;
}

}  // namespace sinew
