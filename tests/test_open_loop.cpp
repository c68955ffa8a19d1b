// Open loop, as in Mansouri & Reinbolt (2012) Fig. 3: arm26 driven by the static-optimisation
// excitations for 1 s, integrated by the stub host's solvers through sfunction/sinew_sfun.c,
// against the forward tool (Simbody's RungeKuttaMerson, as OpenSim's Forward Dynamics Tool).
// Both muscle forms: the OpenSim 2.x Thelen model (what the paper's OpenSim 2.3 used, the
// Forward test's setup) and the 3.x+ Thelen2003Muscle (OpenSim 4.1's setup, equilibrium at 0).
//
// Comparisons (sinew::compare_storages, what `sinew compare A.sto B.sto` prints): A is the run
// whose own rows are compared (a host run: its major steps); B is interpolated linearly at A's
// times. Where B is a forward-tool reference at the tolerance under test, it is the tool's
// every-step rows merged with a second run's rows every 1e-4 s (Simbody's interpolation of the
// same steps; the step counts are checked to agree), so the linear interpolation adds nothing
// measurable (except in the 2.x form's first ms, see kSettled). The 1e-10 truth is compared as
// its every-step rows (~0.35 ms apart): at 1e-8 the "vs truth" figures (~1e-5 deg) are that
// interpolation; at 1e-3 they are the integration error. Figures printed: RMS per joint (deg),
// largest joint differences, largest activation and fiber-length differences, rows compared.
// Runtime: ~7 s on this 2-core machine, the two 1e-10 truth runs ~1.5 s of it; under ASan +
// UBSan ~40 s.
//
// Initial states: the host's S-function gets the forward tool's first row (the setup's states
// file for the 2.x form; the muscle equilibrium for the 3.x form) through its
// initial_states_file parameter, written with round-trip precision, so both start from exactly
// the same state.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/compare.h"
#include "io/storage.h"
#include "plant/load_options.h"
#include "stubhost.h"
#include "stubhost_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

constexpr double kDeg = M_PI / 180.0;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

// The truth: the forward tool at this tolerance. The paper's tolerance and the tight one.
constexpr double kTruthTolerance = 1e-10;
constexpr double kTightTolerance = 1e-8;
constexpr double kPaperTolerance = 1e-3;
// Host settings at the tight tolerance: reltol 1e-8 and one absolute tolerance for all states.
// The states are O(0.1..1) (rad, rad/s, activations, fiber lengths in m), so abstol 1e-10 keeps
// the error control relative almost everywhere and absolute only near zero crossings; Simbody's
// accuracy 1e-8 is, for comparison, relative with an absolute floor of about 1e-8.
constexpr double kTightAbstol = 1e-10;
// Dense reference rows (s).
constexpr double kDenseInterval = 1e-4;

// Tolerances at 1e-8, host vs forward tool (the target for the angles; the others are
// ours). The largest differences are taken over t >= kSettled: the 2.x form starts at the
// optimal fiber lengths (the setup's states file), far from equilibrium, and the fibers jump by
// up to 3 mm in the first ~30 us, faster than the forward tool's first step (6 us), then settle
// over a few ms; linear interpolation between rows cannot follow that, so over the whole run
// only a looser bound holds (what the interpolation allows, not the integration). Measured over
// t >= 5 ms: fibers 1.5e-7 m (2.x; 1.2e-8 m for the 3.x form); over the whole run fibers
// 8.7e-6 m (2.x). The activations' bound is set by the runs' own accuracy: at 1e-8 the forward
// tool's largest activation error against the 1e-10 truth is 3e-6 (2.x) to 6e-6 (3.x), so two
// such runs need not agree more closely than that. (They agreed to 4e-7 until a 5e-14 change
// in the wrap computation moved the forward tool's step sequence and made it 1.4e-6, the same
// for all three host solvers.)
constexpr double kAngleRmsTight = 1e-4 * kDeg;  // rad, RMS per joint, whole run
constexpr double kSettled = 5e-3;               // s
constexpr double kActivationMaxTight = 1e-5;    // largest |difference| of any activation
constexpr double kFiberLengthMaxTight = 5e-7;   // m, largest |difference| of any fiber length
constexpr double kActivationMaxStart = 1e-5;    // the same over the whole run
constexpr double kFiberLengthMaxStart = 3e-5;   // m

