// ForwardTool setup files: the three reference setups, OpenSim's defaults, errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/forward_setup.h"
#include "model/error.h"
#include "test_support.h"

using sinew::ForwardSetup;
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

std::string normal(const std::string &p) {
    return std::filesystem::path(p).lexically_normal().generic_string();
}

bool exists(const std::string &p) {
    return std::filesystem::exists(p);
}

}  // namespace

TEST(IoForwardSetup, OpenSimForwardTest) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/Forward/arm26_Setup_Forward.xml");
    const std::string dir = reference_path("opensim-core/HEAD/Forward");
    ForwardSetup s = sinew::read_forward_setup(dir + "/arm26_Setup_Forward.xml");
    EXPECT_EQ(s.name, "arm26");
    EXPECT_EQ(s.document_version, 20302);
    EXPECT_EQ(s.model_file, normal(dir + "/arm26.osim"));
    EXPECT_TRUE(exists(s.model_file));
    EXPECT_FALSE(s.replace_force_set);
    EXPECT_TRUE(s.force_set_files.empty());
    EXPECT_EQ(s.results_directory, normal(dir + "/Results"));
    EXPECT_EQ(s.output_precision, 8);
    EXPECT_EQ(s.initial_time, 0.0);
    EXPECT_EQ(s.final_time, 1.0);
    EXPECT_FALSE(s.solve_for_equilibrium_for_auxiliary_states);
    EXPECT_EQ(s.maximum_number_of_integrator_steps, 30000);
    EXPECT_EQ(s.maximum_integrator_step_size, 1.0);
    EXPECT_EQ(s.minimum_integrator_step_size, 1e-8);
    EXPECT_EQ(s.integrator_error_tolerance, 1e-5);
    EXPECT_EQ(s.states_file, normal(dir + "/arm26_InitialStates.sto"));
    EXPECT_TRUE(exists(s.states_file));
    EXPECT_EQ(s.external_loads_file, "");
    EXPECT_FALSE(s.use_specified_dt);
    ASSERT_EQ(s.controllers.size(), 1u);
    EXPECT_EQ(s.controllers[0].type, "ControlSetController");
    EXPECT_EQ(s.controllers[0].name, "ControlSetController");
    EXPECT_TRUE(s.controllers[0].enabled);
    EXPECT_TRUE(s.controllers[0].actuators.empty());
    EXPECT_EQ(s.controls_file(), normal(dir + "/arm26_StaticOptimization_controls.xml"));
    EXPECT_TRUE(exists(s.controls_file()));
    EXPECT_TRUE(s.other_controllers.empty());
    EXPECT_TRUE(s.analyses.empty());
    EXPECT_EQ(s.results_file("_states.sto"), normal(dir + "/Results/arm26_states.sto"));
}

TEST(IoForwardSetup, OpenSim41Setup) {
    SINEW_REQUIRE_REFERENCE("opensim41/arm26_SO_tol1e-8.xml");
    const std::string dir = reference_path("opensim41");
    ForwardSetup s = sinew::read_forward_setup(dir + "/arm26_SO_tol1e-8.xml");
    EXPECT_EQ(s.name, "arm26_SO_tol1e-8");
    EXPECT_EQ(s.document_version, 40000);
    EXPECT_EQ(s.model_file, normal(reference_path("arm26.osim")));
    EXPECT_TRUE(exists(s.model_file));
    EXPECT_EQ(s.results_directory, normal(dir + "/Results"));
    EXPECT_EQ(s.output_precision, 10);
    EXPECT_EQ(s.initial_time, 0.0);
    EXPECT_EQ(s.final_time, 1.0);
    EXPECT_TRUE(s.solve_for_equilibrium_for_auxiliary_states);
    EXPECT_EQ(s.maximum_number_of_integrator_steps, 1000000);
    EXPECT_EQ(s.maximum_integrator_step_size, 1.0);
    EXPECT_EQ(s.minimum_integrator_step_size, 1e-8);
    EXPECT_EQ(s.integrator_error_tolerance, 1e-8);
    EXPECT_EQ(s.states_file, "");
    EXPECT_EQ(s.external_loads_file, "");
    ASSERT_EQ(s.controllers.size(), 1u);
    EXPECT_EQ(s.controllers[0].name, "controls");
    EXPECT_EQ(
        s.controls_file(),
        normal(reference_path("opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml")));
    EXPECT_TRUE(exists(s.controls_file()));
    EXPECT_EQ(s.analyses, std::vector<std::string>{"ForceReporter"});
    // The other two tolerances differ only in tolerance and name.
    EXPECT_EQ(sinew::read_forward_setup(dir + "/arm26_SO_tol1e-3.xml").integrator_error_tolerance,
              1e-3);
    EXPECT_EQ(sinew::read_forward_setup(dir + "/arm26_SO_tol1e-5.xml").name, "arm26_SO_tol1e-5");
}

