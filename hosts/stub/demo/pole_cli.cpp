// `sinew demo pole`: one run with its files and plots, or many seeds with their statistics.
#include "pole_cli.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <thread>

#include "bundled_files.h"
#include "host_error.h"
#include "io/io_text.h"
#include "plant/load_options.h"
#include "pole_stats.h"
#include "tools/viewer.h"

#ifndef SINEW_STUB_SOURCE_DIR
#define SINEW_STUB_SOURCE_DIR "."
#endif

namespace sinew::stub {

namespace {

using cli::choice;
using cli::Kind;
using cli::option;
using cli::Option;

std::string g6(const std::vector<double> &v) {
    std::string s;
    char buf[32];
    for (size_t i = 0; i < v.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%.6g", v[i]);
        s += (i ? "," : "") + std::string(buf);
    }
    return s;
}

}  // namespace

std::vector<Option> pole_run_options() {
    return {
        option("amplitude", Kind::Number, "F", "pushes uniform in [-F, F] N", "30", 0, false),
        option("period", Kind::Number, "P", "a new push every P s", "0.01", 0, true),
        option("solver", Kind::Text, "NAME",
               "ode45, ode15s (CVODE BDF), ode113, ode23s, ode23tb, ode4", "ode45"),
        option("reltol", Kind::Number, "R", "relative tolerance", "1e-3", 0, true, 1),
        // At least 10 us: that is already 1e5 steps a simulated second, seconds of CPU each.
        option("fixed-step", Kind::Number, "H", "ode4's step (s); only with --solver ode4",
               "duration / 50", 1e-5),
        choice("controller", {"lqr", "pid", "off", "on"},
               "lqr: state feedback with the muscle states; pid: the paper's PID cascade; off: "
               "the static-optimisation excitations alone (the pole falls); on: the default",
               pole_controller_name(PoleDemoOptions().controller)),
        choice("hand-loop", {"on", "off"}, "pid: the outer loop that keeps the hand near its start",
               "on"),
        option("gains", Kind::Text, "kp,ki,kd,n,hand_kp,hand_ki,hand_kd,hand_n",
               "pid: override the tuned gains"),
        option("reach", Kind::Text, "d,kp,kd,n",
               "pid: the reach PD on the hand offset beyond +-d m (kp = kd = 0: off)"),
        option("lqr-gains", Kind::Text, "k1,...,k16,ki",
               "lqr: the 16 state gains (hand, angle, their speeds, activations, fiber lengths) "
               "and the hand integral's"),
        option("wall", Kind::Text, "d,kp,kd,n",
               "lqr: the PD on the hand offset beyond +-d m, as pole-angle setpoint (rad/m)"),
        option("cocontraction", Kind::Number, "A",
               "baseline activations at least A (static optimisation floor)", "0.024", 0.01, false,
               1),
        option("model", Kind::Text, "FILE", "the model", "models/arm26_pole.osim"),
        option("sfunction", Kind::Text, "FILE", "the S-function module", "the build's sinew_sfun"),
        option("jobs", Kind::Integer, "N", "threads for many seeds", "the cores, at most 8", 1,
               false, 256),
    };
}

std::vector<double> gain_list(const std::string &option, const std::string &text, size_t count) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        double v = 0;
        if (!iotext::parse_double(item, v) || !std::isfinite(v))
            throw cli::UsageError("--" + option + ": '" + item + "' is not a finite number");
        out.push_back(v);
    }
    if (out.size() != count)
        throw cli::UsageError("--" + option + ": needs " + std::to_string(count) +
                              " comma-separated numbers, got " + std::to_string(out.size()));
    return out;
}

