// URDF and muscle sidecar writer; the rules are in urdf_writer.h.
#include "io/urdf_writer.h"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>

#include "io/io_text.h"
#include "io/rotations.h"
#include "model/error.h"

namespace sinew {
namespace {

using namespace rotations;

// Shortest text that reads back to the same double.
std::string num(double v) {
    if (v == 0) return "0";
    char buf[400];
    // Plain decimals for ordinary magnitudes (0.0003 rather than 3e-04), else the shortest.
    const bool plain = std::fabs(v) >= 1e-5 && std::fabs(v) < 1e15;
    auto [p, ec] = plain ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                         : std::to_chars(buf, buf + sizeof buf, v);
    return ec == std::errc() ? std::string(buf, p) : "nan";
}

std::string vec(const Vec3d &v) {
    return num(v[0]) + " " + num(v[1]) + " " + num(v[2]);
}

std::string esc(const std::string &s) {
    return iotext::xml_escape(s);
}

bool is_zero_function(const TransformAxisSpec &a) {
    return a.coordinates.empty() && (!a.function || a.function->value(0.0) == 0.0);
}
double constant_value(const TransformAxisSpec &a) {
    return a.function ? a.function->value(0.0) : 0.0;
}

// +1 or -1 if f(q) = +-q exactly (a LinearFunction of slope +-1 and intercept 0), else 0.
int unit_sign(const FunctionPtr &f) {
    if (!f || f->kind() != "LinearFunction" || f->value(0.0) != 0.0) return 0;
    const double s = f->value(1.0);
    return s == 1.0 ? 1 : s == -1.0 ? -1 : 0;
}

// One exported joint.
struct UrdfJoint {
    std::string name, type;  // URDF name and type
    Frame origin;            // in the parent link frame
    Vec3d axis{1, 0, 0};
    bool has_axis = false;
    int coordinate = -1;  // the 1-dof joint's coordinate
};

class Writer {
  public:
    Writer(const ModelSpec &spec, std::vector<std::string> *notes) : spec_(spec), notes_(notes) {}

    std::string urdf() {
        check_tree();
        const std::size_t nb = spec_.bodies.size();
        link_frame_.assign(nb, Frame{});
        joint_of_body_.assign(nb, -1);
        for (std::size_t j = 0; j < spec_.joints.size(); ++j)
            joint_of_body_[spec_.joints[j].child_body] = static_cast<int>(j);
        // A link frame is its joint's child frame (in the old body frame).
        for (std::size_t b = 1; b < nb; ++b)
            link_frame_[b] = from_placement(spec_.joints[joint_of_body_[b]].child_frame);
        // Every joint is tried, so a refusal lists all the joints that cannot be mapped.
        std::vector<UrdfJoint> joints;
        std::string problems;
        for (const auto &j : spec_.joints) {
            try {
                joints.push_back(map_joint(j));
            } catch (const Error &e) {
                problems += std::string(problems.empty() ? "" : "\n") + e.what();
            }
        }
        if (!problems.empty()) throw Error(problems);
        std::map<std::string, int> used;
        for (const auto &j : joints)
            if (++used[j.name] > 1)
                refuse("joint name '" + j.name + "' would be used twice in the URDF");
        for (const auto &c : spec_.coordinates) {
            if (c.locked)
                refuse("Coordinate '" + c.name + "' is locked; URDF has no locked joints");
            if (c.default_value != 0 || c.default_speed != 0)
                note("Coordinate '" + c.name + "': default value " + num(c.default_value) +
                     " and speed " + num(c.default_speed) + " are not kept (URDF starts at 0)");
            if (c.clamped) note("Coordinate '" + c.name + "': clamping is not kept");
        }
        std::map<int, std::string> mimic_of;  // joint index -> <mimic .../>
        for (const auto &cs : spec_.constraints) mimic_of_constraint(cs, joints, mimic_of);

        std::ostringstream o;
        o << "<?xml version=\"1.0\"?>\n";
        o << "<!-- Written by sinew export-urdf from " << esc(spec_.source_file)
          << ". Muscles, wrap objects, markers and gravity are in the muscle sidecar. -->\n";
        o << "<robot name=\"" << esc(spec_.name.empty() ? "model" : spec_.name) << "\">\n";
        o << "  <link name=\"world\"/>\n";
        for (std::size_t b = 1; b < nb; ++b) write_link(o, static_cast<int>(b));
        for (std::size_t ji = 0; ji < joints.size(); ++ji) {
            const JointSpec &js = spec_.joints[ji];
            const UrdfJoint &j = joints[ji];
            o << "  <joint name=\"" << esc(j.name) << "\" type=\"" << j.type << "\">\n";
            o << "    <parent link=\"" << esc(link_name(js.parent_body)) << "\"/>\n";
            o << "    <child link=\"" << esc(link_name(js.child_body)) << "\"/>\n";
            o << "    <origin xyz=\"" << vec(j.origin.p) << "\" rpy=\"" << vec(to_rpy(j.origin.R))
              << "\"/>\n";
            if (j.has_axis) o << "    <axis xyz=\"" << vec(j.axis) << "\"/>\n";
            if (j.coordinate >= 0) {
                const auto &c = spec_.coordinates[j.coordinate];
                // OpenSim coordinates have no effort or velocity limits: 0 stands for "none".
                o << "    <limit lower=\"" << num(c.range_min) << "\" upper=\"" << num(c.range_max)
                  << "\" effort=\"0\" velocity=\"0\"/>\n";
                if (c.damping != 0 || c.friction != 0)
                    o << "    <dynamics damping=\"" << num(c.damping) << "\" friction=\""
                      << num(c.friction) << "\"/>\n";
            }
            if (mimic_of.count(static_cast<int>(ji))) o << mimic_of[static_cast<int>(ji)];
            o << "  </joint>\n";
        }
        o << "</robot>\n";
        return o.str();
    }

