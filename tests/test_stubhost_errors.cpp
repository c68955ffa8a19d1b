// Errors end a run with the C ABI's message through ssSetErrorStatus, never a crash: a bad
// model_file, a wrong input width, bad parameters, bad inputs; over the stand-in library and,
// when the build has it, the real libsinew.
#include <gtest/gtest.h>

#include <cmath>

#include "stubhost_support.h"

using namespace sinew;

namespace {

std::string single_block(const std::string &model, const std::string &input_value,
                         const std::string &extra = "") {
    std::string d = "time 0 0.01\nsolver ode45\n";
    if (!input_value.empty()) d += "block u constant value=" + input_value + "\n";
    d += "block plant sfunction model_file=\"" + model + "\" " + extra + "\n";
    if (!input_value.empty()) d += "connect u -> plant\n";
    return d;
}

bool called(const std::vector<stub::SfunctionCall> &calls, const std::string &method) {
    for (const auto &c : calls)
        if (c.method == method) return true;
    return false;
}

// A bad model_file: the run ends in mdlInitializeSizes with exactly the ABI's load message.
void expect_bad_model_file(const std::string &module) {
    auto dir = test::scratch_dir("stubhost_err_model");
    const std::string missing = dir + "/no_such_model.osim";
    stubtest::AbiProbe abi(module);
    ASSERT_TRUE(abi.ok());
    const std::string abi_message = abi.load_error(missing);
    ASSERT_FALSE(abi_message.empty()) << "the library loaded a missing file";
    auto r = stubtest::run_text(single_block(missing, "0"), dir, module);
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.error.find(abi_message), std::string::npos)
        << "error: " << r.error << "\nABI message: " << abi_message;
    EXPECT_NE(r.error.find("sinew_sfun"), std::string::npos);
    ASSERT_GE(r.calls.size(), 2u);
    EXPECT_EQ(r.calls[0].method, "mdlInitializeSizes");
    EXPECT_EQ(r.calls[1].method, "error in mdlInitializeSizes");
    EXPECT_FALSE(called(r.calls, "mdlStart"));
    EXPECT_FALSE(called(r.calls, "mdlOutputs"));
    EXPECT_FALSE(called(r.calls, "mdlTerminate"));  // sizes failed: nothing to terminate
}

// A wrong input width: mdlSetInputPortWidth rejects it naming the model's inputs; the block
// is terminated cleanly (its work vectors were never allocated).
void expect_wrong_width(const std::string &module, const std::string &model, int nu) {
    auto dir = test::scratch_dir("stubhost_err_width");
    std::string value;
    for (int i = 0; i < nu + 2; ++i) value += (i ? ",0.1" : "0.1");
    auto r = stubtest::run_text(single_block(model, value), dir, module);
    ASSERT_FALSE(r.ok);
    const std::string expected =
        "input port 1 (excitations) has width " + std::to_string(nu + 2) + ", but model";
    EXPECT_NE(r.error.find(expected), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("has " + std::to_string(nu) + " controlled actuator"), std::string::npos)
        << r.error;
    ASSERT_GE(r.calls.size(), 3u);
    EXPECT_EQ(r.calls[0].method, "mdlInitializeSizes");
    EXPECT_EQ(r.calls[1].method, "mdlSetInputPortWidth");
    EXPECT_EQ(r.calls[2].method, "error in mdlSetInputPortWidth");
    EXPECT_FALSE(called(r.calls, "mdlStart"));
    EXPECT_TRUE(called(r.calls, "mdlTerminate"));  // SS_OPTION_CALL_TERMINATE_ON_EXIT
}

}  // namespace

TEST(StubhostErrors, BadModelFileFake) {
    expect_bad_model_file(stubtest::fake_module());
}

TEST(StubhostErrors, WrongInputWidthFake) {
    auto dir = test::scratch_dir("stubhost_err_width_fake");
    auto model = test::write_scratch_file(dir, "osc.fake", "k 1\n");
    expect_wrong_width(stubtest::fake_module(), model, 1);
    auto r = stubtest::run_text(single_block(model, "0.1,0.2"), dir, stubtest::fake_module());
    EXPECT_NE(r.error.find("(tau)"), std::string::npos) << "names the model's inputs: " << r.error;
}

