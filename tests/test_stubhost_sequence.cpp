// The S-function's calling sequence as the stub host performs it (Simulink's order), recorded
// call by call for 0.01 s runs: first over the stand-in library (a driven oscillator), then
// over the real libsinew with models/pendulum.osim. Also the blocks around the S-function.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "io/controls_file.h"
#include "stubhost_support.h"

using namespace sinew;
using stub::SfunctionCall;

namespace {

std::string fake_model(const std::string &dir, const std::string &text = "k 4\nc 0.5\n") {
    return test::write_scratch_file(dir, "oscillator.fake", text);
}

std::string call_text(const std::vector<SfunctionCall> &calls, size_t from, size_t n) {
    std::ostringstream s;
    for (size_t i = from; i < calls.size() && i < from + n; ++i)
        s << i << ": " << calls[i].method << " t=" << calls[i].t
          << (calls[i].major ? " major" : " minor") << "\n";
    return s.str();
}

// Checks the Simulink order and returns the major-step times. expect_width_call: the input is
// dynamically sized and connected, so mdlSetInputPortWidth comes between sizes and sample times.
std::vector<double> check_sequence(const std::vector<SfunctionCall> &calls, double t0, double tf,
                                   bool expect_width_call) {
    std::vector<double> majors;
    std::vector<std::string> head = {"mdlInitializeSizes"};
    if (expect_width_call) head.push_back("mdlSetInputPortWidth");
    for (const char *m : {"mdlInitializeSampleTimes", "mdlStart", "mdlInitializeConditions"})
        head.push_back(m);
    EXPECT_GT(calls.size(), head.size() + 2);
    if (calls.size() <= head.size() + 2) return majors;
    for (size_t i = 0; i < head.size(); ++i) {
        EXPECT_EQ(calls[i].method, head[i]) << call_text(calls, 0, 8);
        EXPECT_TRUE(calls[i].major) << "initialization runs as a major step";
        EXPECT_EQ(calls[i].t, t0);
    }
    EXPECT_EQ(calls.back().method, "mdlTerminate");
    double current = -1;  // time of the last major step
    for (size_t i = head.size(); i + 1 < calls.size(); ++i) {
        const auto &c = calls[i];
        if (c.method == "mdlOutputs" && c.major) {
            EXPECT_GT(c.t, current) << "major times increase\n" << call_text(calls, i - 3, 6);
            current = c.t;
            majors.push_back(c.t);
            continue;
        }
        EXPECT_FALSE(c.major) << "after initialization only mdlOutputs is major\n"
                              << call_text(calls, i, 1);
        EXPECT_GE(c.t, current) << "minor steps lie after the last major step";
        EXPECT_LE(c.t, tf + 1e-12);
        if (c.method == "mdlOutputs") {
            // A minor mdlOutputs is followed by mdlDerivatives at the same time and state.
            EXPECT_EQ(calls[i + 1].method, "mdlDerivatives") << call_text(calls, i, 2);
            EXPECT_EQ(calls[i + 1].t, c.t);
        } else if (c.method == "mdlDerivatives") {
            // Preceded by minor outputs at the same time, or by the major outputs (first stage).
            const auto &p = calls[i - 1];
            EXPECT_EQ(p.method, "mdlOutputs") << call_text(calls, i - 1, 2);
            EXPECT_EQ(p.t, c.t);
        } else {
            ADD_FAILURE() << "unexpected call " << c.method << " at " << i;
        }
    }
    EXPECT_FALSE(majors.empty());
    if (!majors.empty()) {
        EXPECT_EQ(majors.front(), t0);
        EXPECT_NEAR(majors.back(), tf, 1e-15);
    }
    return majors;
}

std::string diagram_text(const std::string &model, const std::string &solver, double tf, int nu,
                         const std::string &extra_sfun_params = "") {
    std::string d = "name seq\ntime 0 " + std::to_string(tf) + "\nsolver " + solver + "\n";
    if (nu > 0) {
        d += "block u constant value=";
        for (int i = 0; i < nu; ++i) d += (i ? ",0.5" : "0.5");
        d += "\n";
    }
    d += "block plant sfunction model_file=\"" + model + "\" " + extra_sfun_params + "\n";
    d += "block log log\n";
    if (nu > 0) d += "connect u -> plant\n";
    d += "connect plant -> log\n";
    return d;
}

}  // namespace

