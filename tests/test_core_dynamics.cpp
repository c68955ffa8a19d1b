// The skeleton's dynamics against exact answers: the large-amplitude pendulum period, energy
// conservation of a passive double pendulum with every integrator, and arm26's two file layouts
// giving the same motion.
#include <gtest/gtest.h>

#include <cmath>

#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double elliptic_k(double k) {
    double a = 1.0, b = std::sqrt(1.0 - k * k);
    for (int i = 0; i < 60 && std::fabs(a - b) > 1e-17 * a; ++i) {
        double an = 0.5 * (a + b);
        b = std::sqrt(a * b);
        a = an;
    }
    return M_PI / (2.0 * a);
}

ForwardOptions quiet_options(const std::string &model, const std::string &name) {
    ForwardOptions o;
    o.model_file = model;
    o.name = name;
    o.results_directory = test::scratch_dir("core_dynamics");
    o.quiet = true;
    return o;
}

}  // namespace

TEST(Pendulum, LargeAmplitudePeriodMatchesEllipticIntegral) {
    const std::string model = test::source_path("models/pendulum.osim");
    ModelSpec spec = read_model_file(model);
    ASSERT_EQ(spec.bodies.size(), 2u);
    const BodySpec &bob = spec.bodies[1];
    const double g = std::fabs(spec.gravity[1]);
    const double d = std::fabs(bob.mass_center[1]);  // pivot at the body origin
    const double I_pivot = bob.inertia[2] + bob.mass * d * d;
    const double theta0 = spec.coordinates[0].default_value;
    const double period =
        4.0 * std::sqrt(I_pivot / (bob.mass * g * d)) * elliptic_k(std::sin(theta0 / 2.0));
    // Integrate a quarter period: the pendulum is then at the bottom, moving fastest, so the
    // angle there measures the timing error directly: delta_t = theta / omega.
    ForwardOptions o = quiet_options(model, "pendulum_quarter");
    o.final_time = period / 4.0;
    o.tolerance = 1e-10;
    o.max_step = 1e-2;
    ForwardResult r = run_forward(o);
    ASSERT_TRUE(r.ok) << r.message;
    const auto &last = r.states.rows.back();
    ASSERT_DOUBLE_EQ(last[0], o.final_time);
    const double theta = last[1], omega = last[2];
    const double timing_error = std::fabs(theta / omega);
    const double relative = 4.0 * timing_error / period;
    std::printf("pendulum: theta0 %.3f rad, exact period %.9f s, relative period error %.2e\n",
                theta0, period, relative);
    EXPECT_LT(relative, 1e-6);
    EXPECT_GT(r.steps, 10);
}

TEST(DoublePendulum, ConservesEnergyWithEveryIntegrator) {
    const std::string model = test::source_path("models/double_pendulum.osim");
    auto plant = Plant::build(read_model_file(model), LoadOptions{});
    Instance inst(plant);
    auto energy = [&](const std::vector<double> &row) {
        SimTK::State &s = inst.upd_state();
        s.setTime(row[0]);
        plant->x_to_state(row.data() + 1, s);
        plant->system().realize(s, SimTK::Stage::Dynamics);
        return plant->system().calcEnergy(s);
    };
    for (const char *method : {"rk-merson", "rk-feldberg", "cvode-bdf", "cvode-adams"}) {
        ForwardOptions o = quiet_options(model, std::string("double_") + method);
        o.final_time = 5.0;
        o.tolerance = 1e-10;
        o.integrator = method;
        o.max_steps = 2000000;
        ForwardResult r = run_forward(o);
        ASSERT_TRUE(r.ok) << method << ": " << r.message;
        ASSERT_GT(r.states.rows.size(), 10u);
        const double e0 = energy(r.states.rows.front());
        double worst = 0;
        for (const auto &row : r.states.rows) worst = std::max(worst, std::fabs(energy(row) - e0));
        const double scale = std::fabs(e0) > 1.0 ? std::fabs(e0) : 1.0;
        std::printf("double pendulum %-11s: %5d steps, %6ld evaluations, max |dE|/|E| = %.2e\n",
                    method, r.steps, r.derivative_evaluations, worst / scale);
        EXPECT_LT(worst / scale, 1e-7) << method;
    }
}

TEST(ForwardTool, RefusesCPodesWithAReasonInsteadOfAborting) {
    ForwardOptions o = quiet_options(test::source_path("models/pendulum.osim"), "cpodes");
    o.integrator = "cpodes";
    try {
        run_forward(o);
        FAIL() << "cpodes accepted";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("cvode-bdf"), std::string::npos) << e.what();
    }
}

TEST(Arm26, BothFileLayoutsSwingTheSameWithoutMuscles) {
    SINEW_REQUIRE_REFERENCE("arm26.osim", "opensim-core/HEAD/Forward/arm26.osim");
    const std::string v4 = test::reference_path("arm26.osim");
    const std::string v2 = test::reference_path("opensim-core/HEAD/Forward/arm26.osim");
    // Start away from the hanging rest pose so that gravity swings both joints.
    Storage initial;
    initial.name = "arm26_initial";
    initial.labels = {"time", "r_shoulder_elev", "r_elbow_flex", "r_shoulder_elev_u",
                      "r_elbow_flex_u"};
    initial.rows = {{0.0, 0.6, 0.9, 0.0, 0.0}};
    const std::string states = test::scratch_dir("core_dynamics") + "/arm26_initial.sto";
    write_storage(states, initial);
    std::vector<Storage> runs;
    for (const auto &file : {v4, v2}) {
        ForwardOptions o =
            quiet_options(file, file == v4 ? "arm26_v4_skeleton" : "arm26_v2_skeleton");
        o.load = parse_load_options("muscles=off;gravity=0,-9.80665,0");
        o.final_time = 1.0;
        o.tolerance = 1e-12;
        o.report_interval = 0.01;
        o.states_file = states;
        ForwardResult r = run_forward(o);
        ASSERT_TRUE(r.ok) << r.message;
        runs.push_back(r.states);
    }
    // Same initial state (defaults: all zero) and the same report times.
    ASSERT_EQ(runs[0].labels, runs[1].labels);
    ASSERT_EQ(runs[0].rows.size(), runs[1].rows.size());
    double worst = 0;
    int compared = 0;
    for (size_t i = 0; i < runs[0].rows.size(); ++i) {
        ASSERT_DOUBLE_EQ(runs[0].rows[i][0], runs[1].rows[i][0]);
        for (int c = 1; c <= 2; ++c) {
            worst = std::max(worst, std::fabs(runs[0].rows[i][c] - runs[1].rows[i][c]));
            ++compared;
        }
    }
    const auto &end = runs[0].rows.back();
    std::printf(
        "arm26 skeleton: %d values compared, max |dq| = %.2e rad; at 1 s shoulder %.4f, "
        "elbow %.4f rad\n",
        compared, worst, end[1], end[2]);
    EXPECT_GT(compared, 100);
    EXPECT_LT(worst, 1e-9);
    // It really swung: gravity moved the arm.
    EXPECT_GT(std::fabs(end[1] - 0.6) + std::fabs(end[2] - 0.9), 0.3);
}
