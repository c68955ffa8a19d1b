// Sinew's own dynamics on constrained models and function-based CustomJoints (issue 23, items
// 1 and 2: src/plant/own_constraints.h, function_joint_kinematics.h) against Simbody's
// realize(Acceleration) (dynamics=simbody), and on Simbody's kinematics (kinematics=simbody)
// against the same: 100 states a model, positions scattered around the default pose and
// projected onto the constraints (Simbody's projection, where it converges), speeds random and
// left off the velocity constraints, muscle states scattered. The speeds' derivatives and the
// muscle states' derivatives must agree to 1e-10 of the largest of their kind at that state.
// A second suite adds constraints the shipped models lack (a point, a distance and a moving
// line between moving bodies, one locked coordinate of a six-coordinate joint, a redundant
// point on a planar pendulum).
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
    bool own_kinematics;  // expected of the default build (own dynamics always)
    std::string options;
};

std::vector<Case> cases() {
    using test::reference_path;
    using test::source_path;
    return {
        {"arm26_pole", source_path("models/arm26_pole.osim"), true, ""},
        {"leg6dof9musc", reference_path("models/leg6dof9musc.osim"), true, ""},
        // Couplers and locked coordinates, universal joints, point and torque actuators.
        {"Rajagopal2016", reference_path("models/Rajagopal2016.osim"), true, ""},
        {"gait10dof18musc", reference_path("models/gait10dof18musc.osim"), true, ""},
        {"gait2392_millard", reference_path("models/gait2392_millard2012muscle.osim"), true, ""},
        {"gait2354", reference_path("models/gait2354_simbody.osim"), true, ""},
        {"Hamner2010", reference_path("models/FullBodyModel_Hamner2010_v2_0.osim"), true, ""},
        {"subject01_path_actuator",
         reference_path("models/subject01_metabolics_path_actuator.osim"), true, ""},
    };
}

struct Agreement {
    int compared = 0;
    double speeds = 0, muscles = 0;  // largest difference relative to the largest of its kind
};

// The states of the comparison: positions scattered by 0.1 (of their size, or 0.1) and
// projected, speeds N(0, 1), muscle states scattered by 5% (at least half their default).
std::vector<std::vector<double>> scattered_states(const std::shared_ptr<const Plant> &plant,
                                                  int count) {
    Instance projector(plant);
    const int nx = plant->num_states(), nc = plant->num_coordinates();
    std::vector<double> x0(nx);
    EXPECT_EQ(projector.initial_states(0.0, x0.data()), Status::Ok);
    std::mt19937 random(23);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<std::vector<double>> states;
    int unprojected = 0;
    for (int k = 0; k < count; ++k) {
        std::vector<double> x(x0);
        for (int i = 0; i < nc; ++i) {
            const double size = std::fabs(x0[i]) > 0.01 ? std::fabs(x0[i]) : 1.0;
            x[i] += 0.1 * size * normal(random);
        }
        const double t = 0.01 * k;
        // Simbody's projection stalls short of 1e-12 on some constraints (the distance between
        // the feet, at 1e-5 to 1e-3): such a state is compared where it is, as the equations
        // agree off the constraints too.
        std::vector<double> projected(x);
        if (projector.project(t, projected.data(), 1e-12, 1e-12) == Status::Ok)
            x = projected;
        else
            ++unprojected;
        for (int i = nc; i < 2 * nc; ++i) x[i] = normal(random);
        for (int i = 2 * nc; i < nx; ++i)
            x[i] = std::max(x0[i] * (1.0 + 0.05 * normal(random)), 0.5 * std::fabs(x0[i]));
        states.push_back(x);
    }
    if (unprojected > 0)
        std::printf("(%d of %d states left where Simbody's projection stalled)\n", unprojected,
                    count);
    return states;
}