struct Form {
    const char *label;
    const char *setup;  // ForwardTool setup, relative to the reference folder
    const char *load_options;
    // The host solvers asserted at 1e-3 to be at least as close to the truth as the forward tool
    // at 1e-3: those for which that holds at every tolerance of bench/tolerance_sweep.sh (seven
    // in [0.95, 1.05] x 1e-3). At 1e-3 the answers carry real integration error, and which one
    // a solver lands on moves erratically with the exact tolerance and with changes of the
    // model's arithmetic at the 1e-13 level (stiff fiber dynamics at the explicit solvers'
    // stability limit; CVODE's loose corrector). The others are printed, not asserted; at
    // exactly 1e-3 their comparison is a draw (docs/open_loop.md).
    const char *asserted_at_paper_tolerance;
};

const Form kForms[] = {
    {"2.x Thelen (Thelen2003Muscle_Deprecated)",
     "opensim-core/HEAD/Forward/arm26_Setup_Forward.xml", "thelen=deprecated", "ode15s,ode113"},
    {"3.x+ Thelen2003Muscle (equilibrium at t = 0)", "opensim41/arm26_SO_tol1e-8.xml", "",
     "ode45,ode15s,ode113"},
};

bool asserted_at_paper_tolerance(const Form &form, const std::string &solver) {
    const std::string list = std::string(",") + form.asserted_at_paper_tolerance + ",";
    return list.find("," + solver + ",") != std::string::npos;
}

struct HostSolver {
    const char *name;  // as the description's solver line takes it
};
const HostSolver kVariableStep[] = {{"ode45"}, {"ode15s"}, {"ode113"}};

struct ForwardRun {
    Storage states;     // a row at every step
    Storage reference;  // states, with dense: merged with the dense rows (see run_forward_tool)
    int steps = 0;
    long evals = 0;
    double seconds = 0;
};

ForwardRun run_forward_once(const Form &form, double tolerance, double report_interval,
                            const std::string &name) {
    ForwardOptions o = forward_options_from_setup(test::reference_path(form.setup));
    o.load = parse_load_options(form.load_options);
    o.results_directory = test::scratch_dir("open_loop");
    o.name = name;
    o.quiet = true;
    o.tolerance = tolerance;
    o.report_interval = report_interval;
    o.max_steps = 1000000;
    o.precision = 12;
    auto start = Clock::now();
    ForwardResult r = run_forward(o);
    ForwardRun out;
    out.seconds = seconds_since(start);
    EXPECT_TRUE(r.ok) << name << ": " << r.message;
    out.states = std::move(r.states);
    out.steps = r.steps;
    out.evals = r.derivative_evaluations;
    return out;
}

// The forward tool's rows at every step; with dense, merged with the rows of a second run that
// reports every kDenseInterval (the same steps, interpolated by Simbody): a reference that
// linear interpolation reproduces both in the fast start transient (where the steps are far
// shorter than kDenseInterval) and between the long steps later.
ForwardRun run_forward_tool(const Form &form, double tolerance, bool dense,
                            const std::string &name) {
    ForwardRun steps = run_forward_once(form, tolerance, 0, name);
    steps.reference = steps.states;
    if (!dense) return steps;
    ForwardRun grid = run_forward_once(form, tolerance, kDenseInterval, name + "_dense");
    EXPECT_EQ(steps.steps, grid.steps) << name << ": dense reporting changed the steps";
    auto &rows = steps.reference.rows;
    rows.insert(rows.end(), grid.states.rows.begin(), grid.states.rows.end());
    std::stable_sort(rows.begin(), rows.end(),
                     [](const auto &a, const auto &b) { return a[0] < b[0]; });
    rows.erase(std::unique(rows.begin(), rows.end(),
                           [](const auto &a, const auto &b) { return a[0] == b[0]; }),
               rows.end());
    steps.seconds += grid.seconds;
    return steps;
}

struct HostRun {
    bool ok = false;
    std::string error;
    Storage states;
    long steps = 0, rejected = 0, evals = 0;
    double seconds = 0;
};