TEST(IoForwardSetup, CmcTutorialSetup) {
    SINEW_REQUIRE_REFERENCE(
        "opensim-models/CMC_tutorial/OutputReference/ForwardDynamics/arm26_Setup_Forward.xml");
    const std::string dir =
        reference_path("opensim-models/CMC_tutorial/OutputReference/ForwardDynamics");
    ForwardSetup s = sinew::read_forward_setup(dir + "/arm26_Setup_Forward.xml");
    EXPECT_EQ(s.name, "arm26");
    EXPECT_EQ(s.model_file, normal(dir + "/arm26.osim"));
    EXPECT_EQ(s.results_directory, normal(dir + "/NonphysiologicalResults"));
    EXPECT_TRUE(exists(s.results_directory));
    EXPECT_TRUE(s.solve_for_equilibrium_for_auxiliary_states);
    EXPECT_EQ(s.maximum_number_of_integrator_steps, 30000);
    EXPECT_EQ(s.integrator_error_tolerance, 1e-5);
    EXPECT_EQ(s.states_file, "");
    EXPECT_EQ(s.controls_file(), normal(dir + "/../StaticOptimization/NonphysiologicalResults/"
                                              "arm26_StaticOptimization_controls.xml"));
    EXPECT_TRUE(exists(s.controls_file()));
    EXPECT_TRUE(exists(s.results_file("_states.sto")));
}

TEST(IoForwardSetup, DefaultsLegacyControlsAndOtherControllers) {
    std::string dir = scratch_dir("io_forward_setup");
    ForwardSetup d = sinew::read_forward_setup(
        write_scratch_file(dir, "minimal.xml",
                           "<OpenSimDocument Version=\"40000\"><ForwardTool name=\"m\"/>"
                           "</OpenSimDocument>"));
    EXPECT_EQ(d.name, "m");
    EXPECT_EQ(d.model_file, "");
    EXPECT_EQ(d.initial_time, 0.0);
    EXPECT_EQ(d.final_time, 1.0);
    EXPECT_EQ(d.integrator_error_tolerance, 1e-5);
    EXPECT_EQ(d.maximum_integrator_step_size, 1.0);
    EXPECT_EQ(d.minimum_integrator_step_size, 1e-8);
    EXPECT_EQ(d.maximum_number_of_integrator_steps, 20000);
    EXPECT_EQ(d.output_precision, 8);
    EXPECT_FALSE(d.solve_for_equilibrium_for_auxiliary_states);
    EXPECT_FALSE(d.replace_force_set);
    EXPECT_EQ(d.results_directory, normal(dir + "/"));
    EXPECT_EQ(d.results_file("_states.sto"), normal(dir + "/m_states.sto"));
    EXPECT_TRUE(d.controllers.empty());
    EXPECT_EQ(d.controls_file(), "");

    ForwardSetup l = sinew::read_forward_setup(write_scratch_file(
        dir, "legacy.xml",
        "<ForwardTool name=\"old\">\n<controls_file> sub\\dir\\c.xml </controls_file>\n"
        "<model_file>/abs/model.osim</model_file>\n"
        "<force_set_files> a.xml  b.xml </force_set_files>\n"
        "<ControllerSet><objects>\n"
        "<PrescribedController name=\"p\"/>\n"
        "<ControlSetController name=\"off\"><enabled>false</enabled>"
        "<controls_file>x.xml</controls_file><actuators>BIClong BRA</actuators>"
        "</ControlSetController>\n"
        "</objects></ControllerSet>\n</ForwardTool>\n"));
    EXPECT_EQ(l.model_file, "/abs/model.osim");
    EXPECT_EQ(l.force_set_files,
              (std::vector<std::string>{normal(dir + "/a.xml"), normal(dir + "/b.xml")}));
    ASSERT_EQ(l.controllers.size(), 2u);
    EXPECT_FALSE(l.controllers[0].enabled);
    EXPECT_EQ(l.controllers[0].actuators, (std::vector<std::string>{"BIClong", "BRA"}));
    EXPECT_EQ(l.controls_file(), normal(dir + "/sub/dir/c.xml"));
    ASSERT_EQ(l.other_controllers.size(), 1u);
    EXPECT_EQ(l.other_controllers[0].type, "PrescribedController");
    EXPECT_EQ(l.other_controllers[0].line, 6);
}

