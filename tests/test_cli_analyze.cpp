// `sinew analyze` analyses the motion it is given: a forward run's states file carries the
// muscles' activations and fiber lengths, and the analysis must use them (as OpenSim's
// MuscleAnalysis does) rather than its --activation and an equilibrium of its own.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/model_reader.h"
#include "plant/instance.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/forward_tool.h"
#include "tools/muscle_analysis.h"

using namespace sinew;

namespace {

// arm26 flexing under the bundled controls for 0.3 s, states every 0.05 s.
Storage flexion_states(const std::string &dir) {
    ForwardOptions o;
    o.model_file = test::source_path("models/arm26.osim");
    o.controls_file = test::source_path("models/arm26_flexion_controls.xml");
    o.equilibrate = true;
    o.final_time = 0.3;
    o.report_interval = 0.05;
    o.results_directory = dir;
    o.name = "flexion";
    o.quiet = true;
    ForwardResult r = run_forward(o);
    EXPECT_TRUE(r.ok) << r.message;
    return read_storage(r.states_path);  // the rounded values the analysis reads
}

int muscle_index(const Plant &plant, const std::string &name) {
    for (int m = 0; m < plant.num_muscles(); ++m)
        if (plant.muscles()[m].model->name() == name) return m;
    return -1;
}

}  // namespace

TEST(Analyze, ActiveForceIsTheRunsForceFromTheStatesFile) {
    const std::string dir = test::scratch_dir("cli_analyze");
    const Storage states = flexion_states(dir);
    ASSERT_GT(states.num_rows(), 5);

    MuscleAnalysisOptions o;
    o.model_file = test::source_path("models/arm26.osim");
    o.motion_file = dir + "/flexion_states.sto";
    o.results_directory = dir;
    MuscleAnalysisReport report;
    MuscleAnalysisResult result = run_muscle_analysis(o, &report);
    // Files are named after the motion.
    EXPECT_TRUE(
        std::filesystem::exists(dir + "/flexion_states_MuscleAnalysis_ActiveFiberForce.sto"));
    EXPECT_EQ(report.files.size(), result.size());
    EXPECT_TRUE(report.warnings.empty());

    // The run's own force: the model evaluated at each row's full state.
    auto plant = Plant::build(read_model_file(o.model_file), LoadOptions());
    Instance inst(plant);
    const int m = muscle_index(*plant, "TRIlong");
    ASSERT_GE(m, 0);
    const Storage &active = result.at("ActiveFiberForce");
    const int column = active.column("TRIlong");
    ASSERT_GT(column, 0);
    ASSERT_EQ(active.num_rows(), states.num_rows());
    std::vector<double> u(plant->num_inputs(), 0.0);
    double worst = 0, largest = 0;
    for (int r = 0; r < states.num_rows(); ++r) {
        const std::vector<double> x(states.rows[r].begin() + 1, states.rows[r].end());
        ASSERT_NE(inst.load(states.time(r), x.data(), u.data(), SimTK::Stage::Dynamics),
                  Status::Error);
        const double run_force = plant->muscle_outputs(inst.state(), m).active_fiber_force;
        worst = std::max(worst, std::fabs(active.rows[r][column] - run_force));
        largest = std::max(largest, std::fabs(run_force));
    }
    std::printf("TRIlong active force: largest %.3f N, worst difference %.2e N over %d rows\n",
                largest, worst, states.num_rows());
    ASSERT_GT(largest, 1.0);           // the muscle is active: a comparison of zeros proves nothing
    EXPECT_LT(worst, 1e-6 * largest);  // same state, same model: rounding only

    // --activation only fills what the motion lacks: with activations present it changes nothing.
    o.activation = 1.0;
    o.name = "with_activation_one";
    MuscleAnalysisResult again = run_muscle_analysis(o);
    EXPECT_EQ(again.at("ActiveFiberForce").rows, active.rows);
}

TEST(Analyze, CoordinatesOnlyMotionUsesTheActivationOption) {
    const std::string dir = test::scratch_dir("cli_analyze_coordinates");
    Storage states = flexion_states(dir);
    // Keep time and the coordinates only: muscles then take --activation (1: far above the
    // run's), so the active force must differ from the full-state analysis.
    Storage coordinates;
    coordinates.name = "coordinates";
    coordinates.labels = {"time", "r_shoulder_elev", "r_elbow_flex"};
    for (const auto &row : states.rows) coordinates.rows.push_back({row[0], row[1], row[2]});
    write_storage(dir + "/coordinates.sto", coordinates);
    MuscleAnalysisOptions o;
    o.model_file = test::source_path("models/arm26.osim");
    o.results_directory = dir;
    o.motion_file = dir + "/coordinates.sto";
    const Storage at_one = run_muscle_analysis(o).at("ActiveFiberForce");
    o.motion_file = dir + "/flexion_states.sto";
    const Storage from_states = run_muscle_analysis(o).at("ActiveFiberForce");
    const int c = from_states.column("TRIlong");
    ASSERT_GT(c, 0);
    ASSERT_EQ(at_one.num_rows(), from_states.num_rows());
    const int last = from_states.num_rows() - 1;
    std::printf("TRIlong at t = %g: %.2f N at activation 1, %.2f N from the states\n",
                from_states.time(last), at_one.rows[last][c], from_states.rows[last][c]);
    EXPECT_GT(at_one.rows[last][c], 2 * from_states.rows[last][c]);
}
