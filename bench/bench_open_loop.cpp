// Open-loop arm26 for 1 s (the static-optimisation excitations, as the paper's Fig. 3): wall time
// through the stub host (sfunction/sinew_sfun.c driven by each host solver) and through the
// forward tool (Simbody's RungeKuttaMerson, as OpenSim's Forward Dynamics Tool), at tolerances
// 1e-3 and 1e-5. Medians of repeated runs, derivative evaluations, time per evaluation, and the
// ratio forward-tool time / best host time.
//
// Both are timed end to end, as a user sees them: the host from the diagram description to the
// logger's .sto file (three model loads in the S-function's mdlInitializeSizes, the width check
// and mdlStart, the ControlSet read, the integration); the forward tool from the setup to its
// _states.sto (one model load, the integration, a row written at every step).
//
// usage: bench_open_loop [--runs N] [--form 2x|3x|both] [--tol T[,T...]] [--solvers a,b,...]
//        bench_open_loop --work-precision [--runs N] [--solvers a,b,...]
//   defaults: 7 runs, both forms, tolerances 1e-3,1e-5, solvers ode45,ode15s,ode113
// "Best host" is the solver with the least CPU time (wall time on a shared machine is noisy).
// --work-precision: the 3.x form (OpenSim 4.1's setup) at the seven tolerances 1e-3 ... 1e-9,
// each host solver (default ode45,ode15s,ode113,ode23s,ode23tb) and the forward tool: the
// median CPU time of a whole run (model load, integration, file; CPU time, as wall time on a
// shared machine is noisy) against the elbow's RMS error from a forward-tool run at 1e-10,
// with the process's peak memory (docs/open_loop.md's table).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "blocks.h"
#include "description.h"
#include "diagram.h"
#include "host_error.h"
#include "io/compare.h"
#include "io/storage.h"
#include "plant/load_options.h"
#include "stubhost.h"
#include "tools/forward_tool.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Form {
    const char *key;
    const char *label;
    const char *setup;  // relative to the reference folder
    const char *load_options;
};

