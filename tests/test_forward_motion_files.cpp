// Files for OpenSim's GUI from the forward tool: the coordinates as a .mot in degrees
// (OpenSim's Storage header: name, version=1, nRows, nColumns, inDegrees=yes, endheader), and
// states labelled with OpenSim 4's full state paths. Both read back by our own reader.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "io/model_reader.h"
#include "io/storage.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/forward_tool.h"

namespace {

sinew::ForwardOptions short_flexion(const std::string &name) {
    sinew::ForwardOptions o;
    o.model_file = sinew::test::source_path("models/arm26.osim");
    o.controls_file = sinew::test::source_path("models/arm26_flexion_controls.xml");
    o.equilibrate = true;
    o.final_time = 0.3;
    o.report_interval = 0.05;
    o.results_directory = sinew::test::scratch_dir("forward_motion_files");
    o.name = name;
    o.quiet = true;
    return o;
}

std::vector<std::string> lines_of(const std::string &path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

TEST(ForwardMotionFiles, MotHasOpenSimsHeaderAndDegrees) {
    sinew::ForwardOptions o = short_flexion("flexion");
    o.write_mot = true;
    sinew::ForwardResult r = sinew::run_forward(o);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_FALSE(r.mot_path.empty());
    const std::vector<std::string> lines = lines_of(r.mot_path);
    ASSERT_GE(lines.size(), 8u);
    const int rows = static_cast<int>(r.states.rows.size());
    EXPECT_EQ(lines[0], "flexion");
    EXPECT_EQ(lines[1], "version=1");
    EXPECT_EQ(lines[2], "nRows=" + std::to_string(rows));
    EXPECT_EQ(lines[3], "nColumns=3");  // time and the two coordinates
    EXPECT_EQ(lines[4], "inDegrees=yes");
    EXPECT_EQ(lines[5], "endheader");
    EXPECT_EQ(lines[6], "time\tr_shoulder_elev\tr_elbow_flex");
    EXPECT_EQ(static_cast<int>(lines.size()), 7 + rows);

    sinew::Storage mot = sinew::read_storage(r.mot_path);
    EXPECT_TRUE(mot.in_degrees);
    ASSERT_EQ(mot.num_rows(), rows);
    // The values are the states' coordinates times 180/pi, to the file's 8 decimals.
    const double tolerance = 1e-7;  // deg; half a unit of the 8th decimal, and some
    int compared = 0;
    for (int i = 0; i < rows; ++i) {
        EXPECT_NEAR(mot.time(i), r.states.rows[i][0], 1e-8);
        for (int c = 0; c < 2; ++c) {
            EXPECT_NEAR(mot.rows[i][1 + c], r.states.rows[i][1 + c] * 180 / M_PI, tolerance);
            ++compared;
        }
    }
    // The elbow flexes during this run: the file holds a motion, not a pose.
    EXPECT_GT(std::fabs(mot.rows.back()[2] - mot.rows.front()[2]), 1.0);
    EXPECT_EQ(compared, 2 * rows);
    // Converted back to radians by our reader, the columns are the states again.
    EXPECT_EQ(sinew::convert_to_radians(mot), 2);
    for (int i = 0; i < rows; ++i)
        EXPECT_NEAR(mot.rows[i][2], r.states.rows[i][2], tolerance * M_PI / 180);
}

TEST(ForwardMotionFiles, StatePathNamesReadBackAsTheSameStates) {
    sinew::ForwardOptions names = short_flexion("by_name");
    sinew::ForwardOptions paths = short_flexion("by_path");
    paths.state_path_names = true;
    sinew::ForwardResult a = sinew::run_forward(names), b = sinew::run_forward(paths);
    ASSERT_TRUE(a.ok && b.ok);
    sinew::Storage sb = sinew::read_storage(b.states_path);
    EXPECT_EQ(sb.labels[1], "/jointset/r_shoulder/r_shoulder_elev/value");
    EXPECT_EQ(sb.labels[3], "/jointset/r_shoulder/r_shoulder_elev/speed");
    EXPECT_EQ(sb.column("/forceset/BIClong/activation") > 0, true);
    EXPECT_EQ(sb.column("/forceset/BIClong/fiber_length") > 0, true);
    auto plant = sinew::Plant::build(sinew::read_model_file(names.model_file), {});
    ASSERT_EQ(sb.num_columns(), plant->num_states() + 1);
    // Each path names the state the short name does, and the values are the same.
    sinew::Storage sa = sinew::read_storage(a.states_path);
    ASSERT_EQ(sa.num_rows(), sb.num_rows());
    for (int k = 1; k < sb.num_columns(); ++k) {
        EXPECT_EQ(plant->state_index(sb.labels[k]), k - 1) << sb.labels[k];
        EXPECT_EQ(plant->state_index(sa.labels[k]), k - 1) << sa.labels[k];
        for (int i = 0; i < sa.num_rows(); ++i) EXPECT_EQ(sa.rows[i][k], sb.rows[i][k]);
    }
}

}  // namespace