Agreement compare(const std::shared_ptr<const Plant> &ours,
                  const std::shared_ptr<const Plant> &simbody,
                  const std::vector<std::vector<double>> &states) {
    Instance a(ours), b(simbody);
    const int nx = ours->num_states(), nc = ours->num_coordinates(), nu = ours->num_inputs();
    std::vector<double> u(nu), xa(nx), xb(nx);
    Agreement result;
    for (size_t k = 0; k < states.size(); ++k) {
        const std::vector<double> &x = states[k];
        for (int i = 0; i < nu; ++i) u[i] = std::fmod(0.37 * k + 0.11 * i, 1.0);
        const double t = 0.01 * k;
        const Status sa = a.derivatives(t, x.data(), u.data(), xa.data());
        const Status sb = b.derivatives(t, x.data(), u.data(), xb.data());
        EXPECT_EQ(sa >= Status::Discard, sb >= Status::Discard) << a.message() << b.message();
        if (sa >= Status::Discard || sb >= Status::Discard) continue;
        for (int i = 0; i < nc; ++i) EXPECT_EQ(xa[i], xb[i]) << "qdot " << i;
        auto relative = [&](int from, int to) {
            double largest = 0, worst = 0;
            for (int i = from; i < to; ++i) {
                largest = std::max(largest, std::fabs(xb[i]));
                worst = std::max(worst, std::fabs(xa[i] - xb[i]));
            }
            return worst / std::max(1.0, largest);
        };
        result.speeds = std::max(result.speeds, relative(nc, 2 * nc));
        result.muscles = std::max(result.muscles, relative(2 * nc, nx));
        ++result.compared;
    }
    return result;
}

class OwnConstrainedDynamics : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(OwnConstrainedDynamics, AgreesWithSimbodyAtHundredStates) {
    const Case &c = GetParam();
    SINEW_REQUIRE_REFERENCE(c.file);
    const ModelSpec spec = read_model_file(c.file);
    const std::string options = c.options.empty() ? "" : c.options + ";";
    const auto own = Plant::build(spec, parse_load_options(c.options));
    const auto simbody_kinematics =
        Plant::build(spec, parse_load_options(options + "kinematics=simbody"));
    const auto simbody = Plant::build(spec, parse_load_options(options + "dynamics=simbody"));
    ASSERT_TRUE(own->has_direct_dynamics());
    EXPECT_EQ(own->has_own_kinematics(), c.own_kinematics);
    ASSERT_TRUE(simbody_kinematics->has_direct_dynamics());
    ASSERT_FALSE(simbody->has_direct_dynamics());
    const auto states = scattered_states(simbody, 100);
    ASSERT_EQ(states.size(), 100u);
    const double tolerance = 1e-10;
    for (const auto &[label, plant] : {std::make_pair("default", own),
                                       std::make_pair("kinematics=simbody", simbody_kinematics)}) {
        const Agreement r = compare(plant, simbody, states);
        std::printf(
            "%-24s %-19s %3d states (%d constraint equations): udot %.2e, muscle states "
            "%.2e (relative; tolerance %.0e)\n",
            c.name, label, r.compared, own->num_constraints(), r.speeds, r.muscles, tolerance);
        EXPECT_GE(r.compared, 95) << label;
        EXPECT_LE(r.speeds, tolerance) << label;
        EXPECT_LE(r.muscles, tolerance) << label;
    }
}

INSTANTIATE_TEST_SUITE_P(Models, OwnConstrainedDynamics, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case> &i) { return i.param.name; });

