// The forward tool's own RK-Merson (src/tools/rk_merson.h) on systems with known answers: the
// harmonic oscillator's exact solution and its order of accuracy, interpolation between steps,
// the step limits, and an evaluation that fails.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tools/rk_merson.h"

using namespace sinew;

namespace {

// x'' = -x as (q, u): q(t) = cos t, u(t) = -sin t from (1, 0). Optionally refuses to be
// evaluated at t > refuse_after.
class Oscillator : public OdeFunction {
  public:
    double refuse_after = 1e300;
    long refuse_call = -1;     // refuses this one evaluation (counted from 1)
    double nan_after = 1e300;  // gives NaN derivatives at t > nan_after
    long calls = 0;
    bool derivatives(double t, const double *x, double *xdot) override {
        if (++calls == refuse_call) {
            message_ = "refused call " + std::to_string(calls);
            return false;
        }
        if (t > refuse_after) {
            message_ = "refused at t > " + std::to_string(refuse_after);
            return false;
        }
        xdot[0] = t > nan_after ? std::nan("") : x[1];
        xdot[1] = -x[0];
        return true;
    }
    const std::string &message() const override { return message_; }

  private:
    std::string message_;
};

ErrorWeights oscillator_weights() {
    ErrorWeights w;
    w.weight = {1, 1};
    w.relative = {0, 1};
    w.group = {0, 1};
    w.num_groups = 2;
    return w;
}

struct RunResult {
    double error = 0;  // largest |q - cos t| over the accepted steps
    int steps = 0;
    bool ok = true;
};

RunResult run_oscillator(double accuracy, double tf) {
    Oscillator f;
    RkMersonSettings s;
    s.accuracy = accuracy;
    RkMerson rk(f, oscillator_weights(), s);
    const double x0[2] = {1, 0};
    RunResult r;
    r.ok = rk.initialize(0, x0);
    while (r.ok && rk.time() < tf) {
        r.ok = rk.step(tf);
        r.error = std::max(r.error, std::fabs(rk.state()[0] - std::cos(rk.time())));
    }
    r.steps = rk.steps();
    EXPECT_DOUBLE_EQ(rk.time(), tf);
    return r;
}

TEST(RkMerson, FollowsTheOscillatorsExactSolution) {
    double previous = 0;
    for (double accuracy : {1e-4, 1e-7, 1e-10}) {
        RunResult r = run_oscillator(accuracy, 10.0);
        ASSERT_TRUE(r.ok);
        std::printf("accuracy %.0e: %4d steps, largest |q - cos t| %.2e\n", accuracy, r.steps,
                    r.error);
        // The accuracy is a local (per step) one: over 1.6 periods and tens to hundreds of
        // steps the global error stays within 1000x of it, and falls with it.
        EXPECT_LT(r.error, 1000 * accuracy) << accuracy;
        if (previous > 0) {
            EXPECT_LT(r.error, 0.01 * previous) << "1000x tighter than the last";
        }
        previous = r.error;
        EXPECT_GT(r.steps, 5);
    }
}

TEST(RkMerson, StepsGrowAsTheAccuracyToTheQuarter) {
    // The error estimate behaves as h^4: 1000x tighter accuracy takes about 1000^(1/4) = 5.6x
    // the steps (fewer where Simbody's rules hold a step that could grow by less than 1.2x).
    const double ratio =
        static_cast<double>(run_oscillator(1e-10, 10.0).steps) / run_oscillator(1e-7, 10.0).steps;
    EXPECT_GT(ratio, 3.0);
    EXPECT_LT(ratio, 8.0);
}

TEST(RkMerson, InterpolatesBetweenItsSteps) {
    Oscillator f;
    RkMersonSettings s;
    s.accuracy = 1e-9;
    RkMerson rk(f, oscillator_weights(), s);
    const double x0[2] = {1, 0};
    ASSERT_TRUE(rk.initialize(0, x0));
    int checked = 0;
    while (rk.time() < 3.0) {
        ASSERT_TRUE(rk.step(3.0));
        const double mid = 0.5 * (rk.previous_time() + rk.time());
        double x[2];
        ASSERT_TRUE(rk.interpolate(mid, x));
        EXPECT_NEAR(x[0], std::cos(mid), 1e-7) << "t = " << mid;
        EXPECT_NEAR(x[1], -std::sin(mid), 1e-7) << "t = " << mid;
        ++checked;
    }
    EXPECT_GT(checked, 10);
}

TEST(RkMerson, KeepsToTheMaximumStep) {
    Oscillator f;
    RkMersonSettings s;
    s.accuracy = 1e-2;
    s.max_step = 0.05;
    RkMerson rk(f, oscillator_weights(), s);
    const double x0[2] = {1, 0};
    ASSERT_TRUE(rk.initialize(0, x0));
    while (rk.time() < 1.0) {
        ASSERT_TRUE(rk.step(1.0));
        EXPECT_LE(rk.time() - rk.previous_time(), 0.05 * (1 + 1e-12));
    }
    EXPECT_GE(rk.steps(), 20);
}

// Steps an RK-Merson (accuracy 1e-6, minimum step 1e-6) on `f`, which goes bad after
// t = 0.5, towards t = 1 until a step fails. The last accepted state must stay current: finite,
// on the exact solution, at or just before 0.5. Returns the failure message.
std::string expect_fails_keeping_the_last_accepted_state(Oscillator &f) {
    RkMersonSettings s;
    s.accuracy = 1e-6;
    s.min_step = 1e-6;
    RkMerson rk(f, oscillator_weights(), s);
    const double x0[2] = {1, 0};
    EXPECT_TRUE(rk.initialize(0, x0));
    bool ok = true;
    while (ok && rk.time() < 1.0) ok = rk.step(1.0);
    EXPECT_FALSE(ok) << "no step failed";
    EXPECT_LE(rk.time(), 0.5);
    EXPECT_GT(rk.time(), 0.4);
    EXPECT_TRUE(std::isfinite(rk.state()[0]) && std::isfinite(rk.state()[1]));
    EXPECT_NEAR(rk.state()[0], std::cos(rk.time()), 1e-5);
    return rk.failure();
}

TEST(RkMerson, FailsWithTheReasonWhenTheModelCannotBeEvaluated) {
    Oscillator f;
    f.refuse_after = 0.5;
    const std::string failure = expect_fails_keeping_the_last_accepted_state(f);
    EXPECT_NE(failure.find("refused at t > 0.5"), std::string::npos) << failure;
    EXPECT_NE(failure.find("minimum"), std::string::npos) << failure;
}

// A step whose end point cannot be evaluated is not taken: time, state and step count stay at
// the last accepted step.
TEST(RkMerson, KeepsTheLastAcceptedStepWhenTheStepsEndCannotBeEvaluated) {
    Oscillator f;
    RkMersonSettings s;
    s.accuracy = 1e-2;
    RkMerson rk(f, oscillator_weights(), s);
    const double x0[2] = {1, 0};
    ASSERT_TRUE(rk.initialize(0, x0));
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(rk.step(10.0));
    const double t = rk.time();
    const std::vector<double> x = rk.state();
    const int steps = rk.steps();
    // An accepted attempt takes 4 evaluations; the 5th is the end point's.
    f.refuse_call = f.calls + 5;
    ASSERT_FALSE(rk.step(10.0)) << "the end point was evaluated";
    EXPECT_EQ(rk.time(), t);
    EXPECT_EQ(rk.state(), x);
    EXPECT_EQ(rk.steps(), steps);
    EXPECT_NE(rk.failure().find("end of the step"), std::string::npos) << rk.failure();
    EXPECT_NE(rk.failure().find("refused call"), std::string::npos) << rk.failure();
}

// A step whose error estimate is not finite fails, down to the minimum step, rather than being
// accepted there: the last accepted (finite) state stays current.
TEST(RkMerson, FailsRatherThanAcceptANonFiniteError) {
    Oscillator f;
    f.nan_after = 0.5;
    const std::string failure = expect_fails_keeping_the_last_accepted_state(f);
    EXPECT_NE(failure.find("not finite"), std::string::npos) << failure;
}

}  // namespace
