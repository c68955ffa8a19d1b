// PathActuator and PathSpring against their definitions, and the model file's controllers
// (PrescribedController controls added to the inputs; other controllers refused, or dropped
// with controllers=off). The model: a 1 kg block on a slider along ground x (coordinate x),
// no gravity, with a straight path from a ground point at height h above the slider's line to
// the block's origin, so that L(x) = sqrt(x^2 + h^2) and dL/dx = x / L. A path tension T then
// accelerates the block by -T x / (m L).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "model/error.h"
#include "muscle/schutte1993_muscle.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"

using namespace sinew;

namespace {

constexpr double kHeight = 0.3;  // m, the ground anchor above the slider line

std::string block_model(const std::string &forces, const std::string &controllers = "") {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">"
           "<Model name=\"block\"><Ground name=\"ground\" /><gravity>0 0 0</gravity>"
           "<BodySet name=\"bodyset\"><objects><Body name=\"b\"><mass>1</mass><mass_center>0 0 "
           "0</mass_center><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>"
           "<JointSet name=\"jointset\"><objects><SliderJoint name=\"j\"><socket_parent_frame>"
           "/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>"
           "<coordinates><Coordinate name=\"x\"><default_value>0.4</default_value><range>-10 10"
           "</range></Coordinate></coordinates></SliderJoint></objects></JointSet>"
           "<ControllerSet name=\"controllerset\"><objects>" +
           controllers + "</objects></ControllerSet><ForceSet name=\"forceset\"><objects>" +
           forces + "</objects></ForceSet></Model></OpenSimDocument>\n";
}

std::string path_xml() {
    return "<GeometryPath name=\"path\"><PathPointSet><objects><PathPoint name=\"anchor\">"
           "<socket_parent_frame>/ground</socket_parent_frame><location>0 " +
           std::to_string(kHeight) +
           " 0</location></PathPoint><PathPoint name=\"hook\"><socket_parent_frame>/bodyset/b"
           "</socket_parent_frame><location>0 0 0</location></PathPoint></objects>"
           "</PathPointSet></GeometryPath>";
}

const std::string kActuator = "<PathActuator name=\"cable\"><optimal_force>40</optimal_force>" +
                              path_xml() + "</PathActuator>";
const std::string kSpring =
    "<PathSpring name=\"band\"><resting_length>0.35</resting_length>"
    "<stiffness>500</stiffness><dissipation>0.2</dissipation>" +
    path_xml() + "</PathSpring>";

std::shared_ptr<const Plant> build(const std::string &text, const std::string &name,
                                   const std::string &options = "") {
    const std::string path =
        test::write_scratch_file(test::scratch_dir("forces_and_controllers"), name + ".osim", text);
    return Plant::build(read_model_file(path), parse_load_options(options));
}

std::string error_of(const std::string &text, const std::string &name,
                     const std::string &options = "") {
    try {
        build(text, name, options);
    } catch (const Error &e) {
        return e.what();
    }
    return "(no error)";
}

// A state (x, xdot) and control for case i of 10, spread over both sides of x = 0 and over
// slack and stretched spring lengths.
void case_state(int i, double &x, double &v, double &control) {
    x = -0.6 + 0.13 * i;
    v = 0.7 * std::sin(1.3 * i + 0.2);
    control = -0.5 + 0.17 * i;  // PathActuator controls are not bounded to [0, 1]
}

struct Evaluation {
    double acceleration = 0, tension = 0, length = 0, speed = 0;
};

Evaluation evaluate(const std::shared_ptr<const Plant> &plant, double t, double x, double v,
                    const std::vector<double> &u, const std::string &name) {
    Instance inst(plant);
    std::vector<double> state(plant->num_states(), 0.0), xdot(plant->num_states());
    state[0] = x;
    state[1] = v;
    EXPECT_EQ(inst.derivatives(t, state.data(), u.data(), xdot.data()), Status::Ok)
        << inst.message();
    Evaluation e;
    e.acceleration = xdot[1];
    const auto &outs = plant->available_outputs();
    for (size_t k = 0; k < outs.size(); ++k) {
        if (outs[k].kind != OutputKind::MuscleQuantity) continue;
        const double value = outs[k].field == static_cast<int>(MuscleField::TendonForce)
                                 ? plant->muscle_outputs(inst.state(), outs[k].index).tendon_force
                             : outs[k].field == static_cast<int>(MuscleField::Length)
                                 ? plant->muscle_path_length(inst.state(), outs[k].index)
                                 : plant->muscle_path_speed(inst.state(), outs[k].index);
        if (outs[k].name == name + ".tension") e.tension = value;
        if (outs[k].name == name + ".length") e.length = value;
        if (outs[k].name == name + ".lengthening_speed") e.speed = value;
    }
    return e;
}

}  // namespace

