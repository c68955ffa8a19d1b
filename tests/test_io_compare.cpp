// Comparing storages: label mapping across OpenSim versions, interpolation, degrees.
#include <gtest/gtest.h>

#include <cmath>

#include "io/compare.h"
#include "model/error.h"
#include "test_support.h"

using sinew::Storage;
using sinew::test::data_path;
using sinew::test::reference_path;

namespace {
const std::string kFD = "opensim-models/CMC_tutorial/OutputReference/ForwardDynamics/";

Storage linear_storage(double t0, double t1, double dt, double offset, double shift = 0) {
    Storage s;
    s.name = "lin";
    s.labels = {"time", "q", "BIClong.activation"};
    int n = static_cast<int>(std::round((t1 - t0) / dt));
    for (int i = 0; i <= n; ++i) {
        double t = t0 + i * dt;
        s.rows.push_back({t, 3.0 * (t - shift) + offset, 0.5});
    }
    return s;
}
}  // namespace

TEST(IoCompare, CanonicalNames) {
    using sinew::canonical_state_name;
    EXPECT_EQ(canonical_state_name("/jointset/r_elbow/r_elbow_flex/value"), "r_elbow_flex");
    EXPECT_EQ(canonical_state_name("/jointset/r_elbow/r_elbow_flex/speed"), "r_elbow_flex_u");
    EXPECT_EQ(canonical_state_name("/forceset/BIClong/activation"), "BIClong.activation");
    EXPECT_EQ(canonical_state_name("/forceset/BIClong/fiber_length"), "BIClong.fiber_length");
    EXPECT_EQ(canonical_state_name("/forceset/BIClong/normalized_tendon_force"),
              "BIClong.normalized_tendon_force");
    EXPECT_EQ(canonical_state_name("r_elbow_flex_speed"), "r_elbow_flex_u");
    EXPECT_EQ(canonical_state_name("BIClong_activation"), "BIClong.activation");
    EXPECT_EQ(canonical_state_name("BIClong_fiber_length"), "BIClong.fiber_length");
    EXPECT_EQ(canonical_state_name(" r_elbow_flex_u "), "r_elbow_flex_u");
    EXPECT_EQ(canonical_state_name("BIClong.activation"), "BIClong.activation");
    EXPECT_EQ(canonical_state_name("time"), "time");
    EXPECT_EQ(canonical_state_name("/value"), "/value");
    EXPECT_EQ(canonical_state_name("/"), "/");
}

TEST(IoCompare, FileAgainstItself) {
    Storage s = sinew::read_storage(data_path("opensim-core/HEAD/Forward/std_arm26_states.sto"));
    sinew::StorageComparison c = sinew::compare_storages(s, s);
    EXPECT_EQ(c.rows, 389);
    ASSERT_EQ(c.columns.size(), 16u);
    for (const auto &d : c.columns) {
        EXPECT_EQ(d.rms, 0.0) << d.name;
        EXPECT_EQ(d.max_abs, 0.0) << d.name;
        EXPECT_EQ(d.rows, 389);
    }
    EXPECT_TRUE(c.only_in_a.empty());
    EXPECT_TRUE(c.only_in_b.empty());
    EXPECT_EQ(c.t_begin, 0.0);
    EXPECT_EQ(c.t_end, 1.0);
    EXPECT_NE(sinew::format_comparison(c).find("389 rows compared"), std::string::npos);
}

// An OpenSim 4.1 file (path labels, other column order) against a 2.x-labelled copy of itself.
TEST(IoCompare, MatchesPathLabelsToOldNames) {
    Storage v4 = sinew::read_storage(data_path("opensim41/arm26_SO_tol1e-8_states.sto"));
    Storage old = v4;
    for (std::string &l : old.labels) l = sinew::canonical_state_name(l);
    EXPECT_EQ(old.labels[2], "r_shoulder_elev_u");
    EXPECT_EQ(old.labels[16], "BRA.fiber_length");
    sinew::StorageComparison c = sinew::compare_storages(old, v4);
    EXPECT_EQ(c.rows, 827);
    ASSERT_EQ(c.columns.size(), 16u);
    for (const auto &d : c.columns) EXPECT_EQ(d.max_abs, 0.0) << d.name;
    const sinew::ColumnDifference *elbow = c.find("/jointset/r_elbow/r_elbow_flex/value");
    ASSERT_NE(elbow, nullptr);
    EXPECT_EQ(elbow->label_a, "r_elbow_flex");
    EXPECT_EQ(elbow->column_b, 3);

    // Against the 2.x standard (a different simulation): all 16 columns pair up.
    Storage std26 =
        sinew::read_storage(data_path("opensim-core/HEAD/Forward/std_arm26_states.sto"));
    sinew::StorageComparison x = sinew::compare_storages(std26, v4);
    EXPECT_EQ(x.columns.size(), 16u);
    EXPECT_EQ(x.rows, 389);
    EXPECT_GT(x.find("r_elbow_flex")->rms, 0.1);  // 2.x and 3.x Thelen models differ
}

