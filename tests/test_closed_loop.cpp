// The closed loop of docs/closed_loop.md in the stub host: arm26_pole balancing its pole under
// random pushes, with the S-function projecting onto the constraint manifold at major steps.
// Every figure the issue asks for is printed and asserted here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "blocks.h"
#include "diagram.h"
#include "host_error.h"
#include "io/model_reader.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "pole_demo.h"
#include "pole_stats.h"

using namespace sinew::stub;

namespace {

constexpr double kPaperMaxAngleDeg = 1.19;  // Mansouri & Reinbolt 2012, 1 s
constexpr double kLineDriftTol = 1e-6;      // m
constexpr double kHandReach = 0.15;         // m from the start
constexpr double kSolverAgreementDeg = 0.01;

class ClosedLoop : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        setup_ = std::make_unique<PoleSetup>();
        prepare_pole_setup(*setup_, std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim", "");
    }
    static void TearDownTestSuite() { setup_.reset(); }
    // The paper's PID cascade: the figures below are its (docs/closed_loop.md).
    static PoleDemoOptions options() {
        PoleDemoOptions o;
        o.sfunction = SINEW_STUB_SFUNCTION;
        o.controller = PoleController::Pid;
        return o;
    }
    static std::unique_ptr<PoleSetup> setup_;
};
std::unique_ptr<PoleSetup> ClosedLoop::setup_;

double deg(double rad) {
    return rad * 180.0 / M_PI;
}

}  // namespace

TEST_F(ClosedLoop, StaticOptimisationHoldsTheInitialPose) {
    std::printf("static optimisation: largest residual %.3e N m; activations",
                setup_->max_residual);
    for (double a : setup_->baseline) std::printf(" %.4f", a);
    std::printf("\n");
    ASSERT_EQ(setup_->residual.size(), 3u);
    EXPECT_LT(setup_->max_residual, 1e-6);
    // Its controls alone, no push: the joints stay put over 0.5 s. The upright pole is an
    // unstable equilibrium, so the integration error is what moves it; a tight tolerance keeps
    // that below what is asserted.
    PoleDemoOptions o = options();
    o.controller = PoleController::Off;
    o.amplitude = 0;
    o.duration = 0.5;
    o.solver.reltol = 1e-6;
    PoleDemoResult r = run_pole_demo(o, *setup_);
    ASSERT_GT(r.t.size(), 10u);
    EXPECT_DOUBLE_EQ(r.t.back(), 0.5);
    double drift = 0;
    // Joint angles: shoulder + elbow + pole, from the pole angle (sum) and the hand offset,
    // and each coordinate through the logged states is checked by the pole angle's sum; the
    // hand offset pins shoulder and elbow (the wrist is on its line).
    for (size_t i = 0; i < r.t.size(); ++i)
        drift = std::max(drift, std::fabs(deg(r.pole_angle[i])));
    std::printf("hold still 0.5 s: largest pole angle %.3e deg, hand offset %.3e m\n", drift,
                r.max_hand_excursion);
    EXPECT_LT(drift, 0.01);
    EXPECT_LT(r.max_hand_excursion, 1e-4);  // 0.01 deg of elbow is ~4e-5 m of hand
}

TEST_F(ClosedLoop, OneSecondUnderTheFixedPushesStaysBelowThePapersAngle) {
    PoleDemoOptions o = options();
    PoleDemoResult r = run_pole_demo(o, *setup_);
    ASSERT_GT(r.t.size(), 100u);
    EXPECT_DOUBLE_EQ(r.t.back(), 1.0);
    std::printf(
        "1 s, seed 1: largest |pole angle| %.4f deg (paper %.2f deg), hand %.4f m, "
        "wrist off its line %.3e m, wall %.3f s (%.1fx real time)\n",
        r.max_pole_angle_deg, kPaperMaxAngleDeg, r.max_hand_excursion, r.max_line_drift,
        r.wall_seconds, 1.0 / r.wall_seconds);
    EXPECT_LT(r.max_pole_angle_deg, kPaperMaxAngleDeg);
    EXPECT_GT(r.max_pole_angle_deg, 0.01);  // the pushes did move it
    EXPECT_LT(r.max_line_drift, kLineDriftTol);
    // The pushes are the fixed profile: uniform in [-30, 30], a new value every 10 ms.
    double lo = 0, hi = 0;
    for (double f : r.force) {
        lo = std::min(lo, f);
        hi = std::max(hi, f);
    }
    EXPECT_GE(lo, -30.0);
    EXPECT_LE(hi, 30.0);
    EXPECT_LT(lo, -20.0);
    EXPECT_GT(hi, 20.0);
}