namespace {

// PathActuator tension and generalized force at 10 states, on the plant built with `options`.
void check_path_actuator(const char *options) {
    SCOPED_TRACE(options);
    auto plant = build(block_model(kActuator), "actuator", options);
    ASSERT_EQ(plant->num_inputs(), 1);
    EXPECT_EQ(plant->input_names()[0], "cable");
    EXPECT_FALSE(plant->input_is_excitation(0));
    const double kTolerance = 1e-12;  // relative to the force scale 40 N
    int compared = 0;
    double worst = 0;
    for (int i = 0; i < 10; ++i) {
        double x, v, control;
        case_state(i, x, v, control);
        const Evaluation e = evaluate(plant, 0.0, x, v, {control}, "cable");
        const double L = std::sqrt(x * x + kHeight * kHeight);
        const double tension = 40.0 * control;
        const double generalized_force = -tension * x / L;  // tension times moment arm -dL/dx
        EXPECT_NEAR(e.length, L, 1e-14);
        EXPECT_NEAR(e.speed, x * v / L, 1e-14);
        EXPECT_NEAR(e.tension, tension, kTolerance * 40);
        EXPECT_NEAR(e.acceleration, generalized_force, kTolerance * 40) << "case " << i;
        worst = std::max(worst, std::fabs(e.acceleration - generalized_force));
        ++compared;
    }
    std::printf(
        "PathActuator (%s): %d states, largest generalized-force error %.2e N (tolerance "
        "%.0e)\n",
        *options ? options : "defaults", compared, worst, kTolerance * 40);
    EXPECT_EQ(compared, 10);
}

}  // namespace

TEST(PathForces, PathActuatorTensionIsOptimalForceTimesControlAlongItsPath) {
    // Sinew's own kinematics (the default), Simbody's kinematics, Simbody's dynamics.
    for (const char *options : {"", "kinematics=simbody", "dynamics=simbody"})
        check_path_actuator(options);
}

TEST(PathForces, PathSpringForceIsStiffnessTimesStretchWithDissipation) {
    auto plant = build(block_model(kSpring), "spring");
    ASSERT_EQ(plant->num_inputs(), 0);
    const double kTolerance = 1e-12;  // relative to the largest tension
    int compared = 0, slack = 0;
    double worst = 0;
    for (int i = 0; i < 10; ++i) {
        double x, v, control;
        case_state(i, x, v, control);
        const Evaluation e = evaluate(plant, 0.0, x, v, {}, "band");
        // OpenSim's PathSpring: k * max(0, L - L0) * (1 + d * dL/dt).
        const double L = std::sqrt(x * x + kHeight * kHeight), Ldot = x * v / L;
        const double stretch = std::max(0.0, L - 0.35);
        const double tension = 500.0 * stretch * (1.0 + 0.2 * Ldot);
        slack += stretch == 0.0;
        EXPECT_NEAR(e.tension, tension, kTolerance * 500 * 0.5);
        EXPECT_NEAR(e.acceleration, -tension * x / L, kTolerance * 500 * 0.5) << "case " << i;
        worst = std::max(worst, std::fabs(e.acceleration + tension * x / L));
        ++compared;
    }
    std::printf("PathSpring: %d states (%d slack), largest generalized-force error %.2e N\n",
                compared, slack, worst);
    EXPECT_EQ(compared, 10);
    EXPECT_GT(slack, 0);  // both sides of the resting length were visited
    EXPECT_LT(slack, compared);
}

TEST(PathForces, PathSpringNeedsItsProperties) {
    const std::string text = block_model(
        "<PathSpring name=\"band\"><stiffness>500</stiffness><dissipation>0.2"
        "</dissipation>" +
        path_xml() + "</PathSpring>");
    EXPECT_NE(error_of(text, "no_rest").find("PathSpring 'band': resting_length is missing"),
              std::string::npos)
        << error_of(text, "no_rest");
}

namespace {
// A PrescribedController driving the cable with 0.25 + 0.5 t (a LinearFunction of time).
const char *kPrescribed =
    "<PrescribedController name=\"pull\"><enabled>true</enabled><actuator_list>cable"
    "</actuator_list><FunctionSet name=\"ControlFunctions\"><objects><LinearFunction "
    "name=\"cable\"><coefficients>0.5 0.25</coefficients></LinearFunction></objects>"
    "</FunctionSet></PrescribedController>";
}  // namespace

TEST(Controllers, PrescribedControllerControlsAddToTheInputs) {
    auto plant = build(block_model(kActuator, kPrescribed), "prescribed");
    ASSERT_TRUE(plant->has_controller_controls());
    int compared = 0;
    for (int i = 0; i < 10; ++i) {
        double x, v, control;
        case_state(i, x, v, control);
        const double t = 0.1 * i;
        const Evaluation e = evaluate(plant, t, x, v, {control}, "cable");
        const double tension = 40.0 * (control + 0.25 + 0.5 * t);  // host input + controller
        const double L = std::sqrt(x * x + kHeight * kHeight);
        EXPECT_NEAR(e.tension, tension, 1e-12 * 40) << "case " << i;
        EXPECT_NEAR(e.acceleration, -tension * x / L, 1e-12 * 40) << "case " << i;
        ++compared;
    }
    EXPECT_EQ(compared, 10);
    // A disabled controller does nothing, as in OpenSim.
    std::string disabled = kPrescribed;
    disabled.replace(disabled.find("true"), 4, "false");
    auto off = build(block_model(kActuator, disabled), "prescribed_disabled");
    EXPECT_FALSE(off->has_controller_controls());
    EXPECT_NEAR(evaluate(off, 0.5, 0.2, 0.0, {0.1}, "cable").tension, 4.0, 1e-12);
}

