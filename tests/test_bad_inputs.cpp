// The catalogue of bad inputs: each case provokes one problem through the door a user meets it
// at (the C ABI for models and evaluation, the readers for .sto, ControlSet and setup files,
// the forward tool for mismatched files), and asserts its status and the parts of its message
// that name the file, element and value.
//
// The test also writes the catalogue as a markdown table to <build>/bad_inputs.md and compares
// it with docs/bad_inputs.md, so the documented list cannot go stale. After changing a case or
// a message, regenerate the document with
//     SINEW_REGENERATE_DOCS=1 ./test_bad_inputs
// (the only time a test writes into the source tree, and only when asked).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "io/control_set.h"
#include "io/forward_setup.h"
#include "io/storage.h"
#include "model/error.h"
#include "sinew/sinew.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using sinew::test::scratch_dir;
using sinew::test::source_path;
using sinew::test::write_scratch_file;

namespace {

// What a bad input produced: the call that reported it, its status and its message.
struct Outcome {
    std::string status;  // a sinew_status name, or "Error" for a sinew::Error thrown by a reader
    std::string message;
};

struct Case {
    std::string input;                // what is wrong, in words
    std::string door;                 // the call a user meets it through
    std::string status;               // expected status
    std::vector<std::string> expect;  // substrings the message must contain
    std::function<Outcome()> provoke;
};

std::string read_text(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// text with the first occurrence of `from` replaced by `to`; fails the test if absent.
std::string mutate(const std::string &text, const std::string &from, const std::string &to) {
    const std::size_t at = text.find(from);
    if (at == std::string::npos) {
        ADD_FAILURE() << "mutation target not found: " << from;
        return text;
    }
    std::string out = text;
    out.replace(at, from.size(), to);
    return out;
}

const std::string &dir() {
    static const std::string d = scratch_dir("bad_inputs");
    return d;
}

// ---- doors ----------------------------------------------------------------------------------

Outcome load(const std::string &path, const char *options = nullptr) {
    sinew_model *m = nullptr;
    char err[2048] = "unset";
    sinew_status st = sinew_model_load_ex(path.c_str(), options, &m, err, sizeof err);
    Outcome o{sinew_status_name(st), err};
    if (m && st == SINEW_OK) o.message = "(loaded)";
    if ((m != nullptr) != (st == SINEW_OK)) o.message += " [model pointer disagrees with status]";
    sinew_model_free(m);
    return o;
}

Outcome load_text(const std::string &name, const std::string &text, const char *options = nullptr) {
    return load(write_scratch_file(dir(), name, text), options);
}

template <typename F>
Outcome reader(F &&f) {
    try {
        f();
    } catch (const sinew::Error &e) {
        return {"Error", e.what()};
    } catch (const std::exception &e) {
        return {"exception (not sinew::Error)", e.what()};
    }
    return {"OK", "(no error)"};
}

Outcome storage_text(const std::string &name, const std::string &text) {
    const std::string path = write_scratch_file(dir(), name, text);
    return reader([&] { sinew::read_storage(path); });
}

Outcome controls_text(const std::string &name, const std::string &text) {
    const std::string path = write_scratch_file(dir(), name, text);
    return reader([&] { sinew::read_control_set(path); });
}

Outcome setup_text(const std::string &name, const std::string &text) {
    const std::string path = write_scratch_file(dir(), name, text);
    return reader([&] { sinew::read_forward_setup(path); });
}

// A forward run of arm26 for a short time with the given files (empty: none).
Outcome forward(const std::string &controls, const std::string &states) {
    sinew::ForwardOptions o;
    o.model_file = source_path("models/arm26.osim");
    o.final_time = 0.01;
    o.controls_file = controls;
    o.states_file = states;
    o.results_directory = dir() + "/forward";
    o.quiet = true;
    return reader([&] {
        sinew::ForwardResult r = sinew::run_forward(o);
        if (!r.ok) throw sinew::Error("(run failed) " + r.message);
    });
}

// Lines of text, joined with newlines.
std::string joined(const std::vector<std::string> &lines) {
    std::string out;
    for (const std::string &l : lines) out += (out.empty() ? "" : "\n") + l;
    return out;
}

// A model load that may succeed with warnings: "warning" and the load's warnings
// (sinew_model_warning), one a line; "OK" without warnings; else the failed load's status.
Outcome load_warnings(const std::string &name, const std::string &text,
                      const char *options = nullptr) {
    const std::string path = write_scratch_file(dir(), name, text);
    sinew_model *m = nullptr;
    char err[4096] = "";
    const sinew_status st = sinew_model_load_ex(path.c_str(), options, &m, err, sizeof err);
    if (st != SINEW_OK) return {sinew_status_name(st), err};
    std::vector<std::string> lines;
    for (int i = 0; i < sinew_model_num_warnings(m); ++i)
        lines.push_back(sinew_model_warning(m, i));
    if (sinew_model_warning(m, sinew_model_num_warnings(m)) != nullptr)
        lines.push_back("[sinew_model_warning past the end is not null]");
    if (sinew_model_num_warnings(nullptr) != -1 || sinew_model_warning(nullptr, 0) != nullptr)
        lines.push_back("[a null model has warnings]");
    sinew_model_free(m);
    return {lines.empty() ? "OK" : "warning", joined(lines)};
}

// A setup file read for its warnings (ForwardSetup::warnings), or its error.
Outcome setup_warnings(const std::string &name, const std::string &text, bool strict) {
    const std::string path = write_scratch_file(dir(), name, text);
    std::vector<std::string> warnings;
    Outcome o = reader([&] { warnings = sinew::read_forward_setup(path, strict).warnings; });
    if (o.status == "OK" && !warnings.empty()) o = {"warning", joined(warnings)};
    return o;
}

// A short arm26 forward run from a states file: its warnings (ForwardResult::warnings), or
// its error.
Outcome forward_states(const std::string &states, bool strict) {
    sinew::ForwardOptions o;
    o.model_file = source_path("models/arm26.osim");
    o.final_time = 0.01;
    o.states_file = states;
    o.load.strict = strict;
    o.results_directory = dir() + "/forward";
    o.quiet = true;
    std::vector<std::string> warnings;
    Outcome out = reader([&] {
        sinew::ForwardResult r = sinew::run_forward(o);
        if (!r.ok) throw sinew::Error("(run failed) " + r.message);
        warnings = r.warnings;
    });
    if (out.status == "OK" && !warnings.empty()) out = {"warning", joined(warnings)};
    return out;
}

// The model file's derivatives at its default start state (inputs 0.1; null for none).
Outcome derivatives_at_start(const std::string &path, const char *options) {
    sinew_model *m = nullptr;
    char err[512] = "";
    if (sinew_model_load_ex(path.c_str(), options, &m, err, sizeof err) != SINEW_OK)
        return Outcome{"load failed", err};
    sinew_instance *s = nullptr;
    sinew_instance_new(m, &s);
    std::vector<double> x, xdot, u;
    x.assign(sinew_num_states(m), 0.0);
    xdot.assign(x.size(), 0.0);
    u.assign(sinew_num_inputs(m), 0.1);
    sinew_initial_states(s, 0.0, x.data());
    Outcome o{sinew_status_name(
                  sinew_derivatives(s, 0.0, x.data(), u.empty() ? nullptr : u.data(), xdot.data())),
              sinew_last_error(s)};
    sinew_instance_free(s);
    sinew_model_free(m);
    return o;
}

// An arm26 instance ready for evaluation, and a call on it.
struct Arm {
    sinew_model *model = nullptr;
    sinew_instance *inst = nullptr;
    std::vector<double> x, u, xdot;
    explicit Arm(const char *options = nullptr, bool initialize = true) {
        char err[1024] = "";
        sinew_model_load_ex(source_path("models/arm26.osim").c_str(), options, &model, err,
                            sizeof err);
        EXPECT_NE(model, nullptr) << err;
        if (!model) return;
        sinew_instance_new(model, &inst);
        x.assign(sinew_num_states(model), 0.0);
        u.assign(sinew_num_inputs(model), 0.1);
        xdot.assign(x.size(), 0.0);
        if (initialize) {
            sinew_initial_states(inst, 0.0, x.data());
            // The defaults are the fiber lengths before equilibrium; make them consistent.
            sinew_equilibrate(inst, 0.0, x.data(), u.data());
        }
    }
    ~Arm() {
        sinew_instance_free(inst);
        sinew_model_free(model);
    }
    int state(const char *name) const { return sinew_state_index(model, name); }
    Outcome result(sinew_status st) const {
        return {sinew_status_name(st), sinew_last_error(inst)};
    }
    Outcome derivatives() {
        return result(sinew_derivatives(inst, 0.0, x.data(), u.data(), xdot.data()));
    }
};

// ---- the catalogue --------------------------------------------------------------------------

const std::string kControlsHead =
    "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"30000\">\n<ControlSet name=\"c\">\n"
    "<objects>\n";
const std::string kControlsTail = "</objects>\n</ControlSet>\n</OpenSimDocument>\n";
std::string control(const std::string &name, const std::string &nodes) {
    return "<ControlLinear name=\"" + name + "\">\n<x_nodes>\n" + nodes + "</x_nodes>\n" +
           "</ControlLinear>\n";
}
std::string node(const std::string &t, const std::string &v) {
    return "<ControlLinearNode><t>" + t + "</t><value>" + v + "</value></ControlLinearNode>\n";
}

std::string setup(const std::string &body) {
    return "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"30000\">\n"
           "<ForwardTool name=\"run\">\n<model_file>arm26.osim</model_file>\n" +
           body + "</ForwardTool>\n</OpenSimDocument>\n";
}

// The pendulum's ground with a thin ellipsoid (one-sided, +z), and a muscle on ground over it.
const char *const kThinEllipsoidOnGround =
    "<Ground name=\"ground\"><WrapObjectSet name=\"wrapobjectset\"><objects>\n"
    "<WrapEllipsoid name=\"thin\"><xyz_body_rotation>0 0 0</xyz_body_rotation>"
    "<translation>0 0 0</translation><quadrant>+z</quadrant>"
    "<dimensions>0.04 0.02 0.01</dimensions></WrapEllipsoid>\n"
    "</objects></WrapObjectSet></Ground>";
const char *const kMuscleOverIt =
    "<ForceSet name=\"forceset\"><objects><Thelen2003Muscle name=\"m\">\n"
    "<GeometryPath name=\"geometrypath\"><PathPointSet><objects>\n"
    "<PathPoint name=\"p1\"><socket_parent_frame>/ground</socket_parent_frame>"
    "<location>-0.0010868664860474581 -0.01588604612197602 -0.0060699616508685522</location>"
    "</PathPoint>\n"
    "<PathPoint name=\"p2\"><socket_parent_frame>/ground</socket_parent_frame>"
    "<location>0.026900269060206497 -0.028912286644323878 0.046873969372826008</location>"
    "</PathPoint>\n"
    "</objects></PathPointSet><PathWrapSet><objects><PathWrap name=\"pw\">"
    "<wrap_object>thin</wrap_object><method>hybrid</method></PathWrap></objects></PathWrapSet>"
    "</GeometryPath>\n"
    "<max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.05"
    "</optimal_fiber_length><tendon_slack_length>0.03</tendon_slack_length>\n"
    "</Thelen2003Muscle></objects></ForceSet>";

const std::string kStoHead = "states\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\n";

using AddCase = std::function<void(std::string, std::string, std::string, std::vector<std::string>,
                                   std::function<Outcome()>)>;

// Misspelt elements in model files: warnings with the closest known name, errors with strict.
void model_typo_cases(const AddCase &add, const std::string &arm, const std::string &pend) {
    const std::string W = "sinew_model_warning", L = "sinew_model_load";
    add("misspelt muscle property <max_isometric_forc>", W, "warning",
        {"typo_fmax.osim:213:", "Thelen2003Muscle 'TRIlong'",
         "unknown element <max_isometric_forc>", "did you mean max_isometric_force?"},
        [arm] {
            std::string t = mutate(arm, "<max_isometric_force>798.52</max_isometric_force>",
                                   "<max_isometric_forc>798.52</max_isometric_forc>");
            return load_warnings("typo_fmax.osim", t);
        });
    add("misspelt <gravty> in the Model", W, "warning",
        {"typo_gravity.osim:9:", "Model 'pendulum'", "unknown element <gravty>",
         "did you mean gravity?"},
        [pend] {
            std::string t =
                mutate(pend, "<gravity>0 -9.80665 0</gravity>", "<gravty>0 -1 0</gravty>");
            return load_warnings("typo_gravity.osim", t);
        });
    add("British spelling <optimal_fibre_length>", W, "warning",
        {"typo_fibre.osim:214:", "unknown element <optimal_fibre_length>",
         "did you mean optimal_fiber_length?"},
        [arm] {
            std::string t = mutate(arm, "<optimal_fiber_length>0.134</optimal_fiber_length>",
                                   "<optimal_fibre_length>0.134</optimal_fibre_length>");
            return load_warnings("typo_fibre.osim", t);
        });
    add("misspelt coordinate property <default_vaule>", W, "warning",
        {"typo_default.osim:26:", "Coordinate 'theta'", "unknown element <default_vaule>",
         "did you mean default_value?"},
        [pend] {
            std::string t = mutate(pend, "<default_value>1.0</default_value>",
                                   "<default_vaule>1.0</default_vaule>");
            return load_warnings("typo_default.osim", t);
        });
    add("misspelt wrap cylinder <radious>", W, "warning",
        {"typo_radius.osim:28:", "WrapCylinder 'TRIlongglen'", "unknown element <radious>",
         "did you mean radius?"},
        [arm] {
            return load_warnings("typo_radius.osim",
                                 mutate(arm, "<radius>0.003</radius>", "<radious>0.003</radious>"));
        });
    add("misspelt set name <MarkerSett>", W, "warning",
        {"typo_set.osim:", "Model 'pendulum'", "unknown element <MarkerSett>",
         "did you mean MarkerSet?"},
        [pend] {
            return load_warnings("typo_set.osim",
                                 mutate(pend, "</JointSet>", "</JointSet><MarkerSett/>"));
        });
    add("unknown element with no close name", W, "warning",
        {"typo_far.osim:13:", "Body 'bob'", "unknown element <banana>"}, [pend] {
            return load_warnings("typo_far.osim", mutate(pend, "<mass>1</mass>",
                                                         "<mass>1</mass><banana>2</banana>"));
        });
    add("misspelt <mas>: the error says mass is missing and names the typo", L, "ERROR",
        {"typo_mass.osim:12: Body 'bob': mass is missing",
         "typo_mass.osim:13:", "unknown element <mas>", "did you mean mass?"},
        [pend] {
            return load_warnings("typo_mass.osim", mutate(pend, "<mass>1</mass>", "<mas>1</mas>"));
        });
    add("misspelt <gravty> under strict=on", "sinew_model_load_ex", "ERROR",
        {"strict_gravity.osim:9:", "unknown element <gravty>", "did you mean gravity?",
         "strict: an error"},
        [pend] {
            std::string t =
                mutate(pend, "<gravity>0 -9.80665 0</gravity>", "<gravty>0 -1 0</gravty>");
            return load_warnings("strict_gravity.osim", t, "strict=on");
        });
    add("strict load option that is neither on nor off", "sinew_model_load_ex", "ERROR",
        {"load options: strict must be off or on, got 'yes'"},
        [] { return load(source_path("models/pendulum.osim"), "strict=yes"); });
}

// Bad numbers in model files, refused before Simbody sees them.
void model_number_cases(const AddCase &add, const std::string &arm, const std::string &pend) {
    const std::string L = "sinew_model_load";
    add("non-numeric max_isometric_force", L, "ERROR",
        {"fmaxabc.osim:198: Thelen2003Muscle 'TRIlong'", "max_isometric_force",
         "expected a number, got 'abc'"},
        [arm] {
            return load_text("fmaxabc.osim", mutate(arm, "<max_isometric_force>798.52<",
                                                    "<max_isometric_force>abc<"));
        });
    add("inertia product too large to be physical", L, "ERROR",
        {"products.osim:12: Body 'bob'", "is not physical", "|2 Ixy| <= Izz"}, [pend] {
            return load_text("products.osim",
                             mutate(pend, "1e-6 1e-6 1e-6 0 0 0", "1e-6 1e-6 1e-6 1e-6 0 0"));
        });
    add("infinite mass", L, "ERROR",
        {"infmass.osim:12: Body 'bob'", "mass must be finite, got 'inf'"}, [pend] {
            return load_text("infmass.osim", mutate(pend, "<mass>1</mass>", "<mass>inf</mass>"));
        });
    add("NaN in gravity", L, "ERROR",
        {"nangravity.osim:7: Model 'pendulum'", "gravity must be finite, got 'nan'"}, [pend] {
            return load_text("nangravity.osim", mutate(pend, "<gravity>0 -9.80665 0</gravity>",
                                                       "<gravity>0 nan 0</gravity>"));
        });
    add("negative tendon_slack_length", L, "ERROR",
        {"ltsneg.osim:198: Thelen2003Muscle 'TRIlong'",
         "tendon_slack_length must be > 0, got -0.143"},
        [arm] {
            return load_text("ltsneg.osim", mutate(arm, "<tendon_slack_length>0.143<",
                                                   "<tendon_slack_length>-0.143<"));
        });
    add("zero activation_time_constant", L, "ERROR",
        {"tact0.osim:198: Thelen2003Muscle 'TRIlong'",
         "activation_time_constant must be > 0, got 0"},
        [arm] {
            return load_text("tact0.osim", mutate(arm, "<activation_time_constant>0.01<",
                                                  "<activation_time_constant>0<"));
        });
    add("pennation angle of 2 rad", L, "ERROR",
        {"penn2.osim:198: Thelen2003Muscle 'TRIlong'",
         "pennation_angle_at_optimal must be in [0, pi/2), got 2"},
        [arm] {
            return load_text("penn2.osim", mutate(arm, "<pennation_angle_at_optimal>0.20943951<",
                                                  "<pennation_angle_at_optimal>2<"));
        });
}

// Misspelt setup elements and states-file columns.
void setup_and_states_cases(const AddCase &add) {
    add("misspelt setup element <final_tme>", "read_forward_setup", "warning",
        {"finaltme.xml:5:", "ForwardTool 'run'", "unknown element <final_tme>",
         "did you mean final_time?"},
        [] { return setup_warnings("finaltme.xml", setup("<final_tme>2</final_tme>\n"), false); });
    add("misspelt setup element <final_tme> with strict", "read_forward_setup", "Error",
        {"strictsetup.xml:5:", "unknown element <final_tme>", "did you mean final_time?",
         "strict: an error"},
        [] {
            return setup_warnings("strictsetup.xml", setup("<final_tme>2</final_tme>\n"), true);
        });
    add("misspelt <controls_fle> in a ControlSetController", "read_forward_setup", "Error",
        {"ctlfile.xml:6: ControlSetController 'c' has no <controls_file>",
         "unknown element <controls_fle>", "did you mean controls_file?"},
        [] {
            return setup_warnings(
                "ctlfile.xml",
                setup("<ControllerSet><objects>\n<ControlSetController name=\"c\">"
                      "<controls_fle>c.xml</controls_fle></ControlSetController>"
                      "</objects></ControllerSet>\n"),
                false);
        });
    const std::string F = "run_forward (states_file)";
    const std::string states =
        kStoHead + "endheader\ntime\tr_elbw_flex\tr_shoulder_elev\n" + "0\t0.5\t0\n0.1\t0.5\t0\n";
    add("states column misspelt (r_elbw_flex)", F, "warning",
        {"elbw.sto: column 'r_elbw_flex' names no state of the model", "closest: r_elbow_flex"},
        [states] { return forward_states(write_scratch_file(dir(), "elbw.sto", states), false); });
    add("states column misspelt, with strict", F, "Error",
        {"elbw_strict.sto: column 'r_elbw_flex'", "closest: r_elbow_flex", "strict: an error"},
        [states] {
            return forward_states(write_scratch_file(dir(), "elbw_strict.sto", states), true);
        });
    add("states column with a misspelt muscle state", F, "warning",
        {"act.sto: column 'BIClong.activaton' names no state", "closest: BIClong.activation"}, [] {
            const std::string t = kStoHead + "endheader\ntime\tr_elbow_flex\tBIClong.activaton\n" +
                                  "0\t0.5\t0.2\n0.1\t0.5\t0.2\n";
            return forward_states(write_scratch_file(dir(), "act.sto", t), false);
        });
}

std::vector<Case> catalogue() {
    const std::string arm = read_text(source_path("models/arm26.osim"));
    const std::string pend = read_text(source_path("models/pendulum.osim"));
    EXPECT_FALSE(arm.empty());
    EXPECT_FALSE(pend.empty());
    std::vector<Case> c;
    auto add = [&](std::string input, std::string door, std::string status,
                   std::vector<std::string> expect, std::function<Outcome()> provoke) {
        c.push_back({std::move(input), std::move(door), std::move(status), std::move(expect),
                     std::move(provoke)});
    };
    const std::string L = "sinew_model_load";

    // -- model files: not a model at all
    add("model file does not exist", L, "ERROR", {"nowhere.osim", "cannot open"},
        [] { return load(dir() + "/nowhere.osim"); });
    add("model file is empty (0 bytes)", L, "ERROR", {"empty.osim", "XML"},
        [] { return load_text("empty.osim", ""); });
    add("model file is plain text, not XML", L, "ERROR", {"text.osim:1", "not a readable XML"},
        [] { return load_text("text.osim", "this is not a model\n"); });
    add("model file is binary garbage", L, "ERROR", {"binary.osim", "XML"}, [] {
        return load_text("binary.osim", std::string("\x7f"
                                                    "ELF\x02\x01\x01\0\0\xff\xfe",
                                                    12));
    });
    add("model file truncated halfway", L, "ERROR", {"truncated.osim:", "XML"},
        [arm] { return load_text("truncated.osim", arm.substr(0, arm.size() / 2)); });
    add("unknown model file extension", L, "ERROR", {"model.txt", "unknown model format"},
        [] { return load_text("model.txt", "<OpenSimDocument/>"); });
    add("null path argument", L, "ERROR", {"null path"}, [] {
        sinew_model *m = nullptr;
        char err[256] = "";
        sinew_status st = sinew_model_load(nullptr, &m, err, sizeof err);
        return Outcome{sinew_status_name(st), err};
    });
    // -- wrong document
    add("root element is not OpenSimDocument", L, "ERROR",
        {"root.osim:1", "root element must be OpenSimDocument", "'Model'"},
        [] { return load_text("root.osim", "<Model name=\"m\"/>\n"); });
    add("OpenSimDocument without a Version attribute", L, "ERROR",
        {"noversion.osim:", "Version attribute"},
        [pend] { return load_text("noversion.osim", mutate(pend, " Version=\"40000\"", "")); });
    add("unsupported document version (1.9.1 format)", L, "ERROR",
        {"v10901.osim:", "unsupported document version 10901"}, [pend] {
            return load_text("v10901.osim", mutate(pend, "Version=\"40000\"", "Version=\"10901\""));
        });
    add("OpenSimDocument without a Model", L, "ERROR", {"nomodel.osim:1", "no Model element"}, [] {
        return load_text("nomodel.osim", "<OpenSimDocument Version=\"40000\"></OpenSimDocument>");
    });
    // -- unknown or unsupported elements
    add("unknown element in a BodySet", L, "ERROR", {"bone.osim:", "Bone 'x'", "BodySet"}, [pend] {
        return load_text("bone.osim", mutate(pend, "<Body name=\"bob\">",
                                             "<Bone name=\"x\"/><Body name=\"bob\">"));
    });
    add("unsupported joint type", L, "ERROR",
        {"screw.osim:", "ScrewJoint 'pivot'", "unsupported joint type"}, [pend] {
            std::string t = mutate(pend, "<PinJoint", "<ScrewJoint");
            return load_text("screw.osim", mutate(t, "</PinJoint>", "</ScrewJoint>"));
        });
    add("unsupported constraint type", L, "ERROR",
        {"roll.osim:", "RollingOnSurfaceConstraint 'roll'", "unsupported constraint type"}, [pend] {
            return load_text("roll.osim", mutate(pend, "</JointSet>",
                                                 "</JointSet><ConstraintSet><objects>"
                                                 "<RollingOnSurfaceConstraint name=\"roll\"/>"
                                                 "</objects></ConstraintSet>"));
        });
    // -- references to missing things
    add("joint names a missing body frame", L, "ERROR",
        {"nobody.osim:", "PinJoint 'pivot'", "socket_child_frame", "/bodyset/ghost"}, [pend] {
            return load_text("nobody.osim", mutate(pend, "/bodyset/bob", "/bodyset/ghost"));
        });
    add("joint names a missing offset frame", L, "ERROR",
        {"noframe.osim:", "r_humerus_offset_gone"}, [arm] {
            return load_text(
                "noframe.osim",
                mutate(arm, "<socket_child_frame>r_humerus_offset</socket_child_frame>",
                       "<socket_child_frame>r_humerus_offset_gone</socket_child_frame>"));
        });
    add("path point on a missing body", L, "ERROR",
        {"nopathbody.osim:", "PathPoint 'TRIlong-P2'", "/bodyset/ghost"}, [arm] {
            return load_text("nopathbody.osim",
                             mutate(arm,
                                    "<PathPoint name=\"TRIlong-P2\"><socket_parent_frame>/bodyset/"
                                    "r_humerus",
                                    "<PathPoint name=\"TRIlong-P2\"><socket_parent_frame>/bodyset/"
                                    "ghost"));
        });
    add("path wrap names a missing wrap object", L, "ERROR",
        {"nowrap.osim:", "PathWrap 'pathwrap'", "NOWRAP"}, [arm] {
            return load_text("nowrap.osim",
                             mutate(arm, "<PathWrap name=\"pathwrap\"><wrap_object>TRI<",
                                    "<PathWrap name=\"pathwrap\"><wrap_object>NOWRAP<"));
        });
    add("conditional path point names a missing coordinate", L, "ERROR",
        {"nocoord.osim:", "ConditionalPathPoint 'TRIlong-P3'", "r_elbow_nope"}, [arm] {
            return load_text(
                "nocoord.osim",
                mutate(arm,
                       "<PathPoint name=\"TRIlong-P3\"><socket_parent_frame>/bodyset/"
                       "r_humerus</socket_parent_frame><location>-0.03184 -0.22637 -0.01217"
                       "</location></PathPoint>",
                       "<ConditionalPathPoint name=\"TRIlong-P3\"><socket_parent_frame>"
                       "/bodyset/r_humerus</socket_parent_frame><location>-0.03184 -0.22637 "
                       "-0.01217</location><socket_coordinate>/jointset/r_elbow/r_elbow_nope"
                       "</socket_coordinate><range>0 1</range></ConditionalPathPoint>"));
        });
    // -- impossible mass properties
    add("negative mass", L, "ERROR", {"negmass.osim:", "Body 'bob'", "mass must be >= 0", "-1"},
        [pend] {
            return load_text("negmass.osim", mutate(pend, "<mass>1</mass>", "<mass>-1</mass>"));
        });
    add("negative principal moment of inertia", L, "ERROR",
        {"neginertia.osim:", "Body 'bob'", "inertia moments must be >= 0"}, [pend] {
            return load_text("neginertia.osim",
                             mutate(pend, "<inertia>1e-6 1e-6", "<inertia>-1e-6 1e-6"));
        });
    add("inertia with 3 numbers instead of 6", L, "ERROR",
        {"inertia3.osim:", "Body 'bob'", "inertia must have 6 numbers, got 3"}, [pend] {
            return load_text("inertia3.osim",
                             mutate(pend, "1e-6 1e-6 1e-6 0 0 0", "1e-6 1e-6 1e-6"));
        });
    add("non-numeric mass", L, "ERROR", {"abcmass.osim:", "Body 'bob'", "mass", "heavy"}, [pend] {
        return load_text("abcmass.osim", mutate(pend, "<mass>1</mass>", "<mass>heavy</mass>"));
    });
    add("NaN in a mass center", L, "ERROR", {"nancom.osim:", "Body 'bob'", "finite", "nan"},
        [pend] {
            return load_text("nancom.osim",
                             mutate(pend, "<mass_center>0 -1 0", "<mass_center>0 nan 0"));
        });
    add("coordinate range with min > max", L, "ERROR",
        {"range.osim:", "Coordinate 'r_shoulder_elev'", "range"}, [arm] {
            return load_text("range.osim", mutate(arm, "<range>-1.57079633 3.14159265</range>",
                                                  "<range>3.14159265 -1.57079633</range>"));
        });
    // -- impossible muscle parameters
    add("optimal_fiber_length = 0", L, "ERROR",
        {"lopt0.osim:", "Thelen2003Muscle 'TRIlong'", "optimal_fiber_length", "> 0", "got 0"},
        [arm] {
            return load_text("lopt0.osim", mutate(arm, "<optimal_fiber_length>0.134<",
                                                  "<optimal_fiber_length>0<"));
        });
    add("negative optimal_fiber_length", L, "ERROR",
        {"loptneg.osim:", "Thelen2003Muscle 'TRIlong'", "optimal_fiber_length", "-0.1"}, [arm] {
            return load_text("loptneg.osim", mutate(arm, "<optimal_fiber_length>0.134<",
                                                    "<optimal_fiber_length>-0.1<"));
        });
    add("tendon_slack_length = 0", L, "ERROR",
        {"lts0.osim:", "Thelen2003Muscle 'TRIlong'", "tendon_slack_length", "got 0"}, [arm] {
            return load_text("lts0.osim",
                             mutate(arm, "<tendon_slack_length>0.143<", "<tendon_slack_length>0<"));
        });
    add("negative max_isometric_force", L, "ERROR",
        {"fmaxneg.osim:", "Thelen2003Muscle 'TRIlong'", "max_isometric_force", "-798.52"}, [arm] {
            return load_text("fmaxneg.osim", mutate(arm, "<max_isometric_force>798.52<",
                                                    "<max_isometric_force>-798.52<"));
        });
    add("non-numeric optimal_fiber_length", L, "ERROR",
        {"loptabc.osim:", "optimal_fiber_length", "long"}, [arm] {
            return load_text("loptabc.osim", mutate(arm, "<optimal_fiber_length>0.134<",
                                                    "<optimal_fiber_length>long<"));
        });
    // -- load options
    add("unknown Thelen variant in the load options", "sinew_model_load_ex", "ERROR",
        {"load options", "thelen must be modern or deprecated", "'new'"},
        [] { return load(source_path("models/arm26.osim"), "thelen=new"); });
    add("unknown ellipsoid wrap method in the load options", "sinew_model_load_ex", "ERROR",
        {"load options", "ellipsoid_wrap must be opensim or geodesic", "'exact'"},
        [] { return load(source_path("models/arm26.osim"), "ellipsoid_wrap=exact"); });
    add("output selection names no output", "sinew_model_load_ex", "ERROR",
        {"arm26.osim", "output 'elbow_torque'"},
        [] { return load(source_path("models/arm26.osim"), "outputs=states,elbow_torque"); });

    // -- storage files
    const std::string S = "read_storage";
    add(".sto file is empty", S, "Error", {"empty.sto", "empty"},
        [] { return storage_text("empty.sto", "\n\n"); });
    add(".sto header without endheader", S, "Error", {"noend.sto:", "no 'endheader' line"},
        [] { return storage_text("noend.sto", kStoHead + "time\ta\tb\n0\t1\t2\n"); });
    add(".sto label count disagrees with nColumns", S, "Error",
        {"ncols.sto:7", "nColumns=3", "label line has 2 labels"},
        [] { return storage_text("ncols.sto", kStoHead + "endheader\ntime\ta\n0\t1\n"); });
    add(".sto row with too few values", S, "Error",
        {"shortrow.sto:9", "row has 2 values, expected 3"}, [] {
            return storage_text("shortrow.sto",
                                kStoHead + "endheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\n");
        });
    add(".sto row with too many values", S, "Error",
        {"longrow.sto:8", "row has 4 values, expected 3"}, [] {
            return storage_text("longrow.sto", kStoHead + "endheader\ntime\ta\tb\n0\t1\t2\t3\n");
        });
    add(".sto cell that is not a number", S, "Error",
        {"cell.sto:9", "column 3 (b)", "'1.2.3' is not a number"}, [] {
            return storage_text("cell.sto",
                                kStoHead + "endheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\t1.2.3\n");
        });
    add(".sto first column is not time", S, "Error",
        {"notime.sto:7", "first column label must be 'time'", "'t'"},
        [] { return storage_text("notime.sto", kStoHead + "endheader\nt\ta\tb\n0\t1\t2\n"); });
    add(".sto nRows that is not a number", S, "Error", {"nrows.sto:3", "nRows", "'many'"}, [] {
        return storage_text("nrows.sto",
                            "states\nversion=1\nnRows=many\nnColumns=3\nendheader\ntime\ta\tb\n");
    });
    add(".sto with nothing after endheader", S, "Error",
        {"nolabels.sto:", "no column label line after endheader"},
        [] { return storage_text("nolabels.sto", kStoHead + "endheader\n"); });
    add("initial states file naming no state of the model", "run_forward (states_file)", "Error",
        {"otherstates.sto", "none of its columns names a state of the model"}, [] {
            const std::string p =
                write_scratch_file(dir(), "otherstates.sto",
                                   kStoHead + "endheader\ntime\tknee\thip\n0\t1\t2\n0.1\t1\t2\n");
            return forward("", p);
        });

    // -- ControlSet files
    const std::string C = "read_control_set";
    add("ControlSet naming a muscle the model lacks", "run_forward (controls_file)", "Error",
        {"ghost.xml", "control 'DELT1.excitation'", "names no actuator of the model"}, [] {
            const std::string p = write_scratch_file(
                dir(), "ghost.xml",
                kControlsHead + control("DELT1.excitation", node("0", "0.5") + node("1", "0.5")) +
                    kControlsTail);
            return forward(p, "");
        });
    add("ControlSet that is not well-formed XML", C, "Error", {"badxml.xml:", "XML error"},
        [] { return controls_text("badxml.xml", kControlsHead + "<ControlLinear name=\"a\">"); });
    add("unsupported control type", C, "Error",
        {"ctype.xml:", "unsupported control type <ControlSpline>", "'BRA.excitation'"}, [] {
            return controls_text(
                "ctype.xml",
                kControlsHead + "<ControlSpline name=\"BRA.excitation\"/>\n" + kControlsTail);
        });
    add("control nodes out of time order", C, "Error",
        {"order.xml:", "ControlLinear 'BRA.excitation'", "before the previous node", "0.2"}, [] {
            return controls_text(
                "order.xml",
                kControlsHead + control("BRA.excitation", node("0.5", "0.1") + node("0.2", "0.3")) +
                    kControlsTail);
        });
    add("control node value that is not a number", C, "Error",
        {"nodeval.xml:", "ControlLinearNode 2 of ControlLinear 'BRA.excitation'", "'high'"}, [] {
            return controls_text(
                "nodeval.xml", kControlsHead +
                                   control("BRA.excitation", node("0", "0.1") + node("1", "high")) +
                                   kControlsTail);
        });
    add("control defined twice", C, "Error", {"twice.xml:", "defined twice"}, [] {
        return controls_text("twice.xml",
                             kControlsHead + control("BRA.excitation", node("0", "0.1")) +
                                 control("BRA.excitation", node("0", "0.2")) + kControlsTail);
    });

    // -- setup files
    const std::string U = "read_forward_setup";
    add("setup file with final_time before initial_time", U, "Error",
        {"times.xml:", "<final_time> of ForwardTool 'run'", "must be >= initial_time"}, [] {
            return setup_text("times.xml", setup("<initial_time>1</initial_time>\n"
                                                 "<final_time>0.5</final_time>\n"));
        });
    add("setup file with a non-positive integrator tolerance", U, "Error",
        {"tol.xml:", "integrator_error_tolerance", "must be > 0, got 0"}, [] {
            return setup_text("tol.xml", setup("<integrator_error_tolerance>0"
                                               "</integrator_error_tolerance>\n"));
        });
    add("setup file with a non-numeric time", U, "Error",
        {"num.xml:", "<final_time> of ForwardTool 'run'", "must be a number", "'soon'"},
        [] { return setup_text("num.xml", setup("<final_time>soon</final_time>\n")); });
    add("setup file without a ForwardTool", U, "Error", {"notool.xml:", "no <ForwardTool> element"},
        [] {
            return setup_text("notool.xml",
                              "<OpenSimDocument Version=\"30000\"><CMCTool/></OpenSimDocument>");
        });

    // -- evaluation through the C ABI
    const std::string D = "sinew_derivatives";
    add("derivatives before initial states", D, "ERROR",
        {"sinew_derivatives called before sinew_initial_states"}, [] {
            Arm a(nullptr, false);
            return a.derivatives();
        });
    add("equilibrate before initial states", "sinew_equilibrate", "ERROR",
        {"sinew_equilibrate called before sinew_initial_states"}, [] {
            Arm a(nullptr, false);
            return a.result(sinew_equilibrate(a.inst, 0.0, a.x.data(), a.u.data()));
        });
    add("NaN in x", D, "ERROR", {"state 1 'r_elbow_flex' is not finite: nan"}, [] {
        Arm a;
        a.x[a.state("r_elbow_flex")] = std::numeric_limits<double>::quiet_NaN();
        return a.derivatives();
    });
    add("Inf in u", D, "ERROR", {"input 3 'BIClong' is not finite: inf"}, [] {
        Arm a;
        a.u[sinew_input_index(a.model, "BIClong")] = std::numeric_limits<double>::infinity();
        return a.derivatives();
    });
    add("NaN time", D, "ERROR", {"time is not finite"}, [] {
        Arm a;
        return a.result(
            sinew_derivatives(a.inst, std::nan(""), a.x.data(), a.u.data(), a.xdot.data()));
    });
    add("excitations outside [0, 1] (clamped, then evaluated)", D, "WARNING",
        {"2 excitation(s) outside [0, 1] clamped at t = 0"}, [] {
            Arm a;
            a.u[0] = 1.5;
            a.u[1] = -0.2;
            return a.derivatives();
        });
    add("projection tolerance that is not positive", "sinew_project_ex", "ERROR",
        {"projection tolerance must be positive and finite, got -1e-06"}, [] {
            Arm a;
            return a.result(sinew_project_ex(a.inst, 0.0, a.x.data(), 1e-10, -1e-6));
        });
    add("null xdot", D, "ERROR", {"sinew_derivatives: null vector argument"}, [] {
        Arm a;
        return a.result(sinew_derivatives(a.inst, 0.0, a.x.data(), a.u.data(), nullptr));
    });
    add("null u for a model with inputs", "sinew_outputs", "ERROR",
        {"sinew_outputs: null u for a model with inputs"}, [] {
            Arm a;
            std::vector<double> y(sinew_num_outputs(a.model));
            return a.result(sinew_outputs(a.inst, 0.0, a.x.data(), nullptr, y.data()));
        });
    add("null instance", D, "FATAL", {"null instance"}, [] {
        std::vector<double> x(4), xdot(4);
        sinew_status st = sinew_derivatives(nullptr, 0.0, x.data(), nullptr, xdot.data());
        return Outcome{sinew_status_name(st), sinew_last_error(nullptr)};
    });
    add("new instance of a null model", "sinew_instance_new", "ERROR", {"(no instance)"}, [] {
        sinew_instance *s = reinterpret_cast<sinew_instance *>(&s);  // must be overwritten
        sinew_status st = sinew_instance_new(nullptr, &s);
        return Outcome{sinew_status_name(st), s == nullptr ? "(no instance)" : "(instance set)"};
    });
    add("fiber length <= 0 (2.x Thelen form): cannot be evaluated", D, "DISCARD",
        {"Thelen2003Muscle_Deprecated 'BIClong'", "fiber length is too short to evaluate",
         "fiber_length -0.001"},
        [] {
            Arm a("thelen=deprecated");
            a.x[a.state("BIClong.fiber_length")] = -0.001;
            return a.derivatives();
        });
    add("zero mass and zero inertia on a moving joint (singular mass matrix)", D, "DISCARD",
        {"body 'bob' makes the mass matrix singular", "no mass or inertia"}, [pend] {
            std::string t = mutate(pend, "<mass>1</mass>", "<mass>0</mass>");
            t = mutate(t, "1e-6 1e-6 1e-6 0 0 0", "0 0 0 0 0 0");
            return derivatives_at_start(write_scratch_file(dir(), "massless.osim", t), nullptr);
        });
    // A path end on a thin, one-sided ellipsoid's surface, where the geodesic search finds no
    // shortest path (found by a random scan): OpenSim's path stands in, and the call says so.
    add("ellipsoid_wrap=geodesic finds no geodesic (OpenSim's path used)", D, "WARNING",
        {"Thelen2003Muscle 'm': ellipsoid_wrap=geodesic found no geodesic over 'thin'",
         "OpenSim's path stands in"},
        [pend] {
            std::string t = mutate(pend, "<Ground name=\"ground\" />", kThinEllipsoidOnGround);
            t = mutate(t, "</JointSet>", std::string("</JointSet>\n") + kMuscleOverIt);
            return derivatives_at_start(write_scratch_file(dir(), "nogeodesic.osim", t),
                                        "ellipsoid_wrap=geodesic");
        });
    model_typo_cases(add, arm, pend);
    model_number_cases(add, arm, pend);
    setup_and_states_cases(add);
    return c;
}

// ---- the document ---------------------------------------------------------------------------

// Paths that differ between machines are replaced by placeholders.
std::string portable(std::string s) {
    auto replace_all = [&s](const std::string &from, const std::string &to) {
        for (std::size_t at = s.find(from); at != std::string::npos;
             at = s.find(from, at + to.size()))
            s.replace(at, from.size(), to);
    };
    replace_all(dir(), "<tmp>");
    replace_all(std::string(SINEW_SOURCE_DIR), "<src>");
    return s;
}

std::string cell(const std::string &s) {
    std::string out;
    for (char ch : s) {
        if (ch == '|')
            out += "\\|";
        else if (ch == '\n')
            out += "<br>";
        else if (ch == '\r')
            continue;
        else
            out += ch;
    }
    return out;
}

std::string markdown(const std::vector<Case> &cases, const std::vector<Outcome> &outcomes) {
    std::ostringstream md;
    md << "# Bad inputs and their messages\n\n"
          "Generated by `tests/test_bad_inputs.cpp`; do not edit by hand. The test fails when\n"
          "this file differs from what it generates; after changing a case or a message, run\n"
          "`SINEW_REGENERATE_DOCS=1 build/tests/test_bad_inputs` to rewrite it.\n\n"
          "Each row is one bad input, the call a user meets it through, the status that call\n"
          "returned (a `sinew_status` name, or `Error` for a `sinew::Error` thrown by a reader or\n"
          "the forward tool; `warning` for a load or run that succeeded with warnings, shown\n"
          "as `sinew_model_warning`, `ForwardSetup::warnings` or `ForwardResult::warnings` give\n"
          "them, one a line) and its message. `<tmp>` stands for the test's scratch folder and\n"
          "`<src>` for the source tree. Wrong input port widths are reported by the S-function\n"
          "(`sfunction/sinew_sfun.c`, tested in `tests/test_stubhost_errors.cpp`); the C ABI\n"
          "itself takes the widths from "
          "`sinew_num_states`/`sinew_num_inputs`/`sinew_num_outputs`.\n\n"
          "| # | bad input | call | status | message |\n|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < cases.size(); ++i) {
        md << "| " << i + 1 << " | " << cell(cases[i].input) << " | `" << cases[i].door << "` | "
           << outcomes[i].status << " | " << cell(portable(outcomes[i].message)) << " |\n";
    }
    md << "\n" << cases.size() << " cases.\n";
    return md.str();
}

TEST(BadInputs, EachIsReportedWithItsMessage) {
    const std::vector<Case> cases = catalogue();
    ASSERT_GE(cases.size(), 30u);
    std::vector<Outcome> outcomes;
    for (const Case &k : cases) {
        SCOPED_TRACE(k.input);
        Outcome o = k.provoke();
        EXPECT_EQ(o.status, k.status) << o.message;
        for (const std::string &part : k.expect)
            EXPECT_NE(o.message.find(part), std::string::npos)
                << "message: " << o.message << "\n  lacks: " << part;
        outcomes.push_back(std::move(o));
    }

    const std::string generated = markdown(cases, outcomes);
    const std::string out_path = std::string(SINEW_BINARY_DIR) + "/bad_inputs.md";
    std::ofstream(out_path, std::ios::binary) << generated;
    const std::string doc_path = source_path("docs/bad_inputs.md");
    const char *regen = std::getenv("SINEW_REGENERATE_DOCS");
    if (regen && std::string(regen) == "1") {
        std::ofstream(doc_path, std::ios::binary) << generated;
        std::printf("rewrote %s\n", doc_path.c_str());
    }
    EXPECT_EQ(read_text(doc_path), generated)
        << doc_path << " is stale: compare with " << out_path
        << ", then regenerate it with SINEW_REGENERATE_DOCS=1";
}

// nRows is a hint: a corrupt, huge value must not make the reader reserve gigabytes (found by
// reading the reader for the fuzzers: std::bad_alloc would have escaped it).
TEST(BadInputs, HugeDeclaredRowCountIsOnlyAHint) {
    const sinew::Storage s = sinew::parse_storage(
        "big\nversion=1\nnRows=2000000000\nnColumns=2\nendheader\ntime\ta\n0\t1\n", "big.sto");
    EXPECT_EQ(s.declared_rows, 2000000000);
    ASSERT_EQ(s.num_rows(), 1);
    EXPECT_LT(s.rows.capacity(), 1000u);
}

// DISCARD leaves the host's buffers untouched, and the instance recovers on the next good x.
TEST(BadInputs, DiscardWritesNothing) {
    Arm a("thelen=deprecated;outputs=states,muscle_forces");
    ASSERT_NE(a.inst, nullptr);
    const double sentinel = -12345.678;
    std::vector<double> good = a.x;
    a.x[a.state("TRIlat.fiber_length")] = 0.0;
    std::fill(a.xdot.begin(), a.xdot.end(), sentinel);
    EXPECT_EQ(sinew_derivatives(a.inst, 0.0, a.x.data(), a.u.data(), a.xdot.data()), SINEW_DISCARD);
    for (double v : a.xdot) EXPECT_EQ(v, sentinel);
    std::vector<double> y(sinew_num_outputs(a.model), sentinel);
    ASSERT_GT(y.size(), a.x.size());
    EXPECT_EQ(sinew_outputs(a.inst, 0.0, a.x.data(), a.u.data(), y.data()), SINEW_DISCARD);
    EXPECT_NE(std::string(sinew_last_error(a.inst)).find("TRIlat"), std::string::npos);
    for (double v : y) EXPECT_EQ(v, sentinel);
    // Equilibrium from an unevaluable x: x is left as it was.
    std::vector<double> before = a.x;
    sinew_status eq = sinew_equilibrate(a.inst, 0.0, a.x.data(), a.u.data());
    if (eq != SINEW_OK && eq != SINEW_WARNING) {
        for (std::size_t i = 0; i < a.x.size(); ++i) EXPECT_EQ(a.x[i], before[i]) << i;
    }
    // A good x afterwards evaluates normally and clears the message.
    EXPECT_EQ(sinew_derivatives(a.inst, 0.0, good.data(), a.u.data(), a.xdot.data()), SINEW_OK);
    EXPECT_STREQ(sinew_last_error(a.inst), "");
    for (double v : a.xdot) EXPECT_TRUE(std::isfinite(v) && v != sentinel);
}

// ERROR for NaN input also leaves the buffers untouched; WARNING (clamped) writes them.
TEST(BadInputs, ErrorWritesNothingWarningWrites) {
    Arm a;
    ASSERT_NE(a.inst, nullptr);
    const double sentinel = 777.0;
    std::fill(a.xdot.begin(), a.xdot.end(), sentinel);
    std::vector<double> u = a.u;
    u[2] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(sinew_derivatives(a.inst, 0.0, a.x.data(), u.data(), a.xdot.data()), SINEW_ERROR);
    for (double v : a.xdot) EXPECT_EQ(v, sentinel);
    std::vector<double> y(sinew_num_outputs(a.model), sentinel);
    EXPECT_EQ(sinew_outputs(a.inst, 0.0, a.x.data(), u.data(), y.data()), SINEW_ERROR);
    for (double v : y) EXPECT_EQ(v, sentinel);
    // Clamping: u = 2 evaluates as u = 1.
    u = a.u;
    u[2] = 2.0;
    std::vector<double> clamped(a.xdot.size()), at_one(a.xdot.size());
    EXPECT_EQ(sinew_derivatives(a.inst, 0.0, a.x.data(), u.data(), clamped.data()), SINEW_WARNING);
    u[2] = 1.0;
    EXPECT_EQ(sinew_derivatives(a.inst, 0.0, a.x.data(), u.data(), at_one.data()), SINEW_OK);
    EXPECT_EQ(clamped, at_one);
}

// Freeing the model before its instances is safe: an instance keeps the plant alive. (Calls on
// freed handles: tests/test_abi_edges.cpp.)
TEST(BadInputs, ModelFreedBeforeInstance) {
    sinew_model *m = nullptr;
    char err[512] = "";
    ASSERT_EQ(sinew_model_load(source_path("models/pendulum.osim").c_str(), &m, err, sizeof err),
              SINEW_OK)
        << err;
    sinew_instance *s = nullptr;
    ASSERT_EQ(sinew_instance_new(m, &s), SINEW_OK);
    std::vector<double> x(sinew_num_states(m)), xdot(x.size());
    sinew_model_free(m);
    ASSERT_EQ(sinew_initial_states(s, 0.0, x.data()), SINEW_OK);
    EXPECT_EQ(sinew_derivatives(s, 0.0, x.data(), nullptr, xdot.data()), SINEW_OK);
    EXPECT_NEAR(xdot[1], -9.80665 * std::sin(1.0), 1e-3);  // pendulum, theta = 1 rad
    sinew_instance_free(s);
    sinew_instance_free(nullptr);
    sinew_model_free(nullptr);
}

// The forward tool stops at a state it cannot evaluate, reports time, reason and last good
// state, and keeps every row written so far on disk.
TEST(BadInputs, ForwardFailureKeepsRows) {
    const std::string d = scratch_dir("bad_inputs_forward");
    const std::string states =
        write_scratch_file(d, "tiny.sto",
                           "tiny\nversion=1\nnRows=1\nnColumns=3\ninDegrees=no\nendheader\n"
                           "time\tBIClong.fiber_length\tTRIlong.fiber_length\n0\t0.0005\t0.0005\n");
    const std::string controls = write_scratch_file(
        d, "full.xml",
        kControlsHead + control("BIClong.excitation", node("0", "1") + node("1", "1")) +
            kControlsTail);
    sinew::ForwardOptions o;
    o.model_file = source_path("models/arm26.osim");
    o.load.thelen_deprecated = true;
    o.final_time = 0.2;
    o.states_file = states;
    o.controls_file = controls;
    o.results_directory = d + "/results";
    o.name = "failing";
    o.quiet = true;
    sinew::ForwardResult r = sinew::run_forward(o);
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.message.find("integration failed at t = "), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("fiber length is too short"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("last good state (t = "), std::string::npos) << r.message;
    EXPECT_NE(r.message.find(r.partial_path), std::string::npos) << r.message;
    EXPECT_LT(r.message.size(), 1000u) << r.message;  // names a few states, not all
    ASSERT_GT(r.states.num_rows(), 1);
    const double t_fail = r.states.rows.back()[0];
    EXPECT_LT(t_fail, o.final_time);
    // Every row is on disk in the partial file, and it reads back.
    sinew::Storage disk = sinew::read_storage(r.partial_path);
    EXPECT_EQ(disk.num_rows(), r.states.num_rows());
    EXPECT_EQ(disk.declared_rows, r.states.num_rows());
    EXPECT_NEAR(disk.rows.back()[0], t_fail, 1e-8);

    // A step limit: the same report, and the rows so far.
    o.load.thelen_deprecated = false;
    o.states_file.clear();
    o.controls_file.clear();
    o.max_steps = 10;
    o.name = "limited";
    r = sinew::run_forward(o);
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.message.find("maximum_number_of_integrator_steps (10)"), std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("last good state"), std::string::npos);
    EXPECT_NE(r.message.find("larger --max-steps"), std::string::npos) << r.message;
    EXPECT_EQ(sinew::read_storage(r.partial_path).num_rows(), 11);

    // A singular mass matrix (a massless bob): refused before the first step, naming the
    // coordinate and the body; no file is written.
    std::string pend = read_text(source_path("models/pendulum.osim"));
    pend = mutate(mutate(pend, "<mass>1</mass>", "<mass>0</mass>"), "1e-6 1e-6 1e-6 0 0 0",
                  "0 0 0 0 0 0");
    o = sinew::ForwardOptions();
    o.model_file = write_scratch_file(d, "massless.osim", pend);
    o.final_time = 0.1;
    o.results_directory = d + "/results";
    o.name = "massless";
    o.quiet = true;
    std::filesystem::remove(d + "/results/massless_states.sto");  // a stale file of an old run
    try {
        sinew::run_forward(o);
        ADD_FAILURE() << "a massless pendulum was integrated";
    } catch (const sinew::Error &e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("massless.osim: the mass matrix is singular"), std::string::npos)
            << what;
        EXPECT_NE(what.find("coordinate(s) theta (massless bodies 'bob'"), std::string::npos)
            << what;
    }
    EXPECT_FALSE(std::ifstream(d + "/results/massless_states.sto").good());
}

}  // namespace
