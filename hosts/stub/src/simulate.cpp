// `sinew simulate`: runs a diagram description (or a preset) in the stub host.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "blocks.h"
#include "host_error.h"
#include "io/io_text.h"
#include "options/options.h"
#include "sfunction_block.h"
#include "stubhost.h"

// The C entry point (stub_commands.h); the command itself is sinew::stub::simulate_main.
extern "C" int sinew_stub_simulate_main(int argc, char **argv) {
    return sinew::stub::simulate_main(argc, argv);
}

namespace sinew::stub {

namespace {

// The command, declared for the one option parser of `sinew` (src/options/options.h), which
// checks the arguments and writes the usage.
sinew::cli::Option option(const char *name, const char *placeholder, const char *help,
                          const char *default_text = "") {
    return sinew::cli::option(name, sinew::cli::Kind::Text, placeholder, help, default_text);
}

const sinew::cli::Command &simulate_command() {
    using sinew::cli::Kind;
    static const sinew::cli::Command c = [] {
        sinew::cli::Command command{
            "simulate",
            "DESCRIPTION | --preset arm26-open-loop | --print-preset arm26-open-loop",
            "run a block diagram description (or a preset) in the stub host (docs/stubhost.md)",
            0,
            1,
            {option("preset", "NAME", "run a preset diagram instead of a description file"),
             option("print-preset", "NAME",
                    "print the preset's description (with the paths "
                    "below) and exit"),
             option("model", "FILE", "preset: the model", "models/arm26.osim"),
             option("controls", "FILE", "preset: the ControlSet",
                    "models/arm26_flexion_controls.xml"),
             option("initial-states", "FILE", "preset: the initial states (.sto)",
                    "the model's defaults"),
             option("model-options", "OPTS", "preset: the model's load options"),
             option("out", "FILE", "preset: the states file", "arm26_open_loop_states.sto"),
             option("solver", "NAME", "the solver", "ode45"),
             option("reltol", "R", "relative tolerance", "1e-3"),
             option("abstol", "A|auto",
                    "absolute tolerance, one value or comma-separated per "
                    "state",
                    "auto"),
             option("max-step", "H|auto", "largest step", "(tf - t0) / 50"),
             option("initial-step", "H|auto", "first step", "auto"),
             option("fixed-step", "H|auto", "ode4's step", "(tf - t0) / 50"),
             option("min-step", "H|auto", "smallest step", "16 eps |t|"),
             option("t0", "T", "override the description's start time"),
             option("tf", "T", "override the description's stop time"),
             option("sfunction", "FILE", "the S-function module for blocks without module="),
             option("trace", "FILE", "write every S-function call (method, t, major) to FILE")},
            "solvers: ode45, ode4, ode15s (CVODE BDF), ode113 (CVODE Adams), ode23s "
            "(Rosenbrock), ode23tb (TR-BDF2)\n"};
        return command;
    }();
    return c;
}

// Preset argument names map to PresetPaths fields.
bool take_preset_arg(PresetPaths &p, const std::string &arg, const std::string &value) {
    if (arg == "--model")
        p.model = value;
    else if (arg == "--controls")
        p.controls = value;
    else if (arg == "--initial-states")
        p.initial_states = value;
    else if (arg == "--model-options")
        p.model_options = value;
    else if (arg == "--out")
        p.out = value;
    else
        return false;
    return true;
}

// A finite number for option `arg`, or HostError naming it.
double finite_number(const std::string &arg, const std::string &text) {
    double v = 0;  // independent of the process locale, as every reader
    if (!iotext::parse_double(text, v) || !std::isfinite(v))
        throw HostError(arg + " " + text + ": must be a finite number");
    return v;
}

std::string quoted(const std::string &s) {
    return "\"" + s + "\"";
}

}  // namespace

std::string preset_description(const std::string &preset, const PresetPaths &p) {
    if (preset != "arm26-open-loop")
        throw HostError("unknown preset '" + preset + "' (arm26-open-loop)");
    std::string d;
    d += "# arm26, open loop: the Forward tool's setting as a diagram. Excitations from a\n";
    d += "# ControlSet, ordered for the model's inputs, drive the S-function; a logger writes\n";
    d += "# the states.\n";
    d += "name arm26_open_loop\n";
    d += "time 0 " + std::to_string(p.tf) + "\n";
    d += "solver " + p.solver + "\n";
    d += "block controls controlset file=" + quoted(p.controls) + " for=arm\n";
    d += "block arm sfunction model_file=" + quoted(p.model);
    if (!p.initial_states.empty()) d += " initial_states_file=" + quoted(p.initial_states);
    if (!p.model_options.empty()) d += " model_options=" + quoted(p.model_options);
    d += "\n";
    d += "block states log file=" + quoted(p.out) + "\n";
    d += "connect controls -> arm\n";
    d += "connect arm -> states\n";
    return d;
}

namespace {

// What the command line asks for, once the options are read.
struct SimulateRequest {
    std::string description_path, preset, print_preset, trace_path;
    std::string module = default_sfunction_module();
    PresetPaths paths;
    std::vector<std::pair<std::string, std::string>> solver_settings;
    std::string solver_name;
    double t0 = 0, tf = 0;
    bool have_t0 = false, have_tf = false;
};

// The options' values into the request; throws for a value that is not valid.
SimulateRequest read_request(const sinew::cli::Args &args) {
    SimulateRequest r;
    if (!args.positional.empty()) r.description_path = args.positional[0];
    for (const auto &[name, value] : args.values) {
        const std::string arg = "--" + name;
        if (name == "preset") {
            r.preset = value;
        } else if (name == "print-preset") {
            r.print_preset = value;
        } else if (name == "solver") {
            r.solver_name = value;
        } else if (name == "t0") {
            r.t0 = finite_number(arg, value);
            r.have_t0 = true;
        } else if (name == "tf") {
            r.tf = finite_number(arg, value);
            r.have_tf = true;
            r.paths.tf = r.tf;
        } else if (name == "sfunction") {
            r.module = value;
        } else if (name == "trace") {
            r.trace_path = value;
        } else if (!take_preset_arg(r.paths, arg, value)) {
            std::string key = name;  // a solver setting: reltol, max_step, ...
            for (auto &c : key)
                if (c == '-') c = '_';
            r.solver_settings.emplace_back(key, value);
        }
    }
    return r;
}

// The description file or preset, with the command line's solver and times.
Description requested_description(const SimulateRequest &r) {
    Description d = r.preset.empty() ? read_description(r.description_path)
                                     : parse_description(preset_description(r.preset, r.paths),
                                                         "preset " + r.preset, "");
    if (!r.solver_name.empty()) d.solver.kind = parse_solver_kind(r.solver_name);
    for (const auto &kv : r.solver_settings) apply_solver_setting(d.solver, kv.first, kv.second);
    if (r.have_t0) d.t0 = r.t0;
    if (r.have_tf) d.tf = r.tf;
    check_tolerances(d.solver);  // before the loggers open their files
    return d;
}

// --trace: every S-function block's recorded calls, one a line.
void write_trace(const Diagram &diagram, const std::string &path) {
    std::ofstream f(path);
    f << "block\tmethod\tt\tmajor\n";
    for (const auto &b : diagram.blocks()) {
        auto *s = dynamic_cast<SfunctionBlock *>(b.get());
        if (s == nullptr) continue;
        char t[40];
        for (const auto &c : s->calls()) {
            std::snprintf(t, sizeof t, "%.17g", c.t);
            f << s->name() << '\t' << c.method << '\t' << t << '\t' << (c.major ? 1 : 0) << '\n';
        }
    }
}

// After a failed run: the failure, and the rows each logger kept.
void report_failure(const Diagram &diagram, const std::string &failure) {
    std::cerr << "sinew simulate: " << failure << "\n";
    for (const auto &b : diagram.blocks())
        if (auto *l = dynamic_cast<LoggerBlock *>(b.get()))
            if (!l->partial_path().empty())
                std::cerr << "sinew simulate: kept " << l->times().size() << " rows in "
                          << l->partial_path() << "\n";
}

void print_summary(const Description &d, const Diagram &diagram, const RunResult &result) {
    std::printf("%s: t = %g .. %g with %s: %ld steps, %ld rejected, %ld derivative evaluations\n",
                d.name.c_str(), d.t0, result.t_end, solver_kind_name(d.solver.kind),
                result.stats.steps, result.stats.rejected, result.stats.derivative_evals);
    for (const auto &b : diagram.blocks())
        if (auto *l = dynamic_cast<LoggerBlock *>(b.get()))
            std::printf("  %s: %zu rows x %zu columns\n", l->name().c_str(), l->times().size(),
                        l->labels().size());
}

// Builds and runs the diagram; the exit code (0 ran, 1 failed). The trace is written either way.
int run_request(const SimulateRequest &r) {
    const Description d = requested_description(r);
    Diagram diagram(d.name);
    BuildOptions options;
    options.default_sfunction = r.module;
    options.record_calls = !r.trace_path.empty();
    build_diagram(d, diagram, options);
    std::string failure;
    RunResult result;
    try {
        result = diagram.run(d.t0, d.tf, d.solver);
    } catch (const std::exception &e) {
        failure = e.what();
    }
    if (!r.trace_path.empty()) write_trace(diagram, r.trace_path);
    if (!failure.empty()) {
        report_failure(diagram, failure);
        return 1;
    }
    print_summary(d, diagram, result);
    return 0;
}

}  // namespace

int simulate_main(int argc, char **argv) {
    const sinew::cli::Command &command = simulate_command();
    SimulateRequest request;
    try {
        const sinew::cli::Args args = sinew::cli::parse(command, argc, argv, 1);
        if (args.help) {
            std::cout << sinew::cli::usage(command);
            return 0;
        }
        request = read_request(args);
        if (!request.print_preset.empty()) {
            std::cout << preset_description(request.print_preset, request.paths);
            return 0;
        }
        if (request.description_path.empty() == request.preset.empty())
            throw HostError("give one DESCRIPTION file or --preset NAME");
    } catch (const std::exception &e) {
        std::cerr << "sinew simulate: " << e.what() << "\n" << sinew::cli::usage(command);
        return 2;
    }
    try {
        return run_request(request);
    } catch (const std::exception &e) {
        std::cerr << "sinew simulate: " << e.what() << "\n";
        return 1;
    }
}

}  // namespace sinew::stub
