// The `sinew` command: forward, info, compare, and the tools built on the core.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "io/compare.h"
#include "io/model_reader.h"
#include "io/storage.h"
#include "model/error.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "tools/export_fmu.h"
#include "tools/export_urdf.h"
#include "tools/forward_tool.h"

extern "C" int sinew_stub_simulate_main(int argc, char **argv);  // hosts/stub
extern "C" int sinew_stub_demo_main(int argc, char **argv);      // hosts/stub/demo
#include <sstream>

#include "io/control_set.h"
#include "tools/muscle_analysis.h"
#include "tools/static_optimization.h"
#include "tools/viewer.h"
#include "tools/viewer_frames.h"

namespace {

const char *kUsage =
    "usage: sinew COMMAND ...\n"
    "  forward [SETUP.xml] [options]   run a forward simulation (OpenSim ForwardTool setup)\n"
    "      --model FILE  --controls FILE  --states FILE  --results-dir DIR  --name NAME\n"
    "      --initial-time T  --final-time T  --tolerance TOL  --max-step H  --min-step H\n"
    "      --max-steps N  --integrator rk-merson|rk-feldberg|rk3|cvode-bdf|cvode-adams\n"
    "      --equilibrate on|off  --precision N  --report-interval DT\n"
    "      --mot (coordinates in degrees for OpenSim's GUI)  --state-names names|paths\n"
    "      --load-options 'muscles=off;thelen=deprecated;gravity=0,-9.80665,0'  --quiet\n"
    "  info MODEL [--load-options OPTS]  print states, inputs and outputs\n"
    "  compare A.sto B.sto  RMS and max difference per column over the common span\n"
    "  analyze MODEL MOTION.sto [--activation A] [--results-dir DIR] [--name N]\n"
    "      [--load-options OPTS]   muscle lengths, forces and moment arms along a motion\n"
    "  simulate DIAGRAM.txt | --preset NAME [options]  run a block diagram in the stub host\n"
    "      (the S-function integrated by the host's solvers; see docs/stubhost.md)\n"
    "  export-fmu MODEL.osim -o OUT.fmu [--load-options S] [--model-identifier ID]\n"
    "      [--fmu-binary PATH]   an FMI 2.0 Model Exchange FMU of the model\n"
    "  export-urdf MODEL.osim -o OUT.urdf   the skeleton as URDF plus a muscle sidecar\n"
    "  demo pole [--duration S] [--seed N] [--solver ode45|ode15s] [--controller off] [--out DIR]\n"
    "      the arm balancing a pole under random pushes (docs/closed_loop.md)\n"
    "  static-opt MODEL [--pose q1,q2,...] [--controls-out FILE] [--states-out FILE]\n"
    "      [--load-options OPTS]"
    "      activations that hold the pose at rest (least squared activations), residuals\n"
    "  view RESULTS.sto --model MODEL [-o view.html] [--geometry DIR] [--three three.min.js]\n"
    "      [--extra FILE.sto] [--arrow BODY@x,y,z=COLX,COLY,COLZ] [--title T]\n"
    "      [--frames DIR [--fps 30] [--width W] [--height H]]   a browser viewer, PNG frames\n";

// Command-line arguments as name -> value, with positionals kept in order.
struct Args {
    std::vector<std::string> positional;
    std::vector<std::pair<std::string, std::string>> named;
    bool flag(const std::string &name) const {
        for (const auto &n : named)
            if (n.first == name) return true;
        return false;
    }
    const std::string *get(const std::string &name) const {
        const std::string *found = nullptr;
        for (const auto &n : named)
            if (n.first == name) found = &n.second;
        return found;
    }
};

Args parse_args(int argc, char **argv, int first, const std::vector<std::string> &flags) {
    Args a;
    for (int i = first; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) == 0) {
            std::string name = s.substr(2);
            auto eq = name.find('=');
            if (eq != std::string::npos) {
                a.named.push_back({name.substr(0, eq), name.substr(eq + 1)});
            } else if (std::find(flags.begin(), flags.end(), name) != flags.end()) {
                a.named.push_back({name, ""});
            } else {
                if (i + 1 >= argc) throw sinew::Error("option --" + name + " needs a value");
                a.named.push_back({name, argv[++i]});
            }
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

double to_number(const std::string &option, const std::string &text) {
    char *end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0')
        throw sinew::Error("option --" + option + ": '" + text + "' is not a number");
    return v;
}

int cmd_forward(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {"quiet", "mot"});
    sinew::ForwardOptions o;
    if (!a.positional.empty()) o = sinew::forward_options_from_setup(a.positional[0]);
    static const char *known[] = {
        "model",       "controls",  "states",          "results-dir",  "name",      "initial-time",
        "final-time",  "tolerance", "max-step",        "min-step",     "max-steps", "integrator",
        "equilibrate", "precision", "report-interval", "load-options", "quiet"};
    static const char *gui_files[] = {"mot", "state-names"};  // docs/viewing.md
    for (const auto &n : a.named) {
        bool ok = false;
        for (const char *k : known) ok = ok || n.first == k;
        for (const char *k : gui_files) ok = ok || n.first == k;
        if (!ok) throw sinew::Error("forward: unknown option --" + n.first);
    }
    if (auto v = a.get("model")) o.model_file = *v;
    if (auto v = a.get("controls")) o.controls_file = *v;
    if (auto v = a.get("states")) o.states_file = *v;
    if (auto v = a.get("results-dir")) o.results_directory = *v;
    if (auto v = a.get("name")) o.name = *v;
    if (auto v = a.get("initial-time")) o.initial_time = to_number("initial-time", *v);
    if (auto v = a.get("final-time")) o.final_time = to_number("final-time", *v);
    if (auto v = a.get("tolerance")) o.tolerance = to_number("tolerance", *v);
    if (auto v = a.get("max-step")) o.max_step = to_number("max-step", *v);
    if (auto v = a.get("min-step")) o.min_step = to_number("min-step", *v);
    if (auto v = a.get("max-steps")) o.max_steps = static_cast<int>(to_number("max-steps", *v));
    if (auto v = a.get("integrator")) o.integrator = *v;
    if (auto v = a.get("equilibrate")) o.equilibrate = *v == "on" || *v == "true";
    if (auto v = a.get("precision")) o.precision = static_cast<int>(to_number("precision", *v));
    if (auto v = a.get("report-interval")) o.report_interval = to_number("report-interval", *v);
    if (auto v = a.get("load-options")) o.load = sinew::parse_load_options(*v);
    o.quiet = a.flag("quiet");
    o.write_mot = a.flag("mot");
    if (auto v = a.get("state-names")) {
        if (*v != "names" && *v != "paths")
            throw sinew::Error("forward: --state-names " + *v + ": choose names or paths");
        o.state_path_names = *v == "paths";
    }
    if (o.model_file.empty())
        throw sinew::Error("forward: no model (give a setup file or --model)");
    sinew::ForwardResult r = sinew::run_forward(o);
    if (!r.ok) {
        std::fprintf(stderr, "%s\n", r.message.c_str());
        std::fprintf(stderr, "rows written so far: %s (%d rows)\n", r.states_path.c_str(),
                     static_cast<int>(r.states.rows.size()));
        return 1;
    }
    if (!o.quiet && isatty(1))
        std::printf("wrote %s: %d steps, %ld evaluations, %.3f s\n", r.states_path.c_str(), r.steps,
                    r.derivative_evaluations, r.wall_seconds);
    return 0;
}

int cmd_info(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {});
    if (a.positional.size() != 1) throw sinew::Error("info: give one model file");
    sinew::LoadOptions opts;
    if (auto v = a.get("load-options")) opts = sinew::parse_load_options(*v);
    auto plant = sinew::Plant::build(sinew::read_model_file(a.positional[0]), opts);
    const auto &spec = plant->spec();
    std::printf("model %s (%s, document version %d)\n", spec.name.c_str(), spec.source_file.c_str(),
                spec.file_version);
    std::printf(
        "bodies %zu, joints %zu, coordinates %d, muscles %d, other actuators %d, "
        "constraints %d\n",
        spec.bodies.size() - 1, spec.joints.size(), plant->num_coordinates(), plant->num_muscles(),
        plant->num_actuators(), plant->num_constraints());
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

int cmd_analyze(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {});
    if (a.positional.size() != 2) throw sinew::Error("analyze: give a model and a motion file");
    sinew::MuscleAnalysisOptions o;
    o.model_file = a.positional[0];
    o.motion_file = a.positional[1];
    if (auto v = a.get("activation")) o.activation = to_number("activation", *v);
    if (auto v = a.get("results-dir")) o.results_directory = *v;
    if (auto v = a.get("name")) o.name = *v;
    if (auto v = a.get("load-options")) o.load = sinew::parse_load_options(*v);
    auto result = sinew::run_muscle_analysis(o);
    std::printf("wrote %zu MuscleAnalysis files (%d rows) to %s\n", result.size(),
                result.begin()->second.num_rows(), o.results_directory.c_str());
    return 0;
}

