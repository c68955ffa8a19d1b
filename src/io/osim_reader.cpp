// OpenSim .osim reader. Two layouts share most of the element readers below:
//  - 4.0 (Version >= 40000): Ground, BodySet, JointSet whose joints name their frames through
//    sockets (offset frames in the joint's <frames>, or bodies by path), MarkerSet and path
//    points with socket_parent_frame, constraints with socket_* bodies or frames.
//  - 2.x/3.x (20302..30516): each Body holds its <Joint> (parent_body, location_in_parent,
//    orientation_in_parent, location, orientation) and the joint's CoordinateSet; path points
//    and markers name their <body>.
// Values absent from the file take OpenSim's class defaults. Visual-only elements are skipped;
// anything unknown that would change the dynamics is an error.
#include "io/osim_reader.h"

#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "io/osim_known_names.h"
#include "model/error.h"

namespace sinew {
namespace {

using Element = tinyxml2::XMLElement;

constexpr int kFirstOldVersion = 20302;
constexpr int kLastOldVersion = 30516;
constexpr int kFirstNewVersion = 40000;

// OpenSim's Coordinate default range.
constexpr double kDefaultRangeMin = -10.0;
constexpr double kDefaultRangeMax = 10.0;

// ---- small text helpers -----------------------------------------------------------------

std::string trim(const std::string &s) {
    const char *ws = " \t\r\n";
    const auto b = s.find_first_not_of(ws);
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(ws);
    return s.substr(b, e - b + 1);
}

// Whitespace runs collapsed to one space, ends trimmed.
std::string squeeze(const std::string &s) {
    std::string out;
    bool space = false;
    for (char c : s) {
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
            space = !out.empty();
        } else {
            if (space) out += ' ';
            out += c;
            space = false;
        }
    }
    return out;
}

std::vector<std::string> split_words(const std::string &s) {
    std::vector<std::string> words;
    std::istringstream in(s);
    std::string w;
    while (in >> w) words.push_back(w);
    return words;
}

std::string lower(std::string s) {
    for (char &c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string last_path_component(const std::string &path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Joins a socket path to the path of the component that owns the socket and removes "." and
// ".." steps; absolute paths (leading '/') ignore the context.
std::string resolve_path(const std::string &context, const std::string &path) {
    std::vector<std::string> parts;
    auto push = [&parts](const std::string &p) {
        std::string part;
        std::istringstream in(p);
        while (std::getline(in, part, '/')) {
            if (part.empty() || part == ".") continue;
            if (part == "..") {
                if (!parts.empty()) parts.pop_back();
            } else {
                parts.push_back(part);
            }
        }
    };
    if (path.empty() || path[0] != '/') push(context);
    push(path);
    std::string out;
    for (const auto &p : parts) out += "/" + p;
    return out.empty() ? "/" : out;
}

// ---- rotations (body-fixed X-Y-Z angles) ------------------------------------------------

using Mat3 = std::array<std::array<double, 3>, 3>;

Mat3 rotation_xyz(const Vec3d &a) {
    const double cx = std::cos(a[0]), sx = std::sin(a[0]);
    const double cy = std::cos(a[1]), sy = std::sin(a[1]);
    const double cz = std::cos(a[2]), sz = std::sin(a[2]);
    // Rx(a0) * Ry(a1) * Rz(a2)
    Mat3 r;
    r[0] = {cy * cz, -cy * sz, sy};
    r[1] = {cx * sz + sx * sy * cz, cx * cz - sx * sy * sz, -sx * cy};
    r[2] = {sx * sz - cx * sy * cz, sx * cz + cx * sy * sz, cx * cy};
    return r;
}

Vec3d angles_xyz(const Mat3 &r) {
    const double y = std::atan2(r[0][2], std::sqrt(r[0][0] * r[0][0] + r[0][1] * r[0][1]));
    if (std::sqrt(r[0][0] * r[0][0] + r[0][1] * r[0][1]) < 1e-12) {
        // Gimbal lock: put all of the remaining rotation on x.
        return {std::atan2(r[2][1], r[1][1]), y, 0.0};
    }
    return {std::atan2(-r[1][2], r[2][2]), y, std::atan2(-r[0][1], r[0][0])};
}

Mat3 multiply(const Mat3 &a, const Mat3 &b) {
    Mat3 c{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
    return c;
}

Vec3d rotate(const Mat3 &r, const Vec3d &v) {
    return {r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2]};
}

bool is_identity(const Placement &p) {
    for (int i = 0; i < 3; ++i)
        if (p.translation[i] != 0 || p.xyz_body_rotation[i] != 0) return false;
    return true;
}

// outer * inner: the placement of a frame given in `outer`'s frame, expressed in outer's base.
Placement compose(const Placement &outer, const Placement &inner) {
    if (is_identity(outer)) return inner;
    if (is_identity(inner)) return outer;
    const Mat3 ro = rotation_xyz(outer.xyz_body_rotation);
    Placement out;
    const Vec3d moved = rotate(ro, inner.translation);
    for (int i = 0; i < 3; ++i) out.translation[i] = outer.translation[i] + moved[i];
    out.xyz_body_rotation = angles_xyz(multiply(ro, rotation_xyz(inner.xyz_body_rotation)));
    return out;
}

Vec3d transform_point(const Placement &p, const Vec3d &v) {
    const Vec3d r = rotate(rotation_xyz(p.xyz_body_rotation), v);
    return {p.translation[0] + r[0], p.translation[1] + r[1], p.translation[2] + r[2]};
}

// ---- the reader ---------------------------------------------------------------------------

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

const std::set<std::string> &contact_geometry_types() {
    static const std::set<std::string> names = {
        "ContactHalfSpace", "ContactSphere", "ContactMesh",  "ContactEllipsoid",
        "ContactCylinder",  "ContactTorus",  "ContactBrick", "ContactGeometry"};
    return names;
}

bool is_function_type(const std::string &n) {
    return n == "Constant" || n == "LinearFunction" || n == "SimmSpline" ||
           n == "NaturalCubicSpline" || n == "PiecewiseLinearFunction" ||
           n == "PolynomialFunction" || n == "Polynomial" || n == "MultiplierFunction" ||
           n == "PiecewiseConstantFunction" || n == "Sine" || n == "StepFunction";
}

class Reader {
  public:
    Reader(std::string file, bool strict) : file_(std::move(file)), strict_(strict) {}

    // The sets of a muscle sidecar (see read_osim_component_sets): `spec` already holds the
    // bodies, joints and coordinates; frames are bodies named by /bodyset/NAME, NAME, /ground.
    ModelSpec read_sets(const Element *holder, ModelSpec spec) {
        spec_ = std::move(spec);
        FrameEntry gf;
        gf.body = 0;
        frames_["/ground"] = gf;
        frames_["/world"] = gf;
        for (const char *set : {"WrapObjectSet", "ForceSet", "MarkerSet"})
            if (const Element *e = holder->FirstChildElement(set)) report_unknown_children(e);
        if (!spec_.bodies.empty()) frames_["/" + spec_.bodies[0].name] = gf;
        if (spec_.find_body("world") < 0) frames_["/bodyset/world"] = gf;
        for (std::size_t b = 1; b < spec_.bodies.size(); ++b) {
            FrameEntry bf;
            bf.body = static_cast<int>(b);
            frames_["/bodyset/" + spec_.bodies[b].name] = bf;
        }
        if (const Element *objs = objects_of(holder->FirstChildElement("WrapObjectSet"))) {
            for (const Element *w = objs->FirstChildElement(); w; w = w->NextSiblingElement()) {
                const ResolvedFrame f =
                    socket_frame(w, "socket_frame", "/wrapobjectset/" + attr_name(w));
                WrapObjectSpec ws = wrap_object(w, f.body);
                ws.placement = compose(f.placement, ws.placement);
                for (const auto &other : spec_.wrap_objects)
                    if (other.name == ws.name) fail(w, "wrap object name is used twice");
                spec_.wrap_objects.push_back(ws);
            }
        }
        read_forces(holder, true);
        read_markers(holder, true);
        return std::move(spec_);
    }

    ModelSpec read(const std::string &xml) {
        tinyxml2::XMLDocument doc;
        const tinyxml2::XMLError rc = doc.Parse(xml.data(), xml.size());
        if (rc != tinyxml2::XML_SUCCESS) {
            std::ostringstream msg;
            msg << file_ << ":" << doc.ErrorLineNum() << ": not a readable XML document ("
                << tinyxml2::XMLDocument::ErrorIDToName(rc);
            const char *detail = doc.ErrorStr();
            if (detail && *detail) msg << ": " << detail;
            msg << ")";
            throw Error(msg.str());
        }
        const Element *root = doc.RootElement();
        if (!root || std::string(root->Name()) != "OpenSimDocument") {
            throw Error(file_ + ":" + std::to_string(root ? root->GetLineNum() : 1) +
                        ": root element must be OpenSimDocument, got '" +
                        (root ? root->Name() : "") + "'");
        }
        const char *version_text = root->Attribute("Version");
        int version = 0;
        if (!version_text || !parse_int(version_text, version))
            fail(root, std::string("missing or non-numeric Version attribute '") +
                           (version_text ? version_text : "") + "'");
        const bool new_layout = version >= kFirstNewVersion;
        if (!new_layout && (version < kFirstOldVersion || version > kLastOldVersion)) {
            fail(root, "unsupported document version " + std::to_string(version) +
                           " (supported: " + std::to_string(kFirstOldVersion) + ".." +
                           std::to_string(kLastOldVersion) +
                           " and >= " + std::to_string(kFirstNewVersion) + ")");
        }
        const Element *model = root->FirstChildElement("Model");
        if (!model) fail(root, "has no Model element");

        spec_.source_file = file_;
        spec_.file_version = version;
        spec_.name = attr_name(model);
        report_unknown_children(model);
        try {
            if (const Element *g = model->FirstChildElement("gravity"))
                spec_.gravity = vec3(model, g);
            if (new_layout) {
                read_new(model);
            } else {
                read_old(model);
            }
            read_common_sets(model, new_layout);
        } catch (const Error &e) {
            throw Error(with_unknown_elements(e.what()));
        }
        return std::move(spec_);
    }

  private:
    // ---- unknown elements (osim_known_names.h) ----

    // Warns of every unknown child element under `e`; with strict, they are an error.
    void report_unknown_children(const Element *e) {
        std::vector<std::string> unknown;
        osimnames::find_unknown_children(e, file_, unknown);
        if (unknown.empty()) return;
        if (strict_) {
            std::string msg = unknown.front() + " (strict: an error, not a warning)";
            for (std::size_t i = 1; i < unknown.size(); ++i) msg += "\n" + unknown[i];
            throw Error(msg);
        }
        for (const std::string &u : unknown) {
            spec_.warnings.push_back(u);
            unknown_elements_.push_back(u);
        }
    }

    // An error's message followed by the unknown elements met before it, which may explain
    // it (a misspelt <mass> makes the mass missing).
    std::string with_unknown_elements(const std::string &what) const {
        std::string msg = what;
        for (const std::string &u : unknown_elements_) msg += "\n  (" + u + ")";
        return msg;
    }

    // ---- errors ----

    static std::string attr_name(const Element *e) {
        const char *n = e->Attribute("name");
        return n ? n : "";
    }

    std::string where(const Element *e) const {
        return file_ + ":" + std::to_string(e->GetLineNum());
    }

    // "file:line: Element 'name': what"
    [[noreturn]] void fail(const Element *e, const std::string &what) const {
        std::string msg = where(e) + ": " + e->Name();
        const std::string name = attr_name(e);
        if (!name.empty()) msg += " '" + name + "'";
        throw Error(msg + ": " + what);
    }

    SourceLocation location(const Element *e) const { return {file_, e->GetLineNum()}; }

    // ---- scalar parsing ----

    static bool parse_int(const std::string &text, int &out) {
        const std::string t = trim(text);
        if (t.empty()) return false;
        const char *b = t.data();
        const char *e = b + t.size();
        if (*b == '+') ++b;
        auto [p, ec] = std::from_chars(b, e, out);
        return ec == std::errc() && p == e;
    }

    static bool parse_number(const std::string &word, double &out) {
        const char *b = word.data();
        const char *e = b + word.size();
        if (b != e && *b == '+') ++b;
        auto [p, ec] = std::from_chars(b, e, out);
        return ec == std::errc() && p == e;
    }

    static std::string text_of(const Element *e) {
        const char *t = e->GetText();
        return t ? trim(t) : "";
    }

    // All numbers in `e`'s text; `owner` is the object named in messages.
    std::vector<double> numbers(const Element *owner, const Element *e) const {
        std::vector<double> out;
        for (const auto &w : split_words(text_of(e))) {
            double v = 0;
            if (!parse_number(w, v))
                fail(owner, std::string(e->Name()) + " must be numeric, got '" + w + "'");
            if (!std::isfinite(v))
                fail(owner, std::string(e->Name()) + " must be finite, got '" + w + "'");
            out.push_back(v);
        }
        return out;
    }

    std::vector<double> numbers(const Element *owner, const Element *e, std::size_t count) const {
        std::vector<double> v = numbers(owner, e);
        if (v.size() != count) {
            fail(owner, std::string(e->Name()) + " must have " + std::to_string(count) +
                            " numbers, got " + std::to_string(v.size()) + " ('" + text_of(e) +
                            "')");
        }
        return v;
    }

    double number(const Element *owner, const Element *e) const { return numbers(owner, e, 1)[0]; }

    Vec3d vec3(const Element *owner, const Element *e) const {
        const auto v = numbers(owner, e, 3);
        return {v[0], v[1], v[2]};
    }

    double opt_number(const Element *owner, const char *tag, double fallback) const {
        const Element *e = owner->FirstChildElement(tag);
        return e ? number(owner, e) : fallback;
    }

    Vec3d opt_vec3(const Element *owner, const char *tag, const Vec3d &fallback) const {
        const Element *e = owner->FirstChildElement(tag);
        return e ? vec3(owner, e) : fallback;
    }

    bool opt_bool(const Element *owner, const char *tag, bool fallback) const {
        const Element *e = owner->FirstChildElement(tag);
        if (!e) return fallback;
        const std::string t = lower(text_of(e));
        if (t == "true" || t == "1") return true;
        if (t == "false" || t == "0") return false;
        fail(owner, std::string(tag) + " must be true or false, got '" + text_of(e) + "'");
    }

    std::string opt_text(const Element *owner, const char *tag, const std::string &fallback) const {
        const Element *e = owner->FirstChildElement(tag);
        return e ? text_of(e) : fallback;
    }

    static const Element *objects_of(const Element *set) {
        return set ? set->FirstChildElement("objects") : nullptr;
    }

    // ---- functions ----

    // A function element (Constant, LinearFunction, ...). `unit_linear` is set when it is a
    // LinearFunction of slope +-1 (OpenSim then calls the coordinate purely rotational or
    // translational).
    FunctionPtr function(const Element *e, bool *unit_linear = nullptr) const {
        const std::string type = e->Name();
        if (unit_linear) *unit_linear = false;
        try {
            if (type == "Constant") {
                return make_constant(opt_number(e, "value", 0.0));
            }
            if (type == "LinearFunction") {
                std::vector<double> c{1.0, 0.0};
                if (const Element *ce = e->FirstChildElement("coefficients")) c = numbers(e, ce, 2);
                if (unit_linear) *unit_linear = (c[0] == 1.0 || c[0] == -1.0);
                return make_linear(c[0], c[1]);
            }
            if (type == "SimmSpline" || type == "NaturalCubicSpline" ||
                type == "PiecewiseLinearFunction" || type == "PiecewiseConstantFunction") {
                const Element *xe = e->FirstChildElement("x");
                const Element *ye = e->FirstChildElement("y");
                if (!xe || !ye) fail(e, "needs both x and y");
                std::vector<double> x = numbers(e, xe), y = numbers(e, ye);
                if (x.size() != y.size())
                    fail(e, "x has " + std::to_string(x.size()) + " values but y has " +
                                std::to_string(y.size()));
                if (type == "PiecewiseLinearFunction")
                    return make_piecewise_linear(std::move(x), std::move(y));
                if (type == "PiecewiseConstantFunction")
                    return make_piecewise_constant(std::move(x), std::move(y));
                return make_natural_cubic_spline(std::move(x), std::move(y));
            }
            if (type == "PolynomialFunction" || type == "Polynomial") {
                const Element *ce = e->FirstChildElement("coefficients");
                if (!ce) fail(e, "needs coefficients");
                return make_polynomial(numbers(e, ce));
            }
            if (type == "Sine")
                return make_sine(opt_number(e, "amplitude", 1.0), opt_number(e, "omega", 1.0),
                                 opt_number(e, "phase", 0.0), opt_number(e, "offset", 0.0));
            if (type == "StepFunction")
                return make_step(opt_number(e, "transition_start_time", 0.99),
                                 opt_number(e, "transition_end_time", 1.01),
                                 opt_number(e, "start_value", 0.0),
                                 opt_number(e, "end_value", 1.0));
            if (type == "MultiplierFunction") {
                const Element *inner = function_child(e, "function");
                if (!inner) fail(e, "needs a function to scale");
                return make_multiplier(function(inner), opt_number(e, "scale", 1.0));
            }
        } catch (const Error &err) {
            const std::string what = err.what();
            if (what.rfind(file_ + ":", 0) == 0) throw;
            fail(e, what);
        }
        fail(e, "unsupported function type '" + type + "'");
    }

    // The function element held by property `tag` of `owner`: <tag><Type/></tag> (older files)
    // or <Type name="tag"/> (4.0).
    const Element *function_child(const Element *owner, const char *tag) const {
        if (const Element *wrapper = owner->FirstChildElement(tag)) {
            for (const Element *c = wrapper->FirstChildElement(); c; c = c->NextSiblingElement())
                if (is_function_type(c->Name())) return c;
            if (wrapper->FirstChildElement())
                fail(wrapper->FirstChildElement(), "unsupported function type");
            return nullptr;
        }
        const Element *unnamed = nullptr;
        for (const Element *c = owner->FirstChildElement(); c; c = c->NextSiblingElement()) {
            if (!is_function_type(c->Name())) continue;
            if (attr_name(c) == tag) return c;
            if (!unnamed) unnamed = c;
        }
        return unnamed;
    }

    // ---- bodies ----

    BodySpec body(const Element *e, bool old_layout) {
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

    // Simbody needs moments >= 0 that obey the triangle inequality (with a slack of
    // max moment * eps^(7/8)). Negative moments are an error here. A triangle-inequality
    // violation is what OpenSim repairs with a warning (released models have one, e.g. the
    // toes of leg6dof9musc): it substitutes a sphere-like inertia with every moment equal to
    // |(Ixx, Iyy, Izz)| / sqrt(3) and no products; so does this reader, recording a warning.
    // A massless body gets zero inertia, as in OpenSim.
    void check_inertia(const Element *e, BodySpec &b) {
        std::array<double, 6> &in = b.inertia;
        const double xx = in[0], yy = in[1], zz = in[2];
        const double slack =
            std::max(std::max(xx, yy), zz) * std::pow(2.220446049250313e-16, 0.875);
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
                                     values.str() +
                                     " violate the triangle inequality; replaced by " +
                                     fmt(moment) + " about each axis, as OpenSim does");
            in = {moment, moment, moment, 0, 0, 0};
            return;
        }
        check_inertia_products(e, in, slack);
    }

    // Simbody refuses a product of inertia larger than half the moment about the third axis
    // (|2 Ixy| <= Izz, |2 Ixz| <= Iyy, |2 Iyz| <= Ixx): no rigid body has one.
    void check_inertia_products(const Element *e, const std::array<double, 6> &in,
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

    void add_wrap_objects(const Element *holder, int body_index) {
        const Element *objs = objects_of(holder->FirstChildElement("WrapObjectSet"));
        if (!objs) return;
        for (const Element *w = objs->FirstChildElement(); w; w = w->NextSiblingElement())
            spec_.wrap_objects.push_back(wrap_object(w, body_index));
    }

    WrapObjectSpec wrap_object(const Element *w, int body_index) const {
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
            if (!(s.inner_radius > 0))
                fail(w, "inner_radius must be > 0, got " + fmt(s.inner_radius));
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
            fail(w, "quadrant must be all, x, -x, y, -y, z or -z, got '" +
                        opt_text(w, "quadrant", "") + "'");
        s.quadrant = q;
        return s;
    }

    static std::string fmt(double v) {
        std::ostringstream s;
        s.precision(17);
        s << v;
        return s.str();
    }

    // ---- coordinates and joints ----

    CoordinateSpec coordinate(const Element *e) {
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

    // OpenSim refuses a clamped coordinate whose default value lies outside its range by more
    // than sqrt(eps) (Coordinate::extendFinalizeFromProperties).
    void check_clamped_default(const Element *e, const CoordinateSpec &c) const {
        const double slack = 1.4901161193847656e-08;  // SimTK::SqrtEps
        if (c.default_value > c.range_min - slack && c.default_value < c.range_max + slack) return;
        std::ostringstream msg;
        msg.precision(15);
        msg << "clamped, but default_value " << c.default_value << " is outside its range ["
            << c.range_min << ", " << c.range_max << "]";
        fail(e, msg.str());
    }

    // prescribed_function (of time) and the prescribed flag. As in OpenSim, the flag without a
    // function prescribes nothing (recorded as a warning), and a locked coordinate is not
    // prescribed (the lock takes precedence).
    void read_prescribed(const Element *e, CoordinateSpec &c) {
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

    static bool joint_type(const std::string &name, JointType &out) {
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

    // Motion of each coordinate of a non-custom joint, in order.
    static std::vector<MotionType> fixed_motions(JointType t) {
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

    // Adds the joint's coordinates (declared as `coords`) and its spatial transform. The joint's
    // type, bodies and frames are already set.
    void finish_joint(const Element *e, JointSpec &j, const std::vector<const Element *> &coords) {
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

    // Reads a CustomJoint's SpatialTransform. Coordinates end up in the order they first appear
    // in the transform axes (as OpenSim 4 reorders them), followed by any unused ones; motion
    // types follow OpenSim's rule (a LinearFunction of slope +-1 on a rotation axis makes the
    // coordinate rotational, on a translation axis translational; otherwise coupled).
    void custom_transform(const Element *e, JointSpec &j, std::vector<CoordinateSpec> &declared,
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
                const double n =
                    std::sqrt(axis.axis[0] * axis.axis[0] + axis.axis[1] * axis.axis[1] +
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

    // ---- 4.0 layout ----

    void register_offset_frame(const Element *f, const std::string &owner_path) {
        if (std::string(f->Name()) != "PhysicalOffsetFrame")
            fail(f, "unsupported frame type '" + std::string(f->Name()) + "'");
        FrameEntry fe;
        fe.element = f;
        const std::string path = owner_path + "/" + attr_name(f);
        fe.owner_path = path;
        const Element *sp = f->FirstChildElement("socket_parent");
        if (!sp) fail(f, "has no socket_parent");
        fe.parent_socket = text_of(sp);
        fe.offset.translation = opt_vec3(f, "translation", {0, 0, 0});
        fe.offset.xyz_body_rotation = opt_vec3(f, "orientation", {0, 0, 0});
        frames_[path] = fe;
    }

    void register_frames_in(const Element *holder, const char *list, const std::string &path) {
        const Element *fl = holder->FirstChildElement(list);
        if (!fl) return;
        for (const Element *f = fl->FirstChildElement(); f; f = f->NextSiblingElement()) {
            if (osimnames::is_visual_element(f->Name())) continue;
            register_offset_frame(f, path);
        }
    }

    // Resolves `socket` (as written in element `user`, relative to `context`) to a body and
    // the placement of the named frame in that body.
    ResolvedFrame resolve_frame(const Element *user, const char *socket_tag,
                                const std::string &socket, const std::string &context,
                                int depth = 0) const {
        if (depth > 32) fail(user, std::string(socket_tag) + " '" + socket + "': frame cycle");
        std::string full = resolve_path(context, socket);
        auto it = frames_.find(full);
        // Lenient fallback for relative names: look next to each ancestor of the context too
        // (a sibling frame named without its "../").
        for (std::string up = context;
             it == frames_.end() && !socket.empty() && socket[0] != '/' && up.size() > 1;) {
            up = resolve_path(up, "..");
            it = frames_.find(resolve_path(up, socket));
        }
        if (it == frames_.end() && socket.find('/') == std::string::npos) {
            // A bare body name.
            const int b = spec_.find_body(socket);
            if (b >= 0) return {b, Placement{}};
        }
        if (it == frames_.end()) {
            const std::string last = last_path_component(socket);
            const int b = spec_.find_body(last);
            const bool body_path = b >= 0 && (full == "/bodyset/" + last || full == "/" + last);
            if (body_path) return {b, Placement{}};
            fail(user, std::string(socket_tag) + " '" + socket + "' names no body or frame");
        }
        const FrameEntry &fe = it->second;
        if (fe.body >= 0) return {fe.body, Placement{}};
        ResolvedFrame parent =
            resolve_frame(fe.element, "socket_parent", fe.parent_socket, fe.owner_path, depth + 1);
        parent.placement = compose(parent.placement, fe.offset);
        return parent;
    }

    ResolvedFrame socket_frame(const Element *user, const char *tag, const std::string &context,
                               bool required = true) const {
        const Element *s = user->FirstChildElement(tag);
        if (!s || text_of(s).empty()) {
            if (required) fail(user, std::string(tag) + " is missing");
            return {};
        }
        return resolve_frame(user, tag, text_of(s), context);
    }

    void read_new(const Element *model) {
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

    // ---- 2.x / 3.x layout ----

    void read_old(const Element *model) {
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

    // ---- sets common to both layouts ----

    int coordinate_by_reference(const Element *user, const char *tag,
                                const std::string &ref) const {
        const int c = spec_.find_coordinate(last_path_component(ref));
        if (c < 0) fail(user, std::string(tag) + " '" + ref + "' names no coordinate");
        return c;
    }

    // The body (and placement) an element is attached to: 4.0 socket_parent_frame or a
    // legacy <body>/<tag>.
    ResolvedFrame attachment(const Element *e, bool new_layout, const char *new_tag,
                             const char *old_tag, const std::string &context) const {
        if (new_layout && e->FirstChildElement(new_tag)) return socket_frame(e, new_tag, context);
        const Element *b = e->FirstChildElement(old_tag);
        if (!b) fail(e, std::string(new_layout ? new_tag : old_tag) + " is missing");
        const std::string name = text_of(b);
        if (new_layout) return resolve_frame(e, old_tag, name, context);
        const int bi = spec_.find_body(name);
        if (bi < 0) fail(e, std::string(old_tag) + " '" + name + "' names no body");
        return {bi, Placement{}};
    }

    void read_common_sets(const Element *model, bool new_layout) {
        read_constraints(model, new_layout);
        read_forces(model, new_layout);
        read_markers(model, new_layout);
        if (const Element *objs = objects_of(model->FirstChildElement("ContactGeometrySet")))
            read_contact_geometry(objs, new_layout);
        if (const Element *objs = objects_of(model->FirstChildElement("ControllerSet")))
            read_controllers(objs);
        // Probes only report (metabolic power, ...); they change no dynamics.
        if (const Element *objs = objects_of(model->FirstChildElement("ProbeSet")))
            for (const Element *p = objs->FirstChildElement(); p; p = p->NextSiblingElement())
                spec_.warnings.push_back(where(p) + ": " + p->Name() + " '" + attr_name(p) +
                                         "': ignored (probes are not computed)");
    }

    // Controllers as OpenSim 4 reads them: actuators named by actuator_list (before 4.6, "ALL"
    // for every actuator) or socket_actuators (paths); a PrescribedController's i-th function
    // drives its i-th actuator. The plant builds PrescribedControllers and refuses (or, with
    // controllers=off, drops) the rest.
    void read_controllers(const Element *objs) {
        for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
            ControllerSpec cs;
            cs.type = c->Name();
            cs.name = attr_name(c);
            cs.where = location(c);
            cs.enabled = opt_bool(c, "enabled", true) && !opt_bool(c, "isDisabled", false);
            const char *list_tag =
                c->FirstChildElement("socket_actuators") ? "socket_actuators" : "actuator_list";
            for (const std::string &a : split_words(opt_text(c, list_tag, "")))
                cs.actuators.push_back(last_path_component(a));
            if (cs.actuators.size() == 1 && lower(cs.actuators[0]) == "all") {
                cs.actuators.clear();
                for (const ForceSpec &f : spec_.forces)
                    if (f.is_muscle || f.type.find("Actuator") != std::string::npos)
                        cs.actuators.push_back(f.name);
            }
            if (cs.type == "PrescribedController") {
                if (!opt_text(c, "controls_file", "").empty())
                    fail(c,
                         "controls_file is unsupported (give the controls through the "
                         "setup's controls file instead)");
                const Element *set = c->FirstChildElement("FunctionSet");
                if (!set) set = c->FirstChildElement("ControlFunctions");
                if (set && set->FirstChildElement("FunctionSet"))
                    set = set->FirstChildElement("FunctionSet");
                if (const Element *fobjs = objects_of(set))
                    for (const Element *f = fobjs->FirstChildElement(); f;
                         f = f->NextSiblingElement())
                        cs.functions.push_back(function(f));
                if (cs.functions.size() != cs.actuators.size())
                    fail(c, "has " + std::to_string(cs.functions.size()) +
                                " control functions for " + std::to_string(cs.actuators.size()) +
                                " actuators");
                for (const std::string &a : cs.actuators)
                    if (spec_.find_force(a) < 0)
                        fail(c, "actuator '" + a + "' is not in the model's ForceSet");
            }
            spec_.controllers.push_back(std::move(cs));
        }
    }

    void read_markers(const Element *model, bool new_layout) {
        const Element *objs = objects_of(model->FirstChildElement("MarkerSet"));
        if (!objs) return;
        for (const Element *m = objs->FirstChildElement("Marker"); m;
             m = m->NextSiblingElement("Marker")) {
            MarkerSpec ms;
            ms.name = attr_name(m);
            const ResolvedFrame f =
                attachment(m, new_layout, "socket_parent_frame", "body", "/markerset/" + ms.name);
            ms.body = f.body;
            ms.location = transform_point(f.placement, opt_vec3(m, "location", {0, 0, 0}));
            spec_.markers.push_back(ms);
        }
    }

    void read_constraints(const Element *model, bool new_layout) {
        const Element *objs = objects_of(model->FirstChildElement("ConstraintSet"));
        if (!objs) return;
        for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
            ConstraintSpec cs;
            cs.name = attr_name(c);
            cs.where = location(c);
            cs.enabled = opt_bool(c, "isEnforced", true) && !opt_bool(c, "isDisabled", false);
            const std::string type = c->Name();
            const std::string path = "/constraintset/" + cs.name;
            auto attach = [&](const char *new_tag, const char *old_tag, const char *loc_tag,
                              int &body, Vec3d &point) {
                const ResolvedFrame f = attachment(c, new_layout, new_tag, old_tag, path);
                body = f.body;
                point = transform_point(f.placement, opt_vec3(c, loc_tag, {0, 0, 0}));
                return f;
            };
            if (type == "PointOnLineConstraint") {
                cs.type = ConstraintType::PointOnLine;
                const ResolvedFrame lf =
                    attach("socket_line_body", "line_body", "point_on_line", cs.body1, cs.point1);
                attach("socket_follower_body", "follower_body", "point_on_follower", cs.body2,
                       cs.point2);
                cs.line_direction = rotate(rotation_xyz(lf.placement.xyz_body_rotation),
                                           opt_vec3(c, "line_direction_vec", {1, 0, 0}));
                const auto &d = cs.line_direction;
                if (!(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0))
                    fail(c, "line_direction_vec must be nonzero");
            } else if (type == "PointConstraint" || type == "ConstantDistanceConstraint") {
                cs.type = type == "PointConstraint" ? ConstraintType::Point
                                                    : ConstraintType::ConstantDistance;
                attach("socket_body_1", "body_1", "location_body_1", cs.body1, cs.point1);
                attach("socket_body_2", "body_2", "location_body_2", cs.body2, cs.point2);
                if (cs.type == ConstraintType::ConstantDistance) {
                    cs.distance = opt_number(c, "constant_distance", 0.0);
                    if (cs.distance < 0)
                        fail(c, "constant_distance must be >= 0, got " + fmt(cs.distance));
                }
            } else if (type == "WeldConstraint") {
                cs.type = ConstraintType::Weld;
                if (new_layout && c->FirstChildElement("socket_frame1")) {
                    const ResolvedFrame f1 = socket_frame(c, "socket_frame1", path);
                    const ResolvedFrame f2 = socket_frame(c, "socket_frame2", path);
                    cs.body1 = f1.body;
                    cs.frame1 = f1.placement;
                    cs.body2 = f2.body;
                    cs.frame2 = f2.placement;
                } else {
                    const ResolvedFrame f1 =
                        attachment(c, new_layout, "socket_body_1", "body_1", path);
                    const ResolvedFrame f2 =
                        attachment(c, new_layout, "socket_body_2", "body_2", path);
                    Placement p1, p2;
                    p1.translation = opt_vec3(c, "location_body_1", {0, 0, 0});
                    p1.xyz_body_rotation = opt_vec3(c, "orientation_body_1", {0, 0, 0});
                    p2.translation = opt_vec3(c, "location_body_2", {0, 0, 0});
                    p2.xyz_body_rotation = opt_vec3(c, "orientation_body_2", {0, 0, 0});
                    cs.body1 = f1.body;
                    cs.frame1 = compose(f1.placement, p1);
                    cs.body2 = f2.body;
                    cs.frame2 = compose(f2.placement, p2);
                }
            } else if (type == "CoordinateCouplerConstraint") {
                cs.type = ConstraintType::CoordinateCoupler;
                const Element *fe = function_child(c, "coupled_coordinates_function");
                if (!fe) fail(c, "coupled_coordinates_function is missing");
                cs.coupler_function = function(fe);
                const double scale = opt_number(c, "scale_factor", 1.0);
                if (scale != 1.0) cs.coupler_function = make_multiplier(cs.coupler_function, scale);
                const auto names = split_words(opt_text(c, "independent_coordinate_names", ""));
                if (names.size() != 1)
                    fail(c, "needs exactly one independent coordinate, got '" +
                                opt_text(c, "independent_coordinate_names", "") + "'");
                for (const auto &n : names)
                    cs.independent_coordinates.push_back(
                        coordinate_by_reference(c, "independent_coordinate_names", n));
                cs.dependent_coordinate = coordinate_by_reference(
                    c, "dependent_coordinate_name", opt_text(c, "dependent_coordinate_name", ""));
            } else {
                fail(c, "unsupported constraint type '" + type + "'");
            }
            if ((cs.body1 >= 0 || cs.body2 >= 0) && cs.body1 == cs.body2)
                fail(c, "both sides are on the same body");
            spec_.constraints.push_back(std::move(cs));
        }
    }

    void read_forces(const Element *model, bool new_layout) {
        const Element *objs = objects_of(model->FirstChildElement("ForceSet"));
        if (!objs) return;
        for (const Element *f = objs->FirstChildElement(); f; f = f->NextSiblingElement()) {
            ForceSpec fs;
            fs.type = f->Name();
            fs.name = attr_name(f);
            fs.where = location(f);
            fs.is_muscle = fs.type.find("Muscle") != std::string::npos;
            fs.applies_force =
                opt_bool(f, "appliesForce", true) && !opt_bool(f, "isDisabled", false);
            if (spec_.find_force(fs.name) >= 0 && !fs.name.empty())
                fail(f, "force name is used twice");
            const std::string force_path = "/forceset/" + fs.name;
            // Offset frames a force owns (4.0 BushingForce <frames>), for its sockets.
            if (new_layout) register_frames_in(f, "frames", force_path);
            for (const Element *c = f->FirstChildElement(); c; c = c->NextSiblingElement()) {
                const std::string n = c->Name();
                if (n == "appliesForce" || n == "isDisabled" || n == "frames") continue;
                if (n == "GeometryPath") {
                    fs.has_path = true;
                    fs.path = geometry_path(c, new_layout, force_path);
                    continue;
                }
                if (n == "contact_parameters") {  // 3.x: <contact_parameters><...Set>
                    read_contact_parameters(c, fs);
                    continue;
                }
                if (is_contact_parameters_set(c)) {  // 4.x: <...Set name="contact_parameters">
                    read_contact_parameter_objects(c, fs);
                    continue;
                }
                if (read_function_property(c, fs)) continue;
                flatten(c, "", fs.properties);
            }
            read_force_attachments(f, new_layout, force_path, fs);
            spec_.forces.push_back(std::move(fs));
        }
    }

    // The bodies and frames of the force elements the plant builds (see ForceAttachmentSpec).
    void read_force_attachments(const Element *f, bool new_layout, const std::string &path,
                                ForceSpec &fs) const {
        struct Socket {
            const char *type, *name, *old_name;
        };
        static const Socket sockets[] = {
            {"PointToPointSpring", "body1", "body1"}, {"PointToPointSpring", "body2", "body2"},
            {"TorqueActuator", "bodyA", "bodyA"},     {"TorqueActuator", "bodyB", "bodyB"},
            {"PointActuator", "body", "body"},        {"BushingForce", "frame1", "body_1"},
            {"BushingForce", "frame2", "body_2"}};
        for (const Socket &sk : sockets) {
            if (fs.type != sk.type) continue;
            const std::string new_tag = std::string("socket_") + sk.name;
            const Element *named = f->FirstChildElement(new_tag.c_str());
            if (!named) named = f->FirstChildElement(sk.old_name);
            // An absent optional body (TorqueActuator bodyB) is left out; the plant checks.
            if (!named || text_of(named).empty()) continue;
            ForceAttachmentSpec a;
            a.socket = sk.name;
            const ResolvedFrame r = attachment(f, new_layout, new_tag.c_str(), sk.old_name, path);
            a.body = r.body;
            a.placement = r.placement;
            if (fs.type == "BushingForce" && !f->FirstChildElement(new_tag.c_str())) {
                // 3.x: the bushing frames are offsets given beside the body names.
                const std::string k = sk.name[5] == '1' ? "1" : "2";
                Placement offset;
                offset.translation = opt_vec3(f, ("location_body_" + k).c_str(), {0, 0, 0});
                offset.xyz_body_rotation =
                    opt_vec3(f, ("orientation_body_" + k).c_str(), {0, 0, 0});
                a.placement = compose(a.placement, offset);
            }
            fs.attachments.push_back(a);
        }
    }

    // HuntCrossleyForce::ContactParametersSet, ElasticFoundationForce::ContactParametersSet.
    static bool is_contact_parameters_set(const Element *e) {
        const std::string n = e->Name();
        const std::string suffix = "::ContactParametersSet";
        return n.size() > suffix.size() &&
               n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
    }

    // A force property that holds a function: 4.0 <SimmSpline name="tendon_force_length_curve">,
    // or 3.x <tendon_force_length_curve><SimmSpline>; stored under the property's name.
    bool read_function_property(const Element *c, ForceSpec &fs) const {
        if (is_function_type(c->Name()) && !attr_name(c).empty()) {
            fs.functions[attr_name(c)] = function(c);
            return true;
        }
        const Element *inner = c->FirstChildElement();
        if (inner && !inner->NextSiblingElement() && is_function_type(inner->Name())) {
            fs.functions[c->Name()] = function(inner);
            return true;
        }
        return false;
    }

    void read_contact_parameters(const Element *holder, ForceSpec &fs) const {
        for (const Element *set = holder->FirstChildElement(); set; set = set->NextSiblingElement())
            read_contact_parameter_objects(set, fs);
    }

    void read_contact_parameter_objects(const Element *set, ForceSpec &fs) const {
        const Element *objs = objects_of(set);
        if (!objs) return;
        for (const Element *p = objs->FirstChildElement(); p; p = p->NextSiblingElement()) {
            ContactParametersSpec cp;
            cp.geometry = split_words(opt_text(p, "geometry", ""));
            cp.stiffness = opt_number(p, "stiffness", 0.0);
            cp.dissipation = opt_number(p, "dissipation", 0.0);
            cp.static_friction = opt_number(p, "static_friction", 0.0);
            cp.dynamic_friction = opt_number(p, "dynamic_friction", 0.0);
            cp.viscous_friction = opt_number(p, "viscous_friction", 0.0);
            fs.contact_parameters.push_back(std::move(cp));
        }
    }

    void read_contact_geometry(const Element *objs, bool new_layout) {
        for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
            if (!contact_geometry_types().count(c->Name()))
                fail(c, "unsupported contact geometry type '" + std::string(c->Name()) + "'");
            ContactGeometrySpec g;
            g.name = attr_name(c);
            g.type_name = c->Name();
            g.where = location(c);
            g.type = g.type_name == "ContactSphere"      ? ContactGeometryType::Sphere
                     : g.type_name == "ContactHalfSpace" ? ContactGeometryType::HalfSpace
                     : g.type_name == "ContactMesh"      ? ContactGeometryType::Mesh
                                                         : ContactGeometryType::Other;
            const std::string path = "/contactgeometryset/" + g.name;
            const ResolvedFrame r = attachment(c, new_layout, "socket_frame", "body_name", path);
            Placement local;
            local.translation = opt_vec3(c, "location", {0, 0, 0});
            local.xyz_body_rotation = opt_vec3(c, "orientation", {0, 0, 0});
            g.body = r.body;
            g.placement = compose(r.placement, local);
            if (g.type == ContactGeometryType::Sphere) {
                g.radius = opt_number(c, "radius", 0.0);
                if (!(g.radius > 0)) fail(c, "radius must be > 0, got " + fmt(g.radius));
            }
            if (g.type == ContactGeometryType::Mesh) {
                // Relative to the model file's folder, as OpenSim looks first. (A mesh no force
                // uses may lack one; the plant checks the ones it builds.)
                g.mesh_file = opt_text(c, "filename", "");
                const auto slash = file_.find_last_of('/');
                if (!g.mesh_file.empty() && g.mesh_file[0] != '/' && slash != std::string::npos)
                    g.mesh_file = file_.substr(0, slash + 1) + g.mesh_file;
            }
            spec_.contact_geometry.push_back(std::move(g));
        }
    }

    static void flatten(const Element *e, const std::string &prefix,
                        std::map<std::string, std::string> &out) {
        const std::string n = e->Name();
        if (osimnames::is_visual_element(n)) return;
        const std::string key = prefix.empty() ? n : prefix + "." + n;
        if (!e->FirstChildElement()) {
            out[key] = squeeze(e->GetText() ? e->GetText() : "");
            return;
        }
        for (const Element *c = e->FirstChildElement(); c; c = c->NextSiblingElement())
            flatten(c, key, out);
    }

    GeometryPathSpec geometry_path(const Element *gp, bool new_layout, const std::string &owner) {
        GeometryPathSpec path;
        const std::string context = owner + "/" + attr_name(gp);
        const Element *pts = objects_of(gp->FirstChildElement("PathPointSet"));
        if (pts) {
            for (const Element *p = pts->FirstChildElement(); p; p = p->NextSiblingElement())
                path.points.push_back(path_point(p, new_layout, context));
        }
        if (path.points.size() < 2)
            fail(gp, "a path needs at least 2 points, got " + std::to_string(path.points.size()));
        const Element *wraps = objects_of(gp->FirstChildElement("PathWrapSet"));
        if (wraps) {
            for (const Element *w = wraps->FirstChildElement(); w; w = w->NextSiblingElement()) {
                if (std::string(w->Name()) != "PathWrap") fail(w, "unexpected in PathWrapSet");
                PathWrapSpec ws;
                const std::string obj = opt_text(w, "wrap_object", "");
                for (std::size_t i = 0; i < spec_.wrap_objects.size(); ++i)
                    if (spec_.wrap_objects[i].name == obj) ws.wrap_object = static_cast<int>(i);
                if (ws.wrap_object < 0) fail(w, "wrap_object '" + obj + "' names no wrap object");
                const std::string method = lower(opt_text(w, "method", "hybrid"));
                if (method == "hybrid") {
                    ws.method = WrapMethod::Hybrid;
                } else if (method == "midpoint") {
                    ws.method = WrapMethod::Midpoint;
                } else if (method == "axial") {
                    ws.method = WrapMethod::Axial;
                } else {
                    fail(w, "method must be hybrid, midpoint or axial, got '" +
                                opt_text(w, "method", "") + "'");
                }
                if (const Element *r = w->FirstChildElement("range")) {
                    const auto v = numbers(w, r, 2);
                    int a = static_cast<int>(v[0]), b = static_cast<int>(v[1]);
                    if (a != v[0] || b != v[1])
                        fail(w, "range must be whole numbers, got '" + text_of(r) + "'");
                    const int n = static_cast<int>(path.points.size());
                    const bool all = a == -1 && b == -1;
                    if (!all && (a < 1 || b < 1 || a > n || b > n || a > b))
                        fail(w, "range '" + text_of(r) +
                                    "' must be -1 -1 or 1-based point "
                                    "indices within 1.." +
                                    std::to_string(n));
                    ws.range_begin = a;
                    ws.range_end = b;
                }
                path.wraps.push_back(ws);
            }
        }
        return path;
    }

    PathPointSpec path_point(const Element *p, bool new_layout, const std::string &context) {
        PathPointSpec pp;
        pp.name = attr_name(p);
        pp.where = location(p);
        const std::string type = p->Name();
        if (type == "PathPoint") {
            pp.type = PathPointType::Fixed;
        } else if (type == "ConditionalPathPoint") {
            pp.type = PathPointType::Conditional;
        } else if (type == "MovingPathPoint") {
            pp.type = PathPointType::Moving;
        } else {
            fail(p, "unsupported path point type '" + type + "'");
        }
        const std::string own = context + "/" + pp.name;
        const ResolvedFrame f = attachment(p, new_layout, "socket_parent_frame", "body", own);
        pp.body = f.body;
        pp.location = opt_vec3(p, "location", {0, 0, 0});
        if (pp.type == PathPointType::Conditional) {
            const char *tag = new_layout && p->FirstChildElement("socket_coordinate")
                                  ? "socket_coordinate"
                                  : "coordinate";
            pp.coordinate = coordinate_by_reference(p, tag, opt_text(p, tag, ""));
            const Element *r = p->FirstChildElement("range");
            if (!r) fail(p, "range is missing");
            const auto v = numbers(p, r, 2);
            pp.range_min = v[0];
            pp.range_max = v[1];
        } else if (pp.type == PathPointType::Moving) {
            static const char *loc_tags[3] = {"x_location", "y_location", "z_location"};
            static const char *new_tags[3] = {"socket_x_coordinate", "socket_y_coordinate",
                                              "socket_z_coordinate"};
            static const char *old_tags[3] = {"x_coordinate", "y_coordinate", "z_coordinate"};
            for (int i = 0; i < 3; ++i) {
                const Element *fe = function_child(p, loc_tags[i]);
                if (!fe) continue;
                pp.moving_functions[i] = function(fe);
                const char *tag =
                    new_layout && p->FirstChildElement(new_tags[i]) ? new_tags[i] : old_tags[i];
                pp.moving_coordinates[i] = coordinate_by_reference(p, tag, opt_text(p, tag, ""));
            }
            if (!is_identity(f.placement))
                fail(p, "moving path points on offset frames are unsupported");
        }
        pp.location = transform_point(f.placement, pp.location);
        return pp;
    }

    std::string file_;
    bool strict_ = false;
    std::vector<std::string> unknown_elements_;
    ModelSpec spec_;
    std::map<std::string, FrameEntry> frames_;
};

}  // namespace

ModelSpec read_osim_component_sets(const tinyxml2::XMLElement *holder, const std::string &file,
                                   ModelSpec spec) {
    Reader reader(file, false);
    return reader.read_sets(holder, std::move(spec));
}

ModelSpec read_osim_string(const std::string &xml, const std::string &name_for_messages,
                           bool strict) {
    Reader reader(name_for_messages, strict);
    return reader.read(xml);
}

ModelSpec read_osim_file(const std::string &path, bool strict) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open model file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path + ": cannot read model file");
    return read_osim_string(text.str(), path, strict);
}

}  // namespace sinew