TEST(Controllers, PrescribedControllerNamesMustMatch) {
    std::string wrong = kPrescribed;
    wrong.replace(wrong.find("cable</actuator_list>"), 5, "winch");
    const std::string e = error_of(block_model(kActuator, wrong), "wrong_actuator");
    EXPECT_NE(
        e.find("PrescribedController 'pull': actuator 'winch' is not in the model's ForceSet"),
        std::string::npos)
        << e;
    std::string two = kPrescribed;
    two.replace(two.find("cable</actuator_list>"), 5, "cable cable");
    const std::string e2 = error_of(block_model(kActuator, two), "two_actuators");
    EXPECT_NE(e2.find("has 1 control functions for 2 actuators"), std::string::npos) << e2;
}

TEST(Controllers, OtherControllersAreRefusedUnlessDroppedWithControllersOff) {
    const std::string reflex =
        "<ToyReflexController name=\"reflexes\"><enabled>true</enabled><actuator_list>cable"
        "</actuator_list><gain>0.85</gain></ToyReflexController>";
    const std::string text = block_model(kActuator, reflex + kPrescribed);
    const std::string e = error_of(text, "reflex");
    EXPECT_NE(e.find("ToyReflexController 'reflexes': this controller type is not supported"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("controllers=off"), std::string::npos) << e;
    // controllers=off drops every controller of the file, each named in a warning.
    auto plant = build(text, "reflex_off", "controllers=off");
    EXPECT_FALSE(plant->has_controller_controls());
    int dropped = 0;
    for (const std::string &w : plant->warnings())
        if (w.find("dropped (load option controllers=off)") != std::string::npos) ++dropped;
    EXPECT_EQ(dropped, 2);
    EXPECT_NEAR(evaluate(plant, 0.5, 0.2, 0.0, {0.1}, "cable").tension, 4.0, 1e-12);
    // controllers=prescribed keeps the PrescribedController and drops the other one.
    auto kept = build(text, "reflex_prescribed", "controllers=prescribed");
    ASSERT_TRUE(kept->has_controller_controls());
    ASSERT_EQ(kept->warnings().size(), 1u);
    EXPECT_NE(kept->warnings()[0].find("ToyReflexController 'reflexes': dropped"),
              std::string::npos);
    EXPECT_NEAR(evaluate(kept, 0.5, 0.2, 0.0, {0.1}, "cable").tension, 40.0 * (0.1 + 0.5), 1e-12);
    EXPECT_NE(error_of(text, "bad_option", "controllers=maybe")
                  .find("controllers must be on, off or prescribed, got 'maybe'"),
              std::string::npos);
}

TEST(ModelFiles, WristLoadsItsSchutteMusclesWithTheFilesCurves) {
    const std::string model = test::reference_path("models/wrist.osim");
    if (!std::ifstream(model)) {
        std::printf("needs %s (../shared/reference)\n", model.c_str());
        std::exit(77);
    }
    auto plant = Plant::build(read_model_file(model), LoadOptions{});
    ASSERT_EQ(plant->num_muscles(), 25);
    SimTK::State s = plant->default_state();
    plant->system().realize(s, SimTK::Stage::Velocity);
    int evaluated = 0;
    for (int m = 0; m < plant->num_muscles(); ++m) {
        const auto *schutte =
            dynamic_cast<const muscle::Schutte1993Muscle *>(plant->muscles()[m].model.get());
        ASSERT_NE(schutte, nullptr) << m;
        // The file's active curve is 0 below 0.4 optimal lengths (to the spline's 1e-4 ripple);
        // the class default is not.
        EXPECT_LT(std::fabs(schutte->params().active_force_length->value(0.3)), 1e-3);
        EXPECT_GT(muscle::schutte_default_active_curve()->value(0.3), 0.1);
        ASSERT_TRUE(schutte->params().passive_force_length != nullptr);
        double length = 0, speed = 0;
        plant->path_length_and_speed(s, m, length, speed);
        double z[2] = {0.2, schutte->optimal_fiber_length()}, zdot[2];
        schutte->equilibrate(z, 0.2, length, speed);
        muscle::MuscleOutputs out;
        ASSERT_EQ(schutte->evaluate(z, 0.2, length, speed, out, zdot), muscle::EvalStatus::Ok);
        EXPECT_TRUE(std::isfinite(out.tendon_force) && out.tendon_force >= 0) << m;
        EXPECT_TRUE(std::isfinite(zdot[0]) && std::isfinite(zdot[1])) << m;
        ++evaluated;
    }
    EXPECT_EQ(evaluated, 25);
}
