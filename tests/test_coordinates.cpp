// Locked, prescribed and clamped coordinates against their definitions (OpenSim's): a locked
// coordinate never moves, a prescribed one follows its function of time, a clamped one refuses
// a default value outside its range. Models are written by the test or taken from models/.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "io/model_reader.h"
#include "io/osim_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

std::string read_text(const std::string &path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Replaces the first `from` in text (which must be there) by `to`.
std::string replace_once(std::string text, const std::string &from, const std::string &to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

// Two 1 kg links under gravity: `joint1` (a PinJoint or UniversalJoint named j1, coordinates
// given as XML) from ground to link1, and a PinJoint j2 (coordinate q2, starting at 0.4 rad)
// from link1 to link2.
std::string two_links(const std::string &joint1_type, const std::string &joint1_coordinates) {
    std::ostringstream m;
    m << R"(<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="two_links">
    <Ground name="ground" />
    <gravity>0 -9.80665 0</gravity>
    <BodySet name="bodyset"><objects>
      <Body name="link1"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
        <inertia>0.08 0.01 0.08 0 0 0</inertia></Body>
      <Body name="link2"><mass>1</mass><mass_center>0 -0.5 0</mass_center>
        <inertia>0.08 0.01 0.08 0 0 0</inertia></Body>
    </objects></BodySet>
    <JointSet name="jointset"><objects>
      <)"
      << joint1_type << R"( name="j1">
        <socket_parent_frame>/ground</socket_parent_frame>
        <socket_child_frame>/bodyset/link1</socket_child_frame>
        <coordinates>)"
      << joint1_coordinates << R"(</coordinates>
      </)"
      << joint1_type << R"(>
      <PinJoint name="j2">
        <socket_parent_frame>link1_end</socket_parent_frame>
        <socket_child_frame>/bodyset/link2</socket_child_frame>
        <coordinates><Coordinate name="q2"><default_value>0.4</default_value></Coordinate>
        </coordinates>
        <frames><PhysicalOffsetFrame name="link1_end">
          <socket_parent>/bodyset/link1</socket_parent>
          <translation>0 -1 0</translation><orientation>0 0 0</orientation>
        </PhysicalOffsetFrame></frames>
      </PinJoint>
    </objects></JointSet>
  </Model>
</OpenSimDocument>
)";
    return m.str();
}

ForwardResult run(const std::string &model, const std::string &dir, double tolerance,
                  const std::string &controls = "") {
    ForwardOptions o;
    o.model_file = model;
    o.controls_file = controls;
    o.final_time = 0.5;
    o.tolerance = tolerance;
    o.equilibrate = true;
    o.quiet = true;
    o.results_directory = dir;
    o.name = "run";
    ForwardResult r = run_forward(o);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_GT(r.states.num_rows(), 10);
    return r;
}

// Largest |column - f(t)| over the run.
template <typename F>
double largest_deviation(const Storage &s, const std::string &label, F &&f) {
    const int c = s.column(label);
    EXPECT_GE(c, 0) << label;
    if (c < 0) return INFINITY;
    double worst = 0;
    for (const auto &row : s.rows) worst = std::max(worst, std::fabs(row[c] - f(row[0])));
    return worst;
}

double range_of(const Storage &s, const std::string &label) {
    const int c = s.column(label);
    double lo = INFINITY, hi = -INFINITY;
    for (const auto &row : s.rows) {
        lo = std::min(lo, row[c]);
        hi = std::max(hi, row[c]);
    }
    return hi - lo;
}

}  // namespace