namespace {

// A constraint added to a model: its kind and two bodies, the points placed where the
// default pose already satisfies it (so that the projection lands near that pose).
struct AddedConstraint {
    const char *name;
    std::string file;
    ConstraintType type;
    std::string body1, body2;  // body2 empty: a locked coordinate named by `coordinate`
    std::string coordinate;
};

std::vector<AddedConstraint> added_constraints() {
    using test::reference_path;
    using test::source_path;
    const std::string gait = reference_path("models/gait10dof18musc.osim");
    return {
        // Between moving bodies whose common ancestor (the pelvis) moves: Simbody's ancestor
        // frame terms.
        {"point_between_feet", gait, ConstraintType::Point, "calcn_r", "calcn_l", ""},
        {"distance_between_feet", gait, ConstraintType::ConstantDistance, "calcn_r", "calcn_l", ""},
        {"point_on_line_on_pelvis", gait, ConstraintType::PointOnLine, "pelvis", "calcn_r", ""},
        {"locked_pelvis_tx", gait, ConstraintType::Weld, "", "", "pelvis_tx"},
        // A planar pendulum's tip held at a point: three equations, one redundant (z).
        {"pendulum_tip_held", source_path("models/double_pendulum.osim"), ConstraintType::Point,
         "ground", "link2", ""},
    };
}

int body_named(const ModelSpec &spec, const std::string &name) {
    for (size_t b = 0; b < spec.bodies.size(); ++b)
        if (spec.bodies[b].name == name) return static_cast<int>(b);
    ADD_FAILURE() << "no body " << name;
    return 0;
}

// The constraint placed at the default pose of the unconstrained model.
ModelSpec with_constraint(const AddedConstraint &c) {
    ModelSpec spec = read_model_file(c.file);
    if (!c.coordinate.empty()) {
        for (auto &coordinate : spec.coordinates)
            if (coordinate.name == c.coordinate) coordinate.locked = true;
        return spec;
    }
    const auto free = Plant::build(spec, parse_load_options(""));
    SimTK::State s = free->default_state();
    free->system().realize(s, SimTK::Stage::Position);
    ConstraintSpec k;
    k.name = c.name;
    k.type = c.type;
    k.body1 = body_named(spec, c.body1);
    k.body2 = body_named(spec, c.body2);
    auto pose = [&](int body) {
        return free->matter().getMobilizedBody(free->body_mobod(body)).getBodyTransform(s);
    };
    const SimTK::Transform X1 = pose(k.body1), X2 = pose(k.body2);
    const SimTK::Vec3 point2 = c.type == ConstraintType::ConstantDistance
                                   ? SimTK::Vec3(0)
                                   : SimTK::Vec3(0.05, -0.1, 0.02);  // off body 2's origin
    const SimTK::Vec3 in_ground = X2 * point2;
    const SimTK::Vec3 point1 =
        c.type == ConstraintType::ConstantDistance ? SimTK::Vec3(0) : ~X1 * in_ground;
    for (int i = 0; i < 3; ++i) {
        k.point1[i] = point1[i];
        k.point2[i] = point2[i];
    }
    k.distance = (X2.p() - X1.p()).norm();
    k.line_direction = {0, 1, 0};
    spec.constraints.push_back(k);
    return spec;
}

class AddedConstraintCase : public ::testing::TestWithParam<AddedConstraint> {};

}  // namespace

TEST_P(AddedConstraintCase, AgreesWithSimbodyAtHundredStates) {
    const AddedConstraint &c = GetParam();
    SINEW_REQUIRE_REFERENCE(c.file);
    const ModelSpec spec = with_constraint(c);
    const auto own = Plant::build(spec, parse_load_options(""));
    const auto simbody = Plant::build(spec, parse_load_options("dynamics=simbody"));
    ASSERT_TRUE(own->has_direct_dynamics());
    ASSERT_GT(own->num_constraints(), 0);
    const auto states = scattered_states(simbody, 100);
    ASSERT_EQ(states.size(), 100u);
    const double tolerance = 1e-10;
    const Agreement r = compare(own, simbody, states);
    std::printf(
        "%-24s %3d states (%d constraint equations): udot %.2e, muscle states %.2e "
        "(relative; tolerance %.0e)\n",
        c.name, r.compared, own->num_constraints(), r.speeds, r.muscles, tolerance);
    EXPECT_GE(r.compared, 95);
    EXPECT_LE(r.speeds, tolerance);
    EXPECT_LE(r.muscles, tolerance);
}

INSTANTIATE_TEST_SUITE_P(Constraints, AddedConstraintCase, ::testing::ValuesIn(added_constraints()),
                         [](const ::testing::TestParamInfo<AddedConstraint> &i) {
                             return i.param.name;
                         });

// A Weld constraint is not one of OwnConstraints': the plant keeps Simbody's realize, whose
// derivatives it returns.
TEST(OwnConstrainedDynamicsScope, WeldConstraintKeepsSimbodysPath) {
    ModelSpec spec = read_model_file(test::source_path("models/double_pendulum.osim"));
    ConstraintSpec weld;
    weld.name = "tip_welded";
    weld.type = ConstraintType::Weld;
    weld.body1 = 0;
    weld.body2 = body_named(spec, "link2");
    spec.constraints.push_back(weld);
    const auto plant = Plant::build(spec, parse_load_options(""));
    EXPECT_FALSE(plant->has_direct_dynamics());
    EXPECT_GT(plant->num_constraints(), 0);
    Instance inst(plant);
    std::vector<double> x(plant->num_states()), xdot(plant->num_states());
    ASSERT_EQ(inst.initial_states(0.0, x.data()), Status::Ok);
    EXPECT_LT(inst.derivatives(0.0, x.data(), nullptr, xdot.data()), Status::Discard)
        << inst.message();
}