    std::string sidecar(const std::string &urdf_file_name) const {
        std::ostringstream o;
        o << "<?xml version=\"1.0\"?>\n";
        o << "<!-- Sinew muscle sidecar written by sinew export-urdf from "
          << esc(spec_.source_file) << " (schema: docs/urdf.md). -->\n";
        o << "<SinewMuscles Version=\"1\">\n";
        o << "  <urdf_file>" << esc(urdf_file_name) << "</urdf_file>\n";
        o << "  <gravity>" << vec(spec_.gravity) << "</gravity>\n";
        if (!spec_.wrap_objects.empty()) {
            o << "  <WrapObjectSet><objects>\n";
            for (const auto &w : spec_.wrap_objects) write_wrap(o, w);
            o << "  </objects></WrapObjectSet>\n";
        }
        o << "  <ForceSet><objects>\n";
        for (const auto &f : spec_.forces) write_force(o, f);
        o << "  </objects></ForceSet>\n";
        if (!spec_.markers.empty()) {
            o << "  <MarkerSet><objects>\n";
            for (const auto &m : spec_.markers)
                o << "    <Marker name=\"" << esc(m.name) << "\"><socket_parent_frame>"
                  << frame_path(m.body) << "</socket_parent_frame><location>"
                  << vec(in_link(m.body, m.location)) << "</location></Marker>\n";
            o << "  </objects></MarkerSet>\n";
        }
        o << "</SinewMuscles>\n";
        return o.str();
    }

  private:
    [[noreturn]] void refuse(const std::string &why) const {
        throw Error(spec_.source_file + ": not representable as URDF: " + why);
    }
    [[noreturn]] void refuse(const JointSpec &j, const std::string &why) const {
        std::string w = spec_.source_file;
        if (j.where.line > 0) w += ":" + std::to_string(j.where.line);
        throw Error(w + ": " + joint_type_name(j.type) + " '" + j.name +
                    "' is not representable as URDF: " + why);
    }
    void note(const std::string &n) const {
        if (notes_) notes_->push_back(n);
    }

    std::string link_name(int body) const { return body == 0 ? "world" : spec_.bodies[body].name; }
    std::string frame_path(int body) const {
        return body == 0 ? "/ground" : "/bodyset/" + esc(spec_.bodies[body].name);
    }
    // A point given in old body b's frame, in its link frame.
    Vec3d in_link(int b, const Vec3d &p) const {
        if (b <= 0 || is_identity(link_frame_[b])) return p;
        return transform_point(inverse(link_frame_[b]), p);
    }
    Frame in_link(int b, const Frame &f) const {
        if (b <= 0 || is_identity(link_frame_[b])) return f;
        return compose(inverse(link_frame_[b]), f);
    }