// The arm in the stub host: ControlSet source -> sinew_sfun -> logger, as the preset
// arm26-open-loop, with the forward setup's model, controls, load options and start state.
HostRun run_host(const Form &form, const std::string &initial_states, const std::string &solver,
                 double reltol, const std::string &abstol, const std::string &log_name) {
    ForwardOptions f = forward_options_from_setup(test::reference_path(form.setup));
    stub::PresetPaths p;
    p.model = f.model_file;
    p.controls = f.controls_file;
    p.initial_states = initial_states;
    p.model_options = form.load_options;
    p.out = log_name + ".sto";
    p.solver = solver + " reltol=" + number(reltol) + " abstol=" + abstol;
    const std::string text = stub::preset_description("arm26-open-loop", p);
    auto start = Clock::now();
    stubtest::RunOutcome r = stubtest::run_text(text, test::scratch_dir("open_loop"),
                                                stubtest::real_module(), "arm", "states");
    HostRun out;
    out.seconds = seconds_since(start);
    out.ok = r.ok;
    out.error = r.error;
    out.steps = r.result.stats.steps;
    out.rejected = r.result.stats.rejected;
    out.evals = r.result.stats.derivative_evals;
    out.states.name = "host_" + solver;
    out.states.labels.push_back("time");
    for (const auto &l : r.log_labels) out.states.labels.push_back(l);
    for (size_t i = 0; i < r.log_rows.size(); ++i) {
        std::vector<double> row{r.log_times[i]};
        row.insert(row.end(), r.log_rows[i].begin(), r.log_rows[i].end());
        out.states.rows.push_back(std::move(row));
    }
    return out;
}

// The figures of one comparison: RMS per joint (deg), largest activation and fiber-length
// differences.
struct Figures {
    int rows = 0;
    int columns = 0;
    double shoulder_rms = NAN, elbow_rms = NAN;  // deg
    double shoulder_max = NAN, elbow_max = NAN;  // deg
    double activation_max = 0;
    double fiber_max = 0;  // m
    int activations = 0, fibers = 0;
};

Figures compare(const Storage &a, const Storage &b, double t_begin = -1e300) {
    CompareOptions options;
    options.t_begin = t_begin;
    StorageComparison c = compare_storages(a, b, options);
    Figures f;
    f.rows = c.rows;
    f.columns = static_cast<int>(c.columns.size());
    for (const auto &col : c.columns) {
        if (col.name == "r_shoulder_elev") {
            f.shoulder_rms = col.rms / kDeg;
            f.shoulder_max = col.max_abs / kDeg;
        } else if (col.name == "r_elbow_flex") {
            f.elbow_rms = col.rms / kDeg;
            f.elbow_max = col.max_abs / kDeg;
        } else if (col.name.find(".activation") != std::string::npos) {
            f.activation_max = std::max(f.activation_max, col.max_abs);
            ++f.activations;
        } else if (col.name.find(".fiber_length") != std::string::npos) {
            f.fiber_max = std::max(f.fiber_max, col.max_abs);
            ++f.fibers;
        }
    }
    return f;
}

// A comparison that compared the whole arm: 16 states, and rows.
void expect_complete(const Figures &f, const std::string &what) {
    EXPECT_GT(f.rows, 10) << what << ": nothing compared";
    EXPECT_EQ(f.columns, 16) << what << ": columns compared";
    EXPECT_EQ(f.activations, 6) << what;
    EXPECT_EQ(f.fibers, 6) << what;
    EXPECT_TRUE(std::isfinite(f.shoulder_rms) && std::isfinite(f.elbow_rms)) << what;
}

void print_line(const char *what, const Figures &f) {
    std::printf(
        "  %-34s shoulder %.2e deg  elbow %.2e deg  (max %.1e / %.1e)  act %.1e  "
        "fiber %.1e m  [%d rows]\n",
        what, f.shoulder_rms, f.elbow_rms, f.shoulder_max, f.elbow_max, f.activation_max,
        f.fiber_max, f.rows);
}

// The start state the forward tool used, as a states file for the S-function.
std::string write_start_state(const Storage &forward, const std::string &name) {
    Storage s;
    s.name = name;
    s.labels = forward.labels;
    s.rows.push_back(forward.rows.front());
    std::string path = test::scratch_dir("open_loop") + "/" + name + ".sto";
    write_storage(path, s, kRoundTripPrecision);
    return path;
}

