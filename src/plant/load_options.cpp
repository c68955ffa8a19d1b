#include "plant/load_options.h"

#include <cmath>
#include <sstream>

#include "io/io_text.h"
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
        std::string key = trim(item.substr(0, eq)), value = trim(item.substr(eq + 1));
        if (key == "muscles") {
            o.muscles = choice(key, value, "on", "off") == 0;
        } else if (key == "controllers") {
            if (value == "on") {
                o.controllers = LoadOptions::Controllers::On;
            } else if (value == "off") {
                o.controllers = LoadOptions::Controllers::Off;
            } else if (value == "prescribed") {
                o.controllers = LoadOptions::Controllers::PrescribedOnly;
            } else {
                throw Error("load options: controllers must be on, off or prescribed, got '" +
                            value + "'");
            }
        } else if (key == "thelen") {
            o.thelen_deprecated = choice(key, value, "modern", "deprecated") == 1;
        } else if (key == "gravity") {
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
                throw Error("load options: gravity needs three components gx,gy,gz, got '" + value +
                            "'");
            o.override_gravity = true;
        } else if (key == "external_force") {
            // BODY[@x,y,z][@ground|@body][@torque]: force inputs on BODY at a fixed point.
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
                    std::stringstream xyz(part);
                    std::string v;
                    int k = 0;
                    while (std::getline(xyz, v, ',')) {
                        v = trim(v);
                        double d = 0;
                        if (k >= 3 || !iotext::parse_double(v, d) || !std::isfinite(d))
                            throw Error("load options: external_force point '" + part +
                                        "' is not x,y,z");
                        load.point[k++] = d;
                    }
                    if (k != 3)
                        throw Error("load options: external_force point '" + part +
                                    "' is not x,y,z");
                }
            }
            load.name = load.body;
            int same = 0;
            for (const auto &l : o.external_loads) same += l.body == load.body;
            if (same > 0) load.name += "_" + std::to_string(same + 1);
            o.external_loads.push_back(load);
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
        } else {
            throw Error("load options: unknown key '" + key +
                        "' (known: muscles, controllers, thelen, gravity, outputs, external_force, "
                        "cylinder_wrap, "
                        "ellipsoid_wrap, dynamics, kinematics, strict)");
        }
    }
    return o;
}

}  // namespace sinew