TEST(StubhostErrors, BadParametersFake) {
    auto dir = test::scratch_dir("stubhost_err_params");
    auto model = test::write_scratch_file(dir, "osc.fake", "k 1\n");
    // Too few dialog parameters.
    auto r = stubtest::run_text(single_block(model, "0", "params=2"), dir, stubtest::fake_module());
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.error.find("expected 6 parameters"), std::string::npos) << r.error;
    // Empty model_file.
    r = stubtest::run_text(single_block("", "0"), dir, stubtest::fake_module());
    EXPECT_NE(r.error.find("model_file) is empty"), std::string::npos) << r.error;
    // External loads are not in the ABI yet: refused by name.
    r = stubtest::run_text(single_block(model, "0", "external_loads_file=loads.xml"), dir,
                           stubtest::fake_module());
    EXPECT_NE(r.error.find("external_loads_file"), std::string::npos) << r.error;
    // An output selection the library rejects: the library's message.
    r = stubtest::run_text(single_block(model, "0", "outputs=nonsense"), dir,
                           stubtest::fake_module());
    EXPECT_NE(r.error.find("unknown output 'nonsense'"), std::string::npos) << r.error;
    // A controls file that does not exist.
    r = stubtest::run_text(single_block(model, "", "controls_file=missing.xml"), dir,
                           stubtest::fake_module());
    EXPECT_NE(r.error.find("controls_file"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("missing.xml"), std::string::npos) << r.error;
    EXPECT_TRUE(called(r.calls, "mdlTerminate"));
}

// The initial_states_file and controls_file, read through the C ABI: each problem stops the run
// naming the file and, from the reader, the line and value.
TEST(StubhostErrors, BadInitialStatesAndControlsFilesFake) {
    auto dir = test::scratch_dir("stubhost_err_files");
    auto model = test::write_scratch_file(dir, "osc.fake", "k 1\n");
    const std::string head = "s\nversion=1\ninDegrees=no\nendheader\n";
    const struct {
        const char *file, *text, *expected;
    } cases[] = {
        {"degrees.sto", "s\nversion=1\ninDegrees=yes\nendheader\ntime\tq\n0\t1\n",
         "is in degrees (inDegrees=yes)"},
        {"backwards.sto", "time\tq\n0\t1\n1\t1\n0.5\t1\n",
         "row 3: time 0.5 is before the previous row's 1"},
        {"nostate.sto", "time\tknee\n0\t1\n", "no column names a state"},
        {"cell.sto", "time\tq\n0\t1,5\n", "cell.sto:6: column 2 (q): '1,5' is not a number"},
        {"empty.sto", "time\tq\n", "the table has no rows"},
    };
    for (const auto &c : cases) {
        const bool with_head = std::string(c.file) != "degrees.sto";
        test::write_scratch_file(dir, c.file, (with_head ? head : "") + c.text);
        auto r = stubtest::run_text(
            single_block(model, "0", std::string("initial_states_file=") + c.file), dir,
            stubtest::fake_module());
        EXPECT_FALSE(r.ok) << c.file;
        EXPECT_NE(r.error.find(c.expected), std::string::npos) << c.file << ": " << r.error;
    }
    test::write_scratch_file(dir, "comma.xml",
                             "<ControlSet><objects>\n<ControlLinear name=\"tau\"><x_nodes>\n"
                             "<ControlLinearNode><t>0</t><value>0,5</value></ControlLinearNode>\n"
                             "</x_nodes></ControlLinear></objects></ControlSet>\n");
    auto r = stubtest::run_text(single_block(model, "", "controls_file=comma.xml"), dir,
                                stubtest::fake_module());
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("comma.xml:3:"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("'0,5'"), std::string::npos) << r.error;
}

// Run-time errors from the library (NaN input -> SINEW_ERROR) stop the run with its message.
TEST(StubhostErrors, RuntimeErrorFromLibraryFake) {
    auto dir = test::scratch_dir("stubhost_err_runtime");
    auto model = test::write_scratch_file(dir, "osc.fake", "k 1\n");
    auto r = stubtest::run_text(single_block(model, "nan"), dir, stubtest::fake_module());
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.error.find("NaN or Inf in x or u"), std::string::npos) << r.error;
    EXPECT_TRUE(called(r.calls, "mdlTerminate"));
    // DISCARD at an accepted step cannot be retried: reported, not hidden.
    auto model2 = test::write_scratch_file(dir, "osc2.fake", "q0 1\ndiscard_above 0.5\n");
    r = stubtest::run_text(single_block(model2, "0"), dir, stubtest::fake_module());
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.error.find("|q| = 1 above 0.5"), std::string::npos) << r.error;
}

