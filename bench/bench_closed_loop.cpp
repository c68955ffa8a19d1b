// Wall time of the pole demo's closed loop in the stub host (docs/closed_loop.md): median of 5
// runs of 1 s under every variable-step solver at the demo's reltol 1e-3 (ode45, CVODE BDF and
// Adams, ode23s, ode23tb) and of 5 s under ode45 (seed 1), the real-time factor (simulated /
// wall time), the cost per derivative evaluation, the largest pole angle's distance from a
// reference run (ode45 at 1e-8), the process's peak memory so far, and the fastest solver
// within 0.01 deg of the reference (the demo's default is chosen by it). The paper's run took
// 5.9 s. Also, measured in the same run as a reference for this shared machine's speed: one
// derivative of arm26_pole through the C ABI and a bare Simbody realize(Acceleration) of its
// skeleton (bench_derivatives' timing). Then the floor that this skeleton's cost puts under any
// of the host's solvers: fixed-step RK4 (ode4, the cheapest per step) from the largest step
// that divides the push period down to the first that completes within 0.01 deg of the
// reference (and of seeds 2-5's), and the fewest evaluations any completed run needed, times the
// cheaper of one derivative and the bare skeleton's realize (what is left counted as free).
// Nothing is asserted.
// usage: bench_closed_loop [runs]   (default 5)
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "derivative_timing.h"
#include "pole_demo.h"

using namespace sinew::stub;

namespace {

// The fewest derivative evaluations per simulated second over the completed runs.
struct FewestEvaluations {
    long per_second = -1;  // -1 : no run completed
    std::string by;

