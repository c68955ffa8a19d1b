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
#include "sfunction_block.h"
#include "stubhost.h"

namespace sinew::stub {

namespace {

const char kUsage[] =
    "usage: sinew simulate DESCRIPTION [options]\n"
    "       sinew simulate --preset arm26-open-loop [--model FILE] [--controls FILE]\n"
    "                      [--initial-states FILE] [--model-options OPTS] [--out FILE] [options]\n"
    "       sinew simulate --print-preset arm26-open-loop [preset paths]\n"
    "options:\n"
    "  --solver NAME         ode45 (default), ode4, ode15s (CVODE BDF), ode113 (CVODE Adams),\n"
    "                        ode23s (Rosenbrock), ode23tb (TR-BDF2)\n"
    "  --reltol R            relative tolerance (default 1e-3)\n"
    "  --abstol A|auto       absolute tolerance, one value or comma-separated per state\n"
    "  --max-step H|auto     largest step (default (tf - t0) / 50)\n"
    "  --initial-step H|auto first step\n"
    "  --fixed-step H|auto   ode4's step (default (tf - t0) / 50)\n"
    "  --t0 T, --tf T        override the description's start and stop times\n"
    "  --sfunction FILE      the S-function module for blocks without module=\n"
    "  --trace FILE          write every S-function call (method, t, major) to FILE\n";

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
    char *end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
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

}  // namespace sinew::stub

extern "C" int sinew_stub_simulate_main(int argc, char **argv) {
    using namespace sinew::stub;
    std::string description_path, preset, print_preset, trace_path;
    std::string module = default_sfunction_module();
    PresetPaths paths;
    std::vector<std::pair<std::string, std::string>> solver_settings;
    std::string solver_name;
    double t0 = 0, tf = 0;
    bool have_t0 = false, have_tf = false;
    try {
        for (int i = 1; i < argc; ++i) {
            std::string arg = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw HostError(arg + " needs a value");
                return argv[++i];
            };
            if (arg == "-h" || arg == "--help") {
                std::cout << kUsage;
                return 0;
            } else if (arg == "--preset") {
                preset = value();
            } else if (arg == "--print-preset") {
                print_preset = value();
            } else if (arg == "--solver") {
                solver_name = value();
            } else if (arg == "--reltol" || arg == "--abstol" || arg == "--max-step" ||
                       arg == "--initial-step" || arg == "--fixed-step" || arg == "--min-step") {
                std::string key = arg.substr(2);
                for (auto &c : key)
                    if (c == '-') c = '_';
                solver_settings.emplace_back(key, value());
            } else if (arg == "--t0") {
                t0 = finite_number(arg, value());
                have_t0 = true;
            } else if (arg == "--tf") {
                tf = finite_number(arg, value());
                have_tf = true;
                paths.tf = tf;
            } else if (arg == "--sfunction") {
                module = value();
            } else if (arg == "--trace") {
                trace_path = value();
            } else if (arg.rfind("--", 0) == 0) {
                PresetPaths probe;
                if (!take_preset_arg(probe, arg, "")) throw HostError("unknown option " + arg);
                take_preset_arg(paths, arg, value());
            } else if (description_path.empty()) {
                description_path = arg;
            } else {
                throw HostError("more than one description file: " + arg);
            }
        }
        if (!print_preset.empty()) {
            std::cout << preset_description(print_preset, paths);
            return 0;
        }
        if (description_path.empty() == preset.empty())
            throw HostError("give one DESCRIPTION file or --preset NAME");
    } catch (const std::exception &e) {
        std::cerr << "sinew simulate: " << e.what() << "\n" << kUsage;
        return 2;
    }

    try {
        Description d = preset.empty() ? read_description(description_path)
                                       : parse_description(preset_description(preset, paths),
                                                           "preset " + preset, "");
        if (!solver_name.empty()) d.solver.kind = parse_solver_kind(solver_name);
        for (const auto &kv : solver_settings) apply_solver_setting(d.solver, kv.first, kv.second);
        if (have_t0) d.t0 = t0;
        if (have_tf) d.tf = tf;
        Diagram diagram(d.name);
        BuildOptions options;
        options.default_sfunction = module;
        options.record_calls = !trace_path.empty();
        build_diagram(d, diagram, options);
        std::string failure;
        RunResult result;
        try {
            result = diagram.run(d.t0, d.tf, d.solver);
        } catch (const std::exception &e) {
            failure = e.what();
        }
        if (!trace_path.empty()) {
            std::ofstream f(trace_path);
            f << "block\tmethod\tt\tmajor\n";
            for (const auto &b : diagram.blocks()) {
                auto *s = dynamic_cast<SfunctionBlock *>(b.get());
                if (s == nullptr) continue;
                char t[40];
                for (const auto &c : s->calls()) {
                    std::snprintf(t, sizeof t, "%.17g", c.t);
                    f << s->name() << '\t' << c.method << '\t' << t << '\t' << (c.major ? 1 : 0)
                      << '\n';
                }
            }
        }
        if (!failure.empty()) {
            std::cerr << "sinew simulate: " << failure << "\n";
            for (const auto &b : diagram.blocks())
                if (auto *l = dynamic_cast<LoggerBlock *>(b.get()))
                    if (!l->partial_path().empty())
                        std::cerr << "sinew simulate: kept " << l->times().size() << " rows in "
                                  << l->partial_path() << "\n";
            return 1;
        }
        std::printf(
            "%s: t = %g .. %g with %s: %ld steps, %ld rejected, %ld derivative evaluations\n",
            d.name.c_str(), d.t0, result.t_end, solver_kind_name(d.solver.kind), result.stats.steps,
            result.stats.rejected, result.stats.derivative_evals);
        for (const auto &b : diagram.blocks())
            if (auto *l = dynamic_cast<LoggerBlock *>(b.get()))
                std::printf("  %s: %zu rows x %zu columns\n", l->name().c_str(), l->times().size(),
                            l->labels().size());
        return 0;
    } catch (const std::exception &e) {
        std::cerr << "sinew simulate: " << e.what() << "\n";
        return 1;
    }
}
