// Sinew's own dynamics (src/plant/tree_dynamics.h), which evaluate the derivatives of
// unconstrained models, against Simbody's realize(Acceleration) (the load option
// dynamics=simbody) on every bundled and shared model, at states scattered around each model's
// default: they must agree to rounding. Both of Sinew's sources are checked: its own kinematics
// (the default on trees of pins, sliders, welds and function-based CustomJoints) and Simbody's
// (kinematics=simbody).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "io/model_reader.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"

using namespace sinew;

namespace {

struct Case {
    const char *name;
    std::string file;
    bool constrained;     // evaluated by Simbody either way
    bool own_kinematics;  // pins, sliders and welds only, no other forces
    std::string options;  // load options of every build
};

std::vector<Case> cases() {
    using test::reference_path;
    using test::source_path;
    return {
        {"arm26", source_path("models/arm26.osim"), false, true, ""},
        {"arm26_urdf", source_path("models/arm26.urdf"), false, true, ""},
        // A force input on the hand, at a point given in ground (its inputs follow the
        // excitations).
        {"arm26_external_force", source_path("models/arm26.osim"), false, true,
         "external_force=r_ulna_radius_hand@0.05,-0.3,0.1@ground"},
        // OpenSim's Forward test model: its CustomJoints turn about their third rotation axis,
        // built as pins all the same.
        {"arm26_forward_test", reference_path("opensim-core/HEAD/Forward/arm26.osim"), false, true,
         "thelen=deprecated"},
        {"pendulum", source_path("models/pendulum.osim"), false, true, ""},
        {"double_pendulum", source_path("models/double_pendulum.osim"), false, true, ""},
        // Constrained (own_constraints.h): the wrist on a line; the patella's couplers.
        {"arm26_pole", source_path("models/arm26_pole.osim"), false, true, ""},
        {"Tug_of_War_Millard", reference_path("models/Tug_of_War_Millard.osim"), false, true, ""},
        // Function-based CustomJoints (knees, the pelvis' six coordinates) on own kinematics.
        {"gait10dof18musc", reference_path("models/gait10dof18musc.osim"), false, true, ""},
        {"gait2392_millard", reference_path("models/gait2392_millard2012muscle.osim"), false, true,
         ""},
        {"leg6dof9musc", reference_path("models/leg6dof9musc.osim"), false, true, ""},
        // Contact forces (and point-on-line constraints): Simbody's path.
        {"bouncing_block", reference_path("models/bouncing_block.osim"), true, false, ""},
    };
}

class TreeDynamicsCase : public ::testing::TestWithParam<Case> {};

// The largest difference of `ours`'s derivatives from Simbody's over 40 scattered states.
double largest_difference(const Case &c, const std::shared_ptr<const Plant> &ours,
                          const std::shared_ptr<const Plant> &simbody) {
    Instance a(ours), b(simbody);
    const int nx = ours->num_states(), nu = ours->num_inputs();
    std::vector<double> x0(nx), x(nx), u(nu), xa(nx), xb(nx);
    EXPECT_EQ(a.initial_states(0.0, x0.data()), Status::Ok);
    std::vector<double> unused(nx);
    EXPECT_EQ(b.initial_states(0.0, unused.data()), Status::Ok);
    std::mt19937 random(7);
    std::normal_distribution<double> normal(0.0, 1.0);
    double worst = 0, largest = 0;
    int compared = 0;
    for (int k = 0; k < 40; ++k) {
        // Coordinates and speeds scattered by 0.2 of their size (or 0.2), muscle states by 5%.
        for (int i = 0; i < nx; ++i) {
            const double size = std::fabs(x0[i]) > 0.01 ? std::fabs(x0[i]) : 1.0;
            const bool skeleton = i < 2 * ours->num_coordinates();
            x[i] = x0[i] + (skeleton ? 0.2 : 0.05) * size * normal(random);
            if (!skeleton) x[i] = std::max(x[i], 0.5 * std::fabs(x0[i]));
        }
        for (int i = 0; i < nu; ++i) u[i] = std::fmod(0.37 * k + 0.11 * i, 1.0);
        const Status sa = a.derivatives(0.01 * k, x.data(), u.data(), xa.data());
        const Status sb = b.derivatives(0.01 * k, x.data(), u.data(), xb.data());
        EXPECT_EQ(sa >= Status::Discard, sb >= Status::Discard) << a.message() << b.message();
        if (sa >= Status::Discard || sb >= Status::Discard) continue;
        for (int i = 0; i < nx; ++i) {
            worst = std::max(worst, std::fabs(xa[i] - xb[i]));
            largest = std::max(largest, std::fabs(xb[i]));
        }
        ++compared;
    }
    std::printf("%-20s %2d states compared: largest difference %.2e, largest |xdot| %.2e\n", c.name,
                compared, worst, largest);
    EXPECT_GE(compared, 30);
    // Rounding in an O(n) recursion over up to 23 mobilities, relative to the largest rate.
    EXPECT_LE(worst, 1e-10 * (1.0 + largest));
    return worst;
}

}  // namespace

