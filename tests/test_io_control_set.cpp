// ControlSet XML: the arm26 static-optimisation controls, steps, extrapolation, errors.
#include <gtest/gtest.h>

#include <cmath>

#include "io/control_set.h"
#include "model/error.h"
#include "test_support.h"

using sinew::ControlSet;
using sinew::test::data_path;
using sinew::test::reference_path;
using sinew::test::scratch_dir;
using sinew::test::write_scratch_file;

namespace {

template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const sinew::Error &e) {
        return e.what();
    }
    return "";
}

std::string control_file(const std::string &objects, const std::string &defaults = "") {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
           "<OpenSimDocument Version=\"30000\">\n"
           "<ControlSet name=\"test\">\n" +
           defaults + "<objects>\n" + objects + "</objects>\n</ControlSet>\n</OpenSimDocument>\n";
}

std::string linear(const std::string &name, const std::string &props,
                   const std::vector<std::pair<std::string, std::string>> &nodes) {
    std::string s = "<ControlLinear name=\"" + name + "\">\n" + props + "<x_nodes>\n";
    for (const auto &n : nodes) {
        s += "<ControlLinearNode><t>" + n.first + "</t><value>" + n.second +
             "</value></ControlLinearNode>\n";
    }
    return s + "</x_nodes>\n</ControlLinear>\n";
}

}  // namespace

TEST(IoControlSet, ReadsArm26StaticOptimizationControls) {
    ControlSet cs = sinew::read_control_set(
        data_path("opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml"));
    EXPECT_EQ(cs.name, "Control Set");
    ASSERT_EQ(cs.size(), 6);
    const char *muscles[] = {"TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"};
    for (int i = 0; i < 6; ++i) {
        const sinew::ControlCurve &c = cs.controls[i];
        EXPECT_EQ(c.name, std::string(muscles[i]) + ".excitation");
        EXPECT_EQ(c.actuator, muscles[i]);
        EXPECT_EQ(c.nodes.size(), 121u);
        EXPECT_TRUE(c.extrapolate);
        EXPECT_FALSE(c.use_steps);
        EXPECT_TRUE(c.is_model_control);
        EXPECT_EQ(c.default_min, 0.0);
        EXPECT_EQ(c.default_max, 1.0);
        EXPECT_EQ(cs.find(muscles[i]), i);
        EXPECT_EQ(cs.find(c.name), i);
    }
    EXPECT_EQ(cs.find("BIC"), -1);
    EXPECT_EQ(cs.find("nothing"), -1);
    EXPECT_EQ(cs.find(""), -1);

    const sinew::ControlCurve &tri = cs.controls[0];
    EXPECT_EQ(tri.nodes.front().t, -0.00000002000000343116);
    EXPECT_EQ(tri.nodes.front().value, 0.01007432202249311700);
    EXPECT_EQ(tri.nodes[1].t, 0.00833331299999651160);
    EXPECT_NEAR(tri.nodes.back().t, 1.0, 1e-7);
    for (int i = 0; i < 6; ++i) {
        const auto &nodes = cs.controls[i].nodes;
        for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
            // At a node: the node's value, exactly.
            ASSERT_EQ(cs.value(i, nodes[k].t), nodes[k].value);
            // At the midpoint of two nodes: their mean.
            double mid = 0.5 * (nodes[k].t + nodes[k + 1].t);
            ASSERT_NEAR(cs.value(i, mid), 0.5 * (nodes[k].value + nodes[k + 1].value), 1e-15);
        }
        EXPECT_EQ(cs.value(i, nodes.back().t), nodes.back().value);
    }
    // extrapolate=true: beyond the ends the end segments continue.
    const auto &n = tri.nodes;
    double slope_end = (n[120].value - n[119].value) / (n[120].t - n[119].t);
    EXPECT_NEAR(cs.value(0, n[120].t + 0.5), n[120].value + 0.5 * slope_end, 1e-14);
    double slope_start = (n[1].value - n[0].value) / (n[1].t - n[0].t);
    EXPECT_NEAR(cs.value(0, n[0].t - 0.01), n[0].value - 0.01 * slope_start, 1e-15);
    EXPECT_TRUE(std::isnan(cs.value(6, 0.5)));
    EXPECT_TRUE(std::isnan(cs.value(-1, 0.5)));
}

