#include "io/control_set.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "io/io_text.h"
#include "io/setup_xml.h"
#include "model/error.h"

namespace sinew {

namespace {

using setupxml::at;
using setupxml::child;
using tinyxml2::XMLElement;

const char kExcitationSuffix[] = ".excitation";
constexpr std::size_t kSuffixLength = sizeof(kExcitationSuffix) - 1;

// The value on the straight line through nodes a and b at time t.
double on_line(const ControlNode &a, const ControlNode &b, double t) {
    double dt = b.t - a.t;
    if (dt == 0) return a.value;
    double slope = (b.value - a.value) / dt;
    return a.value + slope * (t - a.t);
}

std::string actuator_of(const std::string &control_name) {
    if (control_name.size() > kSuffixLength &&
        control_name.compare(control_name.size() - kSuffixLength, kSuffixLength,
                             kExcitationSuffix) == 0) {
        return control_name.substr(0, control_name.size() - kSuffixLength);
    }
    return control_name;
}

// Reads the Control / ControlLinear properties present in e into c (absent ones keep c's).
void read_properties(const std::string &path, const XMLElement *e, const std::string &owner,
                     ControlCurve &c) {
    setupxml::read_bool(path, e, "is_model_control", owner, c.is_model_control);
    setupxml::read_bool(path, e, "extrapolate", owner, c.extrapolate);
    setupxml::read_double(path, e, "default_min", owner, c.default_min);
    setupxml::read_double(path, e, "default_max", owner, c.default_max);
    setupxml::read_bool(path, e, "filter_on", owner, c.filter_on);
    setupxml::read_bool(path, e, "use_steps", owner, c.use_steps);
}

// A node's number; the owner's name is built only for the error.
template <class OwnerName>
double node_value(const std::string &path, const XMLElement *e, const OwnerName &owner) {
    double x = 0;
    const char *text = e->GetText();
    if (text && iotext::parse_double(iotext::trim(text), x)) return x;
    return setupxml::to_double(path, e, owner());
}

void read_nodes(const std::string &path, const XMLElement *list, const std::string &owner,
                std::vector<ControlNode> &nodes) {
    nodes.clear();
    int index = 0;
    for (const XMLElement *n = list->FirstChildElement(); n; n = n->NextSiblingElement()) {
        ++index;
        if (std::strcmp(n->Name(), "ControlLinearNode") != 0) {
            throw Error(at(path, n) + "<" + n->Name() + "> in <" + list->Name() + "> of " + owner +
                        ": expected ControlLinearNode");
        }
        // Named only for a message: hundreds of nodes per control are the rule.
        auto node_owner = [&] {
            return "ControlLinearNode " + std::to_string(index) + " of " + owner;
        };
        const XMLElement *t = child(n, "t");
        const XMLElement *v = child(n, "value");
        if (!v) v = child(n, "x");  // the pre-2.0 name of the value
        if (!t) throw Error(at(path, n) + node_owner() + " has no <t>");
        if (!v) throw Error(at(path, n) + node_owner() + " has no <value>");
        ControlNode node;
        node.t = node_value(path, t, node_owner);
        node.value = node_value(path, v, node_owner);
        if (!std::isfinite(node.t)) {
            throw Error(at(path, t) + "<t> of " + node_owner() + " must be finite, got " +
                        setupxml::text(t));
        }
        if (!std::isfinite(node.value)) {
            throw Error(at(path, v) + "<" + v->Name() + "> of " + node_owner() +
                        " must be finite, got " + setupxml::text(v));
        }
        if (!nodes.empty() && node.t < nodes.back().t) {
            throw Error(at(path, t) + node_owner() + ": time " + setupxml::text(t) +
                        " is before the previous node's; x_nodes must be in time order");
        }
        nodes.push_back(node);
    }
}

}  // namespace

double ControlCurve::value(double t) const {
    const std::size_t n = nodes.size();
    if (n == 0) return std::numeric_limits<double>::quiet_NaN();
    // after: the first node later than t; the node at or before t is the one before it.
    auto after =
        std::upper_bound(nodes.begin(), nodes.end(), t,
                         [](double time, const ControlNode &node) { return time < node.t; });
    const bool line_outside = !use_steps && extrapolate && n >= 2;
    if (after == nodes.begin()) {
        return line_outside ? on_line(nodes[0], nodes[1], t) : nodes[0].value;
    }
    if (after == nodes.end()) {
        return line_outside ? on_line(nodes[n - 2], nodes[n - 1], t) : nodes[n - 1].value;
    }
    const ControlNode &lo = *(after - 1);
    const ControlNode &hi = *after;
    if (!use_steps) return on_line(lo, hi, t);
    // Steps: node i+1's value on (t_i, t_i+1], node i's at exactly t_i.
    return t == lo.t ? lo.value : hi.value;
}

double ControlSet::value(int i, double t) const {
    if (i < 0 || i >= static_cast<int>(controls.size())) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    return controls[static_cast<std::size_t>(i)].value(t);
}

int ControlSet::find(const std::string &actuator) const {
    for (std::size_t i = 0; i < controls.size(); ++i) {
        if (controls[i].name == actuator) return static_cast<int>(i);
    }
    const std::size_t len = actuator.size();
    for (std::size_t i = 0; i < controls.size(); ++i) {
        const std::string &name = controls[i].name;
        if (name.size() == len + kSuffixLength && name.compare(0, len, actuator) == 0 &&
            name.compare(len, kSuffixLength, kExcitationSuffix) == 0) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

namespace {
ControlSet control_set_from(const tinyxml2::XMLDocument &doc, const std::string &path);
}  // namespace

ControlSet read_control_set(const std::string &path) {
    tinyxml2::XMLDocument doc;
    setupxml::load(doc, path);
    return control_set_from(doc, path);
}

ControlSet parse_control_set(const std::string &xml, const std::string &path) {
    tinyxml2::XMLDocument doc;
    setupxml::parse(doc, xml, path);
    return control_set_from(doc, path);
}

namespace {
ControlSet control_set_from(const tinyxml2::XMLDocument &doc, const std::string &path) {
    const XMLElement *root = doc.RootElement();
    if (!root) throw Error(path + ": no XML root element");
    const XMLElement *set =
        std::strcmp(root->Name(), "ControlSet") == 0 ? root : root->FirstChildElement("ControlSet");
    if (!set) {
        throw Error(at(path, root) + "no <ControlSet> element under <" + std::string(root->Name()) +
                    ">");
    }

    ControlSet cs;
    cs.path = path;
    if (const char *n = set->Attribute("name")) cs.name = n;

    // <defaults><ControlLinear name="default"> gives the values for properties an object omits.
    ControlCurve linear_defaults;
    if (const XMLElement *defaults = child(set, "defaults")) {
        if (const XMLElement *d = child(defaults, "ControlLinear")) {
            read_properties(path, d, "the default ControlLinear", linear_defaults);
        }
    }

    const XMLElement *objects = child(set, "objects");
    if (!objects) return cs;  // a ControlSet naming nothing
    for (const XMLElement *e = objects->FirstChildElement(); e; e = e->NextSiblingElement()) {
        const std::string type = e->Name();
        const char *name_attr = e->Attribute("name");
        const std::string name = name_attr ? name_attr : "";
        const std::string owner = type + " '" + name + "'";
        if (type != "ControlLinear" && type != "ControlConstant") {
            throw Error(at(path, e) + "unsupported control type <" + type + "> ('" + name +
                        "'); only ControlLinear and ControlConstant are read");
        }
        if (name.empty()) throw Error(at(path, e) + type + " has no name attribute");
        for (const ControlCurve &other : cs.controls) {
            if (other.name == name) {
                throw Error(at(path, e) + owner + " is defined twice (first at line " +
                            std::to_string(other.line) + ")");
            }
        }
        ControlCurve c = linear_defaults;
        c.type = type;
        c.name = name;
        c.actuator = actuator_of(name);
        c.line = e->GetLineNum();
        read_properties(path, e, owner, c);
        if (type == "ControlLinear") {
            const XMLElement *list = child(e, "x_nodes");
            if (!list) list = child(e, "nodes");
            if (list) read_nodes(path, list, owner, c.nodes);
        } else {
            const XMLElement *v = child(e, "value");
            if (!v) throw Error(at(path, e) + owner + " has no <value>");
            const double value = setupxml::to_double(path, v, owner);
            if (!std::isfinite(value)) {
                throw Error(at(path, v) + "<value> of " + owner + " must be finite, got " +
                            setupxml::text(v));
            }
            c.nodes = {ControlNode{0.0, value}};
        }
        cs.controls.push_back(std::move(c));
    }
    return cs;
}

}  // namespace

}  // namespace sinew

namespace sinew {

void write_constant_control_set(const std::string &path, const std::string &set_name,
                                const std::vector<std::string> &actuators,
                                const std::vector<double> &values, double t0, double t1) {
    std::FILE *f = std::fopen(path.c_str(), "w");
    if (!f) throw Error(path + ": cannot write the control set");
    std::fprintf(
        f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OpenSimDocument Version=\"40000\">\n");
    std::fprintf(f, "  <ControlSet name=\"%s\">\n    <objects>\n", set_name.c_str());
    for (size_t i = 0; i < actuators.size(); ++i) {
        std::fprintf(f, "      <ControlLinear name=\"%s.excitation\">\n", actuators[i].c_str());
        std::fprintf(
            f, "        <extrapolate>true</extrapolate>\n        <use_steps>false</use_steps>\n");
        std::fprintf(f, "        <x_nodes>\n");
        for (double t : {t0, t1})
            std::fprintf(f,
                         "          "
                         "<ControlLinearNode><t>%s</t><value>%s</value></ControlLinearNode>\n",
                         iotext::format_general(t, 17).c_str(),
                         iotext::format_general(values[i], 17).c_str());
        std::fprintf(f, "        </x_nodes>\n      </ControlLinear>\n");
    }
    std::fprintf(f, "    </objects>\n  </ControlSet>\n</OpenSimDocument>\n");
    if (std::fclose(f) != 0) throw Error(path + ": error writing the control set");
}

}  // namespace sinew