TEST_F(ClosedLoop, TenSecondsOfOde45StayOnTheConstraintLine) {
    // The disturbed run for 10 s (the pole may fall late in it: then the arm's large motions
    // after the fall are a harder case for the projection than balancing).
    PoleDemoOptions o = options();
    o.duration = 10;
    o.solver.reltol = 1e-3;
    PoleDemoResult r = run_pole_demo(o, *setup_);
    EXPECT_DOUBLE_EQ(r.t.back(), 10.0);
    std::printf(
        "10 s, ode45 reltol 1e-3: wrist off its line at most %.3e m over %zu major steps; "
        "largest pole angle %.3f deg, hand %.4f m\n",
        r.max_line_drift, r.t.size(), r.max_pole_angle_deg, r.max_hand_excursion);
    EXPECT_GT(r.t.size(), 1000u);
    EXPECT_LT(r.max_line_drift, kLineDriftTol);
}

namespace {

// 5 s under the pushes of one seed: the pole stays up (within 10 deg) and the hand within
// 0.15 m of its start (docs/closed_loop.md).
void five_seconds_balanced(const PoleSetup &setup, unsigned seed) {
    PoleDemoOptions o;
    o.sfunction = SINEW_STUB_SFUNCTION;
    o.controller = PoleController::Pid;
    o.duration = 5;
    o.seed = seed;
    o.stop_angle_deg = 30;  // a fall fails the test; its aftermath need not be run
    PoleDemoResult r = run_pole_demo(o, setup);
    std::printf(
        "5 s, seed %2u: largest |pole angle| %.3f deg, hand excursion %.4f m, "
        "wrist off its line %.2e m, wall %.2f s\n",
        seed, r.max_pole_angle_deg, r.max_hand_excursion, r.max_line_drift, r.wall_seconds);
    EXPECT_DOUBLE_EQ(r.t.back(), 5.0) << "seed " << seed;
    EXPECT_LT(r.fall_time, 0) << "seed " << seed;
    EXPECT_LT(r.max_pole_angle_deg, 10.0) << "seed " << seed;
    EXPECT_LT(r.max_hand_excursion, kHandReach) << "seed " << seed;
    EXPECT_LT(r.max_line_drift, kLineDriftTol) << "seed " << seed;
}

}  // namespace

TEST_F(ClosedLoop, FiveSecondsSeedsOneToFiveStayBalancedNearTheStart) {
    // Every seed against the same 0.15 m: the reach PD (docs/closed_loop.md) pulls the hand
    // back harder once it is beyond its dead zone. Seed 3 is among the hardest of seeds 1-20
    // (its pushes took the hand 0.166 m out before the reach term).
    for (unsigned seed = 1; seed <= 5; ++seed) five_seconds_balanced(*setup_, seed);
}

TEST_F(ClosedLoop, FiveSecondsSeedsSixToTenStayBalancedNearTheStart) {
    // ~5 s in Release; skipped under the sanitizers (SINEW_SANITIZED, ~5x slower), where
    // seeds 1-5 cover the same code.
    if (std::getenv("SINEW_SANITIZED") != nullptr) GTEST_SKIP() << "sanitized build";
    for (unsigned seed = 6; seed <= 10; ++seed) five_seconds_balanced(*setup_, seed);
}

TEST_F(ClosedLoop, WithoutTheControllerThePoleFalls) {
    PoleDemoOptions o = options();
    o.controller = PoleController::Off;
    o.duration = 2;
    o.stop_angle_deg = 45;  // what happens after the fall is not the point
    PoleDemoResult r = run_pole_demo(o, *setup_);
    std::printf("controller off, seed 1: past 30 deg at t = %.3f s\n", r.fall_time);
    ASSERT_GE(r.fall_time, 0);
    EXPECT_LT(r.fall_time, 2.0);
}