const Form kForms[] = {
    {"2x", "2.x Thelen (Thelen2003Muscle_Deprecated), Forward test setup",
     "opensim-core/HEAD/Forward/arm26_Setup_Forward.xml", "thelen=deprecated"},
    {"3x", "3.x+ Thelen2003Muscle, equilibrium at t = 0 (OpenSim 4.1 setup)",
     "opensim41/arm26_SO_tol1e-8.xml", ""},
};

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::vector<std::string> split(const std::string &s) {
    std::vector<std::string> out;
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

// CPU time of the process (one thread runs here): less sensitive than wall time to other
// processes on a shared machine.
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

// The process's peak resident memory so far (MiB).
double peak_memory_mib() {
    struct rusage usage {};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

struct Timing {
    double seconds = 0;      // median wall time
    double cpu = 0;          // median CPU time
    double integration = 0;  // median wall time of the integration alone (no loads, no start)
    long evals = 0;
    long steps = 0;
    long rejected = 0;
    bool ok = true;
    std::string error;
};

sinew::ForwardOptions forward_options(const Form &form, double tol, const std::string &dir,
                                      double tf = 1.0) {
    sinew::ForwardOptions o =
        sinew::forward_options_from_setup(std::string(SINEW_REFERENCE_DIR) + "/" + form.setup);
    o.load = sinew::parse_load_options(form.load_options);
    o.results_directory = dir;
    o.name = std::string("forward_") + form.key;
    o.quiet = true;
    o.tolerance = tol;
    o.max_steps = 1000000;
    o.final_time = tf;
    return o;
}

Timing time_forward(const Form &form, double tol, int runs, const std::string &dir,
                    double tf = 1.0) {
    Timing t;
    std::vector<double> wall, cpu, integration;
    for (int i = 0; i < runs; ++i) {
        auto start = Clock::now();
        double cpu0 = cpu_seconds();
        sinew::ForwardResult r = sinew::run_forward(forward_options(form, tol, dir, tf));
        cpu.push_back(cpu_seconds() - cpu0);
        wall.push_back(std::chrono::duration<double>(Clock::now() - start).count());
        if (!r.ok) {
            t.ok = false;
            t.error = r.message;
            break;
        }
        t.evals = r.derivative_evaluations;
        t.steps = r.steps;
        integration.push_back(r.integration_seconds);
    }
    t.seconds = median(wall);
    t.cpu = median(cpu);
    if (!integration.empty()) t.integration = median(integration);
    return t;
}

std::string host_description(const Form &form, const std::string &solver, double tol,
                             const std::string &start_file, const std::string &out, double tf) {
    sinew::ForwardOptions f =
        sinew::forward_options_from_setup(std::string(SINEW_REFERENCE_DIR) + "/" + form.setup);
    sinew::stub::PresetPaths p;
    p.model = f.model_file;
    p.controls = f.controls_file;
    p.initial_states = start_file;
    p.model_options = form.load_options;
    p.out = out;
    p.tf = tf;
    p.solver = solver + " reltol=" + number(tol) + " abstol=auto";
    return sinew::stub::preset_description("arm26-open-loop", p);
}

Timing time_host(const Form &form, const std::string &solver, double tol, int runs,
                 const std::string &start_file, const std::string &dir, double tf = 1.0) {
    using namespace sinew::stub;
    Timing t;
    std::vector<double> wall, cpu, integration;
    const std::string text = host_description(
        form, solver, tol, start_file, dir + "/host_" + form.key + "_" + solver + ".sto", tf);
    for (int i = 0; i < runs; ++i) {
        auto start = Clock::now();
        double cpu0 = cpu_seconds();
        try {
            Description d = parse_description(text, "bench", dir);
            Diagram diagram(d.name);
            BuildOptions options;
            options.default_sfunction = default_sfunction_module();
            build_diagram(d, diagram, options);
            RunResult r = diagram.run(d.t0, d.tf, d.solver);
            t.evals = r.stats.derivative_evals;
            t.steps = r.stats.steps;
            t.rejected = r.stats.rejected;
            integration.push_back(r.solve_seconds);
        } catch (const std::exception &e) {
            t.ok = false;
            t.error = e.what();
            break;
        }
        cpu.push_back(cpu_seconds() - cpu0);
        wall.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    t.seconds = median(wall);
    t.cpu = median(cpu);
    if (!integration.empty()) t.integration = median(integration);
    return t;
}

// The forward tool's start state (its first row) as a states file for the S-function: the
// setup's initial states (2.x) or the muscle equilibrium (3.x), exactly.
std::string write_start_state(const Form &form, const std::string &dir) {
    sinew::ForwardOptions o = forward_options(form, 1e-3, dir);
    o.final_time = 1e-6;
    sinew::ForwardResult r = sinew::run_forward(o);
    sinew::Storage s;
    s.name = "start";
    s.labels = r.states.labels;
    s.rows.push_back(r.states.rows.front());
    std::string path = dir + "/start_" + form.key + ".sto";
    sinew::write_storage(path, s, sinew::kRoundTripPrecision);
    return path;
}

// startup_cpu: the same tool's start-up CPU time, left out of the last column (CPU time per
// evaluation of the integration alone).
void print_row(const char *who, const Timing &t, double startup_cpu) {
    if (!t.ok) {
        std::printf("  %-22s FAILED: %s\n", who, t.error.c_str());
        return;
    }
    std::printf("  %-22s %9.1f ms %9.1f ms %9.1f ms %8ld %8ld %8ld %10.1f us %10.1f us %8.1f MiB\n",
                who, 1e3 * t.seconds, 1e3 * t.cpu, 1e3 * t.integration, t.steps, t.rejected,
                t.evals, t.evals > 0 ? 1e6 * t.seconds / t.evals : 0.0,
                t.evals > 0 ? 1e6 * (t.cpu - startup_cpu) / t.evals : 0.0, peak_memory_mib());
}

// The elbow's RMS difference (deg) of a states file from the truth; -1 if nothing compared.
double elbow_rms_deg(const sinew::Storage &run, const sinew::Storage &truth) {
    const sinew::StorageComparison c = sinew::compare_storages(run, truth);
    const sinew::ColumnDifference *elbow = c.find("r_elbow_flex");
    if (c.rows == 0 || elbow == nullptr) return -1;
    return elbow->rms * 180.0 / M_PI;
}

// docs/open_loop.md's work-precision table: integration time against the elbow's error.
int work_precision(int runs, const std::vector<std::string> &solvers, const std::string &dir) {
    const Form &form = kForms[1];
    const std::vector<double> tols = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
    // The truth's rows at most 0.1 ms apart and in full precision: the runs' rows are compared
    // with it linearly interpolated, which at its own steps (a few ms) would put a floor of
    // about 1e-5 deg under every error.
    sinew::ForwardOptions truth_options = forward_options(form, 1e-10, dir);
    truth_options.max_step = 1e-4;
    truth_options.precision = 17;
    truth_options.name = "truth";
    sinew::ForwardResult truth = sinew::run_forward(truth_options);
    if (!truth.ok) {
        std::fprintf(stderr, "bench_open_loop: the 1e-10 truth failed: %s\n",
                     truth.message.c_str());
        return 1;
    }
    const std::string start = write_start_state(form, dir);
    std::printf(
        "arm26 open loop (%s), 0..1 s: median CPU time of %d runs, end to end (ms) / elbow "
        "RMS from the forward tool at 1e-10 (deg)\n",
        form.label, runs);
    std::printf("%-8s %-22s", "tol", "forward tool");
    for (const auto &s : solvers) std::printf(" %-22s", ("host " + s).c_str());
    std::printf("\n");
    for (double tol : tols) {
        std::printf("%-8g", tol);
        const Timing fwd = time_forward(form, tol, runs, dir);
        sinew::ForwardOptions full_precision = forward_options(form, tol, dir);
        full_precision.precision = 17;
        const sinew::ForwardResult last = sinew::run_forward(full_precision);
        if (fwd.ok && last.ok)
            std::printf(" %7.2f ms / %9.2e", 1e3 * fwd.cpu,
                        elbow_rms_deg(last.states, truth.states));
        else
            std::printf(" %-22s", "failed");
        for (const auto &s : solvers) {
            const std::string out = dir + "/host_" + form.key + "_" + s + ".sto";
            const Timing h = time_host(form, s, tol, runs, start, dir);
            if (h.ok)
                std::printf(" %7.2f ms / %9.2e", 1e3 * h.cpu,
                            elbow_rms_deg(sinew::read_storage(out), truth.states));
            else
                std::printf(" %-22s", "failed");
        }
        std::printf("  (peak memory %.1f MiB)\n", peak_memory_mib());
        std::fflush(stdout);
    }
    return 0;
}

// The command line; see the usage at the top.
struct BenchArgs {
    int runs = 7;
    std::string form_key = "both";
    std::vector<double> tols = {1e-3, 1e-5};
    std::vector<std::string> solvers = {"ode45", "ode15s", "ode113"};
    bool work_precision = false;
};

// 0, or the exit code 2 after a message on stderr.
int parse_args(int argc, char **argv, BenchArgs &args) {
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--work-precision") {
            args.work_precision = true;
            args.solvers = {"ode45", "ode15s", "ode113", "ode23s", "ode23tb"};
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "%s needs a value\n", a.c_str());
            return 2;
        }
        std::string v = argv[++i];
        if (a == "--runs") {
            args.runs = std::max(1, std::atoi(v.c_str()));
        } else if (a == "--form") {
            args.form_key = v;
        } else if (a == "--tol") {
            args.tols.clear();
            for (const auto &s : split(v)) args.tols.push_back(std::atof(s.c_str()));
        } else if (a == "--solvers") {
            args.solvers = split(v);
        } else {
            std::fprintf(stderr,
                         "usage: bench_open_loop [--runs N] [--form 2x|3x|both] [--tol T,...] "
                         "[--solvers ode45,ode15s,ode113]\n");
            return 2;
        }
    }
    return 0;
}