// arm26 with its shoulder locked at 0.3 rad while the flexion controls pull every muscle (the
// triceps' long head and the biceps cross the shoulder): the shoulder's value and speed are
// exactly 0.3 and 0 in every row, and the elbow moves.
TEST(Coordinates, LockedCoordinateNeverMoves) {
    const std::string dir = test::scratch_dir("coordinates_locked");
    std::string text = read_text(test::source_path("models/arm26.osim"));
    text =
        replace_once(text, "<Coordinate name=\"r_shoulder_elev\">\n            <default_value>0<",
                     "<Coordinate name=\"r_shoulder_elev\">\n            <default_value>0.3<");
    text = replace_once(text,
                        "<locked>false</locked>\n          </Coordinate>\n        </coordinates>",
                        "<locked>true</locked>\n          </Coordinate>\n        </coordinates>");
    const std::string model = test::write_scratch_file(dir, "arm26_locked.osim", text);
    ASSERT_TRUE(read_model_file(model).coordinates[0].locked);
    const ForwardResult r =
        run(model, dir, 1e-5, test::source_path("models/arm26_flexion_controls.xml"));
    EXPECT_EQ(largest_deviation(r.states, "r_shoulder_elev", [](double) { return 0.3; }), 0.0);
    EXPECT_EQ(largest_deviation(r.states, "r_shoulder_elev_u", [](double) { return 0.0; }), 0.0);
    EXPECT_GT(range_of(r.states, "r_elbow_flex"), 0.1);
    std::printf("locked shoulder over %d rows: exactly 0.3 rad, speed 0; elbow moved %.3f rad\n",
                r.states.num_rows(), range_of(r.states, "r_elbow_flex"));
}

// A locked coordinate beside a free one in the same joint (a UniversalJoint): held by
// OpenSim's PrescribedMotion constraint, so to the projection's accuracy.
TEST(Coordinates, LockedCoordinateBesideAFreeOne) {
    const std::string dir = test::scratch_dir("coordinates_locked_universal");
    const std::string model = test::write_scratch_file(
        dir, "universal.osim",
        two_links("UniversalJoint",
                  "<Coordinate name=\"a\"><default_value>0.5</default_value></Coordinate>"
                  "<Coordinate name=\"b\"><default_value>0.2</default_value>"
                  "<locked>true</locked></Coordinate>"));
    const ForwardResult r = run(model, dir, 1e-10);
    const double tolerance = 1e-9;
    EXPECT_LE(largest_deviation(r.states, "b", [](double) { return 0.2; }), tolerance);
    EXPECT_LE(largest_deviation(r.states, "b_u", [](double) { return 0.0; }), tolerance);
    EXPECT_GT(range_of(r.states, "a"), 0.1);
}

// q1 prescribed as a Sine of time: it and its speed follow the function in every row, q2
// swings, and the derivatives give q1 the function's second derivative.
TEST(Coordinates, PrescribedCoordinateFollowsItsFunction) {
    const std::string dir = test::scratch_dir("coordinates_prescribed");
    const double amplitude = 0.5, omega = 2 * M_PI, phase = 0.3, offset = 0.1;
    std::ostringstream coordinate;
    coordinate.precision(17);
    coordinate << "<Coordinate name=\"q1\"><prescribed>true</prescribed><prescribed_function>"
               << "<Sine><amplitude>" << amplitude << "</amplitude><omega>" << omega
               << "</omega><phase>" << phase << "</phase><offset>" << offset
               << "</offset></Sine></prescribed_function></Coordinate>";
    const std::string model =
        test::write_scratch_file(dir, "prescribed.osim", two_links("PinJoint", coordinate.str()));
    auto f = [&](double t) { return amplitude * std::sin(omega * t + phase) + offset; };
    auto fdot = [&](double t) { return amplitude * omega * std::cos(omega * t + phase); };
    const ForwardResult r = run(model, dir, 1e-8);
    const double tolerance = 1e-9;
    const double value_error = largest_deviation(r.states, "q1", f);
    const double speed_error = largest_deviation(r.states, "q1_u", fdot);
    EXPECT_LE(value_error, tolerance);
    EXPECT_LE(speed_error, tolerance);
    EXPECT_GT(range_of(r.states, "q2"), 0.1);
    std::printf("prescribed q1 over %d rows: largest error %.2g rad, speed %.2g rad/s\n",
                r.states.num_rows(), value_error, speed_error);

    // The derivatives at the run's states: q1's acceleration is -amplitude omega^2 sin(...).
    auto plant = Plant::build(read_model_file(model), parse_load_options(""));
    Instance instance(plant);
    std::vector<double> x(plant->num_states()), xdot(plant->num_states());
    int compared = 0;
    for (const auto &row : r.states.rows) {
        std::copy(row.begin() + 1, row.end(), x.begin());
        ASSERT_EQ(instance.derivatives(row[0], x.data(), nullptr, xdot.data()), Status::Ok);
        const double expected = -amplitude * omega * omega * std::sin(omega * row[0] + phase);
        EXPECT_NEAR(xdot[2], expected, 1e-12 * omega * omega) << row[0];
        ++compared;
    }
    EXPECT_GT(compared, 10);
    // Initial states start on the function at any t0.
    instance.initial_states(0.25, x.data());
    EXPECT_DOUBLE_EQ(x[0], f(0.25));
    EXPECT_DOUBLE_EQ(x[2], fdot(0.25));
}

