// The `sinew` command: forward, info, compare, and the tools built on the core.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cli/linearize_command.h"
#include "io/compare.h"
#include "io/control_set.h"
#include "io/io_text.h"
#include "io/model_reader.h"
#include "io/storage.h"
#include "model/error.h"
#include "options/options.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "stub_commands.h"
#include "sweep/sweep_command.h"
#include "sweep/sweep_mpi_launch.h"
#include "tools/export_fmu.h"
#include "tools/export_urdf.h"
#include "tools/forward_tool.h"
#include "tools/muscle_analysis.h"
#include "tools/static_optimization.h"
#include "tools/viewer.h"
#include "tools/viewer_frames.h"

namespace {

using sinew::cli::Command;
using sinew::cli::Kind;
using sinew::cli::Option;
using sinew::cli::UsageError;

const double kInf = std::numeric_limits<double>::infinity();

Option text(const char *name, const char *placeholder, const char *help,
            const char *default_text = "") {
    return sinew::cli::option(name, Kind::Text, placeholder, help, default_text);
}

Option number(const char *name, const char *placeholder, const char *help, const char *default_text,
              double min, bool min_exclusive, double max = kInf, Kind kind = Kind::Number) {
    return sinew::cli::option(name, kind, placeholder, help, default_text, min, min_exclusive, max);
}

using sinew::cli::choice;

// The option, also spelled -o.
Option short_o(Option o) {
    o.short_name = 'o';
    return o;
}

Option flag(const char *name, const char *help) {
    return sinew::cli::option(name, Kind::Flag, "", help);
}

const Option kLoadOptions = text("load-options", "OPTS",
                                 "model load options, e.g. 'muscles=off;thelen=deprecated;"
                                 "gravity=0,-9.80665,0' (docs/load_options.md)",
                                 "none");

const Option kStrictLoad =
    flag("strict", "unknown elements in the model file are errors, not warnings");

const Command &forward_command() {
    static const Command c{
        "forward",
        "[SETUP.xml]",
        "run a forward simulation (an OpenSim ForwardTool setup, or --model); flags override "
        "the setup's values",
        0,
        1,
        {text("model", "FILE", "the model (.osim)", "the setup's <model_file>"),
         text("controls", "FILE",
              "excitations: a ControlSet .xml, or a .sto/.mot with a column per input", "none: 0"),
         text("states", "FILE", "initial states (.sto), columns matched by state name",
              "model defaults"),
         text("results-dir", "DIR", "where the results go", "Results, or the setup's"),
         text("name", "NAME", "result prefix: DIR/NAME_states.sto", "the model's name"),
         number("initial-time", "T", "start time in s", "0", -kInf, false),
         number("final-time", "T", "end time in s, after the start", "1", -kInf, false),
         number("tolerance", "TOL", "integrator error tolerance", "1e-5", 0, true, 1),
         number("max-step", "H", "largest step in s", "1", 0, true),
         number("min-step", "H", "smallest step in s (CVODE: only when not 1e-8)", "1e-8", 0, true),
         number("max-steps", "N", "step limit", "20000", 1, false, 2e9, Kind::Integer),
         choice("integrator", sinew::forward_integrators(), "the integrator", "rk-merson"),
         choice("equilibrate", {"on", "off"},
                "solve the muscle states for equilibrium at the start",
                "on with --model, the setup's value with a setup"),
         number("precision", "N", "decimals written in the .sto", "8", 1, false, 20, Kind::Integer),
         number("report-interval", "DT",
                "write rows every DT s (interpolated) instead of every step", "0: every step", 0,
                false),
         flag("mot",
              "also write DIR/NAME_coordinates.mot: the coordinates in degrees, a motion "
              "OpenSim's GUI loads"),
         choice("state-names", {"names", "paths"},
                "state labels: OpenSim 3 names or OpenSim 4 paths (/jointset/...)", "names"),
         kLoadOptions,
         flag("strict",
              "unknown elements in the setup and model files, unknown states columns and "
              "inputs the controls leave out are errors, not warnings"),
         flag("quiet", "no progress and no list of the files written")},
        "Writes DIR/NAME_states.sto. A run that fails keeps its rows in "
        "DIR/NAME_states.partial.sto\nand leaves an earlier NAME_states.sto untouched.\n"};
    return c;
}

const Command &info_command() {
    static const Command c{"info", "MODEL", "print a model's states, inputs and outputs",
                           1,      1,       {kLoadOptions, kStrictLoad},
                           ""};
    return c;
}

const Command &compare_command() {
    static const Command c{"compare",
                           "A.sto B.sto",
                           "RMS and largest difference per common column over the common span",
                           2,
                           2,
                           {},
                           ""};
    return c;
}

const Command &analyze_command() {
    static const Command c{
        "analyze",
        "MODEL MOTION.sto",
        "muscle lengths, forces and moment arms along a motion (as OpenSim's MuscleAnalysis)",
        2,
        2,
        {number("activation", "A", "activation of the muscles whose activation the motion lacks",
                "1", 0, false, 1),
         text("results-dir", "DIR", "where the results go", "."),
         text("name", "NAME", "result prefix: DIR/NAME_MuscleAnalysis_<quantity>.sto",
              "the motion's file name without extension"),
         kLoadOptions, kStrictLoad, flag("quiet", "no list of the files written")},
        "Coordinates, speeds, activations and fiber lengths come from the motion's columns "
        "when present;\nspeeds missing are differentiated, fiber lengths missing are put at "
        "equilibrium.\n"};
    return c;
}

const Command &static_opt_command() {
    static const Command c{
        "static-opt",
        "MODEL",
        "activations that hold a pose at rest (least squared activations), and the residuals",
        1,
        1,
        {text("pose", "q1,q2,...", "coordinate values in model order", "the model's defaults"),
         text("controls-out", "FILE", "write the activations as a constant ControlSet",
              "not written"),
         text("states-out", "FILE", "write the state at the pose (.sto)", "not written"),
         kLoadOptions, kStrictLoad},
        ""};
    return c;
}

// Commands whose parsing lives elsewhere: their usage comes from their own --help.
struct Delegated {
    const char *name;
    const char *synopsis;
    const char *summary;
};
const Delegated kDelegated[] = {
    {"simulate", "DIAGRAM.txt | --preset NAME",
     "run a block diagram in the stub host (docs/stubhost.md)"},
    {"demo", "pole", "the arm balancing a pole under random pushes (docs/closed_loop.md)"},
    {"tune", "pole",
     "the pole controller's tuning, reported on unseen seeds (docs/closed_loop.md)"},
    {"linearize", "MODEL --states F.sto -o lin.txt|lin.npz",
     "the block's A, B, C, D at a state (docs/linearization.md)"},
};

const Command &view_command() {
    static const Command c{
        "view",
        "RESULTS.sto",
        "a self-contained HTML viewer of a result (docs/viewing.md)",
        1,
        1,
        {text("model", "MODEL", "the model the results belong to (required)"),
         short_o(text("output", "FILE", "the HTML file", "view.html")),
         text("geometry", "DIR", "where the bone meshes (.vtp) are",
              "a Geometry folder beside the model"),
         text("three", "FILE", "three.min.js to inline",
              "$SINEW_THREE_JS, else Debian's libjs-three"),
         text("extra", "FILE.sto", "more columns to plot (may be repeated)"),
         text("arrow", "BODY@x,y,z=COLX,COLY,COLZ",
              "a force arrow from three columns (may be repeated)"),
         text("title", "T", "the page title", "the results file's name"), kLoadOptions,
         text("frames", "DIR", "also write PNG frames (headless Chromium; an MP4 with ffmpeg)"),
         number("fps", "N", "frames per second with --frames", "30", 0, true, 1000),
         number("width", "W", "frame width in pixels", "960", 16, false, 8192, Kind::Integer),
         number("height", "H", "frame height in pixels", "720", 16, false, 8192, Kind::Integer)},
        ""};
    return c;
}

const Command &sweep_command() {
    static const Command c{
        "sweep",
        "SPEC.json",
        "many runs (pole demo, forward, diagram) over varied values, one CSV row each "
        "(docs/sweeps.md)",
        1,
        1,
        {number("workers", "N", "worker threads", "the number of cores", 1, false, 4096,
                Kind::Integer),
         text("output", "FILE.csv", "the results table", "the spec's \"output\""),
         text("sto-dir", "DIR", "also keep each run's .sto files there", "the spec's \"sto_dir\""),
         flag("resume", "keep the table's rows and make only the runs it lacks"),
         flag("quiet", "no progress on stderr")},
        "Under mpirun (Open MPI) the same command runs one worker per rank, rank 0 handing out\n"
        "runs and writing the table: mpirun -np N [--hostfile H] sinew sweep SPEC.json\n"};
    return c;
}

const Command &export_fmu_command() {
    static const Command c{
        "export-fmu",
        "MODEL.osim",
        "an FMI 2.0 Model Exchange FMU of the model (docs/fmi.md)",
        1,
        1,
        {short_o(text("output", "OUT.fmu", "the FMU to write (required)")),
         text("load-options", "OPTS", "load options the FMU's instances use (sinew.h)", "none"),
         text("model-identifier", "ID", "the FMU's model identifier", "from the model's name"),
         text("fmu-binary", "PATH", "the prebuilt FMU binary",
              "$SINEW_FMU_BINARY, else sinew_fmu.so beside the sinew executable")},
        ""};
    return c;
}

const Command &export_urdf_command() {
    static const Command c{
        "export-urdf",
        "MODEL.osim",
        "the skeleton as URDF plus a muscle sidecar (docs/urdf.md)",
        1,
        1,
        {short_o(
             text("output", "OUT.urdf", "the URDF to write", "MODEL.urdf in the current folder")),
         text("sidecar", "OUT_muscles.xml",
              "the muscles, wrap objects, markers and gravity; load it to get the whole model back",
              "OUT_muscles.xml beside the URDF")},
        ""};
    return c;
}

std::vector<const Command *> own_commands() {
    return {&forward_command(), &info_command(),       &compare_command(),
            &analyze_command(), &static_opt_command(), &view_command(),
            &sweep_command(),   &export_fmu_command(), &export_urdf_command()};
}

std::string overview() {
    std::string out =
        "usage: sinew COMMAND [ARGS] [options]\n       sinew help [COMMAND] | "
        "sinew COMMAND --help | sinew --version\ncommands:\n";
    auto line = [&](const std::string &name, const std::string &synopsis,
                    const std::string &summary) {
        out += "  " + name + " " + synopsis + "\n      " + summary + "\n";
    };
    for (const Command *c : own_commands()) line(c->name, c->synopsis, c->summary);
    for (const auto &d : kDelegated) line(d.name, d.synopsis, d.summary);
    return out;
}

// Reads and builds a model (unknown elements are errors under opts.strict) and prints its
// warnings to stderr.
std::shared_ptr<const sinew::Plant> load_plant(const std::string &path,
                                               const sinew::LoadOptions &opts) {
    auto plant = sinew::Plant::build(sinew::read_model_file(path, opts.strict), opts);
    // The reader's warnings and the plant's own (dropped controllers, ignored probes).
    for (const std::string &w : plant->warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
    return plant;
}

// Prints a message once, prefixed with the command ("sinew forward: ..."), dropping a repeated
// "forward: " the message may already start with.
void report(const std::string &command, const std::string &message) {
    std::string text = message;
    const std::string own = command + ": ";
    while (text.rfind(own, 0) == 0) text.erase(0, own.size());
    std::fprintf(stderr, "sinew %s: %s\n", command.c_str(), text.c_str());
}

int cmd_forward(const sinew::cli::Args &a) {
    sinew::ForwardOptions o;
    const bool from_setup = !a.positional.empty();
    if (from_setup) o = sinew::forward_options_from_setup(a.positional[0]);
    // Equilibrium at the start by default for --model runs; a setup's own setting wins.
    if (!from_setup) o.equilibrate = true;
    if (auto v = a.text("model")) o.model_file = *v;
    if (auto v = a.text("controls")) o.controls_file = *v;
    if (auto v = a.text("states")) o.states_file = *v;
    if (auto v = a.text("results-dir")) o.results_directory = *v;
    if (auto v = a.text("name")) o.name = *v;
    o.initial_time = a.number("initial-time", o.initial_time);
    o.final_time = a.number("final-time", o.final_time);
    o.tolerance = a.number("tolerance", o.tolerance);
    o.max_step = a.number("max-step", o.max_step);
    o.min_step = a.number("min-step", o.min_step);
    o.max_steps = a.integer("max-steps", o.max_steps);
    if (auto v = a.text("integrator")) o.integrator = *v;
    if (auto v = a.text("equilibrate")) o.equilibrate = *v == "on";
    o.precision = a.integer("precision", o.precision);
    o.report_interval = a.number("report-interval", o.report_interval);
    if (auto v = a.text("load-options")) o.load = sinew::parse_load_options(*v);
    o.quiet = a.has("quiet");
    o.write_mot = a.has("mot");
    if (auto v = a.text("state-names")) o.state_path_names = *v == "paths";
    o.strict = a.has("strict") || o.load.strict;
    o.load.strict = o.strict;
    if (o.model_file.empty()) throw UsageError("no model (give a setup file or --model)");
    sinew::validate_forward_options(o);  // setup values and flags together
    sinew::ForwardResult r = sinew::run_forward(o);
    for (const auto &w : r.warnings) report("forward", "WARNING: " + w);
    if (!r.ok) {
        report("forward", r.message);
        std::fprintf(stderr, "sinew forward: kept %d rows in %s\n",
                     static_cast<int>(r.states.rows.size()), r.partial_path.c_str());
        return 1;
    }
    if (!o.quiet)
        std::printf("wrote %s (%d rows; %d steps, %ld evaluations, %.3f s)\n",
                    r.states_path.c_str(), r.states.num_rows(), r.steps, r.derivative_evaluations,
                    r.wall_seconds);
    return 0;
}

int cmd_info(const sinew::cli::Args &a) {
    sinew::LoadOptions opts;
    if (auto v = a.text("load-options")) opts = sinew::parse_load_options(*v);
    if (a.has("strict")) opts.strict = true;
    auto plant = load_plant(a.positional[0], opts);
    const auto &spec = plant->spec();
    std::printf("model %s (%s, document version %d)\n", spec.name.c_str(), spec.source_file.c_str(),
                spec.file_version);
    std::printf(
        "bodies %zu, joints %zu, coordinates %d, muscles %d, other actuators %d, "
        "constraints %d, path forces %d\n",
        spec.bodies.size() - 1, spec.joints.size(), plant->num_coordinates(), plant->num_muscles(),
        plant->num_actuators(), plant->num_constraints(), plant->num_path_forces());
    std::printf("gravity %g %g %g\n", spec.gravity[0], spec.gravity[1], spec.gravity[2]);
    std::printf("states (%d), with their default values:\n", plant->num_states());
    std::vector<double> x0(plant->num_states());
    plant->state_to_x(plant->default_state(), x0.data());
    for (int i = 0; i < plant->num_states(); ++i)
        std::printf("  %-40s %.10g\n", plant->state_names()[i].c_str(), x0[i]);
    std::printf("inputs (%d): actuator controls (muscle excitations in [0, 1]), then loads\n",
                plant->num_inputs());
    for (int i = 0; i < plant->num_inputs(); ++i) {
        const char *kind = plant->input_is_excitation(i)  ? "excitation"
                           : i < plant->num_excitations() ? "control"
                                                          : "external load";
        std::printf("  %-40s %s\n", plant->input_names()[i].c_str(), kind);
    }
    std::printf("outputs selected (%zu)%s:\n", plant->outputs().size(),
                plant->output_feedthrough() ? ", direct feedthrough" : "");
    for (const auto &o : plant->outputs()) std::printf("  %s\n", o.name.c_str());
    std::printf("outputs available (%zu):\n", plant->available_outputs().size());
    for (const auto &o : plant->available_outputs())
        std::printf("  %s%s\n", o.name.c_str(), o.feedthrough ? "  (depends on u)" : "");
    return 0;
}

int cmd_analyze(const sinew::cli::Args &a) {
    sinew::MuscleAnalysisOptions o;
    o.model_file = a.positional[0];
    o.motion_file = a.positional[1];
    if (a.has("activation")) o.activation = a.number("activation", o.activation);
    if (auto v = a.text("results-dir")) o.results_directory = *v;
    if (auto v = a.text("name")) o.name = *v;
    if (auto v = a.text("load-options")) o.load = sinew::parse_load_options(*v);
    if (a.has("strict")) o.load.strict = true;
    sinew::MuscleAnalysisReport report_out;
    sinew::run_muscle_analysis(o, &report_out);
    for (const auto &w : report_out.warnings) report("analyze", "WARNING: " + w);
    if (!a.has("quiet"))
        for (const auto &f : report_out.files) std::printf("wrote %s\n", f.c_str());
    return 0;
}

// Coordinate values "q1,q2,..." in model order.
std::vector<double> parse_pose(const std::string &text, const sinew::Plant &plant) {
    std::vector<double> q;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        double v = 0;
        if (!sinew::iotext::parse_double(item, v) || !std::isfinite(v))
            throw UsageError("--pose: '" + item + "' is not a finite number");
        q.push_back(v);
    }
    if (static_cast<int>(q.size()) != plant.num_coordinates())
        throw UsageError("--pose needs " + std::to_string(plant.num_coordinates()) +
                         " values (coordinates in model order), got " + std::to_string(q.size()));
    return q;
}

int cmd_static_opt(const sinew::cli::Args &a) {
    sinew::LoadOptions opts;
    if (auto v = a.text("load-options")) opts = sinew::parse_load_options(*v);
    if (a.has("strict")) opts.strict = true;
    auto plant = load_plant(a.positional[0], opts);
    std::vector<double> q(plant->num_coordinates());
    for (int c = 0; c < plant->num_coordinates(); ++c)
        q[c] = plant->spec().coordinates[c].default_value;
    if (auto v = a.text("pose")) q = parse_pose(*v, *plant);
    sinew::StaticOptimizationResult r = sinew::static_optimization(plant, q.data());
    std::printf("static optimisation of %s (%d iterations)\n", plant->spec().name.c_str(),
                r.iterations);
    for (int c = 0; c < plant->num_coordinates(); ++c)
        std::printf("  %-20s q = %10.6f   residual %.3e\n",
                    plant->spec().coordinates[c].name.c_str(), r.x[c], r.residual[c]);
    for (int m = 0; m < plant->num_muscles(); ++m)
        std::printf("  %-20s activation %.6f\n", plant->muscles()[m].model->name().c_str(),
                    r.activations[m]);
    if (auto v = a.text("controls-out")) {
        std::vector<std::string> names;
        for (const auto &m : plant->muscles()) names.push_back(m.model->name());
        // Written beside and renamed, so a failure never leaves a truncated file.
        const std::string partial = *v + ".partial";
        sinew::write_constant_control_set(partial, plant->spec().name + "_static_optimization",
                                          names, r.activations, 0.0, 1.0);
        std::filesystem::rename(partial, *v);
        std::printf("wrote %s\n", v->c_str());
    }
    if (auto v = a.text("states-out")) {
        sinew::Storage st;
        st.name = plant->spec().name + "_static_optimization_states";
        st.labels.push_back("time");
        for (const auto &n : plant->state_names()) st.labels.push_back(n);
        std::vector<double> row{0.0};
        row.insert(row.end(), r.x.begin(), r.x.end());
        st.rows.push_back(row);
        sinew::write_storage(*v, st, sinew::kRoundTripPrecision);
        std::printf("wrote %s\n", v->c_str());
    }
    return 0;
}

int cmd_view(const sinew::cli::Args &a) {
    sinew::ViewerOptions o;
    o.results_file = a.positional[0];
    const std::string *model = a.text("model");
    if (!model) throw UsageError("--model MODEL is needed (the model the results belong to)");
    o.model_file = *model;
    for (const auto &[name, value] : a.values) {
        if (name == "extra") o.extra_files.push_back(value);
        if (name == "arrow") o.arrows.push_back(sinew::parse_viewer_arrow(value));
    }
    if (auto v = a.text("output")) o.output = *v;
    if (auto v = a.text("geometry")) o.geometry_dir = *v;
    if (auto v = a.text("three")) o.three_js = *v;
    if (auto v = a.text("title")) o.title = *v;
    if (auto v = a.text("load-options")) o.load = sinew::parse_load_options(*v);
    sinew::FrameOptions f;  // checked by the parser before the page is written
    f.fps = a.number("fps", f.fps);
    f.width = a.integer("width", f.width);
    f.height = a.integer("height", f.height);
    sinew::ViewerResult r = sinew::write_viewer(o);
    if (!r.warning.empty()) report("view", "WARNING: " + r.warning);
    std::printf("wrote %s: %d frames, %d meshes\n", r.path.c_str(), r.frames, r.meshes_loaded);
    if (auto dir = a.text("frames")) {
        f.html = r.path;
        f.directory = *dir;
        sinew::Storage results = sinew::read_storage(o.results_file);
        f.t0 = results.time(0);
        f.t1 = results.time(results.num_rows() - 1);
        sinew::FrameResult fr = sinew::write_viewer_frames(f);
        std::printf("wrote %d frames to %s%s%s\n", fr.frames, dir->c_str(),
                    fr.mp4.empty() ? " (no ffmpeg: no MP4)" : ", and ", fr.mp4.c_str());
    }
    return 0;
}

int cmd_compare(const sinew::cli::Args &a) {
    sinew::Storage A = sinew::read_storage(a.positional[0]);
    sinew::Storage B = sinew::read_storage(a.positional[1]);
    sinew::StorageComparison c = sinew::compare_storages(A, B);
    std::printf("%s", sinew::format_comparison(c).c_str());
    if (c.rows == 0 || c.columns.empty()) {
        std::fprintf(stderr, "sinew compare: nothing compared (no common columns or time span)\n");
        return 1;
    }
    return 0;
}

int cmd_sweep(const sinew::cli::Args &a) {
    sinew::sweep::SweepOptions o;
    o.spec = a.positional[0];
    if (auto v = a.text("output")) o.output = *v;
    if (auto v = a.text("sto-dir")) o.sto_dir = *v;
    o.workers = a.integer("workers", 0);
    o.resume = a.has("resume");
    o.quiet = a.has("quiet");
    if (sinew::sweep::under_mpirun()) return sinew::sweep::exec_mpi_sweep(o);
    return sinew::sweep::run_local(o);
}

int cmd_export_fmu(const sinew::cli::Args &a) {
    sinew::ExportFmuOptions o;
    o.model_file = a.positional[0];
    const std::string *out = a.text("output");
    if (!out) throw UsageError("-o OUT.fmu is needed (the FMU to write)");
    o.output_file = *out;
    if (auto v = a.text("load-options")) o.load_options = *v;
    if (auto v = a.text("model-identifier")) o.model_identifier = *v;
    if (auto v = a.text("fmu-binary")) o.fmu_binary = *v;
    sinew::export_fmu(o);
    return 0;
}

int cmd_export_urdf(const sinew::cli::Args &a) {
    sinew::ExportUrdfOptions o;
    o.model_file = a.positional[0];
    if (auto v = a.text("output")) o.urdf_file = *v;
    if (auto v = a.text("sidecar")) o.sidecar_file = *v;
    const sinew::ExportUrdfResult r = sinew::export_urdf(o);
    for (const auto &n : r.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
    std::printf("wrote %s and %s\n", r.urdf_file.c_str(), r.sidecar_file.c_str());
    return 0;
}

using Handler = int (*)(const sinew::cli::Args &);

Handler handler_of(const std::string &name) {
    if (name == "forward") return cmd_forward;
    if (name == "info") return cmd_info;
    if (name == "compare") return cmd_compare;
    if (name == "analyze") return cmd_analyze;
    if (name == "static-opt") return cmd_static_opt;
    if (name == "view") return cmd_view;
    if (name == "sweep") return cmd_sweep;
    if (name == "export-fmu") return cmd_export_fmu;
    if (name == "export-urdf") return cmd_export_urdf;
    return nullptr;
}

const Command *own_command(const std::string &name) {
    for (const Command *c : own_commands())
        if (c->name == name) return c;
    return nullptr;
}

// Runs a command that parses its own arguments; argv[1] is the command's name.
int run_delegated(const std::string &name, int argc, char **argv) {
    if (name == "demo") return sinew_stub_demo_main(argc - 1, argv + 1);
    if (name == "linearize") return sinew::cli::linearize_main(argc, argv);
    if (name == "tune") return sinew_stub_tune_main(argc - 1, argv + 1);
    return sinew_stub_simulate_main(argc - 1, argv + 1);
}

bool is_delegated(const std::string &name) {
    for (const auto &d : kDelegated)
        if (name == d.name) return true;
    return false;
}

std::vector<std::string> command_names() {
    std::vector<std::string> names{"help"};
    for (const Command *c : own_commands()) names.push_back(c->name);
    for (const auto &d : kDelegated) names.push_back(d.name);
    return names;
}

int unknown_command(const std::string &name) {
    const std::string near = sinew::cli::closest(name, command_names());
    std::fprintf(stderr, "sinew: unknown command '%s'%s\n%s", name.c_str(),
                 near.empty() ? "" : (" (did you mean " + near + "?)").c_str(), overview().c_str());
    return 2;
}

int help(const std::string &name) {
    if (name.empty()) {
        std::fputs(overview().c_str(), stdout);
        return 0;
    }
    if (const Command *c = own_command(name)) {
        std::fputs(sinew::cli::usage(*c).c_str(), stdout);
        return 0;
    }
    if (is_delegated(name)) {
        std::string program = "sinew", cmd = name, flag = "--help";
        char *args[] = {program.data(), cmd.data(), flag.data(), nullptr};
        return run_delegated(name, 3, args);
    }
    return unknown_command(name);
}

int run_own(const Command &command, int argc, char **argv) {
    sinew::cli::Args args;
    try {
        args = sinew::cli::parse(command, argc, argv, 2);
    } catch (const UsageError &e) {
        report(command.name, e.what());
        std::fputs(sinew::cli::usage(command).c_str(), stderr);
        return 2;
    }
    if (args.help) return help(command.name);
    try {
        return handler_of(command.name)(args);
    } catch (const UsageError &e) {
        report(command.name, e.what());
        std::fputs(sinew::cli::usage(command).c_str(), stderr);
        return 2;
    } catch (const std::exception &e) {
        report(command.name, e.what());
        return 1;
    }
}

}  // namespace

// The commands' entry point, called by the `sinew` launcher (src/launcher/launcher.cpp).
extern "C" __attribute__((visibility("default"))) int sinew_cli_main(int argc, char **argv) {
    if (argc < 2) {
        std::fputs(overview().c_str(), stderr);
        return 2;
    }
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h") return help("");
    if (cmd == "--version" || cmd == "version") {
        std::printf("sinew %s\n", SINEW_VERSION_STRING);
        return 0;
    }
    if (cmd == "help") {
        if (argc > 3) {
            std::fprintf(stderr, "sinew help: give at most one command\n%s", overview().c_str());
            return 2;
        }
        return help(argc == 3 ? argv[2] : "");
    }
    if (const Command *c = own_command(cmd)) return run_own(*c, argc, argv);
    if (is_delegated(cmd)) {
        try {
            return run_delegated(cmd, argc, argv);
        } catch (const std::exception &e) {
            report(cmd, e.what());
            return 1;
        }
    }
    return unknown_command(cmd);
}