TEST_P(TreeDynamicsCase, DerivativesEqualSimbodysToRounding) {
    const Case &c = GetParam();
    SINEW_REQUIRE_REFERENCE(c.file);
    const ModelSpec spec = read_model_file(c.file);
    const std::string options = c.options.empty() ? "" : c.options + ";";
    const auto own = Plant::build(spec, parse_load_options(c.options));
    const auto simbody_kinematics =
        Plant::build(spec, parse_load_options(options + "kinematics=simbody"));
    const auto simbody = Plant::build(spec, parse_load_options(options + "dynamics=simbody"));
    EXPECT_EQ(own->has_direct_dynamics(), !c.constrained);
    EXPECT_EQ(own->has_own_kinematics(), c.own_kinematics);
    EXPECT_EQ(simbody_kinematics->has_direct_dynamics(), !c.constrained);
    EXPECT_FALSE(simbody_kinematics->has_own_kinematics());
    EXPECT_FALSE(simbody->has_direct_dynamics());
    std::printf("default (%s kinematics): ", c.own_kinematics ? "own" : "Simbody's");
    const double worst = largest_difference(c, own, simbody);
    if (c.constrained) {
        EXPECT_EQ(worst, 0.0);
    }
    if (c.own_kinematics) {
        std::printf("kinematics=simbody:   ");
        largest_difference(c, simbody_kinematics, simbody);
    }
}

INSTANTIATE_TEST_SUITE_P(Models, TreeDynamicsCase, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case> &i) { return i.param.name; });

// A body without mass or inertia on a moving joint makes the mass matrix singular: the call is
// DISCARD, naming the body (Simbody's path reports the non-finite rate instead).
TEST(TreeDynamics, SingularMassMatrixNamesTheBody) {
    ModelSpec spec = read_model_file(test::source_path("models/pendulum.osim"));
    spec.bodies[1].mass = 0;
    spec.bodies[1].inertia = {0, 0, 0, 0, 0, 0};
    const auto plant = Plant::build(spec, parse_load_options(""));
    ASSERT_TRUE(plant->has_direct_dynamics());
    Instance inst(plant);
    std::vector<double> x(plant->num_states()), xdot(plant->num_states(), 7.0);
    ASSERT_EQ(inst.initial_states(0.0, x.data()), Status::Ok);
    EXPECT_EQ(inst.derivatives(0.0, x.data(), nullptr, xdot.data()), Status::Discard);
    EXPECT_NE(inst.message().find("body '" + spec.bodies[1].name + "'"), std::string::npos)
        << inst.message();
    EXPECT_EQ(xdot[0], 7.0);  // untouched
}

// An acceleration output (NAME.acceleration) is the derivative's speed entry, bit for bit (arm26:
// Sinew's pass; arm26_pole: its constrained dynamics).
TEST(TreeDynamics, AccelerationOutputsEqualTheDerivatives) {
    for (const char *model : {"models/arm26.osim", "models/arm26_pole.osim"}) {
        const ModelSpec spec = read_model_file(test::source_path(model));
        std::string selection = "outputs=";
        for (size_t c = 0; c < spec.coordinates.size(); ++c)
            selection += (c ? "," : "") + spec.coordinates[c].name + ".acceleration";
        const auto plant = Plant::build(spec, parse_load_options(selection));
        const int nc = plant->num_coordinates(), nx = plant->num_states();
        ASSERT_EQ(static_cast<int>(plant->outputs().size()), nc);
        Instance inst(plant);
        std::vector<double> x(nx), xdot(nx), y(nc), u(plant->num_inputs(), 0.3);
        ASSERT_EQ(inst.initial_states(0.0, x.data()), Status::Ok);
        int compared = 0;
        for (int k = 0; k < 5; ++k) {
            x[0] += 0.05;
            x[nc] += 0.2;  // the first speed
            // Outputs first (as a host's minor step), then the derivatives at the same point.
            ASSERT_LT(inst.outputs(0.01 * k, x.data(), u.data(), y.data()), Status::Discard)
                << inst.message();
            ASSERT_LT(inst.derivatives(0.01 * k, x.data(), u.data(), xdot.data()), Status::Discard)
                << inst.message();
            for (int c = 0; c < nc; ++c) {
                EXPECT_EQ(y[c], xdot[nc + c]) << model << " coordinate " << c;
                ++compared;
            }
        }
        EXPECT_EQ(compared, 5 * nc);
    }
}
