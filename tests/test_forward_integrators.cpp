// The forward tool's integrators: the own RK-Merson on the evaluation pipeline and CVODE against
// a tight reference on OpenSim 4.1's arm26 setup (OpenSim's accuracy at its 1e-5 tolerance:
// elbow RMS at most 1e-3 deg), the own RK-Merson against Simbody's on a constrained model, and
// that every integrator name runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "io/compare.h"
#include "io/model_reader.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

constexpr double kDeg = M_PI / 180.0;
const char *const kSetup = "opensim41/arm26_SO_tol1e-5.xml";

ForwardOptions arm26_setup(const std::string &integrator, const std::string &name) {
    ForwardOptions o = forward_options_from_setup(test::reference_path(kSetup));
    o.results_directory = test::scratch_dir("forward_integrators");
    o.name = name;
    o.quiet = true;
    o.integrator = integrator;
    return o;
}

// A quiet run of a bundled model (no reference data needed).
ForwardOptions bundled_run(const char *model, const std::string &integrator,
                           const std::string &name, double final_time) {
    ForwardOptions o;
    o.model_file = test::source_path(std::string("models/") + model);
    o.results_directory = test::scratch_dir("forward_integrators");
    o.name = name;
    o.quiet = true;
    o.final_time = final_time;
    o.integrator = integrator;
    return o;
}

// 0.2 s of the bundled arm26 under its flexion controls.
ForwardOptions arm26_flexion(const std::string &integrator, const std::string &name) {
    ForwardOptions o = bundled_run("arm26.osim", integrator, name, 0.2);
    o.controls_file = test::source_path("models/arm26_flexion_controls.xml");
    return o;
}

// The 1e-10 reference of the setup, on Simbody's own integrator (independent of the pipeline's
// integrators under test), computed once.
const Storage &arm26_reference() {
    static const Storage reference = [] {
        ForwardOptions o = arm26_setup("simbody-rk-merson", "reference");
        o.tolerance = 1e-10;
        o.max_step = 1e-4;
        o.max_steps = 200000;
        ForwardResult r = run_forward(o);
        EXPECT_TRUE(r.ok) << r.message;
        return r.states;
    }();
    return reference;
}

// Both coordinates within `rms_tolerance` (radians) RMS of the reference.
void expect_coordinates_within(const ForwardResult &r, double rms_tolerance, const char *what) {
    ASSERT_TRUE(r.ok) << what << ": " << r.message;
    StorageComparison c = compare_storages(r.states, arm26_reference());
    ASSERT_GT(c.rows, 50) << what << ": nothing compared";
    int compared = 0;
    for (const char *coordinate : {"r_shoulder_elev", "r_elbow_flex"}) {
        const ColumnDifference *d = c.find(coordinate);
        ASSERT_NE(d, nullptr) << what << ": " << coordinate << " not compared";
        std::printf(
            "%-18s %-16s rms %.3e rad (%.2e deg; tolerance %.2e rad), %d steps, %ld "
            "evaluations\n",
            what, coordinate, d->rms, d->rms / kDeg, rms_tolerance, r.steps,
            r.derivative_evaluations);
        EXPECT_LT(d->rms, rms_tolerance) << what << " " << coordinate;
        ++compared;
    }
    EXPECT_EQ(compared, 2);
}

TEST(ForwardIntegrators, OwnRkMersonMeetsOpenSimAccuracyOnArm26) {
    SINEW_REQUIRE_REFERENCE(kSetup, "arm26.osim",
                            "opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml");
    ForwardResult r = run_forward(arm26_setup("rk-merson", "own_rk_merson"));
    expect_coordinates_within(r, 1e-3 * kDeg, "rk-merson");
    // Simbody's step control, reproduced: as many steps as Simbody's own RK-Merson takes.
    ForwardResult simbody = run_forward(arm26_setup("simbody-rk-merson", "simbody_rk_merson"));
    ASSERT_TRUE(simbody.ok) << simbody.message;
    EXPECT_NEAR(r.steps, simbody.steps, 0.05 * simbody.steps);
}

TEST(ForwardIntegrators, CvodeBdfMeetsOpenSimAccuracyOnArm26) {
    SINEW_REQUIRE_REFERENCE(kSetup, "arm26.osim",
                            "opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml");
    expect_coordinates_within(run_forward(arm26_setup("cvode-bdf", "cvode_bdf")), 1e-3 * kDeg,
                              "cvode-bdf");
}