    void check_tree() const {
        if (spec_.bodies.empty()) refuse("the model has no bodies");
        std::vector<int> parents(spec_.bodies.size(), 0);
        for (const auto &j : spec_.joints) {
            if (j.child_body <= 0) refuse(j, "its child is ground");
            if (++parents[j.child_body] > 1)
                refuse(j, "body '" + spec_.bodies[j.child_body].name +
                              "' has two joints (a closed loop)");
        }
        for (std::size_t b = 1; b < spec_.bodies.size(); ++b) {
            if (parents[b] == 0) refuse("Body '" + spec_.bodies[b].name + "' has no joint");
            if (spec_.bodies[b].name == "world")
                refuse("Body 'world' would clash with the URDF's ground link 'world'");
        }
    }

    UrdfJoint map_joint(const JointSpec &j) const {
        UrdfJoint u;
        u.name = j.name;
        u.origin = in_link(j.parent_body, from_placement(j.parent_frame));
        auto one_dof = [&](const char *type, const Vec3d &axis) {
            u.type = type;
            u.axis = axis;
            u.has_axis = true;
            u.coordinate = j.coordinates.at(0);
            u.name = spec_.coordinates[u.coordinate].name;
        };
        switch (j.type) {
            case JointType::Weld:
                u.type = "fixed";
                return u;
            case JointType::Pin:
                one_dof("revolute", {0, 0, 1});
                return u;
            case JointType::Slider:
                one_dof("prismatic", {1, 0, 0});
                return u;
            case JointType::Free:
                u.type = "floating";
                note("FreeJoint '" + j.name + "': its coordinates become " + j.name +
                     "_rx.._tz when read back");
                return u;
            case JointType::Planar:
                u.type = "planar";
                u.axis = {0, 0, 1};
                u.has_axis = true;
                note("PlanarJoint '" + j.name + "': its coordinates become " + j.name +
                     "_rz, _tx, _ty when read back");
                return u;
            case JointType::Ball:
            case JointType::Gimbal:
            case JointType::Universal:
                refuse(j,
                       "URDF has no multi-axis rotational joint (only revolute, "
                       "continuous, prismatic, fixed, floating and planar)");
            case JointType::Custom:
                break;
        }
        // CustomJoint.
        static const char *axis_names[6] = {"rotation1",    "rotation2",    "rotation3",
                                            "translation1", "translation2", "translation3"};
        int driven = -1;
        for (int i = 0; i < 6; ++i) {
            const auto &a = j.spatial_transform[i];
            if (a.coordinates.empty()) {
                if (i < 3 && !is_zero_function(a))
                    refuse(j, std::string(axis_names[i]) + " is a nonzero constant rotation");
                continue;
            }
            const std::string fn = a.function ? a.function->kind() : "none";
            const std::string cname = spec_.coordinates[a.coordinates[0]].name;
            if (unit_sign(a.function) == 0)
                refuse(j, std::string(axis_names[i]) + " is a " + fn + " of coordinate '" + cname +
                              "' (coupled or nonlinear motion; URDF joints move by "
                              "f(q) = q only)");
            if (driven >= 0)
                refuse(j, "coordinate(s) drive both " + std::string(axis_names[driven]) + " and " +
                              axis_names[i] + " (URDF joints have one axis)");
            driven = i;
        }
        if (j.coordinates.size() > 1 || (driven < 0 && !j.coordinates.empty()))
            refuse(j, std::to_string(j.coordinates.size()) +
                          " coordinates (URDF joints have one axis)");
        Frame shift;  // the constant translations, in the parent joint frame
        for (int i = 3; i < 6; ++i) {
            if (i == driven) continue;
            const auto &a = j.spatial_transform[i];
            const double v = constant_value(a);
            if (v == 0) continue;
            Vec3d ax = a.axis;
            const double n = std::sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
            for (int k = 0; k < 3; ++k) shift.p[k] += v * ax[k] / n;
        }
        u.origin = compose(u.origin, shift);
        if (driven < 0) {
            u.type = "fixed";
            return u;
        }
        const auto &a = j.spatial_transform[driven];
        const double s = unit_sign(a.function);
        const Vec3d axis = s > 0 ? a.axis : Vec3d{-a.axis[0], -a.axis[1], -a.axis[2]};
        one_dof(driven < 3 ? "revolute" : "prismatic", axis);
        return u;
    }