void check_form(const Form &form, const std::string &tag) {
    if (stubtest::real_module().empty()) GTEST_SKIP() << "this build has no libsinew target";
    std::printf("=== arm26 open loop, %s ===\n", form.label);

    ForwardRun truth = run_forward_tool(form, kTruthTolerance, false, tag + "_truth");
    ASSERT_FALSE(truth.states.rows.empty());
    std::printf("truth: forward tool (RK-Merson) at %.0e, %d steps, %ld evaluations, %.2f s\n",
                kTruthTolerance, truth.steps, truth.evals, truth.seconds);
    const std::string start = write_start_state(truth.states, tag + "_start");

    // ---- tolerance 1e-8: host vs forward tool ----
    ForwardRun tight = run_forward_tool(form, kTightTolerance, true, tag + "_1e-8");
    Figures tight_truth = compare(tight.states, truth.states);
    expect_complete(tight_truth, "forward 1e-8 vs truth");
    std::printf("tolerance %.0e (host reltol %.0e abstol %.0e; forward tool accuracy %.0e):\n",
                kTightTolerance, kTightTolerance, kTightAbstol, kTightTolerance);
    print_line("forward tool vs truth", tight_truth);
    for (const auto &s : kVariableStep) {
        HostRun h = run_host(form, start, s.name, kTightTolerance, number(kTightAbstol),
                             tag + "_host_" + s.name + "_1e-8");
        ASSERT_TRUE(h.ok) << s.name << ": " << h.error;
        Figures f = compare(h.states, tight.reference);
        Figures settled = compare(h.states, tight.reference, kSettled);
        std::string what = std::string(s.name) + " vs forward tool";
        expect_complete(f, what);
        expect_complete(settled, what + " (t >= 5 ms)");
        print_line(what.c_str(), f);
        print_line("  the same over t >= 5 ms", settled);
        print_line((std::string(s.name) + " vs truth").c_str(), compare(h.states, truth.states));
        std::printf("    (%ld steps, %ld rejected, %ld evaluations, %.2f s)\n", h.steps, h.rejected,
                    h.evals, h.seconds);
        EXPECT_LT(f.shoulder_rms, kAngleRmsTight / kDeg) << form.label << " " << what;
        EXPECT_LT(f.elbow_rms, kAngleRmsTight / kDeg) << form.label << " " << what;
        EXPECT_LT(settled.activation_max, kActivationMaxTight) << form.label << " " << what;
        EXPECT_LT(settled.fiber_max, kFiberLengthMaxTight) << form.label << " " << what;
        EXPECT_LT(f.activation_max, kActivationMaxStart) << form.label << " " << what;
        EXPECT_LT(f.fiber_max, kFiberLengthMaxStart) << form.label << " " << what;
    }

    // ---- tolerance 1e-3 (the paper's): everyone against the truth ----
    ForwardRun paper = run_forward_tool(form, kPaperTolerance, true, tag + "_1e-3");
    Figures fwd = compare(paper.states, truth.states);
    expect_complete(fwd, "forward 1e-3 vs truth");
    std::printf("tolerance %.0e (host reltol %.0e abstol auto, as Simulink's default):\n",
                kPaperTolerance, kPaperTolerance);
    print_line("forward tool vs truth", fwd);
    std::printf("    (%d steps, %ld evaluations, %.2f s)\n", paper.steps, paper.evals,
                paper.seconds);
    for (const auto &s : kVariableStep) {
        HostRun h = run_host(form, start, s.name, kPaperTolerance, "auto",
                             tag + "_host_" + s.name + "_1e-3");
        ASSERT_TRUE(h.ok) << s.name << ": " << h.error;
        Figures vs_truth = compare(h.states, truth.states);
        Figures vs_fwd = compare(h.states, paper.reference);
        std::string what = std::string(s.name) + " vs truth";
        expect_complete(vs_truth, what);
        expect_complete(vs_fwd, std::string(s.name) + " vs forward tool");
        print_line(what.c_str(), vs_truth);
        print_line((std::string(s.name) + " vs forward tool 1e-3").c_str(), vs_fwd);
        std::printf("    (%ld steps, %ld rejected, %ld evaluations, %.2f s)\n", h.steps, h.rejected,
                    h.evals, h.seconds);
        // At least as close to the truth as the forward tool at the same tolerance, where that
        // holds robustly (see Form::asserted_at_paper_tolerance).
        const bool beats =
            vs_truth.shoulder_rms <= fwd.shoulder_rms && vs_truth.elbow_rms <= fwd.elbow_rms;
        if (asserted_at_paper_tolerance(form, s.name)) {
            EXPECT_LE(vs_truth.shoulder_rms, fwd.shoulder_rms) << form.label << " " << what;
            EXPECT_LE(vs_truth.elbow_rms, fwd.elbow_rms) << form.label << " " << what;
        } else {
            std::printf(
                "    (not asserted: a draw at this tolerance; this time %s)\n",
                beats ? "at least as close as the forward tool" : "farther than the forward tool");
        }
    }
}

}  // namespace

TEST(OpenLoop, Thelen2xFormAgainstForwardTool) {
    SINEW_REQUIRE_REFERENCE(kForms[0].setup);
    check_form(kForms[0], "thelen2x");
}

TEST(OpenLoop, Thelen3xFormAgainstForwardTool) {
    SINEW_REQUIRE_REFERENCE(kForms[1].setup);
    check_form(kForms[1], "thelen3x");
}