// Tools_Test/arm26_controls.xml: CMC output with use_steps=true for the muscles.
TEST(IoControlSet, UseStepsFollowsOpenSim) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/Tools_Test/arm26_controls.xml");
    ControlSet cs =
        sinew::read_control_set(reference_path("opensim-core/HEAD/Tools_Test/arm26_controls.xml"));
    ASSERT_EQ(cs.size(), 8);
    int stepped = 0;
    for (int i = 0; i < cs.size(); ++i) {
        const sinew::ControlCurve &c = cs.controls[i];
        if (!c.use_steps) continue;
        ++stepped;
        ASSERT_GE(c.nodes.size(), 3u);
        for (std::size_t k = 0; k + 1 < c.nodes.size(); ++k) {
            const auto &a = c.nodes[k];
            const auto &b = c.nodes[k + 1];
            if (a.t == b.t) continue;
            // The node's own value at its time; the next node's value on (t_k, t_k+1].
            ASSERT_EQ(c.value(a.t), a.value) << c.name << " node " << k;
            ASSERT_EQ(c.value(0.5 * (a.t + b.t)), b.value) << c.name << " node " << k;
        }
        // No extrapolation with steps: the end values are held.
        EXPECT_EQ(c.value(c.nodes.front().t - 1), c.nodes.front().value);
        EXPECT_EQ(c.value(c.nodes.back().t + 1), c.nodes.back().value);
    }
    EXPECT_EQ(stepped, 6);
    EXPECT_EQ(cs.find("r_elbow_flex_reserve"), 7);
    EXPECT_EQ(cs.controls[7].default_min, -10000);
}

TEST(IoControlSet, StepsAndExtrapolationOnASmallCurve) {
    std::string dir = scratch_dir("io_control_set");
    const std::vector<std::pair<std::string, std::string>> nodes = {
        {"0", "1"}, {"1", "3"}, {"2", "2"}};
    std::string objects =
        linear("lin.excitation", "", nodes) +
        linear("held.excitation", "<extrapolate>false</extrapolate>", nodes) +
        linear("steps", "<use_steps> true </use_steps>", nodes) +
        linear("one.excitation", "", {{"0.5", "7"}}) + linear("none.excitation", "", {}) +
        "<ControlConstant name=\"const.excitation\"><value>0.25</value></ControlConstant>\n";
    ControlSet cs =
        sinew::read_control_set(write_scratch_file(dir, "small.xml", control_file(objects)));
    ASSERT_EQ(cs.size(), 6);
    // Linear with extrapolation.
    EXPECT_EQ(cs.value(0, 0.5), 2.0);
    EXPECT_EQ(cs.value(0, 1.5), 2.5);
    EXPECT_EQ(cs.value(0, -1.0), -1.0);
    EXPECT_EQ(cs.value(0, 3.0), 1.0);
    // Linear, ends held.
    EXPECT_EQ(cs.value(1, -1.0), 1.0);
    EXPECT_EQ(cs.value(1, 3.0), 2.0);
    EXPECT_EQ(cs.value(1, 1.5), 2.5);
    // Steps (named without the suffix: found by its exact name).
    EXPECT_EQ(cs.find("steps"), 2);
    EXPECT_EQ(cs.value(2, 0.0), 1.0);
    EXPECT_EQ(cs.value(2, 1e-9), 3.0);
    EXPECT_EQ(cs.value(2, 1.0), 3.0);
    EXPECT_EQ(cs.value(2, 1.5), 2.0);
    EXPECT_EQ(cs.value(2, 2.0), 2.0);
    EXPECT_EQ(cs.value(2, -4.0), 1.0);
    EXPECT_EQ(cs.value(2, 9.0), 2.0);
    // One node: constant. No nodes: NaN. ControlConstant: constant.
    EXPECT_EQ(cs.value(3, -10.0), 7.0);
    EXPECT_EQ(cs.value(3, 10.0), 7.0);
    EXPECT_TRUE(std::isnan(cs.value(4, 0.0)));
    EXPECT_EQ(cs.find("const"), 5);
    EXPECT_EQ(cs.value(5, 123.0), 0.25);
}