// The host solver with the least CPU time at one tolerance.
struct BestHost {
    std::string name;  // "" : every host run failed
    double wall = 0, cpu = 0, integration = 0;
};

// The forward tool and the best host again in alternation, one run each per round, so that a
// slow spell of the machine falls on both: the median of the rounds' ratios.
void print_paired_rounds(const Form &form, double tol, int runs, const std::string &best_name,
                         const std::string &start, const std::string &dir) {
    std::vector<double> host_wall, fwd_wall, ratio, integration_ratio;
    for (int i = 0; i < runs; ++i) {
        Timing f = time_forward(form, tol, 1, dir);
        Timing h = time_host(form, best_name, tol, 1, start, dir);
        if (!f.ok || !h.ok) break;
        fwd_wall.push_back(f.seconds);
        host_wall.push_back(h.seconds);
        ratio.push_back(f.seconds / h.seconds);
        integration_ratio.push_back(f.integration / h.integration);
    }
    if (!ratio.empty())
        std::printf(
            "  paired, %zu alternating rounds: forward tool %.1f ms, best host "
            "%.1f ms (medians); forward tool / best host %.2fx (median of the "
            "rounds' ratios, %.2f-%.2fx), integration alone %.2fx\n",
            ratio.size(), 1e3 * median(fwd_wall), 1e3 * median(host_wall), median(ratio),
            *std::min_element(ratio.begin(), ratio.end()),
            *std::max_element(ratio.begin(), ratio.end()), median(integration_ratio));
}