// ode45 over the stand-in: the full record, FSAL (the first step's k1 follows the major
// outputs; later steps reuse the last stage), 6 stages per attempt.
TEST(StubhostSequence, Ode45CallOrderFake) {
    auto dir = test::scratch_dir("stubhost_seq_ode45");
    auto r = stubtest::run_text(diagram_text(fake_model(dir), "ode45", 0.01, 1), dir,
                                stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    auto majors = check_sequence(r.calls, 0, 0.01, true);
    const auto &s = r.result.stats;
    EXPECT_EQ(static_cast<long>(majors.size()), s.steps + 1);
    long derivs = 0, minor_outputs = 0;
    for (const auto &c : r.calls) {
        derivs += c.method == "mdlDerivatives";
        minor_outputs += c.method == "mdlOutputs" && !c.major;
    }
    EXPECT_EQ(derivs, s.derivative_evals);
    EXPECT_EQ(derivs, 6 * (s.steps + s.rejected) + 1);
    EXPECT_EQ(minor_outputs, derivs - 1);  // only the very first k1 has no minor outputs
    // Right after the first major outputs comes the first stage's derivative call.
    EXPECT_EQ(r.calls[5].method, "mdlOutputs");
    EXPECT_TRUE(r.calls[5].major);
    EXPECT_EQ(r.calls[6].method, "mdlDerivatives");
    EXPECT_EQ(r.calls[6].t, 0.0);
    std::printf("ode45 0.01 s (fake): %zu calls, %ld steps, %ld rejected, %ld derivative calls\n",
                r.calls.size(), s.steps, s.rejected, s.derivative_evals);
}

// ode4 with h = 1e-3: the exact record, 10 steps of (major outputs, k1, 3 x minor pair).
TEST(StubhostSequence, Ode4ExactCallRecordFake) {
    auto dir = test::scratch_dir("stubhost_seq_ode4");
    auto r = stubtest::run_text(diagram_text(fake_model(dir), "ode4 fixed_step=1e-3", 0.01, 1), dir,
                                stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    auto majors = check_sequence(r.calls, 0, 0.01, true);
    ASSERT_EQ(majors.size(), 11u);
    ASSERT_EQ(r.calls.size(), 5u + 10u * 8u + 1u + 1u);
    for (int k = 0; k < 10; ++k) {
        const double t = k * 1e-3, h = 1e-3;
        const size_t i = 5 + static_cast<size_t>(k) * 8;
        const std::pair<const char *, double> expected[8] = {
            {"mdlOutputs", t},         {"mdlDerivatives", t},
            {"mdlOutputs", t + h / 2}, {"mdlDerivatives", t + h / 2},
            {"mdlOutputs", t + h / 2}, {"mdlDerivatives", t + h / 2},
            {"mdlOutputs", t + h},     {"mdlDerivatives", t + h}};
        for (int j = 0; j < 8; ++j) {
            EXPECT_EQ(r.calls[i + j].method, expected[j].first) << "step " << k << " call " << j;
            EXPECT_NEAR(r.calls[i + j].t, expected[j].second, 1e-15)
                << "step " << k << " call " << j;
            EXPECT_EQ(r.calls[i + j].major, j == 0) << "step " << k << " call " << j;
        }
    }
    EXPECT_EQ(r.calls[5 + 80].method, "mdlOutputs");
    EXPECT_TRUE(r.calls[5 + 80].major);
    EXPECT_NEAR(r.calls[5 + 80].t, 0.01, 1e-15);
}

TEST(StubhostSequence, CvodeCallOrderFake) {
    for (const char *solver : {"ode15s", "ode113"}) {
        auto dir = test::scratch_dir(std::string("stubhost_seq_") + solver);
        auto r = stubtest::run_text(diagram_text(fake_model(dir), solver, 0.01, 1), dir,
                                    stubtest::fake_module());
        ASSERT_TRUE(r.ok) << solver << ": " << r.error;
        auto majors = check_sequence(r.calls, 0, 0.01, true);
        EXPECT_EQ(static_cast<long>(majors.size()), r.result.stats.steps + 1) << solver;
    }
}

// The stand-in oscillator q'' = -4 q - 0.5 q' + tau, tau = 0.5 from q = 1: the logged states
// agree with the closed form to the solver's tolerance.
TEST(StubhostSequence, FakeOscillatorMatchesClosedForm) {
    auto dir = test::scratch_dir("stubhost_seq_exact");
    auto r =
        stubtest::run_text(diagram_text(fake_model(dir), "ode45 reltol=1e-8 abstol=1e-10", 2.0, 1),
                           dir, stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_EQ(r.log_labels, (std::vector<std::string>{"q", "q_u"}));
    // Particular solution 0.125; homogeneous part with roots -0.25 +- i wd.
    const double a = 0.25, wd = std::sqrt(4 - a * a), c1 = 1 - 0.125, c2 = a * c1 / wd;
    size_t compared = 0;
    for (size_t i = 0; i < r.log_times.size(); ++i) {
        double t = r.log_times[i];
        double q = 0.125 + std::exp(-a * t) * (c1 * std::cos(wd * t) + c2 * std::sin(wd * t));
        EXPECT_NEAR(r.log_rows[i][0], q, 1e-6) << "t = " << t;
        ++compared;
    }
    EXPECT_GT(compared, 10u);
}

// Feedback: a PI controller drives q to a step reference through the S-function (which has no
// direct feedthrough, so the loop is not algebraic).
TEST(StubhostSequence, PidLoopAroundSfunction) {
    auto dir = test::scratch_dir("stubhost_seq_pid");
    std::string text =
        "name pid\ntime 0 20\nsolver ode45\n"
        "block ref step time=1 before=1 after=2\n"
        "block err sum signs=+-\n"
        "block ctl pid kp=20 ki=10 kd=1 n=50\n"
        "block plant sfunction model_file=\"" +
        fake_model(dir) +
        "\"\n"
        "block log log file=pid.sto\n"
        "connect ref -> err:1\n"
        "connect plant:1[1] -> err:2\n"
        "connect ctl -> plant\n"
        "connect err -> ctl\n"
        "connect plant -> log\n";
    auto r = stubtest::run_text(text, dir, stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_FALSE(r.log_rows.empty());
    EXPECT_NEAR(r.log_rows.back()[0], 2.0, 1e-2);
    // The step at t = 1 is a major step.
    bool hit = false;
    for (double t : r.log_times) hit = hit || t == 1.0;
    EXPECT_TRUE(hit);
    std::ifstream f(dir + "/pid.sto");
    std::string first;
    std::getline(f, first);
    EXPECT_EQ(first, "log");
}

// The S-function's own controls_file and initial_states_file (no input port then), and a
// ControlSet source ordered for the S-function's inputs.
TEST(StubhostSequence, ControlsAndInitialStatesFiles) {
    auto dir = test::scratch_dir("stubhost_seq_files");
    auto model = fake_model(dir, "k 0\nc 0\n");  // q'' = tau
    test::write_scratch_file(dir, "controls.sto",
                             "controls\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\n"
                             "time\ttau\n0\t1\n10\t1\n");
    test::write_scratch_file(dir, "init.sto",
                             "init\nversion=1\nnRows=1\nnColumns=3\ninDegrees=no\nendheader\n"
                             "time\tq\tq_u\n0\t0.5\t0\n");
    test::write_scratch_file(
        dir, "controls.xml",
        "<?xml version=\"1.0\"?>\n<OpenSimDocument><ControlSet name=\"c\"><objects>\n"
        "<!-- a comment <ControlLinear name=\"bogus\"> -->\n"
        "<ControlLinear name=\"tau.excitation\"><use_steps> false </use_steps>\n"
        "<x_nodes><ControlLinearNode><t> 0 </t><value> 1 </value></ControlLinearNode>\n"
        "<ControlLinearNode><t>1</t><value>1</value></ControlLinearNode></x_nodes>\n"
        "</ControlLinear></objects></ControlSet></OpenSimDocument>\n");
    // 1: the S-function reads both files itself.
    std::string text =
        "time 0 1\nsolver ode45 reltol=1e-8 abstol=1e-10\n"
        "block plant sfunction model_file=\"" +
        model +
        "\" controls_file=controls.sto initial_states_file=init.sto\n"
        "block log log\nconnect plant -> log\n";
    auto r = stubtest::run_text(text, dir, stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    auto majors = check_sequence(r.calls, 0, 1, false);  // no input port: no width call
    ASSERT_FALSE(r.log_rows.empty());
    EXPECT_NEAR(r.log_rows.front()[0], 0.5, 1e-15);
    EXPECT_NEAR(r.log_rows.back()[0], 0.5 + 0.5, 1e-7);  // q = 0.5 + t^2 / 2
    // 2: a ControlSet block feeds the input port, its curves ordered for=plant.
    text =
        "time 0 1\nsolver ode45 reltol=1e-8 abstol=1e-10\n"
        "block cs controlset file=controls.xml for=plant\n"
        "block plant sfunction model_file=\"" +
        model +
        "\" initial_states_file=init.sto\n"
        "block log log\nconnect cs -> plant\nconnect plant -> log\n";
    r = stubtest::run_text(text, dir, stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_NEAR(r.log_rows.back()[0], 1.0, 1e-7);
}

// An output that depends on the input makes the port direct-feedthrough: the engine then
// evaluates the source first, and a loop through it is algebraic (reported, not run).
TEST(StubhostSequence, DirectFeedthroughFollowsTheSelection) {
    auto dir = test::scratch_dir("stubhost_seq_ft");
    auto model = fake_model(dir);
    std::string text =
        "time 0 0.1\nblock u constant value=0.25\n"
        "block plant sfunction model_file=\"" +
        model +
        "\" outputs=q,tau_force\n"
        "block log log\nconnect u -> plant\nconnect plant -> log\n";
    auto r = stubtest::run_text(text, dir, stubtest::fake_module());
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_EQ(r.log_labels, (std::vector<std::string>{"q", "tau_force"}));
    EXPECT_EQ(r.log_rows.front()[1], 0.25);  // the input reached the outputs at t0
    text =
        "time 0 0.1\nblock g gain k=1\n"
        "block plant sfunction model_file=\"" +
        model +
        "\" outputs=tau_force\n"
        "connect plant -> g\nconnect g -> plant\n";
    r = stubtest::run_text(text, dir, stubtest::fake_module());
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("algebraic loop"), std::string::npos) << r.error;
}

// The random-force source: seeded, inside [lo, hi], a new value every period (on a major step).
TEST(StubhostSequence, RandomForceSource) {
    auto dir = test::scratch_dir("stubhost_seq_random");
    std::string text =
        "time 0 1\nblock f random lo=-2 hi=3 period=0.1 seed=7 width=2\n"
        "block log log\nconnect f -> log\n";
    auto a = stubtest::run_text(text, dir, stubtest::fake_module());
    auto b = stubtest::run_text(text, dir, stubtest::fake_module());
    ASSERT_TRUE(a.ok) << a.error;
    ASSERT_EQ(a.log_rows, b.log_rows);
    std::vector<double> distinct;
    for (size_t i = 0; i < a.log_rows.size(); ++i) {
        for (double v : a.log_rows[i]) {
            EXPECT_GE(v, -2.0);
            EXPECT_LE(v, 3.0);
        }
        if (distinct.empty() || distinct.back() != a.log_rows[i][0])
            distinct.push_back(a.log_rows[i][0]);
    }
    EXPECT_EQ(distinct.size(), 11u);  // intervals [0, 0.1), ..., [0.9, 1) and t = 1
    auto c = stubtest::run_text(
        "time 0 1\nblock f random lo=-2 hi=3 period=0.1 seed=8 width=2\n"
        "block log log\nconnect f -> log\n",
        dir, stubtest::fake_module());
    EXPECT_NE(a.log_rows.front(), c.log_rows.front());
}

// The same checks through the real libsinew with models/pendulum.osim (0.01 s).
TEST(StubhostSequence, RealLibraryPendulum) {
    const std::string module = stubtest::real_module();
    if (module.empty()) GTEST_SKIP() << "this build has no libsinew target";
    const std::string model = test::source_path("models/pendulum.osim");
    stubtest::AbiProbe abi(module);
    ASSERT_TRUE(abi.ok()) << "the module does not reach the C ABI";
    ASSERT_EQ(abi.load_error(model), "") << "libsinew cannot load " << model;
    const int nu = abi.num_inputs(model);
    const int nx = abi.num_states(model);
    ASSERT_GE(nu, 0);
    for (const char *solver : {"ode45", "ode4 fixed_step=1e-3", "ode15s"}) {
        auto dir = test::scratch_dir("stubhost_seq_pendulum");
        auto r = stubtest::run_text(diagram_text(model, solver, 0.01, nu), dir, module);
        ASSERT_TRUE(r.ok) << solver << ": " << r.error;
        auto majors = check_sequence(r.calls, 0, 0.01, nu > 0);
        EXPECT_EQ(static_cast<long>(majors.size()), r.result.stats.steps + 1) << solver;
        EXPECT_EQ(static_cast<int>(r.result.final_states.size()), nx);
        ASSERT_FALSE(r.log_rows.empty());
        for (double v : r.log_rows.back()) EXPECT_TRUE(std::isfinite(v));
        std::printf(
            "pendulum %s: %zu calls, %ld steps, %ld derivative calls, %d states, %d inputs\n",
            solver, r.calls.size(), r.result.stats.steps, r.result.stats.derivative_evals, nx, nu);
    }
}

// The logger writes numbers as printf's "%.15g" does, through a faster exact path for the usual
// magnitudes: the two agree on every value tried, across magnitudes, at the powers of ten and
// their neighbours, at rounding ties and on random bit patterns.
TEST(StubhostLogger, NumbersAreWrittenAsPrintfG15) {
    std::mt19937_64 random(11);
    std::vector<double> values = {0.0,
                                  -0.0,
                                  1.0,
                                  -1.0,
                                  0.5,
                                  2.5,
                                  1e-8,
                                  1e15,
                                  123456789012345.5,
                                  123456789012346.5,
                                  999999999999999.5,
                                  99999999999999.95,
                                  9.999999999999995e-5,
                                  0.1,
                                  1.0 / 3.0,
                                  2.0 / 3.0,
                                  std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::denorm_min(),
                                  std::numeric_limits<double>::max()};
    for (int k = -12; k <= 17; ++k) {
        double p = std::pow(10.0, k);
        for (double v = p, step = 0; step < 4; ++step, v = std::nextafter(v, 0.0))
            values.push_back(v);
        for (double v = p, step = 0; step < 4; ++step, v = std::nextafter(v, 1e300))
            values.push_back(v);
    }
    std::uniform_real_distribution<double> exponent(-12.0, 18.0), unit(0.0, 1.0);
    for (int i = 0; i < 1000000; ++i) {
        const double v = std::pow(10.0, exponent(random));
        values.push_back(unit(random) < 0.5 ? v : -v);
    }
    for (int i = 0; i < 200000; ++i) {  // whole numbers and halves near 15 digits
        const double whole = std::floor(unit(random) * 9e14) + 1e14;
        values.push_back(whole + 0.5);
        values.push_back((whole + 0.5) / 1e6);
    }
    for (int i = 0; i < 200000; ++i) {  // any bit pattern
        const std::uint64_t bits = random();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        values.push_back(v);
    }
    int mismatches = 0;
    for (double v : values) {
        char ours[40], theirs[40];
        *sinew::stub::format_g15(v, ours) = '\0';
        std::snprintf(theirs, sizeof theirs, "%.15g", v);
        if (std::strcmp(ours, theirs) != 0 && ++mismatches <= 5)
            ADD_FAILURE() << std::hexfloat << v << ": " << ours << " instead of " << theirs;
    }
    EXPECT_EQ(mismatches, 0) << "of " << values.size();
}

// The hosts' ControlSet reader keeps the file's order across both kinds of control.
TEST(StubhostControls, MixedControlLinearAndControlConstantInFileOrder) {
    const std::string path = test::scratch_dir("stub_controls") + "/mixed.xml";
    {
        std::ofstream f(path);
        auto linear = [&](const char *name, double v0, double v1) {
            f << "<ControlLinear name=\"" << name << "\"><x_nodes>"
              << "<ControlLinearNode><t>0</t><value>" << v0 << "</value></ControlLinearNode>"
              << "<ControlLinearNode><t>1</t><value>" << v1 << "</value></ControlLinearNode>"
              << "</x_nodes></ControlLinear>\n";
        };
        auto constant = [&](const char *name, double v) {
            f << "<ControlConstant name=\"" << name << "\"><value>" << v
              << "</value></ControlConstant>\n";
        };
        f << "<ControlSet name=\"c\"><objects>\n";
        linear("a", 0.0, 1.0);
        constant("b", 0.25);
        constant("c", 0.5);
        linear("d", 1.0, 0.0);
        linear("e", 0.2, 0.4);
        constant("f", 0.75);
        f << "</objects></ControlSet>\n";
    }
    const ControlSet set = read_controls_file(path);
    const char *names[] = {"a", "b", "c", "d", "e", "f"};
    const double at_half[] = {0.5, 0.25, 0.5, 0.5, 0.3, 0.75};
    ASSERT_EQ(set.size(), 6);
    for (int i = 0; i < 6; ++i) {
        EXPECT_EQ(set.controls[static_cast<size_t>(i)].name, names[i]);
        EXPECT_NEAR(set.value(i, 0.5), at_half[i], 1e-15) << names[i];
    }
}
