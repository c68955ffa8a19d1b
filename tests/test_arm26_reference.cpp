// arm26 against OpenSim's own results: the Forward test's standard (OpenSim 2.x Thelen form),
// OpenSim 4.1's run with the modern Thelen form and equilibrium, moment arms against -dL/dq, and
// the power balance of the muscles.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <random>

#include "io/compare.h"
#include "io/model_reader.h"
#include "io/storage.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "power_balance.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Tolerances, per column group (radians for angles).
struct Tolerances {
    double angle_rms;
    double activation_max;
    double fiber_length_max;  // m
};

// Runs a setup from the (read-only) shared folder with results in a scratch folder.
ForwardResult run_setup(const std::string &setup, const std::string &load_options,
                        const std::string &name) {
    ForwardOptions o = forward_options_from_setup(test::reference_path(setup));
    o.results_directory = test::scratch_dir("arm26_reference");
    o.name = name;
    o.quiet = true;
    if (!load_options.empty()) o.load = parse_load_options(load_options);
    return run_forward(o);
}

void expect_matches(const Storage &ours, const std::string &reference_file, const Tolerances &tol,
                    const char *what) {
    Storage ref = read_storage(test::data_path(reference_file));
    StorageComparison c = compare_storages(ref, ours);
    ASSERT_GT(c.rows, 100) << what << ": nothing compared";
    ASSERT_EQ(c.columns.size(), 16u) << what << ": columns compared";
    std::printf("%s: %d reference rows, %zu columns\n", what, c.rows, c.columns.size());
    for (const auto &col : c.columns) {
        const bool angle = col.name == "r_shoulder_elev" || col.name == "r_elbow_flex";
        const bool activation = col.name.find(".activation") != std::string::npos;
        const bool fiber = col.name.find(".fiber_length") != std::string::npos;
        if (angle) {
            std::printf("  %-22s rms %.2e deg  max %.2e deg (tolerance rms %.1e deg)\n",
                        col.name.c_str(), col.rms / kDeg, col.max_abs / kDeg, tol.angle_rms / kDeg);
            EXPECT_LT(col.rms, tol.angle_rms) << what << " " << col.name;
        } else if (activation) {
            EXPECT_LT(col.max_abs, tol.activation_max) << what << " " << col.name;
        } else if (fiber) {
            EXPECT_LT(col.max_abs, tol.fiber_length_max) << what << " " << col.name;
        }
        if (activation || fiber)
            std::printf("  %-22s rms %.2e  max %.2e\n", col.name.c_str(), col.rms, col.max_abs);
    }
}

}  // namespace

TEST(Arm26Reference, OpenSim2xThelenMatchesForwardTestStandard) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/Forward/arm26_Setup_Forward.xml");
    // OpenSim's testForward renames Thelen2003Muscle to Thelen2003Muscle_Deprecated; the load
    // option does the same. Setup: tolerance 1e-5, initial states file, SO controls.
    ForwardResult r = run_setup("opensim-core/HEAD/Forward/arm26_Setup_Forward.xml",
                                "thelen=deprecated", "arm26_std");
    ASSERT_TRUE(r.ok) << r.message;
    // The standard was itself integrated at 1e-5: activations to 5e-4, fiber lengths to 5e-4 m.
    expect_matches(r.states, "opensim-core/HEAD/Forward/std_arm26_states.sto",
                   {0.005 * kDeg, 5e-4, 5e-4}, "arm26 2.x form vs std_arm26_states.sto");
}

TEST(Arm26Reference, OpenSim41ModernThelenWithEquilibriumAtTolerance1e8) {
    SINEW_REQUIRE_REFERENCE("opensim41/arm26_SO_tol1e-8.xml", "arm26.osim");
    ForwardResult r = run_setup("opensim41/arm26_SO_tol1e-8.xml", "", "arm26_41_tol1e-8");
    ASSERT_TRUE(r.ok) << r.message;
    expect_matches(r.states, "opensim41/arm26_SO_tol1e-8_states.sto", {0.01 * kDeg, 1e-4, 1e-6},
                   "arm26 4.x form vs OpenSim 4.1 (tol 1e-8)");
    // The final pose as the README states it: elbow 41.123 deg, shoulder 0.655 deg.
    const auto &end = r.states.rows.back();
    EXPECT_NEAR(end[2] / kDeg, 41.123, 0.002);
    EXPECT_NEAR(end[1] / kDeg, 0.655, 0.002);
}