TEST(IoControlSet, DefaultsBlockAndEmptySets) {
    SINEW_REQUIRE_REFERENCE(
        "opensim-models/CMC_tutorial/OutputReference/ComputedMuscleControl/Results/"
        "arm26_controls.xml");
    std::string dir = scratch_dir("io_control_set");
    // The CMC result's <defaults> ControlLinear is not a control.
    ControlSet cmc = sinew::read_control_set(
        reference_path("opensim-models/CMC_tutorial/OutputReference/ComputedMuscleControl/Results/"
                       "arm26_controls.xml"));
    EXPECT_EQ(cmc.size(), 8);
    EXPECT_EQ(cmc.find("default"), -1);

    // Defaults fill the properties an object leaves out.
    std::string defaults =
        "<defaults><ControlLinear name=\"default\"><use_steps>true</use_steps>"
        "<default_min>-1</default_min></ControlLinear></defaults>\n";
    ControlSet d = sinew::read_control_set(write_scratch_file(
        dir, "defaults.xml",
        control_file(linear("a.excitation", "", {{"0", "0"}, {"1", "1"}}), defaults)));
    ASSERT_EQ(d.size(), 1);
    EXPECT_TRUE(d.controls[0].use_steps);
    EXPECT_EQ(d.controls[0].default_min, -1.0);
    EXPECT_EQ(d.value(0, 0.5), 1.0);

    // A ControlSet naming nothing.
    ControlSet none =
        sinew::read_control_set(write_scratch_file(dir, "none.xml", control_file("")));
    EXPECT_EQ(none.size(), 0);
    EXPECT_EQ(none.find("BIClong"), -1);
    ControlSet bare = sinew::read_control_set(
        write_scratch_file(dir, "bare.xml", "<ControlSet name=\"bare\"/>\n"));
    EXPECT_EQ(bare.size(), 0);
    EXPECT_EQ(bare.name, "bare");
}

TEST(IoControlSet, BadFilesGiveLocatedMessages) {
    std::string dir = scratch_dir("io_control_set_bad");
    auto read = [&](const std::string &name, const std::string &text) {
        std::string path = write_scratch_file(dir, name, text);
        return error_of([&] { sinew::read_control_set(path); });
    };
    std::string m =
        read("order.xml",
             control_file(linear("a.excitation", "", {{"0", "1"}, {"2", "1"}, {"1", "1"}})));
    EXPECT_NE(m.find("order.xml:9:"), std::string::npos) << m;
    EXPECT_NE(m.find("ControlLinearNode 3 of ControlLinear 'a.excitation'"), std::string::npos)
        << m;
    EXPECT_NE(m.find("time order"), std::string::npos) << m;

    m = read("value.xml", control_file(linear("a.excitation", "", {{"0", "high"}})));
    EXPECT_NE(m.find("value.xml:7:"), std::string::npos) << m;
    EXPECT_NE(m.find("<value> of ControlLinearNode 1 of ControlLinear 'a.excitation'"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("got 'high'"), std::string::npos) << m;

    m = read("bool.xml",
             control_file(linear("a.excitation", "<use_steps>sometimes</use_steps>", {})));
    EXPECT_NE(m.find("bool.xml:6: <use_steps> of ControlLinear 'a.excitation' must be true or "
                     "false, got 'sometimes'"),
              std::string::npos)
        << m;

    m = read("not.xml", "<ControlSet><objects><ControlLinear name='a'>\n</ControlSet>");
    EXPECT_NE(m.find("not.xml:"), std::string::npos) << m;
    EXPECT_NE(m.find("XML error"), std::string::npos) << m;

    m = read("type.xml", control_file("<ControlLinearX name=\"q\"/>\n"));
    EXPECT_NE(m.find("type.xml:5: unsupported control type <ControlLinearX>"), std::string::npos)
        << m;

    m = read("twice.xml", control_file(linear("a", "", {}) + linear("a", "", {})));
    EXPECT_NE(m.find("defined twice"), std::string::npos) << m;

    m = read("root.xml", "<OpenSimDocument><Model/></OpenSimDocument>");
    EXPECT_NE(m.find("no <ControlSet>"), std::string::npos) << m;

    m = error_of([] { sinew::read_control_set("/nonexistent/controls.xml"); });
    EXPECT_NE(m.find("/nonexistent/controls.xml"), std::string::npos) << m;
}