void apply_pole_run_options(const cli::Args &a, PoleDemoOptions &o, std::string &model) {
    o.amplitude = a.number("amplitude", o.amplitude);
    o.period = a.number("period", o.period);
    if (const std::string *s = a.text("solver")) {
        try {
            o.solver.kind = parse_solver_kind(*s);
        } catch (const std::exception &e) {
            throw cli::UsageError(std::string("--solver: ") + e.what());
        }
    }
    o.solver.reltol = a.number("reltol", o.solver.reltol);
    if (a.has("fixed-step")) {
        if (o.solver.kind != SolverKind::Rk4)
            throw cli::UsageError(
                "--fixed-step: only with --solver ode4 (the variable-step "
                "solvers choose their steps)");
        o.solver.fixed_step = a.number("fixed-step", o.solver.fixed_step);
    }
    if (const std::string *c = a.text("controller"); c && *c != "on")
        o.controller = parse_pole_controller(*c);
    if (const std::string *h = a.text("hand-loop")) o.hand_loop = *h == "on";
    if (const std::string *g = a.text("gains")) {
        const std::vector<double> v = gain_list("gains", *g, 8);
        PoleGains &p = o.gains;
        p.kp = v[0], p.ki = v[1], p.kd = v[2], p.n = v[3];
        p.hand_kp = v[4], p.hand_ki = v[5], p.hand_kd = v[6], p.hand_n = v[7];
    }
    if (const std::string *r = a.text("reach")) {
        const std::vector<double> v = gain_list("reach", *r, 4);
        if (!(v[0] >= 0)) throw cli::UsageError("--reach: the dead zone d must be >= 0");
        PoleGains &p = o.gains;
        p.reach_d = v[0], p.reach_kp = v[1], p.reach_kd = v[2], p.reach_n = v[3];
    }
    if (const std::string *k = a.text("lqr-gains")) {
        std::vector<double> v = gain_list("lqr-gains", *k, kPoleLqrStates + 1);
        o.lqr.k_integral = v.back();
        v.pop_back();
        o.lqr.k = v;
    }
    if (const std::string *w = a.text("wall")) {
        const std::vector<double> v = gain_list("wall", *w, 4);
        if (!(v[0] >= 0) || !(v[3] > 0)) throw cli::UsageError("--wall: needs d >= 0 and n > 0");
        o.lqr.wall_d = v[0], o.lqr.wall_kp = v[1], o.lqr.wall_kd = v[2], o.lqr.wall_n = v[3];
    }
    o.baseline_floor = a.number("cocontraction", o.baseline_floor);
    if (const std::string *m = a.text("model")) model = *m;
    if (const std::string *f = a.text("sfunction")) o.sfunction = *f;
}

std::string resolve_pole_model(const std::string &model) {
    auto exists = [](const std::string &p) { return static_cast<bool>(std::ifstream(p)); };
    const std::string in_source = std::string(SINEW_STUB_SOURCE_DIR) + "/" + model;
    return !exists(model) && exists(in_source) ? in_source : model;
}

std::string gains_text(const PoleDemoOptions &o) {
    if (o.controller == PoleController::Lqr) {
        std::vector<double> k = o.lqr.k;
        k.push_back(o.lqr.k_integral);
        return "--lqr-gains " + g6(k) + " --wall " +
               g6({o.lqr.wall_d, o.lqr.wall_kp, o.lqr.wall_kd, o.lqr.wall_n});
    }
    const PoleGains &g = o.gains;
    return "--gains " + g6({g.kp, g.ki, g.kd, g.n, g.hand_kp, g.hand_ki, g.hand_kd, g.hand_n}) +
           " --reach " + g6({g.reach_d, g.reach_kp, g.reach_kd, g.reach_n});
}

}  // namespace sinew::stub