namespace {

// Which wrap surfaces muscle m's current path touches: 0 none, 1 cylinders only, 2 an ellipsoid.
int wrap_kind(const Plant &plant, const SimTK::State &s, int m) {
    int kind = 0;
    const auto &entry = plant.muscles()[m];
    for (const auto &node : plant.muscle_path(s, m).nodes) {
        if (node.wrap < 0) continue;
        const auto &obj = plant.spec().wrap_objects[entry.path.spec().wraps[node.wrap].wrap_object];
        kind = std::max(kind, obj.type == WrapType::Ellipsoid ? 2 : 1);
    }
    return kind;
}

// Moment arms (generalized force of a unit tension, what the dynamics apply) against -dL/dq by
// central differences at 50 random poses; returns the largest |r + dL/dq| per wrap kind.
std::array<double, 3> moment_arm_errors(const std::string &load_options,
                                        std::array<int, 3> &count) {
    auto plant = Plant::build(read_model_file(test::source_path("models/arm26.osim")),
                              parse_load_options(load_options));
    const int nc = plant->num_coordinates();
    std::mt19937 rng(2012);
    std::array<double, 3> worst{0, 0, 0};
    count = {0, 0, 0};
    std::vector<double> arms(nc);
    auto length_at = [&](SimTK::State &s, int m) {
        plant->system().realize(s, SimTK::Stage::Velocity);
        double length = 0, speed = 0;
        plant->path_length_and_speed(s, m, length, speed);
        return length;
    };
    for (int pose = 0; pose < 50; ++pose) {
        SimTK::State s = plant->default_state();
        std::vector<double> q(nc);
        for (int c = 0; c < nc; ++c) {
            const auto &cs = plant->spec().coordinates[c];
            std::uniform_real_distribution<double> d(cs.range_min, cs.range_max);
            q[c] = d(rng);
            s.updQ()[plant->coordinate_q_index(c)] = q[c];
        }
        for (int m = 0; m < plant->num_muscles(); ++m) {
            plant->system().realize(s, SimTK::Stage::Velocity);
            plant->moment_arms(s, m, arms.data());
            const int kind = wrap_kind(*plant, s, m);
            for (int c = 0; c < nc; ++c) {
                const double h = 1e-6;
                SimTK::State sp = s, sm = s;
                sp.updQ()[plant->coordinate_q_index(c)] = q[c] + h;
                sm.updQ()[plant->coordinate_q_index(c)] = q[c] - h;
                const double dLdq = (length_at(sp, m) - length_at(sm, m)) / (2 * h);
                worst[kind] = std::max(worst[kind], std::fabs(arms[c] + dLdq));
                ++count[kind];
            }
        }
    }
    return worst;
}

}  // namespace

// The moment arm OpenSim reports (and applies) is the generalized force of a unit tension along
// the path's straight segments. It equals -dL/dq where the path is a true shortest path. With
// OpenSim's own wrap algorithms it is not quite: the cylinder's tangent points are refined only
// to within 0.1 degree and the ellipsoid's "hybrid" path lies in a plane chosen from the end
// points. Sinew reproduces OpenSim's dynamics by default, and offers exact cylinder geodesics
// (cylinder_wrap=geodesic) and ellipsoid geodesics (ellipsoid_wrap=geodesic); with both, every
// arm26 path is a shortest path and the identity must hold to 1e-7 m.
TEST(Arm26Paths, MomentArmsEqualMinusDLdqWithGeodesicWrapping) {
    const double tolerance = 1e-7;  // m
    std::array<int, 3> n_open{}, n_cyl{}, n_geo{};
    std::array<double, 3> open = moment_arm_errors("", n_open);
    std::array<double, 3> cyl = moment_arm_errors("cylinder_wrap=geodesic", n_cyl);
    std::array<double, 3> geo =
        moment_arm_errors("cylinder_wrap=geodesic;ellipsoid_wrap=geodesic", n_geo);
    std::printf("moment arms vs -dL/dq at 50 poses (6 muscles x 2 coordinates = 600):\n");
    auto row = [](const char *label, const std::array<int, 3> &n, const std::array<double, 3> &e) {
        std::printf(
            "  %-20s no wrap %3d max %.1e m | cylinder %3d max %.1e m | ellipsoid %3d max "
            "%.1e m\n",
            label, n[0], e[0], n[1], e[1], n[2], e[2]);
    };
    row("OpenSim wraps:", n_open, open);
    row("geodesic cylinders:", n_cyl, cyl);
    row("all geodesic:", n_geo, geo);
    EXPECT_EQ(n_open[0] + n_open[1] + n_open[2], 600);
    EXPECT_EQ(n_geo[0] + n_geo[1] + n_geo[2], 600);
    ASSERT_GT(n_open[0], 50);
    ASSERT_GT(n_geo[1], 50);
    ASSERT_GT(n_geo[2], 50);
    EXPECT_LT(open[0], tolerance);  // straight paths: exact
    EXPECT_LT(cyl[1], tolerance);   // exact cylinder geodesics: exact
    // Every muscle at every pose, each path a shortest path.
    EXPECT_LT(geo[0], tolerance);
    EXPECT_LT(geo[1], tolerance);
    EXPECT_LT(geo[2], tolerance);
    // OpenSim's approximate paths: above the tolerance; recorded so a change shows.
    EXPECT_LT(open[1], 1e-3);
    EXPECT_LT(open[2], 1e-2);
}