// How the forward tool compares with the best host at one tolerance.
void print_comparison(const Timing &fwd, const BestHost &best) {
    std::printf(
        "  forward tool / best host (%s): wall %.1f ms / %.1f ms = %.2fx, "
        "cpu %.1f ms / %.1f ms = %.2fx; best host %.1f ms (cpu %.1f ms) "
        "per simulated second\n",
        best.name.c_str(), 1e3 * fwd.seconds, 1e3 * best.wall, fwd.seconds / best.wall,
        1e3 * fwd.cpu, 1e3 * best.cpu, fwd.cpu / best.cpu, 1e3 * best.wall, 1e3 * best.cpu);
    if (best.integration > 0)
        std::printf(
            "  integration alone (no model loads, no files read, no start): "
            "forward tool %.1f ms / best host %.1f ms = %.2fx\n",
            1e3 * fwd.integration, 1e3 * best.integration, fwd.integration / best.integration);
}

// One tolerance's table: the forward tool and every host solver. fwd0 and host0: the start-up
// runs, whose CPU time the last column leaves out.
void bench_tolerance(const Form &form, double tol, const BenchArgs &args, const std::string &start,
                     const std::string &dir, const Timing &fwd0, const Timing &host0) {
    std::printf(
        "tolerance %g (host: reltol %g, abstol auto; forward tool: accuracy "
        "%g)\n",
        tol, tol, tol);
    std::printf("  %-22s %12s %12s %12s %8s %8s %8s %13s %13s %12s\n", "", "wall", "cpu",
                "integration", "steps", "rejected", "evals", "wall/eval", "cpu/eval*",
                "peak memory");
    Timing fwd = time_forward(form, tol, args.runs, dir);
    print_row("forward tool rk-merson", fwd, fwd0.cpu);
    BestHost best;
    for (const auto &s : args.solvers) {
        Timing h = time_host(form, s, tol, args.runs, start, dir);
        print_row(("host " + s).c_str(), h, host0.cpu);
        if (h.ok && (best.name.empty() || h.cpu < best.cpu))
            best = {s, h.seconds, h.cpu, h.integration};
    }
    if (best.name.empty() || !fwd.ok) return;
    print_comparison(fwd, best);
    print_paired_rounds(form, tol, args.runs, best.name, start, dir);
}

// One form's start-up costs and tolerance tables.
void bench_form(const Form &form, const BenchArgs &args, const std::string &dir) {
    std::printf("\n=== %s ===\n", form.label);
    const std::string start = write_start_state(form, dir);
    // Start-up cost (model loads, controls, the t = 0 row). The host's run has zero
    // length: a run to 1 us would take 50 steps, Simulink's default largest step being
    // a fiftieth of the span. The forward tool needs a span; 1 us is one or two steps.
    Timing fwd0 = time_forward(form, 1e-5, args.runs, dir, 1e-6);
    Timing host0 = time_host(form, "ode45", 1e-5, args.runs, start, dir, 0.0);
    std::printf(
        "start-up: forward tool (a run to t = 1 us, %ld evaluations) %.1f ms (cpu %.1f), "
        "host (a run of zero length, %ld evaluations) %.1f ms (cpu %.1f)\n",
        static_cast<long>(fwd0.evals), 1e3 * fwd0.seconds, 1e3 * fwd0.cpu,
        static_cast<long>(host0.evals), 1e3 * host0.seconds, 1e3 * host0.cpu);
    for (double tol : args.tols) bench_tolerance(form, tol, args, start, dir, fwd0, host0);
}

}  // namespace

int main(int argc, char **argv) {
    BenchArgs args;
    if (const int usage_error = parse_args(argc, argv, args)) return usage_error;
    const std::string dir =
        (std::filesystem::temp_directory_path() / "sinew_bench_open_loop").string();
    std::filesystem::create_directories(dir);
    if (args.work_precision) try {
            return work_precision(args.runs, args.solvers, dir);
        } catch (const std::exception &e) {
            std::fprintf(stderr, "bench_open_loop: %s\n", e.what());
            return 1;
        }
    std::printf(
        "arm26 open loop, 0..1 s, static-optimisation excitations; median of %d runs, "
        "wall and CPU time end to end\n(integration: the wall time of the integration loop "
        "alone, its rows included; cpu/eval*: CPU time per derivative evaluation without the "
        "start-up, (cpu - start-up cpu) / evals)\n",
        args.runs);
    try {
        for (const Form &form : kForms)
            if (args.form_key == "both" || args.form_key == form.key) bench_form(form, args, dir);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_open_loop: %s\n", e.what());
        return 1;
    }
    return 0;
}