namespace {

using namespace sinew::stub;
using sinew::cli::Kind;
using sinew::cli::Option;

const sinew::cli::Command &demo_command() {
    static const sinew::cli::Command c = [] {
        sinew::cli::Command cmd;
        cmd.name = "demo";
        cmd.synopsis = "pole";
        cmd.summary =
            "arm26_pole balances a 10 kg, 0.30 m pole on the hand under random horizontal "
            "pushes at the pole's centre of mass (stub host, S-function sinew_sfun; "
            "docs/closed_loop.md)";
        cmd.min_positional = cmd.max_positional = 1;
        auto opt = [](const char *name, Kind kind, const char *ph, const char *help,
                      const char *def = "", double min = -HUGE_VAL, bool excl = false) {
            Option o;
            o.name = name, o.kind = kind, o.placeholder = ph, o.help = help;
            o.default_text = def, o.min = min, o.min_exclusive = excl;
            return o;
        };
        cmd.options = {
            opt("duration", Kind::Number, "T", "simulated time in s", "1, as the paper's figure", 0,
                true),
            opt("seed", Kind::Integer, "N", "seed of the pushes", "1", 0),
            opt("seeds", Kind::Text, "A-B",
                "run every seed from A to B in parallel threads and print the statistics of the "
                "largest pole angle and hand excursion (writes NAME_seeds.sto and a histogram)"),
        };
        for (const Option &o : pole_run_options()) cmd.options.push_back(o);
        for (const Option &o :
             {opt("out", Kind::Text, "DIR",
                  "results folder; writes NAME_states.sto, NAME_signals.sto, "
                  "NAME_excitations.sto and PNG plots",
                  "results"),
              opt("name", Kind::Text, "NAME", "file prefix", "pole"),
              opt("stop-angle", Kind::Number, "DEG", "end the run once |pole angle| passes DEG",
                  "never", 0, true),
              opt("no-plots", Kind::Flag, "", "skip the PNG plots"),
              opt("print-diagram", Kind::Flag, "",
                  "print the diagram description and exit (its initial states written to "
                  "OUT/pole_initial_states.sto, which it names)")})
            cmd.options.push_back(o);
        return cmd;
    }();
    return c;
}

int plot(const std::string &png, const std::string &sto, const std::string &columns, bool degrees,
         const std::string &title, const std::string &extra = "") {
    std::string cmd = "/usr/bin/python3 \"" + bundled_file("scripts/plot_states.py") + "\" \"" +
                      png + "\" \"" + sto + "\" --columns " + columns +
                      (degrees ? " --degrees" : "") + " --title \"" + title + "\"" + extra;
    return std::system(cmd.c_str());
}

// The browser viewer of the run (docs/viewing.md), the pushes drawn as arrows at the point
// the model options apply them. A missing three.js is reported, not fatal.
void write_pole_viewer(const std::string &prefix, const std::string &model,
                       const PoleSetup &setup) {
    sinew::ViewerOptions v;
    v.results_file = prefix + "_states.sto";
    v.model_file = model;
    v.load = sinew::parse_load_options(setup.model_options);
    v.output = prefix + "_view.html";
    v.extra_files = {prefix + "_signals.sto", prefix + "_excitations.sto"};
    v.title = "pole balance";
    // external_force=pole@x,y,z@ground: the push acts at x,y,z in the pole's frame, along
    // ground x (the disturbance_force_x signal).
    const std::string &mo = setup.model_options;
    const auto begin = mo.find('=') + 1, end = mo.rfind('@');
    sinew::ViewerArrow push =
        sinew::parse_viewer_arrow(mo.substr(begin, end - begin) + "=disturbance_force_x");
    push.name = "push";
    v.arrows.push_back(push);
    try {
        sinew::ViewerResult r = sinew::write_viewer(v);
        std::printf("  wrote %s (open it in a browser)\n", r.path.c_str());
    } catch (const std::exception &e) {
        std::fprintf(stderr, "sinew demo: no viewer: %s\n", e.what());
    }
}

int plot_single_run(const std::string &p, const std::string &model, const PoleSetup &setup) {
    std::fflush(stdout);
    int bad = 0;
    bad |= plot(p + "_disturbance.png", p + "_signals.sto", "disturbance_force_x", false,
                "push at the pole's centre of mass (N)");
    bad |= plot(p + "_pole_angle.png", p + "_signals.sto", "pole_angle_from_vertical", true,
                "pole angle from vertical (deg)");
    bad |= plot(p + "_hand.png", p + "_signals.sto", "hand_x_from_start", false,
                "hand (wrist) position along the line, from its start (m)");
    bad |= plot(p + "_joint_angles.png", p + "_states.sto",
                "r_shoulder_elev,r_elbow_flex,pole_angle", true, "joint angles (deg)");
    if (bad != 0) {
        std::fprintf(stderr, "sinew demo: plotting failed (python3 with matplotlib?)\n");
        return 1;
    }
    std::printf("  wrote %s_disturbance.png, %s_pole_angle.png, %s_hand.png, %s_joint_angles.png\n",
                p.c_str(), p.c_str(), p.c_str(), p.c_str());
    write_pole_viewer(p, model, setup);
    return 0;
}

void print_run_header(const PoleDemoOptions &o, const std::string &seeds) {
    const bool fixed = o.solver.kind == SolverKind::Rk4;
    const double step = o.solver.fixed_step > 0 ? o.solver.fixed_step : o.duration / 50;
    std::printf("pole demo: %g s, %s, pushes +-%g N every %g s, %s %s %g, controller %s\n",
                o.duration, seeds.c_str(), o.amplitude, o.period, solver_kind_name(o.solver.kind),
                fixed ? "step" : "reltol", fixed ? step : o.solver.reltol,
                pole_controller_name(o.controller));
}

int single_run(const PoleDemoOptions &o, const PoleSetup &setup, const std::string &model,
               const std::string &prefix, bool plots) {
    PoleDemoResult r = run_pole_demo(o, setup);
    print_run_header(o, "seed " + std::to_string(o.seed));
    std::printf("  static optimisation: activations");
    for (double a : setup.baseline) std::printf(" %.4f", a);
    std::printf(", largest residual %.2e N m\n", setup.max_residual);
    std::printf("  hand force along +x per unit activation (N):");
    for (size_t m = 0; m < setup.drive.size(); ++m)
        std::printf(" %s %.1f", setup.muscles[m].c_str(), setup.drive[m]);
    std::printf("\n");
    // The paper's figure is for its 1 s run.
    std::printf("  largest |pole angle from vertical|  %.4f deg%s\n", r.max_pole_angle_deg,
                o.duration == 1.0 ? " (paper: 1.19 deg over 1 s)" : "");
    if (r.stopped) std::printf("  %s\n", r.message.c_str());
    if (r.fall_time >= 0) std::printf("  the pole fell: past 30 deg at t = %.3f s\n", r.fall_time);
    std::printf("  largest hand excursion from start   %.4f m\n", r.max_hand_excursion);
    std::printf("  largest wrist distance from line    %.3e m\n", r.max_line_drift);
    std::printf("  %ld steps, %ld rejected, %ld derivative evaluations\n", r.run.stats.steps,
                r.run.stats.rejected, r.run.stats.derivative_evals);
    std::printf("  wall time %.3f s (diagram build + run): %.1fx real time\n", r.wall_seconds,
                o.duration / r.wall_seconds);
    std::printf("  wrote %s_states.sto, %s_signals.sto, %s_excitations.sto\n", prefix.c_str(),
                prefix.c_str(), prefix.c_str());
    return plots ? plot_single_run(prefix, model, setup) : 0;
}

int default_jobs() {
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : static_cast<int>(std::min(n, 8u));
}

int seeds_run(const PoleDemoOptions &o, const PoleSetup &setup, const SeedRange &seeds, int jobs,
              const std::string &prefix, bool plots) {
    const std::vector<PoleSeedRun> runs = run_pole_seeds(o, setup, seeds, jobs);
    const PoleSeedStatistics s = pole_seed_statistics(runs);
    print_run_header(o, "seeds " + seed_range_text(seeds) + " (" + std::to_string(s.runs) +
                            " runs, " + std::to_string(jobs) + " threads)");
    std::printf(
        "  largest |pole angle from vertical| per run: median %.4f deg, 95th percentile "
        "%.4f deg, worst %.4f deg (seed %llu)\n",
        s.median_angle_deg, s.p95_angle_deg, s.worst_angle_deg,
        static_cast<unsigned long long>(s.worst_angle_seed));
    std::printf("  largest hand excursion from start: %.4f m (seed %llu)\n", s.max_hand_excursion,
                static_cast<unsigned long long>(s.max_hand_seed));
    std::printf("  fell (past 30 deg): %d of %zu\n", s.fell, s.runs);
    for (const PoleSeedRun &r : runs)
        if (!r.failure.empty())
            std::printf("  seed %llu failed: %s\n", static_cast<unsigned long long>(r.seed),
                        r.failure.c_str());
    write_seed_table(prefix + "_seeds.sto", runs);
    std::printf("  wrote %s_seeds.sto\n", prefix.c_str());
    if (plots) {
        std::fflush(stdout);
        if (plot(prefix + "_seeds_histogram.png", prefix + "_seeds.sto",
                 "largest_pole_angle_deg,largest_hand_excursion", false,
                 "seeds " + seed_range_text(seeds) + ", " + pole_controller_name(o.controller),
                 " --histogram") != 0) {
            std::fprintf(stderr, "sinew demo: plotting failed (python3 with matplotlib?)\n");
            return 1;
        }
    }
    return s.failed > 0 ? 1 : 0;
}

int demo(const sinew::cli::Args &a) {
    if (a.positional[0] != "pole")
        throw sinew::cli::UsageError("the only demo is 'pole', got '" + a.positional[0] + "'");
    PoleDemoOptions o;
    std::string model = bundled_file("models/arm26_pole.osim");
    apply_pole_run_options(a, o, model);
    o.duration = a.number("duration", o.duration);
    o.seed = static_cast<std::uint64_t>(a.integer("seed", 1));
    o.stop_angle_deg = a.number("stop-angle", 0);
    SeedRange seeds;
    const std::string *seeds_text = a.text("seeds");
    if (seeds_text) {
        try {
            seeds = parse_seed_range(*seeds_text);
        } catch (const HostError &e) {
            throw sinew::cli::UsageError(e.what());
        }
    }
    const std::string out = a.text("out") ? *a.text("out") : "results";
    const std::string name = a.text("name") ? *a.text("name") : "pole";
    const bool print = a.has("print-diagram"), plots = !a.has("no-plots");
    model = resolve_pole_model(model);
    {
        // The printed diagram names its initial states file too: it must outlive the command.
        std::error_code ec;  // in-process, without a shell
        std::filesystem::create_directories(out, ec);
        if (ec) throw HostError("--out " + out + ": cannot create the folder: " + ec.message());
    }
    PoleSetup setup;
    // Printed, by its absolute path, so that the saved diagram runs from any folder.
    prepare_pole_setup(setup, model, print ? std::filesystem::absolute(out).string() : out,
                       o.baseline_floor);
    o.out_dir = print ? std::string() : out;
    o.name = name;
    if (print) {
        std::cout << pole_description(o, setup);
        return 0;
    }
    const std::string prefix = out + "/" + name;
    if (seeds_text)
        return seeds_run(o, setup, seeds, a.integer("jobs", default_jobs()), prefix, plots);
    return single_run(o, setup, model, prefix, plots);
}

}  // namespace

extern "C" int sinew_stub_demo_main(int argc, char **argv) {
    const sinew::cli::Command &command = demo_command();
    sinew::cli::Args args;
    try {
        args = sinew::cli::parse(command, argc, argv, 1);
        if (args.help) {
            std::cout << sinew::cli::usage(command);
            return 0;
        }
        return demo(args);
    } catch (const sinew::cli::UsageError &e) {
        std::cerr << "sinew demo: " << e.what() << "\n" << sinew::cli::usage(command);
        return 2;
    } catch (const std::exception &e) {
        std::cerr << "sinew demo: " << e.what() << "\n";
        return 1;
    }
}
