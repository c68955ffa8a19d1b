#include "io/forward_setup.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "io/io_text.h"
#include "io/setup_xml.h"
#include "model/error.h"

namespace sinew {

namespace {

using setupxml::at;
using setupxml::child;
using tinyxml2::XMLElement;

using iotext::split_words;

// The properties OpenSim's ForwardTool (with AbstractTool's) defines, 2.x to 4.x; Sinew reads
// the first group and ignores the rest on purpose (analyses are not run; the 2.x external-load
// kinematics filter has no effect without external loads).
const std::vector<std::string> &forward_tool_properties() {
    static const std::vector<std::string> names = {
        "model_file", "replace_force_set", "force_set_files", "results_directory",
        "output_precision", "initial_time", "final_time",
        "solve_for_equilibrium_for_auxiliary_states", "maximum_number_of_integrator_steps",
        "maximum_integrator_step_size", "minimum_integrator_step_size",
        "integrator_error_tolerance", "ControllerSet", "AnalysisSet", "external_loads_file",
        "states_file", "use_specified_dt", "controls_file",
        // read-and-ignored
        "defaults", "external_loads_model_kinematics_file",
        "lowpass_cutoff_frequency_for_load_kinematics", "external_loads_body1",
        "external_loads_body2"};
    return names;
}

const std::vector<std::string> &controller_properties() {
    static const std::vector<std::string> names = {"controls_file", "actuator_list", "actuators",
                                                   "enabled",       "isDisabled",    "components"};
    return names;
}

// One message per child of `e` not in `known`: "file:line: <Parent 'name'>: unknown element
// <child> (did you mean ...?)".
void find_unknown(const std::string &path, const XMLElement *e,
                  const std::vector<std::string> &known, std::vector<std::string> &out) {
    std::string owner = e->Name();
    if (const char *n = e->Attribute("name")) owner += " '" + std::string(n) + "'";
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (std::find(known.begin(), known.end(), c->Name()) != known.end()) continue;
        out.push_back(at(path, c) + owner + ": unknown element <" + c->Name() + ">" +
                      iotext::did_you_mean(c->Name(), known));
    }
}

std::string format_number(double x) {
    std::ostringstream out;
    out.precision(17);
    out << x;
    return out.str();
}

ControllerEntry read_controller(const std::string &path, const XMLElement *e) {
    ControllerEntry c;
    c.type = e->Name();
    if (const char *n = e->Attribute("name")) c.name = n;
    c.line = e->GetLineNum();
    const std::string owner = c.type + " '" + c.name + "'";
    if (const XMLElement *f = child(e, "controls_file")) {
        c.controls_file = iotext::resolve_path(path, setupxml::text(f));
    }
    if (const XMLElement *list = child(e, "actuator_list")) {
        c.actuators = split_words(setupxml::text(list));
    } else if (const XMLElement *list4 = child(e, "actuators")) {
        c.actuators = split_words(setupxml::text(list4));
    }
    if (const XMLElement *en = child(e, "enabled")) {
        c.enabled = setupxml::to_bool(path, en, owner);
    } else if (const XMLElement *dis = child(e, "isDisabled")) {
        c.enabled = !setupxml::to_bool(path, dis, owner);
    }
    return c;
}

}  // namespace

std::string ForwardSetup::controls_file() const {
    for (const ControllerEntry &c : controllers) {
        if (c.enabled && !c.controls_file.empty()) return c.controls_file;
    }
    return {};
}

std::string ForwardSetup::results_file(const std::string &suffix) const {
    std::string dir = results_directory.empty() ? std::string(".") : results_directory;
    if (dir.back() == '/') dir.pop_back();
    if (dir.empty()) dir = "/";
    return dir + "/" + name + suffix;
}

namespace {
ForwardSetup forward_setup_from(const tinyxml2::XMLDocument &doc, const std::string &path,
                                bool strict);
}  // namespace

ForwardSetup read_forward_setup(const std::string &path, bool strict) {
    tinyxml2::XMLDocument doc;
    setupxml::load(doc, path);
    return forward_setup_from(doc, path, strict);
}