// A prescribed coordinate beside a free one (UniversalJoint): the constraint holds it to the
// projection's accuracy.
TEST(Coordinates, PrescribedCoordinateBesideAFreeOne) {
    const std::string dir = test::scratch_dir("coordinates_prescribed_universal");
    const std::string model = test::write_scratch_file(
        dir, "universal.osim",
        two_links("UniversalJoint",
                  "<Coordinate name=\"a\"><default_value>0.5</default_value></Coordinate>"
                  "<Coordinate name=\"b\"><prescribed>true</prescribed><prescribed_function>"
                  "<LinearFunction><coefficients>0.8 0.1</coefficients></LinearFunction>"
                  "</prescribed_function></Coordinate>"));
    const ForwardResult r = run(model, dir, 1e-10);
    const double tolerance = 1e-9;
    EXPECT_LE(largest_deviation(r.states, "b", [](double t) { return 0.8 * t + 0.1; }), tolerance);
    EXPECT_LE(largest_deviation(r.states, "b_u", [](double) { return 0.8; }), tolerance);
}

// OpenSim's clamped: a default value outside the range (beyond sqrt(eps)) is refused with the
// coordinate, the value and the range named; inside, or within sqrt(eps), it loads; without
// clamped the range does not bind the default.
TEST(Coordinates, ClampedRefusesADefaultOutsideItsRange) {
    auto model = [](const char *default_value, bool clamped) {
        std::string c = std::string("<Coordinate name=\"q1\"><default_value>") + default_value +
                        "</default_value><range>-0.5 0.5</range><clamped>" +
                        (clamped ? "true" : "false") + "</clamped></Coordinate>";
        return two_links("PinJoint", c);
    };
    try {
        read_osim_string(model("0.6", true), "clamped.osim");
        ADD_FAILURE() << "a clamped default outside the range was accepted";
    } catch (const Error &e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("clamped.osim:"), std::string::npos) << what;
        EXPECT_NE(what.find("Coordinate 'q1'"), std::string::npos) << what;
        EXPECT_NE(what.find("0.6"), std::string::npos) << what;
        EXPECT_NE(what.find("[-0.5, 0.5]"), std::string::npos) << what;
    }
    EXPECT_NO_THROW(read_osim_string(model("0.5", true), "clamped.osim"));
    EXPECT_NO_THROW(read_osim_string(model("0.500000001", true), "clamped.osim"));
    EXPECT_NO_THROW(read_osim_string(model("0.6", false), "clamped.osim"));
    EXPECT_TRUE(read_osim_string(model("0.2", true), "clamped.osim").coordinates[0].clamped);
}

// The lock takes precedence over prescribed; prescribed without a function prescribes nothing
// (with a warning), as in OpenSim.
TEST(Coordinates, LockWinsOverPrescribedAndAFunctionIsNeeded) {
    const std::string locked =
        two_links("PinJoint",
                  "<Coordinate name=\"q1\"><default_value>0.1</default_value><locked>true</locked>"
                  "<prescribed>true</prescribed><prescribed_function><Constant><value>0.7</value>"
                  "</Constant></prescribed_function></Coordinate>");
    const ModelSpec spec = read_osim_string(locked, "locked.osim");
    EXPECT_TRUE(spec.coordinates[0].locked);
    EXPECT_FALSE(spec.coordinates[0].prescribed);
    auto plant = Plant::build(spec, parse_load_options(""));
    EXPECT_EQ(plant->coordinate_motion(0)->value(3.0), 0.1);

    const ModelSpec bare = read_osim_string(
        two_links("PinJoint", "<Coordinate name=\"q1\"><prescribed>true</prescribed></Coordinate>"),
        "bare.osim");
    EXPECT_FALSE(bare.coordinates[0].prescribed);
    ASSERT_FALSE(bare.warnings.empty());
    EXPECT_NE(bare.warnings.back().find("no prescribed_function"), std::string::npos);
}
