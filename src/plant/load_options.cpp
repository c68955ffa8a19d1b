#include "plant/load_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "io/io_text.h"
#include "io/osim_known_names.h"
#include "model/error.h"

namespace sinew {

namespace {
std::string trim(std::string s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.erase(s.begin());
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
    return s;
}

// Which of two words an option's value is (0 or 1); anything else is an error naming both.
int choice(const std::string &key, const std::string &value, const char *first,
           const char *second) {
    if (value == first) return 0;
    if (value == second) return 1;
    throw Error("load options: " + key + " must be " + first + " or " + second + ", got '" + value +
                "'");
}
// set=ELEMENT.PROPERTY=VALUE: both parts present.
PropertyOverride parse_override(const std::string &text) {
    const auto eq = text.find('=');
    PropertyOverride o;
    o.path = trim(text.substr(0, eq));
    if (eq != std::string::npos) o.value = trim(text.substr(eq + 1));
    if (eq == std::string::npos || o.path.find('.') == std::string::npos || o.value.empty())
        throw Error("load options: set needs ELEMENT.PROPERTY=VALUE, got '" + text + "'");
    return o;
}

std::string override_text(const PropertyOverride &o) {
    return "load options: set=" + o.path + "=" + o.value;
}

double finite_number(const PropertyOverride &o) {
    double v = 0;
    if (!iotext::parse_double(o.value, v) || !std::isfinite(v))
        throw Error(override_text(o) + ": '" + o.value + "' is not a finite number");
    return v;
}

bool flag_value(const PropertyOverride &o) {
    if (o.value == "true") return true;
    if (o.value == "false") return false;
    throw Error(override_text(o) + ": '" + o.value + "' must be true or false");
}

std::string joined(const std::vector<std::string> &names) {
    std::string out;
    for (const auto &n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

// A force property, or CURVE.PROPERTY of a curve the force type reads.
bool force_reads(const std::string &type, const std::string &property) {
    const auto dot = property.find('.');
    const std::vector<std::string> known = osimnames::read_children(type);
    const std::string head = property.substr(0, dot);
    if (std::find(known.begin(), known.end(), head) == known.end()) return false;
    if (dot == std::string::npos) return head != "GeometryPath";
    const std::vector<std::string> inner = osimnames::read_children(head);
    return std::find(inner.begin(), inner.end(), property.substr(dot + 1)) != inner.end();
}

void set_force_property(ForceSpec &f, const std::string &property, const PropertyOverride &o) {
    if (!force_reads(f.type, property)) {
        std::vector<std::string> known = osimnames::read_children(f.type);
        known.erase(std::remove(known.begin(), known.end(), "GeometryPath"), known.end());
        throw Error(override_text(o) + ": " + f.type + " '" + f.name + "' has no property '" +
                    property + "'" + (known.empty() ? "" : " (known: " + joined(known) + ")"));
    }
    if (o.value != "true" && o.value != "false") finite_number(o);
    f.properties[property] = o.value;
}

void set_coordinate_property(CoordinateSpec &c, const std::string &property,
                             const PropertyOverride &o) {
    if (property == "default_value") {
        c.default_value = finite_number(o);
    } else if (property == "default_speed") {
        c.default_speed = finite_number(o);
    } else if (property == "range_min") {
        c.range_min = finite_number(o);
    } else if (property == "range_max") {
        c.range_max = finite_number(o);
    } else if (property == "clamped") {
        c.clamped = flag_value(o);
    } else if (property == "locked") {
        c.locked = flag_value(o);
    } else {
        throw Error(override_text(o) + ": coordinate '" + c.name + "' has no property '" +
                    property +
                    "' (known: default_value, default_speed, range_min, range_max, clamped, "
                    "locked)");
    }
    if (!(c.range_min <= c.range_max))
        throw Error(override_text(o) + ": coordinate '" + c.name + "' range_min " +
                    std::to_string(c.range_min) + " is above range_max " +
                    std::to_string(c.range_max));
    if (c.clamped && (c.default_value < c.range_min || c.default_value > c.range_max))
        throw Error(override_text(o) + ": coordinate '" + c.name + "' is clamped and its " +
                    "default_value " + std::to_string(c.default_value) + " is outside [" +
                    std::to_string(c.range_min) + ", " + std::to_string(c.range_max) + "]");
}

void set_body_property(BodySpec &b, const std::string &property, const PropertyOverride &o) {
    if (property != "mass")
        throw Error(override_text(o) + ": body '" + b.name + "' has no property '" + property +
                    "' (known: mass)");
    const double m = finite_number(o);
    if (!(m > 0))
        throw Error(override_text(o) + ": body '" + b.name + "' mass must be > 0, got '" + o.value +
                    "'");
    b.mass = m;
}

// Tries ELEMENT.PROPERTY split at each dot in turn (an element name may hold dots).
bool apply_one(ModelSpec &spec, const PropertyOverride &o) {
    for (auto dot = o.path.find('.'); dot != std::string::npos; dot = o.path.find('.', dot + 1)) {
        const std::string element = o.path.substr(0, dot), property = o.path.substr(dot + 1);
        if (property.empty()) break;
        if (int f = spec.find_force(element); f >= 0) {
            set_force_property(spec.forces[static_cast<std::size_t>(f)], property, o);
            return true;
        }
        if (int c = spec.find_coordinate(element); c >= 0) {
            set_coordinate_property(spec.coordinates[static_cast<std::size_t>(c)], property, o);
            return true;
        }
        if (int b = spec.find_body(element); b > 0) {  // ground has no mass to set
            set_body_property(spec.bodies[static_cast<std::size_t>(b)], property, o);
            return true;
        }
    }
    return false;
}

}  // namespace

void apply_property_overrides(ModelSpec &spec, const LoadOptions &options) {
    for (const PropertyOverride &o : options.overrides)
        if (!apply_one(spec, o))
            throw Error(override_text(o) + ": " +
                        (spec.source_file.empty() ? std::string("the model") : spec.source_file) +
                        " has no force, coordinate or body '" + o.path.substr(0, o.path.find('.')) +
                        "'");
}

namespace {

LoadOptions::Controllers parse_controllers(const std::string &value) {
    if (value == "on") return LoadOptions::Controllers::On;
    if (value == "off") return LoadOptions::Controllers::Off;
    if (value == "prescribed") return LoadOptions::Controllers::PrescribedOnly;
    throw Error("load options: controllers must be on, off or prescribed, got '" + value + "'");
}

// gravity=gx,gy,gz
void parse_gravity(const std::string &value, LoadOptions &o) {
    std::stringstream g(value);
    std::string part;
    int k = 0;
    while (std::getline(g, part, ',')) {
        if (k >= 3) break;
        part = trim(part);
        double v = 0;
        if (!iotext::parse_double(part, v) || !std::isfinite(v))
            throw Error("load options: gravity component '" + part + "' is not a number");
        o.gravity[k++] = v;
    }
    if (k != 3 || std::getline(g, part, ','))
        throw Error("load options: gravity needs three components gx,gy,gz, got '" + value + "'");
    o.override_gravity = true;
}

// An external force's point, "x,y,z".
void parse_force_point(const std::string &part, ExternalLoadSpec &load) {
    std::stringstream xyz(part);
    std::string v;
    int k = 0;
    while (std::getline(xyz, v, ',')) {
        v = trim(v);
        double d = 0;
        if (k >= 3 || !iotext::parse_double(v, d) || !std::isfinite(d))
            throw Error("load options: external_force point '" + part + "' is not x,y,z");
        load.point[k++] = d;
    }
    if (k != 3) throw Error("load options: external_force point '" + part + "' is not x,y,z");
}

// BODY[@x,y,z][@ground|@body][@torque]: force inputs on BODY at a fixed point. The second load
// on a body is named BODY_2, and so on.
ExternalLoadSpec parse_external_force(const std::string &value,
                                      const std::vector<ExternalLoadSpec> &earlier) {
    std::stringstream parts(value);
    std::string part;
    ExternalLoadSpec load;
    std::getline(parts, load.body, '@');
    load.body = trim(load.body);
    if (load.body.empty())
        throw Error("load options: external_force needs a body name, got '" + value + "'");
    while (std::getline(parts, part, '@')) {
        part = trim(part);
        if (part == "ground") {
            load.force_in_ground = true;
            load.torque_in_ground = true;
        } else if (part == "body") {
            load.force_in_ground = false;
            load.torque_in_ground = false;
        } else if (part == "torque") {
            load.has_torque = true;
        } else {
            parse_force_point(part, load);
        }
    }
    load.name = load.body;
    int same = 0;
    for (const auto &l : earlier) same += l.body == load.body;
    if (same > 0) load.name += "_" + std::to_string(same + 1);
    return load;
}

// One key=value item into o.
void apply_load_option(const std::string &key, const std::string &value, LoadOptions &o) {
    if (key == "muscles") {
        o.muscles = choice(key, value, "on", "off") == 0;
    } else if (key == "controllers") {
        o.controllers = parse_controllers(value);
    } else if (key == "thelen") {
        o.thelen_deprecated = choice(key, value, "modern", "deprecated") == 1;
    } else if (key == "gravity") {
        parse_gravity(value, o);
    } else if (key == "external_force") {
        o.external_loads.push_back(parse_external_force(value, o.external_loads));
    } else if (key == "cylinder_wrap") {
        o.cylinder_geodesic = choice(key, value, "opensim", "geodesic") == 1;
    } else if (key == "ellipsoid_wrap") {
        o.ellipsoid_geodesic = choice(key, value, "opensim", "geodesic") == 1;
    } else if (key == "dynamics") {
        o.direct_dynamics = choice(key, value, "sinew", "simbody") == 0;
    } else if (key == "kinematics") {
        o.own_kinematics = choice(key, value, "sinew", "simbody") == 0;
    } else if (key == "strict") {
        o.strict = choice(key, value, "off", "on") == 1;
    } else if (key == "outputs") {
        o.outputs = value;
    } else if (key == "set") {
        o.overrides.push_back(parse_override(value));
    } else {
        throw Error("load options: unknown key '" + key +
                    "' (known: muscles, controllers, thelen, gravity, outputs, external_force, "
                    "cylinder_wrap, "
                    "ellipsoid_wrap, dynamics, kinematics, strict, set)");
    }
}

}  // namespace

LoadOptions parse_load_options(const std::string &text) {
    LoadOptions o;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ';')) {
        item = trim(item);
        if (item.empty()) continue;
        auto eq = item.find('=');
        if (eq == std::string::npos)
            throw Error("load options: '" + item + "' is not of the form key=value");
        apply_load_option(trim(item.substr(0, eq)), trim(item.substr(eq + 1)), o);
    }
    return o;
}

}  // namespace sinew