TEST(IoCompare, ShiftedCopyGivesTheShift) {
    // A: q = 3t on a 0.01 grid; B: q = 3(t - 0.1) on a 0.013 grid. Linear interpolation of a
    // linear function is exact, so every difference is 0.3.
    Storage a = linear_storage(0.0, 1.0, 0.01, 0.0);
    Storage b = linear_storage(0.0, 1.3, 0.013, 0.0, 0.1);
    sinew::StorageComparison c = sinew::compare_storages(a, b);
    EXPECT_EQ(c.rows, 101);
    ASSERT_EQ(c.columns.size(), 2u);
    EXPECT_NEAR(c.columns[0].rms, 0.3, 1e-12);
    EXPECT_NEAR(c.columns[0].max_abs, 0.3, 1e-12);
    EXPECT_EQ(c.columns[1].rms, 0.0);

    // A constant offset on a sine: RMS = offset; and only the common span counts.
    Storage s, u;
    s.labels = u.labels = {"time", "x"};
    for (int i = 0; i <= 1000; ++i) {
        double t = i * 1e-3;
        s.rows.push_back({t, std::sin(t)});
        u.rows.push_back({t + 0.5, std::sin(t + 0.5) + 0.02});
    }
    sinew::StorageComparison d = sinew::compare_storages(s, u);
    EXPECT_EQ(d.rows, 501);  // t in [0.5, 1.0]
    EXPECT_NEAR(d.t_begin, 0.5, 1e-15);
    EXPECT_NEAR(d.columns[0].rms, 0.02, 1e-9);
    EXPECT_NEAR(d.columns[0].max_abs, 0.02, 1e-9);

    // A time window.
    sinew::CompareOptions window;
    window.t_begin = 0.2;
    window.t_end = 0.4;
    EXPECT_EQ(sinew::compare_storages(a, b, window).rows, 21);

    // Disjoint spans compare nothing.
    Storage late = linear_storage(5.0, 6.0, 0.1, 0.0);
    EXPECT_EQ(sinew::compare_storages(a, late).rows, 0);
}

// The README's figure: OpenSim 4.1 at tolerance 1e-3 against 1e-8 differs by RMS 1.5 deg
// (shoulder) and 4.2 deg (elbow) over the run.
TEST(IoCompare, ToleranceSpreadOfOpenSim41) {
    Storage fine = sinew::read_storage(data_path("opensim41/arm26_SO_tol1e-8_states.sto"));
    Storage coarse = sinew::read_storage(data_path("opensim41/arm26_SO_tol1e-3_states.sto"));
    sinew::StorageComparison c = sinew::compare_storages(fine, coarse);
    EXPECT_EQ(c.rows, 827);
    EXPECT_EQ(c.columns.size(), 16u);
    const double deg = 180 / 3.14159265358979323846;
    ASSERT_NE(c.find("r_shoulder_elev"), nullptr);
    ASSERT_NE(c.find("r_elbow_flex"), nullptr);
    EXPECT_NEAR(c.find("r_shoulder_elev")->rms * deg, 1.5, 0.05);
    EXPECT_NEAR(c.find("r_elbow_flex")->rms * deg, 4.2, 0.05);
}

TEST(IoCompare, DegreesAgainstRadians) {
    SINEW_REQUIRE_REFERENCE(kFD + "PhysiologicalResults/arm26_states.sto");
    Storage sto =
        sinew::read_storage(reference_path(kFD + "PhysiologicalResults/arm26_states.sto"));
    Storage mot =
        sinew::read_storage(reference_path(kFD + "PhysiologicalResults/arm26_states_degrees.mot"));
    sinew::StorageComparison c = sinew::compare_storages(sto, mot);
    EXPECT_EQ(c.rows, 348);
    ASSERT_EQ(c.columns.size(), 16u);
    int converted = 0;
    for (const auto &d : c.columns) {
        EXPECT_LT(d.max_abs, 6e-9) << d.name;  // both written with 8 decimals
        if (d.scale_b != 1.0) ++converted;
    }
    EXPECT_EQ(converted, 4);
    // Without the conversion the angles are far apart.
    sinew::CompareOptions raw;
    raw.angles_in_radians = false;
    EXPECT_GT(sinew::compare_storages(sto, mot, raw).find("r_elbow_flex")->max_abs, 1.0);
}

TEST(IoCompare, UnmatchedColumnsAndBadTimes) {
    Storage a = linear_storage(0.0, 1.0, 0.1, 0.0);
    Storage b = a;
    b.labels[2] = "BRA.activation";
    sinew::StorageComparison c = sinew::compare_storages(a, b);
    EXPECT_EQ(c.columns.size(), 1u);
    EXPECT_EQ(c.only_in_a, std::vector<std::string>{"BIClong.activation"});
    EXPECT_EQ(c.only_in_b, std::vector<std::string>{"BRA.activation"});
    EXPECT_EQ(c.find("BRA.activation"), nullptr);

    Storage back = a;
    std::swap(back.rows[2], back.rows[3]);
    EXPECT_THROW(sinew::compare_storages(back, a), sinew::Error);
    EXPECT_THROW(sinew::compare_storages(a, back), sinew::Error);
}