    void note(const PoleDemoResult &r, double duration, const std::string &who) {
        const long n = static_cast<long>(r.run.stats.derivative_evals / duration + 0.5);
        if (!r.stopped && (per_second < 0 || n < per_second)) {
            per_second = n;
            by = who;
        }
    }
};

// The demo's settings that every timed run shares.
PoleDemoOptions timed_run_options(double duration, SolverKind kind) {
    PoleDemoOptions o;
    o.controller = PoleController::Pid;  // docs/closed_loop.md's speed figures are its
    o.duration = duration;
    o.solver.kind = kind;
    o.sfunction = SINEW_STUB_SFUNCTION;
    o.stop_angle_deg = 90;  // a fallen pole still gets timed, but not for long
    return o;
}

// The variable-step solvers at the demo's reltol: median wall time of `runs`, and the fastest
// 1 s run within kAgreementDeg of the reference.
void time_variable_step(const PoleSetup &setup, int runs, double reference_deg,
                        FewestEvaluations &fewest) {
    constexpr double kAgreementDeg = 0.01;
    struct Case {
        double duration;
        SolverKind kind;
    };
    double fastest = -1;
    std::string fastest_by;
    for (Case c : {Case{1, SolverKind::DormandPrince45}, Case{1, SolverKind::CvodeBdf},
                   Case{1, SolverKind::CvodeAdams}, Case{1, SolverKind::Rosenbrock23},
                   Case{1, SolverKind::TrBdf2}, Case{5, SolverKind::DormandPrince45}}) {
        std::vector<double> wall;
        PoleDemoResult last;
        for (int i = 0; i < runs; ++i) {
            last = run_pole_demo(timed_run_options(c.duration, c.kind), setup);
            wall.push_back(last.wall_seconds);
        }
        std::sort(wall.begin(), wall.end());
        const double med = wall[wall.size() / 2];
        // The reference is a 1 s run: longer runs have no distance from it.
        const double off = std::fabs(last.max_pole_angle_deg - reference_deg);
        char distance[64] = "";
        if (c.duration == 1)
            std::snprintf(distance, sizeof distance, ", %.4f from the reference", off);
        std::printf(
            "%g s %-11s wall %.3f s (min %.3f, max %.3f) | %.1fx real time | "
            "%ld steps, %ld derivative evaluations, %.1f us each | largest pole angle "
            "%.4f deg%s%s | peak memory %.1f MiB\n",
            c.duration, solver_kind_name(c.kind), med, wall.front(), wall.back(), c.duration / med,
            last.run.stats.steps, last.run.stats.derivative_evals,
            1e6 * med / std::max(1L, last.run.stats.derivative_evals), last.max_pole_angle_deg,
            distance, last.stopped ? " (fell, stopped)" : "", bench::peak_memory_mib());
        fewest.note(last, c.duration, solver_kind_name(c.kind));
        if (c.duration == 1 && !last.stopped && off <= kAgreementDeg &&
            (fastest < 0 || med < fastest)) {
            fastest = med;
            fastest_by = solver_kind_name(c.kind);
        }
    }
    if (fastest > 0)
        std::printf(
            "fastest within %.2f deg of the reference at reltol 1e-3: %s, %.3f s (%.1fx "
            "real time)\n",
            kAgreementDeg, fastest_by.c_str(), fastest, 1.0 / fastest);
}

// Whether the run o (seed 1) is also within `agreement` deg of the reference on seeds 2-5.
bool within_on_other_seeds(const PoleSetup &setup, PoleDemoOptions o, double agreement) {
    PoleDemoOptions reference = timed_run_options(1.0, SolverKind::DormandPrince45);
    reference.solver.reltol = 1e-8;
    for (std::uint64_t seed = 2; seed <= 5; ++seed) {
        o.seed = reference.seed = seed;
        const PoleDemoResult r = run_pole_demo(o, setup), ref = run_pole_demo(reference, setup);
        const double off = std::fabs(r.max_pole_angle_deg - ref.max_pole_angle_deg);
        if (r.stopped || off > agreement) {
            std::printf("  seed %d: %.4f deg from its reference\n", static_cast<int>(seed), off);
            return false;
        }
    }
    return true;
}

// ode4: four evaluations a step and no error control, so its stability bounds the step (the
// controller's derivative filter, eigenvalue -N = -997 1/s: h <= 2.8 ms), and its accuracy
// after that. Steps that divide the pushes' 10 ms period, so that no push adds a step, from
// the largest down to the first within kAgreementDeg of the reference on seeds 1-5.
void time_largest_rk4_step(const PoleSetup &setup, int runs, double reference_deg,
                           FewestEvaluations &fewest) {
    constexpr double kAgreementDeg = 0.01;
    for (int per_push = 2; per_push <= 10; ++per_push) {
        const double h = 0.01 / per_push;
        // With the stop angle, a failure ends the run and is reported, not thrown.
        PoleDemoOptions o = timed_run_options(1.0, SolverKind::Rk4);
        o.solver.fixed_step = h;
        const PoleDemoResult r = run_pole_demo(o, setup);
        if (r.stopped) {
            std::printf("1 s ode4 h = %.3g ms: fails (%s)\n", 1e3 * h, r.message.c_str());
            continue;
        }
        std::printf(
            "1 s ode4 h = %.3g ms (one run): wall %.3f s | %.1fx real time | %ld derivative "
            "evaluations | largest pole angle %.4f deg, %.4f from the reference | peak memory "
            "%.1f MiB\n",
            1e3 * h, r.wall_seconds, 1.0 / r.wall_seconds, r.run.stats.derivative_evals,
            r.max_pole_angle_deg, std::fabs(r.max_pole_angle_deg - reference_deg),
            bench::peak_memory_mib());
        char by[32];
        std::snprintf(by, sizeof by, "ode4 h = %.3g ms", 1e3 * h);
        fewest.note(r, 1.0, by);
        if (std::fabs(r.max_pole_angle_deg - reference_deg) <= kAgreementDeg &&
            within_on_other_seeds(setup, o, kAgreementDeg)) {
            std::vector<double> wall;
            for (int i = 0; i < runs; ++i) wall.push_back(run_pole_demo(o, setup).wall_seconds);
            std::sort(wall.begin(), wall.end());
            const double med = wall[wall.size() / 2];
            std::printf(
                "largest ode4 step within %.2f deg of the reference on seeds 1-5: %.3g ms, "
                "median of %d runs %.3f s (%.1fx real time)\n",
                kAgreementDeg, 1e3 * h, runs, med, 1.0 / med);
            break;
        }
    }
}

// One derivative through the C ABI and the bare skeleton's realize, and the floor the cheaper of
// the two puts under any solver.
void print_skeleton_floor(const std::string &model, const FewestEvaluations &fewest) {
    const bench::DerivativeTiming t = bench::time_derivative(model, nullptr, 11, 1000);
    if (!t.ok) return;
    std::printf(
        "same run, for scale: one arm26_pole derivative %.1f us, its bare skeleton's "
        "realize(Acceleration) %.1f us\n",
        t.sinew_us, t.bare_us);
    if (fewest.per_second <= 0) return;
    const bool own = t.sinew_us < t.bare_us;
    const double floor_ms = 1e-3 * fewest.per_second * (own ? t.sinew_us : t.bare_us);
    std::printf(
        "floor: the fewest evaluations of any completed run, %ld per simulated second "
        "(%s), times %s: %.1f ms per simulated second, at most %.0fx real time with %s free\n",
        fewest.per_second, fewest.by.c_str(),
        own ? "one whole derivative" : "the bare skeleton's realize", floor_ms, 1e3 / floor_ms,
        own ? "the host" : "muscles, wrapping and host");
}

}  // namespace

int main(int argc, char **argv) {
    const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    const std::string model = std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim";
    PoleSetup setup;
    prepare_pole_setup(setup, model, "");
    std::printf("pole demo closed loop, median of %d runs (diagram build + run, one thread)\n",
                runs);
    PoleDemoOptions reference_options;
    reference_options.solver.reltol = 1e-8;
    reference_options.sfunction = SINEW_STUB_SFUNCTION;
    const double reference_deg = run_pole_demo(reference_options, setup).max_pole_angle_deg;
    std::printf("reference: ode45 reltol 1e-8, largest pole angle %.4f deg\n", reference_deg);
    FewestEvaluations fewest;
    time_variable_step(setup, runs, reference_deg, fewest);
    time_largest_rk4_step(setup, runs, reference_deg, fewest);
    print_skeleton_floor(model, fewest);
    std::printf("target: 100x real time; the paper's run: 5.9 s\n");
    return 0;
}