TEST(IoForwardSetup, BadFilesGiveLocatedMessages) {
    std::string dir = scratch_dir("io_forward_setup_bad");
    auto read = [&](const std::string &name, const std::string &body) {
        std::string path = write_scratch_file(dir, name,
                                              "<OpenSimDocument>\n<ForwardTool name=\"t\">\n" +
                                                  body + "</ForwardTool>\n</OpenSimDocument>\n");
        return error_of([&] { sinew::read_forward_setup(path); });
    };
    std::string m = read("number.xml", "<final_time> one </final_time>\n");
    EXPECT_NE(m.find("number.xml:3: <final_time> of ForwardTool 't' must be a number, got 'one'"),
              std::string::npos)
        << m;
    m = read("order.xml", "<initial_time>2</initial_time>\n<final_time>1</final_time>\n");
    EXPECT_NE(m.find("order.xml:4: <final_time> of ForwardTool 't' must be >= initial_time (2), "
                     "got 1"),
              std::string::npos)
        << m;
    m = read("tol.xml", "<integrator_error_tolerance>0</integrator_error_tolerance>\n");
    EXPECT_NE(m.find("tol.xml:3: <integrator_error_tolerance>"), std::string::npos) << m;
    m = read("steps.xml",
             "<maximum_number_of_integrator_steps>1.5</maximum_number_of_integrator_steps>\n");
    EXPECT_NE(m.find("steps.xml:3:"), std::string::npos) << m;
    EXPECT_NE(m.find("whole number, got '1.5'"), std::string::npos) << m;
    m = read("bool.xml",
             "<solve_for_equilibrium_for_auxiliary_states>yes please"
             "</solve_for_equilibrium_for_auxiliary_states>\n");
    EXPECT_NE(m.find("must be true or false, got 'yes please'"), std::string::npos) << m;
    m = read("minstep.xml", "<minimum_integrator_step_size>2</minimum_integrator_step_size>\n");
    EXPECT_NE(m.find("minstep.xml:3: <minimum_integrator_step_size>"), std::string::npos) << m;
    m = read("csc.xml",
             "<ControllerSet><objects>\n<ControlSetController name=\"c\"/>\n"
             "</objects></ControllerSet>\n");
    EXPECT_NE(m.find("csc.xml:4: ControlSetController 'c' has no <controls_file>"),
              std::string::npos)
        << m;
    m = read("xml.xml", "<final_time>1</initial_time>\n");
    EXPECT_NE(m.find("xml.xml:"), std::string::npos) << m;
    EXPECT_NE(m.find("XML error"), std::string::npos) << m;
    std::string path =
        write_scratch_file(dir, "cmc.xml", "<OpenSimDocument><CMCTool/></OpenSimDocument>");
    m = error_of([&] { sinew::read_forward_setup(path); });
    EXPECT_NE(m.find("no <ForwardTool>"), std::string::npos) << m;
    m = error_of([] { sinew::read_forward_setup("/nonexistent/setup.xml"); });
    EXPECT_NE(m.find("/nonexistent/setup.xml: cannot open"), std::string::npos) << m;
}