// The pole's PointOnLineConstraint: the own integrator projects as Simbody's does, and both
// reach the same motion at a tight tolerance.
TEST(ForwardIntegrators, OwnRkMersonAgreesWithSimbodysOnAConstrainedModel) {
    auto run = [](const std::string &integrator) {
        ForwardOptions o = bundled_run("arm26_pole.osim", integrator, "pole_" + integrator, 0.3);
        o.tolerance = 1e-8;
        o.report_interval = 0.01;  // the same times in both: no interpolation in the comparison
        ForwardResult r = run_forward(o);
        EXPECT_TRUE(r.ok) << integrator << ": " << r.message;
        return r;
    };
    ForwardResult own = run("rk-merson"), simbody = run("simbody-rk-merson");
    StorageComparison c = compare_storages(own.states, simbody.states);
    ASSERT_GT(c.rows, 10) << "nothing compared";
    ASSERT_FALSE(c.columns.empty());
    const double tolerance = 1e-6;  // rad or m, RMS, per column
    for (const auto &col : c.columns)
        EXPECT_LT(col.rms, tolerance) << col.name << " rms " << col.rms;
    std::printf("arm26_pole at 1e-8: %zu columns, %d rows within %.0e RMS of Simbody's\n",
                c.columns.size(), c.rows, tolerance);
}

// CVODE has no projection of its own: the forward tool puts its states back on the pole's
// PointOnLineConstraint, so that at every row the wrist stays on its line within the
// constraint tolerance (1e-6 m at the default 1e-5) and its speed off the line within ten
// times it, in both reporting modes. Simbody's projection holds the RMS of the constraint's
// two equations to the tolerance.
TEST(ForwardIntegrators, CvodeKeepsAConstrainedModelOnItsConstraints) {
    const auto plant = Plant::build(read_model_file(test::source_path("models/arm26_pole.osim")),
                                    parse_load_options(""));
    ASSERT_GT(plant->num_constraints(), 0);
    SimTK::State state = plant->system().getDefaultState();
    const double position_tolerance = 1e-6, speed_tolerance = 1e-5;
    for (const std::string integrator : {"cvode-bdf", "cvode-adams"}) {
        for (double interval : {0.0, 0.01}) {
            ForwardOptions o =
                bundled_run("arm26_pole.osim", integrator, "pole_" + integrator, 1.0);
            o.report_interval = interval;
            ForwardResult r = run_forward(o);
            const std::string what = integrator + " interval " + std::to_string(interval);
            ASSERT_TRUE(r.ok) << what << ": " << r.message;
            ASSERT_GT(r.states.rows.size(), 50u) << what;
            double position_error = 0, speed_error = 0;
            for (const auto &row : r.states.rows) {
                ASSERT_EQ(static_cast<int>(row.size()), plant->num_states() + 1);
                state.setTime(row[0]);
                plant->x_to_state(row.data() + 1, state);
                plant->system().realize(state, SimTK::Stage::Velocity);
                ASSERT_GT(state.getQErr().size(), 0);
                position_error = std::max(position_error, state.getQErr().normRMS());
                speed_error = std::max(speed_error, state.getUErr().normRMS());
            }
            EXPECT_LT(position_error, 1.5 * position_tolerance) << what;
            EXPECT_LT(speed_error, 1.5 * speed_tolerance) << what;
            std::printf("%s: %d steps, %zu rows, largest constraint errors %.2e m, %.2e m/s\n",
                        what.c_str(), r.steps, r.states.rows.size(), position_error, speed_error);
        }
    }
}

// The restarts after a projection do not reset the run's step count: --max-steps still stops a
// constrained CVODE run at that many steps.
TEST(ForwardIntegrators, CvodeStepLimitCountsAcrossRestarts) {
    const int limit = 600;  // the run needs about 950; its restarts begin after 300
    for (double interval : {0.0, 0.01}) {
        ForwardOptions o = bundled_run("arm26_pole.osim", "cvode-bdf", "pole_limit", 1.0);
        o.report_interval = interval;
        o.max_steps = limit;
        ForwardResult r = run_forward(o);
        EXPECT_FALSE(r.ok) << interval;
        EXPECT_EQ(r.steps, limit) << interval;
        EXPECT_NE(r.message.find("maximum_number_of_integrator_steps"), std::string::npos)
            << r.message;
        ASSERT_FALSE(r.states.rows.empty());
        EXPECT_LT(r.states.rows.back()[0], 1.0);
    }
}

TEST(ForwardIntegrators, EveryIntegratorNameRunsWithReportInterval) {
    for (const std::string &integrator : forward_integrators()) {
        ForwardOptions o = arm26_flexion(integrator, "every_" + integrator);
        o.report_interval = 0.01;
        ForwardResult r = run_forward(o);
        ASSERT_TRUE(r.ok) << integrator << ": " << r.message;
        ASSERT_EQ(r.states.rows.size(), 21u) << integrator;
        EXPECT_NEAR(r.states.rows.back()[0], 0.2, 1e-12) << integrator;
        EXPECT_GT(r.derivative_evaluations, 0) << integrator;
    }
}