ForwardSetup parse_forward_setup(const std::string &xml, const std::string &path, bool strict) {
    tinyxml2::XMLDocument doc;
    setupxml::parse(doc, xml, path);
    return forward_setup_from(doc, path, strict);
}

namespace {
// The unknown elements of the tool and its ControlSetControllers: warnings, or with `strict`
// an error listing them.
std::vector<std::string> unknown_elements(const std::string &path, const XMLElement *tool,
                                          bool strict) {
    std::vector<std::string> unknown;
    find_unknown(path, tool, forward_tool_properties(), unknown);
    if (const XMLElement *objects = child(child(tool, "ControllerSet"), "objects"))
        for (const XMLElement *e = objects->FirstChildElement("ControlSetController"); e;
             e = e->NextSiblingElement("ControlSetController"))
            find_unknown(path, e, controller_properties(), unknown);
    if (strict && !unknown.empty()) {
        std::string msg = unknown.front() + " (strict: an error, not a warning)";
        for (std::size_t i = 1; i < unknown.size(); ++i) msg += "\n" + unknown[i];
        throw Error(msg);
    }
    return unknown;
}

void read_tool(const XMLElement *tool, const std::string &path, ForwardSetup &s);

// The tool's properties; an error is followed by the unknown elements met before it, which
// may explain it (a misspelt <controls_file>).
ForwardSetup forward_setup_from(const tinyxml2::XMLDocument &doc, const std::string &path,
                                bool strict) {
    const XMLElement *root = doc.RootElement();
    if (!root) throw Error(path + ": no XML root element");

    ForwardSetup s;
    s.setup_file = path;
    const XMLElement *tool = nullptr;
    if (std::strcmp(root->Name(), "ForwardTool") == 0) {
        tool = root;
    } else {
        root->QueryIntAttribute("Version", &s.document_version);
        tool = root->FirstChildElement("ForwardTool");
    }
    if (!tool) {
        throw Error(at(path, root) + "no <ForwardTool> element under <" +
                    std::string(root->Name()) + ">");
    }
    if (const char *n = tool->Attribute("name")) s.name = n;
    s.warnings = unknown_elements(path, tool, strict);
    try {
        read_tool(tool, path, s);
    } catch (const Error &e) {
        std::string msg = e.what();
        for (const std::string &w : s.warnings) msg += "\n  (" + w + ")";
        throw Error(msg);
    }
    return s;
}

// The files the setup names, relative to the setup's folder.
void read_file_properties(const XMLElement *tool, const std::string &path, ForwardSetup &s) {
    auto file_property = [&](const char *element, std::string &value) {
        if (const XMLElement *e = child(tool, element)) {
            value = iotext::resolve_path(path, setupxml::text(e));
        }
    };
    file_property("model_file", s.model_file);
    file_property("states_file", s.states_file);
    file_property("external_loads_file", s.external_loads_file);
    s.results_directory = iotext::resolve_path(path, s.results_directory);
    file_property("results_directory", s.results_directory);
    if (const XMLElement *e = child(tool, "force_set_files")) {
        for (const std::string &f : split_words(setupxml::text(e))) {
            s.force_set_files.push_back(iotext::resolve_path(path, f));
        }
    }
}

void read_integration_properties(const XMLElement *tool, const std::string &path,
                                 const std::string &owner, ForwardSetup &s) {
    setupxml::read_bool(path, tool, "replace_force_set", owner, s.replace_force_set);
    setupxml::read_int(path, tool, "output_precision", owner, s.output_precision);
    setupxml::read_double(path, tool, "initial_time", owner, s.initial_time);
    setupxml::read_double(path, tool, "final_time", owner, s.final_time);
    setupxml::read_bool(path, tool, "solve_for_equilibrium_for_auxiliary_states", owner,
                        s.solve_for_equilibrium_for_auxiliary_states);
    setupxml::read_int(path, tool, "maximum_number_of_integrator_steps", owner,
                       s.maximum_number_of_integrator_steps);
    setupxml::read_double(path, tool, "maximum_integrator_step_size", owner,
                          s.maximum_integrator_step_size);
    setupxml::read_double(path, tool, "minimum_integrator_step_size", owner,
                          s.minimum_integrator_step_size);
    setupxml::read_double(path, tool, "integrator_error_tolerance", owner,
                          s.integrator_error_tolerance);
    setupxml::read_bool(path, tool, "use_specified_dt", owner, s.use_specified_dt);
}

// The ControllerSet, the pre-2.0 controls_file and the names of the analyses.
void read_controllers_and_analyses(const XMLElement *tool, const std::string &path,
                                   ForwardSetup &s) {
    if (const XMLElement *set = child(tool, "ControllerSet")) {
        if (const XMLElement *objects = child(set, "objects")) {
            for (const XMLElement *e = objects->FirstChildElement(); e;
                 e = e->NextSiblingElement()) {
                ControllerEntry c = read_controller(path, e);
                if (c.type == "ControlSetController") {
                    if (c.controls_file.empty()) {
                        throw Error(at(path, e) + "ControlSetController '" + c.name +
                                    "' has no <controls_file>");
                    }
                    s.controllers.push_back(std::move(c));
                } else {
                    s.other_controllers.push_back(std::move(c));
                }
            }
        }
    }
    // Pre-2.0 setups name the controls directly.
    if (const XMLElement *e = child(tool, "controls_file")) {
        std::string f = iotext::resolve_path(path, setupxml::text(e));
        if (!f.empty()) {
            ControllerEntry c;
            c.type = "ControlSetController";
            c.name = "controls_file";
            c.controls_file = f;
            c.line = e->GetLineNum();
            s.controllers.push_back(std::move(c));
        }
    }
    if (const XMLElement *set = child(tool, "AnalysisSet")) {
        if (const XMLElement *objects = child(set, "objects")) {
            for (const XMLElement *e = objects->FirstChildElement(); e;
                 e = e->NextSiblingElement()) {
                s.analyses.push_back(e->Name());
            }
        }
    }
}

// Checks, each naming the element and its value.
void check_tool(const XMLElement *tool, const std::string &path, const std::string &owner,
                const ForwardSetup &s) {
    auto fail = [&](const char *element, const std::string &problem) {
        const XMLElement *e = child(tool, element);
        throw Error(at(path, e ? e : tool) + "<" + element + "> of " + owner + " " + problem);
    };
    if (!std::isfinite(s.initial_time)) fail("initial_time", "must be finite");
    if (!std::isfinite(s.final_time)) fail("final_time", "must be finite");
    if (s.final_time < s.initial_time) {
        fail("final_time", "must be >= initial_time (" + format_number(s.initial_time) + "), got " +
                               format_number(s.final_time));
    }
    if (!(s.integrator_error_tolerance > 0)) {
        fail("integrator_error_tolerance",
             "must be > 0, got " + format_number(s.integrator_error_tolerance));
    }
    if (!(s.maximum_integrator_step_size > 0)) {
        fail("maximum_integrator_step_size",
             "must be > 0, got " + format_number(s.maximum_integrator_step_size));
    }
    if (!(s.minimum_integrator_step_size >= 0) ||
        s.minimum_integrator_step_size > s.maximum_integrator_step_size) {
        fail("minimum_integrator_step_size", "must be in [0, maximum_integrator_step_size = " +
                                                 format_number(s.maximum_integrator_step_size) +
                                                 "], got " +
                                                 format_number(s.minimum_integrator_step_size));
    }
    if (s.maximum_number_of_integrator_steps < 1) {
        fail("maximum_number_of_integrator_steps",
             "must be >= 1, got " + std::to_string(s.maximum_number_of_integrator_steps));
    }
    if (s.output_precision < 0 || s.output_precision > 40) {
        fail("output_precision",
             "must be between 0 and 40, got " + std::to_string(s.output_precision));
    }
}

void read_tool(const XMLElement *tool, const std::string &path, ForwardSetup &s) {
    const std::string owner = "ForwardTool '" + s.name + "'";
    read_file_properties(tool, path, s);
    read_integration_properties(tool, path, owner, s);
    read_controllers_and_analyses(tool, path, s);
    check_tool(tool, path, owner, s);
}

}  // namespace

}  // namespace sinew