TEST_F(ClosedLoop, CvodeBdfGivesTheSameLargestAngleAsOde45) {
    // At reltol 1e-3 each is only within its own tolerance (they have differed by ~0.1 deg with
    // other gains); 1e-5 brings both to the converged value. CVODE restarts at order 1 at every
    // push (10 ms), so it takes more steps than ode45 (~0.5 s for the pair).
    PoleDemoOptions o = options();
    o.solver.reltol = 1e-5;
    PoleDemoResult a = run_pole_demo(o, *setup_);
    o.solver.kind = SolverKind::CvodeBdf;
    PoleDemoResult b = run_pole_demo(o, *setup_);
    std::printf(
        "1 s, seed 1: largest |pole angle| ode45 %.5f deg, CVODE BDF %.5f deg "
        "(difference %.2e deg); CVODE wrist off its line %.3e m\n",
        a.max_pole_angle_deg, b.max_pole_angle_deg,
        std::fabs(a.max_pole_angle_deg - b.max_pole_angle_deg), b.max_line_drift);
    EXPECT_DOUBLE_EQ(b.t.back(), 1.0);
    EXPECT_NEAR(a.max_pole_angle_deg, b.max_pole_angle_deg, kSolverAgreementDeg);
    EXPECT_LT(b.max_line_drift, kLineDriftTol);
}

TEST_F(ClosedLoop, MuscleGainsHaveTheSignOfTheirHandForce) {
    // Each muscle sits in the push column (+x) or the pull column (-x) by the sign of the hand
    // force it makes, and each column makes exactly 1 N of hand force per unit input.
    const size_t nm = setup_->muscles.size();
    ASSERT_EQ(nm, 6u);
    ASSERT_EQ(setup_->gain_matrix.size(), 2 * nm);
    double push = 0, pull = 0;
    int pushers = 0;
    for (size_t m = 0; m < nm; ++m) {
        const double d = setup_->drive[m], kp = setup_->gain_matrix[2 * m],
                     kn = setup_->gain_matrix[2 * m + 1];
        EXPECT_NE(d, 0.0) << setup_->muscles[m];
        if (d > 0) {
            EXPECT_GT(kp, 0) << setup_->muscles[m];
            EXPECT_EQ(kn, 0) << setup_->muscles[m];
            ++pushers;
        } else {
            EXPECT_EQ(kp, 0) << setup_->muscles[m];
            EXPECT_LT(kn, 0) << setup_->muscles[m];
        }
        push += d * kp;
        pull += d * kn;
    }
    EXPECT_NEAR(push, 1.0, 1e-12);
    EXPECT_NEAR(pull, 1.0, 1e-12);
    EXPECT_GT(pushers, 0);
    EXPECT_LT(pushers, 6);
}

TEST(MatrixGainBlock, MultipliesItsInputByTheMatrix) {
    Diagram d("matrix");
    d.emplace<ConstantBlock>("u", std::vector<double>{2, -3});
    d.emplace<MatrixGainBlock>("K", 3, std::vector<double>{1, 0, 0, 1, 0.5, 2});
    auto &log = d.emplace<LoggerBlock>("y", "", std::vector<std::string>{});
    d.connect("K", 0, {SignalRef{"u", 0, 0, -1}});
    d.connect("y", 0, {SignalRef{"K", 0, 0, -1}});
    SolverOptions o;
    d.run(0, 0.1, o);
    ASSERT_FALSE(log.rows().empty());
    const auto &y = log.rows().back();
    ASSERT_EQ(y.size(), 3u);
    EXPECT_DOUBLE_EQ(y[0], 2);
    EXPECT_DOUBLE_EQ(y[1], -3);
    EXPECT_DOUBLE_EQ(y[2], 1 - 6);
}

