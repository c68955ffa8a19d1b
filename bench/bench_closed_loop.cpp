// Wall time of the pole demo's closed loop in the stub host (docs/closed_loop.md): median of 5
// runs each of 1 s and 5 s (seed 1, ode45 reltol 1e-3, and CVODE BDF for 1 s), the real-time
// factor (simulated / wall time), and the cost per derivative evaluation. The paper's run took
// 5.9 s. Also, measured in the same run as a reference for this shared machine's speed: one
// derivative of arm26_pole through the C ABI and a bare Simbody realize(Acceleration) of its
// skeleton (bench_derivatives' timing). Nothing is asserted.
// usage: bench_closed_loop [runs]   (default 5)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "derivative_timing.h"
#include "pole_demo.h"

using namespace sinew::stub;

int main(int argc, char **argv) {
    const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    PoleSetup setup;
    prepare_pole_setup(setup, std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim", "");
    std::printf("pole demo closed loop, median of %d runs (diagram build + run, one thread)\n",
                runs);
    struct Case {
        double duration;
        SolverKind kind;
    };
    for (Case c : {Case{1, SolverKind::DormandPrince45}, Case{5, SolverKind::DormandPrince45},
                   Case{1, SolverKind::CvodeBdf}}) {
        std::vector<double> wall;
        PoleDemoResult last;
        for (int i = 0; i < runs; ++i) {
            PoleDemoOptions o;
            o.duration = c.duration;
            o.solver.kind = c.kind;
            o.sfunction = SINEW_STUB_SFUNCTION;
            o.stop_angle_deg = 90;  // a fallen pole still gets timed, but not for long
            last = run_pole_demo(o, setup);
            wall.push_back(last.wall_seconds);
        }
        std::sort(wall.begin(), wall.end());
        const double med = wall[wall.size() / 2];
        std::printf(
            "%g s %-10s wall %.3f s (min %.3f, max %.3f) | %.1fx real time | "
            "%ld steps, %ld derivative evaluations, %.1f us each | largest pole angle "
            "%.3f deg%s\n",
            c.duration, solver_kind_name(c.kind), med, wall.front(), wall.back(), c.duration / med,
            last.run.stats.steps, last.run.stats.derivative_evals,
            1e6 * med / std::max(1L, last.run.stats.derivative_evals), last.max_pole_angle_deg,
            last.stopped ? " (fell, stopped)" : "");
    }
    const std::string model = std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim";
    const bench::DerivativeTiming t = bench::time_derivative(model, nullptr, 11, 1000);
    if (t.ok)
        std::printf(
            "same run, for scale: one arm26_pole derivative %.1f us, its bare skeleton's "
            "realize(Acceleration) %.1f us\n",
            t.sinew_us, t.bare_us);
    std::printf("target: 100x real time; the paper's run: 5.9 s\n");
    return 0;
}