TEST(StubhostErrors, BadDescriptionsNameTheLine) {
    auto expect_error = [](const std::string &text, const std::string &part) {
        try {
            stub::Description d = stub::parse_description(text, "bad.diagram", ".");
            stub::Diagram diagram;
            stub::BuildOptions o;
            o.default_sfunction = stubtest::fake_module();
            stub::build_diagram(d, diagram, o);
            diagram.run(d.t0, d.tf, d.solver);
            ADD_FAILURE() << "no error for: " << text;
        } catch (const stub::HostError &e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    expect_error("time 0 1\nblock a wobble\n", "bad.diagram:2: unknown block type 'wobble'");
    expect_error("time 1 0\n", "bad.diagram:1: stop time is before start time");
    expect_error("solver ode99\n", "unknown solver 'ode99'");
    expect_error("block a constant value=1\nconnect a -> b\n",
                 "bad.diagram:2: connect: no block named 'b'");
    expect_error("block a constant value=1 colour=red\n", "unknown parameter 'colour'");
    expect_error("block a constant value=1,2\nblock g gain k=1,2,3\nconnect a -> g\n",
                 "gain 'g': k");
    expect_error("block p sfunction module=/nonexistent.so model_file=x\n", "cannot load module");
}

TEST(StubhostErrors, BadModelFileReal) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    expect_bad_model_file(module);
}

TEST(StubhostErrors, WrongInputWidthReal) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    stubtest::AbiProbe abi(module);
    ASSERT_TRUE(abi.ok());
    // The first of the project's models that has actuators (pendulum.osim has none).
    int checked = 0;
    for (const char *name :
         {"models/pendulum.osim", "models/double_pendulum.osim", "models/arm26.osim"}) {
        const std::string model = test::source_path(name);
        if (!abi.load_error(model).empty()) continue;
        const int nu = abi.num_inputs(model);
        if (nu <= 0) continue;
        std::printf("wrong input width checked on %s (%d inputs)\n", name, nu);
        expect_wrong_width(module, model, nu);
        ++checked;
        break;
    }
    EXPECT_EQ(checked, 1) << "no model under models/ loads with actuators";
}

// The controls policy (docs/controls.md) in the S-function over the real library: a partial
// control set runs, its missing input at 0 with one warning naming it; excitations outside
// [0, 1] give one warning naming the inputs, not one per call; a .sto table drives the block
// as the ControlSet does; model_options controls=strict makes the missing input an error.
namespace {

// arm26's muscles but BRA; BIClong above 1 and TRIlong below 0 for the whole run.
const char *const kPartialMuscles[] = {"TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort"};
double partial_value(const std::string &muscle, double t) {
    if (muscle == "BIClong") return 1.5;
    if (muscle == "TRIlong") return -0.2;
    return 0.1 + 0.2 * t;
}

std::string write_partial_xml(const std::string &dir) {
    std::string xml = "<OpenSimDocument Version=\"30000\"><ControlSet name=\"partial\"><objects>\n";
    for (const char *m : kPartialMuscles) {
        xml += std::string("<ControlLinear name=\"") + m + ".excitation\"><x_nodes>";
        for (double t : {0.0, 1.0})
            xml += "<ControlLinearNode><t>" + std::to_string(t) + "</t><value>" +
                   std::to_string(partial_value(m, t)) + "</value></ControlLinearNode>";
        xml += "</x_nodes></ControlLinear>\n";
    }
    xml += "</objects></ControlSet></OpenSimDocument>\n";
    return test::write_scratch_file(dir, "partial_controls.xml", xml);
}

std::string write_partial_sto(const std::string &dir) {
    std::string sto = "partial\nversion=1\nnRows=2\nnColumns=6\ninDegrees=no\nendheader\ntime";
    for (const char *m : kPartialMuscles) sto += std::string("\t") + m;
    sto += "\n";
    for (double t : {0.0, 1.0}) {
        sto += std::to_string(t);
        for (const char *m : kPartialMuscles) sto += "\t" + std::to_string(partial_value(m, t));
        sto += "\n";
    }
    return test::write_scratch_file(dir, "partial_controls.sto", sto);
}

int count_containing(const std::vector<std::string> &texts, const std::string &part) {
    int n = 0;
    for (const auto &t : texts) n += t.find(part) != std::string::npos ? 1 : 0;
    return n;
}

stubtest::RunOutcome run_partial(const std::string &module, const std::string &controls,
                                 const std::string &dir, const std::string &options = "") {
    std::string d = "time 0 0.05\nsolver ode45\n";
    d += "block plant sfunction model_file=\"" + test::source_path("models/arm26.osim") +
         "\" controls_file=\"" + controls + "\"";
    if (!options.empty()) d += " model_options=\"" + options + "\"";
    d += "\nblock log log\nconnect plant -> log\n";
    return stubtest::run_text(d, dir, module);
}

}  // namespace