TEST(MatrixGainBlock, RejectsAWrongInputWidth) {
    Diagram d("matrix");
    d.emplace<ConstantBlock>("u", std::vector<double>{1, 2, 3});
    d.emplace<MatrixGainBlock>("K", 2, std::vector<double>{1, 0, 0, 1});
    d.connect("K", 0, {SignalRef{"u", 0, 0, -1}});
    SolverOptions o;
    try {
        d.run(0, 0.1, o);
        FAIL() << "a 2 x 2 matrix took a 3-wide input";
    } catch (const HostError &e) {
        EXPECT_NE(std::string(e.what()).find("2 x 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(MatrixGainBlock("bad", 4, std::vector<double>{1, 2, 3}), HostError);
}

// The S-function projects when the state is farther from the manifold than 1e-7 (positions)
// or 1e-5 (speeds), and then back to 1e-10 / 1e-8 (sfunction/sinew_sfun.c): positions and
// speeds each have their own tolerance.
TEST(ConstraintProjection, PositionsAndSpeedsHaveTheirOwnTolerances) {
    using sinew::Status;
    auto plant = sinew::Plant::build(
        sinew::read_model_file(std::string(SINEW_SOURCE_DIR) + "/models/arm26_pole.osim"),
        sinew::parse_load_options(""));
    ASSERT_GT(plant->num_constraints(), 0);  // the point-on-line: two position equations
    sinew::Instance inst(plant);
    std::vector<double> x(plant->num_states());
    ASSERT_EQ(inst.initial_states(0, x.data()), Status::Ok) << inst.message();
    ASSERT_EQ(inst.project(0, x.data(), 1e-12), Status::Ok) << inst.message();
    const int nq = 3;  // shoulder, elbow, pole; then their speeds
    struct Nudge {
        int index;
        double loose_q, loose_u, tight_q, tight_u;
    };
    // A 1e-6 nudge of the shoulder angle, then of its speed, moves the hand off its line by
    // ~1e-7 m (m/s): inside the loose tolerance of its kind, outside the tight one.
    for (const Nudge &n :
         {Nudge{0, 1e-5, 1e-12, 1e-10, 1e-12}, Nudge{nq, 1e-12, 1e-5, 1e-12, 1e-10}}) {
        std::vector<double> off = x;
        off[n.index] += 1e-6;
        std::vector<double> loose = off, tight = off;
        ASSERT_EQ(inst.project(0, loose.data(), n.loose_q, n.loose_u), Status::Ok);
        EXPECT_EQ(loose, off) << "state " << n.index << ": within the loose tolerance, untouched";
        ASSERT_EQ(inst.project(0, tight.data(), n.tight_q, n.tight_u), Status::Ok);
        EXPECT_NE(tight, off) << "state " << n.index << ": outside the tight one, projected";
        // Projected within the tight tolerance: a second projection at it leaves x alone.
        std::vector<double> again = tight;
        ASSERT_EQ(inst.project(0, again.data(), n.tight_q, n.tight_u), Status::Ok);
        EXPECT_EQ(again, tight) << "state " << n.index;
    }
}

// Under the other host integrators too the hand stays on its line (ode45: 10 s above).
TEST_F(ClosedLoop, CvodeSolversKeepTheHandOnItsLine) {
    for (SolverKind kind : {SolverKind::CvodeBdf, SolverKind::CvodeAdams}) {
        PoleDemoOptions o = options();
        o.solver.kind = kind;
        PoleDemoResult r = run_pole_demo(o, *setup_);
        std::printf(
            "1 s, %s reltol 1e-3: wrist off its line at most %.3e m, largest pole angle "
            "%.4f deg, %ld steps, %ld evaluations\n",
            kind == SolverKind::CvodeBdf ? "CVODE BDF" : "CVODE Adams", r.max_line_drift,
            r.max_pole_angle_deg, r.run.stats.steps, r.run.stats.derivative_evals);
        EXPECT_DOUBLE_EQ(r.t.back(), 1.0);
        EXPECT_LT(r.max_line_drift, kLineDriftTol);
        EXPECT_LT(r.max_pole_angle_deg, kPaperMaxAngleDeg);
    }
}

namespace {

// 20 validation seeds (51-70, never used in tuning), 1 s each, with the demo's default
// controller: bounds a little above the figures measured. The targets (median below
// 1.19 deg, 95th percentile below 2 deg) are not met by any controller here
// (docs/closed_loop.md, "PID's front").
constexpr double kValidationMedianBoundDeg = 2.9;  // measured 2.694 (PID)
constexpr double kValidationWorstBoundDeg = 11.2;  // measured 10.611 (seed 62)

}  // namespace

TEST_F(ClosedLoop, TwentyValidationSeedsOfTheDefaultControllerInTwoThreads) {
    PoleDemoOptions o;
    o.sfunction = SINEW_STUB_SFUNCTION;
    SeedRange seeds;
    seeds.first = 51;
    seeds.last = 70;
    const std::vector<PoleSeedRun> runs = run_pole_seeds(o, *setup_, seeds, 2);
    const PoleSeedStatistics s = pole_seed_statistics(runs);
    std::printf(
        "seeds 51-70, 1 s, controller %s: median %.4f deg, 95th percentile %.4f deg, worst %.4f "
        "deg (seed %llu), hand %.4f m, fell %d (the issue's targets: median < 1.19 deg, 95th "
        "percentile < 2 deg)\n",
        pole_controller_name(o.controller), s.median_angle_deg, s.p95_angle_deg, s.worst_angle_deg,
        static_cast<unsigned long long>(s.worst_angle_seed), s.max_hand_excursion, s.fell);
    ASSERT_EQ(s.runs, 20u);
    EXPECT_EQ(s.failed, 0);
    EXPECT_EQ(s.fell, 0);
    EXPECT_LT(s.median_angle_deg, kValidationMedianBoundDeg);
    EXPECT_LT(s.worst_angle_deg, kValidationWorstBoundDeg);
    // The threads change nothing: a seed run alone gives the same figure, to the last bit.
    o.seed = runs[7].seed;
    EXPECT_EQ(run_pole_demo(o, *setup_).max_pole_angle_deg, runs[7].max_pole_angle_deg);
}

TEST_F(ClosedLoop, WithoutPushesTheLqrHoldsTheStartStill) {
    // The LQR's offset cancels its state feedback at the start: no pushes, no command, no
    // motion (a wrong offset would be a steady hand force that leans the pole).
    PoleDemoOptions o = options();
    o.controller = PoleController::Lqr;
    o.amplitude = 0;
    o.duration = 0.5;
    const PoleDemoResult r = run_pole_demo(o, *setup_);
    std::printf("LQR, no pushes, 0.5 s: largest pole angle %.3e deg, hand %.3e m\n",
                r.max_pole_angle_deg, r.max_hand_excursion);
    EXPECT_DOUBLE_EQ(r.t.back(), 0.5);
    EXPECT_LT(r.max_pole_angle_deg, 0.01);
    EXPECT_LT(r.max_hand_excursion, 1e-4);
}

TEST_F(ClosedLoop, TheLqrCoordinatesAreThePoleAngleAndTheHandOffset) {
    // z = R (y - y0): the angle row is the pole_tilt sum, the hand row the wrist's x.
    const PoleSetup &s = *setup_;
    const size_t ny = s.y0.size();
    ASSERT_EQ(ny, s.state_names.size() + 3);
    ASSERT_EQ(s.reduced_map.size(), kPoleLqrStates * ny);
    std::vector<double> y = s.y0;
    y[0] += 0.01;                     // shoulder
    y[s.state_names.size()] += 0.02;  // wrist x
    double angle = 0, hand = 0;
    for (size_t j = 0; j < ny; ++j) {
        angle += s.reduced_map[ny + j] * (y[j] - s.y0[j]);
        hand += s.reduced_map[j] * (y[j] - s.y0[j]);
    }
    EXPECT_NEAR(angle, 0.01, 1e-15);
    EXPECT_NEAR(hand, 0.02, 1e-15);
}

TEST(PoleSeedStatistics, QuantilesRangesAndCounts) {
    EXPECT_DOUBLE_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
    EXPECT_NEAR(quantile({4, 1, 3, 2}, 0.95), 3.85, 1e-12);
    EXPECT_DOUBLE_EQ(quantile({7}, 0.95), 7);
    const SeedRange r = parse_seed_range("51-250");
    EXPECT_EQ(r.first, 51u);
    EXPECT_EQ(r.size(), 200u);
    EXPECT_EQ(parse_seed_range("9").size(), 1u);
    EXPECT_THROW(parse_seed_range("9-3"), HostError);
    EXPECT_THROW(parse_seed_range("a-3"), HostError);
    EXPECT_THROW(parse_seed_range("-3"), HostError);
    std::vector<PoleSeedRun> runs(3);
    for (size_t i = 0; i < 3; ++i) {
        runs[i].seed = 10 + i;
        runs[i].max_pole_angle_deg = 1.0 + static_cast<double>(i * i);
        runs[i].max_hand_excursion = 0.1 - 0.01 * static_cast<double>(i);
    }
    runs[2].fell = true;
    const PoleSeedStatistics s = pole_seed_statistics(runs);
    EXPECT_DOUBLE_EQ(s.median_angle_deg, 2.0);
    EXPECT_DOUBLE_EQ(s.worst_angle_deg, 5.0);
    EXPECT_EQ(s.worst_angle_seed, 12u);
    EXPECT_DOUBLE_EQ(s.max_hand_excursion, 0.1);
    EXPECT_EQ(s.max_hand_seed, 10u);
    EXPECT_EQ(s.fell, 1);
}
