// The pole demo (seed 1, 1 s) under every solver of the stub host at its default tolerance:
// the largest pole angle within 0.01 deg of a reference run's (ode45 at reltol 1e-8), the
// accuracy the demo's default solver is chosen at (docs/closed_loop.md); the default and ode4
// at 2 ms on seeds 2-5 as well.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "pole_demo.h"

using namespace sinew::stub;

namespace {

constexpr double kAgreementDeg = 0.01;

PoleDemoResult run(const PoleSetup &setup, SolverKind kind, double reltol, double fixed_step,
                   std::uint64_t seed = 1) {
    PoleDemoOptions o;
    o.sfunction = SINEW_STUB_SFUNCTION;
    o.duration = 1.0;
    o.seed = seed;
    o.solver.kind = kind;
    o.solver.reltol = reltol;
    o.solver.fixed_step = fixed_step;
    return run_pole_demo(o, setup);
}

}  // namespace

TEST(ClosedLoopSolvers, EverySolverWithinAHundredthOfADegreeOfTheReference) {
    PoleSetup setup;
    prepare_pole_setup(setup, std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim", "");
    const PoleDemoResult reference = run(setup, SolverKind::DormandPrince45, 1e-8, 0);
    ASSERT_DOUBLE_EQ(reference.t.back(), 1.0);
    std::printf("reference ode45 reltol 1e-8: largest pole angle %.4f deg\n",
                reference.max_pole_angle_deg);
    struct Case {
        SolverKind kind;
        double fixed_step;
    };
    int compared = 0;
    for (Case c :
         {Case{SolverKind::DormandPrince45, 0}, Case{SolverKind::CvodeBdf, 0},
          Case{SolverKind::CvodeAdams, 0}, Case{SolverKind::Rosenbrock23, 0},
          Case{SolverKind::TrBdf2, 0}, Case{SolverKind::Rk4, 1e-3}, Case{SolverKind::Rk4, 2e-3}}) {
        const PoleDemoResult r = run(setup, c.kind, 1e-3, c.fixed_step);
        const double difference = std::fabs(r.max_pole_angle_deg - reference.max_pole_angle_deg);
        std::printf(
            "%-11s: largest pole angle %.4f deg (%.4f from the reference), %ld steps, "
            "%ld evaluations\n",
            solver_kind_name(c.kind), r.max_pole_angle_deg, difference, r.run.stats.steps,
            r.run.stats.derivative_evals);
        EXPECT_DOUBLE_EQ(r.t.back(), 1.0) << solver_kind_name(c.kind);
        EXPECT_LE(difference, kAgreementDeg) << solver_kind_name(c.kind);
        ++compared;
    }
    EXPECT_EQ(compared, 7);
}

// The two fastest within the agreement on seed 1 (docs/closed_loop.md, "Solvers"), the default
// ode45 and ode4 at 2 ms (five steps a push), hold it on seeds 2-5 too, whose pushes lean the
// pole up to 5 deg.
TEST(ClosedLoopSolvers, TheFastestHoldAHundredthOfADegreeOnSeedsTwoToFive) {
    PoleSetup setup;
    prepare_pole_setup(setup, std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim", "");
    int compared = 0;
    for (std::uint64_t seed = 2; seed <= 5; ++seed) {
        const PoleDemoResult reference = run(setup, SolverKind::DormandPrince45, 1e-8, 0, seed);
        ASSERT_DOUBLE_EQ(reference.t.back(), 1.0);
        for (SolverKind kind : {SolverKind::DormandPrince45, SolverKind::Rk4}) {
            const PoleDemoResult r = run(setup, kind, 1e-3, 2e-3, seed);
            const double difference =
                std::fabs(r.max_pole_angle_deg - reference.max_pole_angle_deg);
            std::printf("seed %d %-6s: largest pole angle %.4f deg, reference %.4f (%.4f off)\n",
                        static_cast<int>(seed), solver_kind_name(kind), r.max_pole_angle_deg,
                        reference.max_pole_angle_deg, difference);
            EXPECT_DOUBLE_EQ(r.t.back(), 1.0) << solver_kind_name(kind) << " seed " << seed;
            EXPECT_LE(difference, kAgreementDeg) << solver_kind_name(kind) << " seed " << seed;
            ++compared;
        }
    }
    EXPECT_EQ(compared, 8);
}
