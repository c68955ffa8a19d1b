// The header's promise: sinew_derivatives and sinew_outputs allocate nothing of their own after
// an instance's first call. Every heap allocation in this program is counted (operator new
// replaced here) around calls at changing states, for models with wraps, constraints, Millard
// muscles, moving and conditional path points. Simbody 3.7's realize itself allocates small
// temporaries (two vectors per forward-dynamics solve, more with constraints and
// function-based mobilizers), so each count is compared with a bare Simbody realize of the
// same skeleton (muscles left out) through the same state change: Sinew must add nothing.
// Unconstrained models with pin joints take Sinew's own articulated-body pass, which realizes
// Simbody only to Velocity (docs/design_notes.md item 15): their calls allocate nothing at all.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "allocation_counter.h"
#include "io/model_reader.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sinew/sinew.h"
#include "test_support.h"

namespace {

struct Case {
    const char *label;
    std::string file;
    const char *options;
    bool allocation_free = false;  // no allocation at all, Simbody's included
};

class HotPath : public ::testing::TestWithParam<Case> {};

// A model and one instance of it through the C ABI at the muscles' equilibrium, two input
// vectors, and buffers for the instance's results and a fresh instance's. Frees both.
struct AbiRun {
    sinew_model *m = nullptr;
    sinew_instance *s = nullptr;
    int nx = 0, nu = 0, ny = 0;
    std::vector<double> x, u1, u2, xdot, fresh_xdot, y, fresh_y;
    AbiRun() = default;
    AbiRun(const AbiRun &) = delete;
    AbiRun &operator=(const AbiRun &) = delete;
    ~AbiRun() {
        sinew_instance_free(s);
        sinew_model_free(m);
    }
};

void open_run(const std::string &file, const char *options, AbiRun &r) {
    char err[1024];
    ASSERT_EQ(sinew_model_load_ex(file.c_str(), options, &r.m, err, sizeof err), SINEW_OK) << err;
    r.nx = sinew_num_states(r.m);
    r.nu = sinew_num_inputs(r.m);
    r.ny = sinew_num_outputs(r.m);
    ASSERT_EQ(sinew_instance_new(r.m, &r.s), SINEW_OK);
    r.x.assign(r.nx, 0.0);
    r.u1.assign(r.nu, 0.2);
    r.u2.assign(r.nu, 0.3);
    r.xdot.assign(r.nx, 0.0);
    r.fresh_xdot.assign(r.nx, 0.0);
    r.y.assign(r.ny, 0.0);
    r.fresh_y.assign(r.ny, 0.0);
    ASSERT_LT(sinew_initial_states(r.s, 0.0, r.x.data()), SINEW_ERROR);
    ASSERT_LT(sinew_equilibrate(r.s, 0.0, r.x.data(), r.u1.data()), SINEW_ERROR);
    for (int k = 0; k < r.nu; ++k) r.u2[k] = 0.1 + 0.05 * k;
}

TEST_P(HotPath, DerivativesAndOutputsDoNotAllocate) {
    const Case &c = GetParam();
    SINEW_REQUIRE_REFERENCE(c.file);
    char err[1024];
    sinew_model *m = nullptr;
    ASSERT_EQ(sinew_model_load_ex(c.file.c_str(), c.options, &m, err, sizeof err), SINEW_OK) << err;
    sinew_instance *s = nullptr;
    ASSERT_EQ(sinew_instance_new(m, &s), SINEW_OK);
    const int nx = sinew_num_states(m), nu = sinew_num_inputs(m), ny = sinew_num_outputs(m);
    std::vector<double> x(nx), x0(nx), xdot(nx), u(nu, 0.2), y(ny > 0 ? ny : 1);
    ASSERT_LT(sinew_initial_states(s, 0.0, x0.data()), SINEW_ERROR) << sinew_last_error(s);
    ASSERT_LT(sinew_derivatives(s, 0.0, x0.data(), u.data(), xdot.data()), SINEW_ERROR)
        << sinew_last_error(s);
    ASSERT_LT(sinew_outputs(s, 0.0, x0.data(), u.data(), y.data()), SINEW_ERROR)
        << sinew_last_error(s);
    // The bare skeleton, its state moved the same way.
    auto skeleton = sinew::Plant::build(sinew::read_model_file(c.file),
                                        sinew::parse_load_options("muscles=off"));
    SimTK::State st = skeleton->default_state();
    skeleton->system().realize(st, SimTK::Stage::Acceleration);
    const int nq = st.getNQ(), nv = st.getNU();
    long worst_extra = 0, most_ours = 0, most_bare = 0;
    for (int i = 1; i <= 20; ++i) {
        // Move every coordinate and speed a little, and change the inputs.
        x = x0;
        for (int k = 0; k < nx; ++k) x[k] += 1e-4 * ((i * (k + 3)) % 7 - 3);
        for (int k = 0; k < nu; ++k) u[k] = 0.05 * ((i + k) % 10);
        sinew_status a = SINEW_OK, b = SINEW_OK;
        const long ours = allocation_counter::during([&] {
            a = sinew_derivatives(s, 1e-3 * i, x.data(), u.data(), xdot.data());
            b = sinew_outputs(s, 1e-3 * i, x.data(), u.data(), y.data());
        });
        ASSERT_LT(a, SINEW_ERROR) << sinew_last_error(s);
        ASSERT_LT(b, SINEW_ERROR) << sinew_last_error(s);
        for (int k = 0; k < nq; ++k) st.updQ()[k] += 1e-4;
        for (int k = 0; k < nv; ++k) st.updU()[k] += 1e-4;
        st.setTime(1e-3 * i);
        const long bare = allocation_counter::during(
            [&] { skeleton->system().realize(st, SimTK::Stage::Acceleration); });
        worst_extra = std::max(worst_extra, ours - bare);
        most_ours = std::max(most_ours, ours);
        most_bare = std::max(most_bare, bare);
    }
    std::printf(
        "%s: per derivative + outputs pair at most %ld allocations; bare Simbody realize %ld; "
        "Sinew's own at most %ld\n",
        c.label, most_ours, most_bare, worst_extra);
    EXPECT_GT(most_bare, 0) << "the counter counts (Simbody's realize always allocates)";
    EXPECT_LE(worst_extra, 0) << c.label;
    if (c.allocation_free) {
        EXPECT_EQ(most_ours, 0) << c.label;
    }
    sinew_instance_free(s);
    sinew_model_free(m);
}

std::vector<Case> cases() {
    const std::string ref = sinew::test::reference_path("models/");
    return {
        {"arm26 (cylinders, ellipsoids)", sinew::test::source_path("models/arm26.osim"),
         "outputs=states,muscle_forces,activations,fiber_lengths", true},
        {"arm26, geodesic wraps", sinew::test::source_path("models/arm26.osim"),
         "cylinder_wrap=geodesic;ellipsoid_wrap=geodesic", true},
        {"arm26 with the pole (constraint, external force)",
         sinew::test::source_path("models/arm26_pole.osim"), "external_force=pole@0,0.15,0@ground",
         true},
        {"leg6dof9musc (coupler, conditional and moving points)", ref + "leg6dof9musc.osim",
         nullptr, true},
        {"gait2392 (Millard)", ref + "gait2392_millard2012muscle.osim", nullptr, true},
        {"Tug_of_War_Millard", ref + "Tug_of_War_Millard.osim", nullptr, true},
        {"double_pendulum (coordinate actuators)", ref + "double_pendulum.osim", nullptr, true},
        {"subject01 with a PathActuator", ref + "subject01_metabolics_path_actuator.osim",
         "outputs=states,PlantarFlexAssist.tension"},
        {"subject01 with a PathSpring", ref + "subject01_metabolics_path_spring.osim", nullptr},
        {"bouncing_block (Hunt-Crossley contact, bushing, constraints)",
         ref + "bouncing_block.osim", nullptr},
    };
}

INSTANTIATE_TEST_SUITE_P(Models, HotPath, ::testing::ValuesIn(cases()));

// An instance sets in its state only what changed since its last evaluation (a host's outputs
// and then derivatives at one t and x realize the state once). Every call must still give, bit
// for bit, what a fresh instance gives for the same arguments: after outputs at the same (t, x)
// with other inputs, the same call again, one bit of one state changed, a projection, and
// after a failed call.
TEST(HotPath, UnchangedArgumentsGiveTheResultsOfAFreshInstance) {
    const std::string file = sinew::test::source_path("models/arm26_pole.osim");
    const char *options =
        "external_force=pole@0,0.15,0@ground;outputs=states,muscle_forces,fiber_lengths";
    AbiRun run;
    ASSERT_NO_FATAL_FAILURE(open_run(file, options, run));
    sinew_model *m = run.m;
    sinew_instance *s = run.s;
    const int nx = run.nx;
    auto &x = run.x, &u1 = run.u1, &u2 = run.u2, &xdot = run.xdot, &y = run.y;
    auto &fresh_xdot = run.fresh_xdot, &fresh_y = run.fresh_y;
    auto fresh = [&](double t, const std::vector<double> &xs, const std::vector<double> &us) {
        sinew_instance *f = nullptr;
        EXPECT_EQ(sinew_instance_new(m, &f), SINEW_OK);
        std::vector<double> x0(nx);
        EXPECT_LT(sinew_initial_states(f, 0.0, x0.data()), SINEW_ERROR);
        EXPECT_LT(sinew_derivatives(f, t, xs.data(), us.data(), fresh_xdot.data()), SINEW_ERROR)
            << sinew_last_error(f);
        EXPECT_LT(sinew_outputs(f, t, xs.data(), us.data(), fresh_y.data()), SINEW_ERROR);
        sinew_instance_free(f);
    };
    auto same = [](const std::vector<double> &a, const std::vector<double> &b) {
        return std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    int compared = 0;
    // Outputs, then derivatives at the same (t, x) with other inputs.
    ASSERT_LT(sinew_outputs(s, 0.01, x.data(), u1.data(), y.data()), SINEW_ERROR);
    ASSERT_LT(sinew_derivatives(s, 0.01, x.data(), u2.data(), xdot.data()), SINEW_ERROR);
    fresh(0.01, x, u2);
    EXPECT_TRUE(same(xdot, fresh_xdot)) << "derivatives after outputs with other inputs";
    ++compared;
    // The same call again, and outputs with those inputs.
    ASSERT_LT(sinew_derivatives(s, 0.01, x.data(), u2.data(), xdot.data()), SINEW_ERROR);
    ASSERT_LT(sinew_outputs(s, 0.01, x.data(), u2.data(), y.data()), SINEW_ERROR);
    EXPECT_TRUE(same(xdot, fresh_xdot)) << "the same derivative call again";
    EXPECT_TRUE(same(y, fresh_y)) << "outputs after derivatives at the same arguments";
    compared += 2;
    // One bit of each state in turn.
    for (int k = 0; k < nx; ++k) {
        std::vector<double> xk = x;
        xk[k] = std::nextafter(xk[k], 1e300);
        ASSERT_LT(sinew_derivatives(s, 0.01, xk.data(), u2.data(), xdot.data()), SINEW_ERROR);
        fresh(0.01, xk, u2);
        EXPECT_TRUE(same(xdot, fresh_xdot)) << "state " << k << " moved by one bit";
        ++compared;
    }
    // As a difference-quotient Jacobian calls it: the base state, then one column's state, in
    // turn (a speed or muscle-state column changes only the later stages' variables).
    for (int k = 0; k < nx; ++k) {
        std::vector<double> xk = x;
        xk[k] += 1e-7 * (1.0 + std::fabs(xk[k]));
        ASSERT_LT(sinew_derivatives(s, 0.01, x.data(), u2.data(), xdot.data()), SINEW_ERROR);
        ASSERT_LT(sinew_derivatives(s, 0.01, xk.data(), u2.data(), xdot.data()), SINEW_ERROR);
        fresh(0.01, xk, u2);
        EXPECT_TRUE(same(xdot, fresh_xdot)) << "Jacobian column " << k;
        ++compared;
    }
    // A projection of a perturbed state (it writes the projected state back), then the
    // perturbed state as it was before.
    std::vector<double> perturbed = x;
    perturbed[0] += 1e-3;
    std::vector<double> xp = perturbed;
    ASSERT_EQ(sinew_project(s, 0.01, xp.data(), 1e-10), SINEW_OK) << sinew_last_error(s);
    ASSERT_FALSE(same(xp, perturbed));
    ASSERT_LT(sinew_derivatives(s, 0.01, perturbed.data(), u2.data(), xdot.data()), SINEW_ERROR);
    fresh(0.01, perturbed, u2);
    EXPECT_TRUE(same(xdot, fresh_xdot)) << "after a projection";
    ++compared;
    fresh(0.01, x, u2);  // the last good arguments below
    // A failed call (a non-finite input), then the last good arguments.
    std::vector<double> bad = u2;
    bad[0] = std::nan("");
    EXPECT_EQ(sinew_derivatives(s, 0.01, x.data(), bad.data(), xdot.data()), SINEW_ERROR);
    ASSERT_LT(sinew_derivatives(s, 0.01, x.data(), u2.data(), xdot.data()), SINEW_ERROR);
    EXPECT_TRUE(same(xdot, fresh_xdot)) << "after a failed call";
    ++compared;
    EXPECT_EQ(compared, 2 * nx + 5);
}

// The same on a plant with direct dynamics (arm26: no constraint), where outputs that need the
// muscles take the derivatives' evaluation and the derivatives at the same arguments reuse it:
// each pair of calls as a host makes them (outputs, then derivatives; other inputs; a state moved
// by one bit; a failed call in between) gives a fresh instance's results bit for bit.
TEST(HotPath, ReusedDirectEvaluationsGiveTheResultsOfAFreshInstance) {
    const std::string file = sinew::test::source_path("models/arm26.osim");
    const char *options = "outputs=states,muscle_forces,fiber_lengths,r_elbow_flex.acceleration";
    AbiRun run;
    ASSERT_NO_FATAL_FAILURE(open_run(file, options, run));
    sinew_model *m = run.m;
    sinew_instance *s = run.s;
    const int nx = run.nx;
    auto &x = run.x, &u1 = run.u1, &u2 = run.u2, &xdot = run.xdot, &y = run.y;
    auto &fresh_xdot = run.fresh_xdot, &fresh_y = run.fresh_y;
    auto fresh = [&](const std::vector<double> &xs, const std::vector<double> &us) {
        sinew_instance *f = nullptr;
        EXPECT_EQ(sinew_instance_new(m, &f), SINEW_OK);
        std::vector<double> x0(nx);
        EXPECT_LT(sinew_initial_states(f, 0.0, x0.data()), SINEW_ERROR);
        EXPECT_LT(sinew_derivatives(f, 0.01, xs.data(), us.data(), fresh_xdot.data()), SINEW_ERROR);
        sinew_instance_free(f);
        EXPECT_EQ(sinew_instance_new(m, &f), SINEW_OK);
        EXPECT_LT(sinew_initial_states(f, 0.0, x0.data()), SINEW_ERROR);
        EXPECT_LT(sinew_outputs(f, 0.01, xs.data(), us.data(), fresh_y.data()), SINEW_ERROR);
        sinew_instance_free(f);
    };
    auto same = [](const std::vector<double> &a, const std::vector<double> &b) {
        return std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    auto pair = [&](const std::vector<double> &xs, const std::vector<double> &us,
                    const std::string &what) {
        ASSERT_LT(sinew_outputs(s, 0.01, xs.data(), us.data(), y.data()), SINEW_ERROR);
        ASSERT_LT(sinew_derivatives(s, 0.01, xs.data(), us.data(), xdot.data()), SINEW_ERROR);
        fresh(xs, us);
        EXPECT_TRUE(same(y, fresh_y)) << "outputs, " << what;
        EXPECT_TRUE(same(xdot, fresh_xdot)) << "derivatives, " << what;
    };
    int compared = 0;
    pair(x, u1, "first pair");
    pair(x, u2, "other inputs");
    pair(x, u2, "the same pair again");
    compared += 3;
    // Derivatives first, then outputs, at new arguments.
    std::vector<double> x2 = x;
    x2[1] += 0.01;
    ASSERT_LT(sinew_derivatives(s, 0.01, x2.data(), u1.data(), xdot.data()), SINEW_ERROR);
    ASSERT_LT(sinew_outputs(s, 0.01, x2.data(), u1.data(), y.data()), SINEW_ERROR);
    fresh(x2, u1);
    EXPECT_TRUE(same(y, fresh_y)) << "outputs after derivatives";
    EXPECT_TRUE(same(xdot, fresh_xdot)) << "derivatives before outputs";
    ++compared;
    for (int k = 0; k < nx; ++k) {
        std::vector<double> xk = x;
        xk[k] = std::nextafter(xk[k], 1e300);
        pair(xk, u2, "state " + std::to_string(k) + " moved by one bit");
        ++compared;
    }
    std::vector<double> bad = u2;
    bad[0] = std::nan("");
    EXPECT_EQ(sinew_outputs(s, 0.01, x.data(), bad.data(), y.data()), SINEW_ERROR);
    pair(x, u2, "after a failed call");
    ++compared;
    EXPECT_EQ(compared, nx + 5);
}

}  // namespace