    void mimic_of_constraint(const ConstraintSpec &cs, const std::vector<UrdfJoint> &joints,
                             std::map<int, std::string> &mimic_of) const {
        if (!cs.enabled) {
            note("constraint '" + cs.name + "' is disabled and left out");
            return;
        }
        if (cs.type != ConstraintType::CoordinateCoupler)
            refuse("constraint '" + cs.name +
                   "': URDF has no constraints other than mimic joints (CoordinateCoupler)");
        auto joint_of = [&](int c) {
            for (std::size_t k = 0; k < joints.size(); ++k)
                if (joints[k].coordinate == c) return static_cast<int>(k);
            return -1;
        };
        const int dep = joint_of(cs.dependent_coordinate);
        const int ind =
            cs.independent_coordinates.size() == 1 ? joint_of(cs.independent_coordinates[0]) : -1;
        const FunctionPtr &f = cs.coupler_function;
        if (dep < 0 || ind < 0 || !f || f->kind() != "LinearFunction")
            refuse("constraint '" + cs.name +
                   "': a mimic joint needs a LinearFunction between two 1-dof joints");
        if (mimic_of.count(dep)) refuse("constraint '" + cs.name + "': a second mimic on a joint");
        const double offset = f->value(0.0), multiplier = f->value(1.0) - offset;
        mimic_of[dep] = "    <mimic joint=\"" + esc(joints[ind].name) + "\" multiplier=\"" +
                        num(multiplier) + "\" offset=\"" + num(offset) + "\"/>\n";
    }

    void write_link(std::ostringstream &o, int b) const {
        const BodySpec &body = spec_.bodies[b];
        const bool no_inertia = body.inertia == std::array<double, 6>{0, 0, 0, 0, 0, 0};
        if (body.mass == 0 && no_inertia) {
            o << "  <link name=\"" << esc(body.name) << "\"/>\n";
            return;
        }
        const Frame &T = link_frame_[b];
        const Vec3d com = in_link(b, body.mass_center);
        const auto in = rotate_inertia(transpose(T.R), body.inertia);
        o << "  <link name=\"" << esc(body.name) << "\">\n";
        o << "    <inertial>\n";
        o << "      <origin xyz=\"" << vec(com) << "\" rpy=\"0 0 0\"/>\n";
        o << "      <mass value=\"" << num(body.mass) << "\"/>\n";
        o << "      <inertia ixx=\"" << num(in[0]) << "\" ixy=\"" << num(in[3]) << "\" ixz=\""
          << num(in[4]) << "\" iyy=\"" << num(in[1]) << "\" iyz=\"" << num(in[5]) << "\" izz=\""
          << num(in[2]) << "\"/>\n";
        o << "    </inertial>\n";
        o << "  </link>\n";
    }

    void write_wrap(std::ostringstream &o, const WrapObjectSpec &w) const {
        static const char *types[4] = {"WrapCylinder", "WrapEllipsoid", "WrapSphere", "WrapTorus"};
        const char *type = types[static_cast<int>(w.type)];
        // Re-expressed only when the link frame moved (keeps the angles' bits otherwise).
        const bool moved = w.body > 0 && !is_identity(link_frame_[w.body]);
        const Placement p =
            moved ? to_placement(in_link(w.body, from_placement(w.placement))) : w.placement;
        o << "    <" << type << " name=\"" << esc(w.name) << "\">\n";
        o << "      <socket_frame>" << frame_path(w.body) << "</socket_frame>\n";
        o << "      <xyz_body_rotation>" << vec(p.xyz_body_rotation) << "</xyz_body_rotation>\n";
        o << "      <translation>" << vec(p.translation) << "</translation>\n";
        o << "      <active>" << (w.active ? "true" : "false") << "</active>\n";
        o << "      <quadrant>" << esc(w.quadrant) << "</quadrant>\n";
        switch (w.type) {
            case WrapType::Cylinder:
                o << "      <radius>" << num(w.radius) << "</radius>\n";
                o << "      <length>" << num(w.length) << "</length>\n";
                break;
            case WrapType::Sphere:
                o << "      <radius>" << num(w.radius) << "</radius>\n";
                break;
            case WrapType::Ellipsoid:
                o << "      <dimensions>" << vec(w.dimensions) << "</dimensions>\n";
                break;
            case WrapType::Torus:
                o << "      <inner_radius>" << num(w.inner_radius) << "</inner_radius>\n";
                o << "      <outer_radius>" << num(w.outer_radius) << "</outer_radius>\n";
                break;
        }
        o << "    </" << type << ">\n";
    }