// --max-steps bounds the whole run of every integrator in both reporting modes: the
// run stops after that many steps with the step-limit failure and keeps what it reached.
TEST(ForwardIntegrators, EveryIntegratorStopsAtTheStepLimit) {
    const int limit = 5;
    const std::vector<std::string> integrators = {"rk-merson",   "cvode-bdf",         "cvode-adams",
                                                  "rk-feldberg", "simbody-rk-merson", "rk3"};
    int checked = 0;
    for (const std::string &integrator : integrators) {
        for (double interval : {0.0, 0.01}) {
            ForwardOptions o = arm26_flexion(integrator, "limit_" + integrator);
            o.report_interval = interval;
            o.max_steps = limit;
            ForwardResult r = run_forward(o);
            const std::string what = integrator + " interval " + std::to_string(interval);
            EXPECT_FALSE(r.ok) << what;
            EXPECT_NE(r.message.find("reached maximum_number_of_integrator_steps (5)"),
                      std::string::npos)
                << what << ": " << r.message;
            EXPECT_EQ(r.steps, limit) << what;
            EXPECT_FALSE(r.partial_path.empty()) << what;
            ASSERT_FALSE(r.states.rows.empty()) << what;
            EXPECT_LT(r.states.rows.back()[0], 0.2) << what;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 12);
}

// CVODE's auto absolute tolerances grow with the states at its internal steps, not at the
// written rows: the steps taken do not depend on --report-interval, and the end state agrees.
TEST(ForwardIntegrators, CvodeStepsDoNotDependOnTheReportInterval) {
    SINEW_REQUIRE_REFERENCE(kSetup, "arm26.osim",
                            "opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml");
    for (const std::string integrator : {"cvode-bdf", "cvode-adams"}) {
        std::vector<ForwardResult> runs;
        for (double interval : {0.0, 0.01, 0.1}) {
            ForwardOptions o = arm26_setup(integrator, "interval_" + integrator);
            o.report_interval = interval;
            runs.push_back(run_forward(o));
            ASSERT_TRUE(runs.back().ok) << integrator << " " << interval << runs.back().message;
        }
        const std::vector<double> &end = runs[0].states.rows.back();
        ASSERT_GT(end.size(), 2u);
        const double tolerance = 1e-12;  // per state, relative to 1 + |x|
        for (size_t k = 1; k < runs.size(); ++k) {
            EXPECT_EQ(runs[k].steps, runs[0].steps) << integrator << " run " << k;
            const std::vector<double> &other = runs[k].states.rows.back();
            ASSERT_EQ(other.size(), end.size());
            for (size_t i = 0; i < end.size(); ++i)
                EXPECT_NEAR(other[i], end[i], tolerance * (1 + std::fabs(end[i])))
                    << integrator << " run " << k << " column " << i;
        }
        std::printf("%s: %d steps at report intervals 0, 0.01 and 0.1\n", integrator.c_str(),
                    runs[0].steps);
    }
}

// A model without states: SUNDIALS makes no 0 x 0 matrix (CVODE BDF crashed on the null it
// returned). CVODE refuses it with the reason; rk-merson runs it.
TEST(ForwardIntegrators, CvodeRefusesAModelWithoutStates) {
    const std::string model = test::scratch_dir("forward_integrators") + "/no_states.osim";
    std::FILE *file = std::fopen(model.c_str(), "w");
    ASSERT_NE(file, nullptr) << model;
    std::fputs(
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument "
        "Version=\"40000\">\n  <Model name=\"no_states\" />\n</OpenSimDocument>\n",
        file);
    std::fclose(file);
    for (const std::string integrator : {"cvode-bdf", "cvode-adams", "rk-merson"}) {
        ForwardOptions o;
        o.model_file = model;
        o.results_directory = test::scratch_dir("forward_integrators");
        o.name = "no_states_" + integrator;
        o.quiet = true;
        o.final_time = 0.1;
        o.integrator = integrator;
        ForwardResult r = run_forward(o);
        if (integrator == "rk-merson") {
            EXPECT_TRUE(r.ok) << r.message;
            continue;
        }
        EXPECT_FALSE(r.ok) << integrator;
        EXPECT_NE(r.message.find("no continuous states"), std::string::npos)
            << integrator << ": " << r.message;
    }
}

}  // namespace