int cmd_static_opt(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {});
    if (a.positional.size() != 1) throw sinew::Error("static-opt: give one model file");
    sinew::LoadOptions opts;
    if (auto v = a.get("load-options")) opts = sinew::parse_load_options(*v);
    auto plant = sinew::Plant::build(sinew::read_model_file(a.positional[0]), opts);
    std::vector<double> q(plant->num_coordinates());
    for (int c = 0; c < plant->num_coordinates(); ++c)
        q[c] = plant->spec().coordinates[c].default_value;
    if (auto v = a.get("pose")) {
        std::stringstream in(*v);
        std::string item;
        int c = 0;
        while (std::getline(in, item, ',')) {
            if (c >= plant->num_coordinates())
                throw sinew::Error("static-opt: --pose has too many values");
            q[c++] = to_number("pose", item);
        }
        if (c != plant->num_coordinates())
            throw sinew::Error("static-opt: --pose needs " +
                               std::to_string(plant->num_coordinates()) +
                               " values (coordinates in model order)");
    }
    sinew::StaticOptimizationResult r = sinew::static_optimization(plant, q.data());
    std::printf("static optimisation of %s (%d iterations)\n", plant->spec().name.c_str(),
                r.iterations);
    for (int c = 0; c < plant->num_coordinates(); ++c)
        std::printf("  %-20s q = %10.6f   residual %.3e\n",
                    plant->spec().coordinates[c].name.c_str(), r.x[c], r.residual[c]);
    for (int m = 0; m < plant->num_muscles(); ++m)
        std::printf("  %-20s activation %.6f\n", plant->muscles()[m].model->name().c_str(),
                    r.activations[m]);
    if (auto v = a.get("controls-out")) {
        std::vector<std::string> names;
        for (const auto &m : plant->muscles()) names.push_back(m.model->name());
        sinew::write_constant_control_set(*v, plant->spec().name + "_static_optimization", names,
                                          r.activations, 0.0, 1.0);
        std::printf("wrote %s\n", v->c_str());
    }
    if (auto v = a.get("states-out")) {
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

int cmd_view(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {});
    sinew::ViewerOptions o;
    std::vector<std::string> files;
    for (size_t i = 0; i < a.positional.size(); ++i) {
        if (a.positional[i] != "-o") {
            files.push_back(a.positional[i]);
        } else if (i + 1 < a.positional.size()) {
            o.output = a.positional[++i];
        } else {
            throw sinew::Error("view: -o needs a file name");
        }
    }
    if (files.size() != 1) throw sinew::Error("view: give one results file (and --model MODEL)");
    o.results_file = files[0];
    static const char *known[] = {"model", "output", "geometry", "three", "load-options", "extra",
                                  "arrow", "title",  "frames",   "fps",   "width",        "height"};
    for (const auto &n : a.named) {
        bool ok = false;
        for (const char *k : known) ok = ok || n.first == k;
        if (!ok) throw sinew::Error("view: unknown option --" + n.first);
        if (n.first == "extra") o.extra_files.push_back(n.second);
        if (n.first == "arrow") o.arrows.push_back(sinew::parse_viewer_arrow(n.second));
    }
    if (auto v = a.get("model")) o.model_file = *v;
    if (o.model_file.empty()) throw sinew::Error("view: --model MODEL is needed");
    if (auto v = a.get("output")) o.output = *v;
    if (auto v = a.get("geometry")) o.geometry_dir = *v;
    if (auto v = a.get("three")) o.three_js = *v;
    if (auto v = a.get("title")) o.title = *v;
    if (auto v = a.get("load-options")) o.load = sinew::parse_load_options(*v);
    sinew::FrameOptions f;  // checked before the page is written
    if (auto v = a.get("fps")) f.fps = to_number("fps", *v);
    if (auto v = a.get("width")) f.width = static_cast<int>(to_number("width", *v));
    if (auto v = a.get("height")) f.height = static_cast<int>(to_number("height", *v));
    if (!(f.fps > 0 && f.fps <= 1000)) throw sinew::Error("view: --fps must be in (0, 1000]");
    sinew::ViewerResult r = sinew::write_viewer(o);
    if (!r.warning.empty()) std::fprintf(stderr, "sinew view: warning: %s\n", r.warning.c_str());
    std::printf("wrote %s: %d frames, %d meshes\n", r.path.c_str(), r.frames, r.meshes_loaded);
    if (auto dir = a.get("frames")) {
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

int cmd_compare(int argc, char **argv) {
    Args a = parse_args(argc, argv, 2, {});
    if (a.positional.size() != 2) throw sinew::Error("compare: give two storage files");
    sinew::Storage A = sinew::read_storage(a.positional[0]);
    sinew::Storage B = sinew::read_storage(a.positional[1]);
    sinew::StorageComparison c = sinew::compare_storages(A, B);
    std::printf("%s", sinew::format_comparison(c).c_str());
    if (c.rows == 0 || c.columns.empty()) {
        std::fprintf(stderr, "compare: nothing compared (no common columns or time span)\n");
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    std::string cmd = argv[1];
    try {
        if (cmd == "forward") return cmd_forward(argc, argv);
        if (cmd == "info") return cmd_info(argc, argv);
        if (cmd == "compare") return cmd_compare(argc, argv);
        if (cmd == "analyze") return cmd_analyze(argc, argv);
        if (cmd == "static-opt") return cmd_static_opt(argc, argv);
        if (cmd == "view") return cmd_view(argc, argv);
        if (cmd == "export-urdf") return sinew::export_urdf_main(argc, argv);
        if (cmd == "export-fmu") return sinew::export_fmu_main(argc - 1, argv + 1);
        if (cmd == "demo") return sinew_stub_demo_main(argc - 1, argv + 1);
        if (cmd == "simulate") return sinew_stub_simulate_main(argc - 1, argv + 1);
        if (cmd == "--version") {
            std::printf("sinew %s\n", SINEW_VERSION_STRING);
            return 0;
        }
        std::fprintf(stderr, "sinew: unknown command '%s'\n%s", cmd.c_str(), kUsage);
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sinew %s: %s\n", cmd.c_str(), e.what());
        return 1;
    }
}