    // Properties flattened with '.' back into nested elements.
    struct Node {
        std::string text;
        std::vector<std::pair<std::string, Node>> children;
        Node &child(const std::string &n) {
            for (auto &c : children)
                if (c.first == n) return c.second;
            children.push_back({n, Node{}});
            return children.back().second;
        }
    };
    static void write_node(std::ostringstream &o, const std::string &name, const Node &n,
                           int indent) {
        const std::string pad(indent, ' ');
        if (n.children.empty()) {
            o << pad << "<" << name << ">" << esc(n.text) << "</" << name << ">\n";
            return;
        }
        o << pad << "<" << name << ">\n";
        for (const auto &c : n.children) write_node(o, c.first, c.second, indent + 2);
        o << pad << "</" << name << ">\n";
    }

    void write_force(std::ostringstream &o, const ForceSpec &f) const {
        o << "    <" << f.type << " name=\"" << esc(f.name) << "\">\n";
        if (!f.applies_force) o << "      <appliesForce>false</appliesForce>\n";
        if (f.has_path) write_path(o, f);
        Node root;
        for (const auto &[key, value] : f.properties) {
            Node *n = &root;
            std::size_t start = 0;
            while (true) {
                const std::size_t dot = key.find('.', start);
                n = &n->child(key.substr(start, dot - start));
                if (dot == std::string::npos) break;
                start = dot + 1;
            }
            n->text = value;
        }
        for (const auto &c : root.children) write_node(o, c.first, c.second, 6);
        o << "    </" << f.type << ">\n";
    }

    void write_path(std::ostringstream &o, const ForceSpec &f) const {
        o << "      <GeometryPath name=\"geometrypath\">\n";
        o << "        <PathPointSet><objects>\n";
        for (const auto &p : f.path.points) {
            const char *type = p.type == PathPointType::Fixed         ? "PathPoint"
                               : p.type == PathPointType::Conditional ? "ConditionalPathPoint"
                                                                      : "MovingPathPoint";
            if (p.type == PathPointType::Moving)
                throw Error(spec_.source_file + ": " + f.type + " '" + f.name +
                            "': MovingPathPoint '" + p.name +
                            "' cannot be exported yet (its functions are not writable)");
            o << "          <" << type << " name=\"" << esc(p.name) << "\"><socket_parent_frame>"
              << frame_path(p.body) << "</socket_parent_frame><location>"
              << vec(in_link(p.body, p.location)) << "</location>";
            if (p.type == PathPointType::Conditional)
                o << "<socket_coordinate>" << esc(spec_.coordinates[p.coordinate].name)
                  << "</socket_coordinate><range>" << num(p.range_min) << " " << num(p.range_max)
                  << "</range>";
            o << "</" << type << ">\n";
        }
        o << "        </objects></PathPointSet>\n";
        if (!f.path.wraps.empty()) {
            static const char *methods[3] = {"hybrid", "midpoint", "axial"};
            o << "        <PathWrapSet><objects>\n";
            int k = 0;
            for (const auto &w : f.path.wraps)
                o << "          <PathWrap name=\"pathwrap" << ++k << "\"><wrap_object>"
                  << esc(spec_.wrap_objects[w.wrap_object].name) << "</wrap_object><method>"
                  << methods[static_cast<int>(w.method)] << "</method><range>" << w.range_begin
                  << " " << w.range_end << "</range></PathWrap>\n";
            o << "        </objects></PathWrapSet>\n";
        }
        o << "      </GeometryPath>\n";
    }

    const ModelSpec &spec_;
    std::vector<std::string> *notes_;
    std::vector<Frame> link_frame_;  // by body: the URDF link frame in the old body frame
    std::vector<int> joint_of_body_;
};

}  // namespace

std::string write_urdf(const ModelSpec &spec, std::string *sidecar_xml,
                       const std::string &urdf_file_name, std::vector<std::string> *notes) {
    Writer w(spec, notes);
    std::string urdf = w.urdf();
    if (sidecar_xml) *sidecar_xml = w.sidecar(urdf_file_name);
    return urdf;
}

}  // namespace sinew