TEST(StubhostControls, PartialSetRunsAndEachProblemWarnsOnce) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    auto dir = test::scratch_dir("stubhost_controls");
    for (const std::string &controls : {write_partial_xml(dir), write_partial_sto(dir)}) {
        auto r = run_partial(module, controls, dir);
        ASSERT_TRUE(r.ok) << controls << ": " << r.error;
        EXPECT_EQ(r.warnings.size(), 2u) << controls;
        EXPECT_EQ(count_containing(r.warnings, "no control for input BRA; they get 0"), 1);
        EXPECT_EQ(count_containing(r.warnings, "clamped"), 1);
        EXPECT_EQ(count_containing(r.warnings, ": TRIlong, BIClong (reported once)"), 1);
        ASSERT_FALSE(r.log_rows.empty());
        EXPECT_GT(r.calls.size(), 20u);  // many evaluations, still one clamp warning
    }
}

TEST(StubhostControls, StrictMakesAMissingControlAnError) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    auto dir = test::scratch_dir("stubhost_controls_strict");
    const std::string controls = write_partial_xml(dir);
    auto r = run_partial(module, controls, dir, "controls=strict");
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.error.find("no control for input BRA (model_options controls=strict)"),
              std::string::npos)
        << r.error;
    auto bad = run_partial(module, controls, dir, "controls=banana");
    ASSERT_FALSE(bad.ok);
    EXPECT_NE(bad.error.find("controls= takes strict or lenient"), std::string::npos) << bad.error;
    // The option is the block's own: the rest of model_options still reaches the library.
    auto lenient = run_partial(module, controls, dir, "thelen=deprecated;controls=lenient");
    EXPECT_TRUE(lenient.ok) << lenient.error;
    EXPECT_EQ(count_containing(lenient.warnings, "no control for input BRA"), 1);
}

// The stub host's own controlset source block follows the same policy: a partial set warns
// once naming the missing input (which gets 0); strict=on makes it an error.
TEST(StubhostControls, ControlsetBlockWarnsOnceOrIsStrict) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    auto dir = test::scratch_dir("stubhost_controlset");
    const std::string controls = write_partial_xml(dir);
    auto diagram = [&](const std::string &strict) {
        return "time 0 0.02\nsolver ode45\nblock plant sfunction model_file=\"" +
               test::source_path("models/arm26.osim") + "\"\nblock u controlset file=\"" +
               controls + "\" for=plant" + strict + "\nconnect u -> plant\n";
    };
    testing::internal::CaptureStderr();
    auto r = stubtest::run_text(diagram(""), dir, module);
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(count_containing({err}, "u: no control for input BRA; they get 0"), 1) << err;
    size_t first = err.find("no control for input"), again = err.find("no control", first + 1);
    EXPECT_EQ(again, std::string::npos) << err;  // once, not once per evaluation
    auto strict = stubtest::run_text(diagram(" strict=on"), dir, module);
    ASSERT_FALSE(strict.ok);
    EXPECT_NE(strict.error.find("controlset 'u': no control for input BRA (strict=on)"),
              std::string::npos)
        << strict.error;
    EXPECT_THROW(stubtest::run_text(diagram(" strict=maybe"), dir, module), stub::HostError);
}