TEST(Arm26Power, KineticEnergyRateEqualsMusclePowerWithoutGravity) {
    SINEW_REQUIRE_REFERENCE("opensim41/arm26_SO_tol1e-8.xml", "arm26.osim");
    // Without gravity: see power_balance.h.
    auto plant = Plant::build(read_model_file(test::reference_path("arm26.osim")),
                              parse_load_options("gravity=0,0,0"));
    ForwardOptions o =
        forward_options_from_setup(test::reference_path("opensim41/arm26_SO_tol1e-8.xml"));
    o.results_directory = test::scratch_dir("arm26_reference");
    o.name = "arm26_no_gravity";
    o.quiet = true;
    o.load = parse_load_options("gravity=0,0,0");
    o.tolerance = 1e-10;
    o.final_time = 0.5;
    ForwardResult r = run_forward(o);
    ASSERT_TRUE(r.ok) << r.message;
    const test::PowerBalance b = test::power_balance(plant, r.states, 5, 0.1);
    std::printf("power balance: %d states, max |dKE/dt - P| = %.2e W, max |P| = %.2e W\n",
                b.compared, b.worst, b.scale);
    ASSERT_GT(b.compared, 20);
    ASSERT_GT(b.scale, 1e-3);
    EXPECT_LT(b.worst, 1e-6 * b.scale);
}

TEST(Arm26Model, ProjectModelFileReproducesOpenSimArm26) {
    SINEW_REQUIRE_REFERENCE("arm26.osim");
    // models/arm26.osim is our own file with the published parameters; it must give the same
    // motion as OpenSim's arm26.osim under the same controls.
    std::vector<Storage> runs;
    for (const auto &file :
         {test::source_path("models/arm26.osim"), test::reference_path("arm26.osim")}) {
        ForwardOptions o;
        o.model_file = file;
        o.controls_file =
            test::data_path("opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml");
        o.equilibrate = true;
        o.tolerance = 1e-10;
        o.report_interval = 0.01;
        o.results_directory = test::scratch_dir("arm26_reference");
        o.name = runs.empty() ? "arm26_ours" : "arm26_opensim";
        o.quiet = true;
        ForwardResult r = run_forward(o);
        ASSERT_TRUE(r.ok) << r.message;
        runs.push_back(r.states);
    }
    ASSERT_EQ(runs[0].rows.size(), runs[1].rows.size());
    ASSERT_EQ(runs[0].labels, runs[1].labels);
    double worst = 0;
    for (size_t i = 0; i < runs[0].rows.size(); ++i)
        for (size_t c = 1; c < runs[0].labels.size(); ++c)
            worst = std::max(worst, std::fabs(runs[0].rows[i][c] - runs[1].rows[i][c]));
    std::printf("models/arm26.osim vs OpenSim arm26.osim: %zu rows x %zu states, max diff %.2e\n",
                runs[0].rows.size(), runs[0].labels.size() - 1, worst);
    EXPECT_GT(runs[0].rows.size(), 100u);
    EXPECT_LT(worst, 1e-9);
}
