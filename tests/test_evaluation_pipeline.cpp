// The evaluation pipeline (src/plant/evaluation.h): its cache invalidates the stages that read
// a changed variable, and an instance that reuses stages across a sequence of changes (same x
// with new u; new speeds, same q; new muscle states only; new t; new q; an equilibrium at the
// same q) gives what a fresh instance gives at each point, bit for bit, on every
// implementation of the stages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "plant/evaluation.h"
#include "plant/instance.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "test_support.h"

using namespace sinew;

TEST(EvaluationCache, InvalidatesTheStagesThatReadAChangedVariable) {
    // Two coordinates, one muscle state, one input.
    EvaluationCache cache(2, 5, 1);
    std::vector<double> x = {0.1, 0.2, 0.3, 0.4, 0.5}, u = {0.6};
    const Stage all[] = {Stage::Positions, Stage::Velocities,    Stage::MusclesAndPaths,
                         Stage::Forces,    Stage::Accelerations, Stage::Outputs};
    auto validate_all = [&] {
        for (Stage s : all) cache.mark_valid(s);
    };
    auto valid_count = [&] {
        int n = 0;
        for (Stage s : all) n += cache.valid(s);
        return n;
    };
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), unsigned(kAllVariables));
    validate_all();
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), 0u);
    EXPECT_EQ(valid_count(), 6);

    u[0] = 0.7;  // inputs: positions and velocities stay
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), unsigned(kInputs));
    EXPECT_TRUE(cache.valid(Stage::Velocities));
    EXPECT_FALSE(cache.valid(Stage::MusclesAndPaths));
    EXPECT_EQ(valid_count(), 2);

    validate_all();
    x[4] = 0.55;  // a muscle state
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), unsigned(kMuscleStates));
    EXPECT_EQ(valid_count(), 2);

    validate_all();
    x[3] = -0.0;  // a speed; bitwise, so 0 and -0 differ
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), unsigned(kSpeeds));
    x[3] = 0.0;
    EXPECT_EQ(cache.load(0.0, x.data(), u.data()), unsigned(kSpeeds));
    EXPECT_TRUE(cache.valid(Stage::Positions));
    EXPECT_EQ(valid_count(), 1);

    validate_all();
    EXPECT_EQ(cache.load(0.5, x.data(), u.data()), unsigned(kTime));
    EXPECT_EQ(valid_count(), 0);

    validate_all();
    x[0] = 0.15;
    EXPECT_EQ(cache.load(0.5, x.data(), u.data()), unsigned(kCoordinates));
    EXPECT_EQ(valid_count(), 0);

    validate_all();
    cache.forget();
    EXPECT_EQ(valid_count(), 0);
    EXPECT_EQ(cache.load(0.5, x.data(), u.data()), unsigned(kAllVariables));
    for (Stage s : all) EXPECT_EQ(stage_reads(s) & kTime, unsigned(kTime)) << stage_name(s);
}

namespace {

struct Case {
    const char *name;
    const char *file;
    const char *options;
    EvaluationStages::Kind kind;
    bool in_reference = false;  // file is in the reference collection, not the project
};

const Case kCases[] = {
    {"arm26_own_kinematics", "models/arm26.osim", "", EvaluationStages::Kind::OwnTree},
    {"arm26_simbody_kinematics", "models/arm26.osim", "kinematics=simbody",
     EvaluationStages::Kind::TreeOnSimbodyKinematics},
    {"arm26_simbody", "models/arm26.osim", "dynamics=simbody", EvaluationStages::Kind::Simbody},
    // Constrained (PointOnLine, a locked coordinate) on own dynamics, on both kinematics.
    {"arm26_pole", "models/arm26_pole.osim", "", EvaluationStages::Kind::OwnTree},
    {"arm26_pole_simbody_kinematics", "models/arm26_pole.osim", "kinematics=simbody",
     EvaluationStages::Kind::TreeOnSimbodyKinematics},
    {"arm26_pole_simbody", "models/arm26_pole.osim", "dynamics=simbody",
     EvaluationStages::Kind::Simbody},
    // Function-based CustomJoints on own kinematics.
    {"gait10dof18musc", "models/gait10dof18musc.osim", "", EvaluationStages::Kind::OwnTree, true},
    {"pendulum", "models/pendulum.osim", "", EvaluationStages::Kind::OwnTree},
    {"double_pendulum_simbody", "models/double_pendulum.osim", "dynamics=simbody",
     EvaluationStages::Kind::Simbody},
};

// The plant with every output it offers selected (states, accelerations, muscle quantities,
// excitations, markers).
std::shared_ptr<const Plant> plant_with_every_output(const Case &c) {
    const ModelSpec spec =
        read_model_file(c.in_reference ? test::reference_path(c.file) : test::source_path(c.file));
    const std::string options = *c.options ? std::string(c.options) + ";" : "";
    const auto plain = Plant::build(spec, parse_load_options(c.options));
    std::string outputs = "outputs=";
    for (size_t i = 0; i < plain->available_outputs().size(); ++i)
        outputs += (i ? "," : "") + plain->available_outputs()[i].name;
    return Plant::build(spec, parse_load_options(options + outputs));
}

enum class Change { Coordinates, Inputs, Speeds, MuscleStates, Time, Equilibrium, Nothing };
const char *change_name(Change c) {
    static const char *names[] = {"new q",      "new u only", "new speeds, same q",
                                  "new z only", "new t only", "equilibrium at the same q",
                                  "nothing"};
    return names[static_cast<int>(c)];
}

// One point's results.
struct Results {
    Status derivatives = Status::Ok, outputs = Status::Ok;
    std::vector<double> xdot, y;
};

bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// A fresh instance's derivatives and another's outputs at (t, x, u).
Results fresh_results(const std::shared_ptr<const Plant> &plant, double t,
                      const std::vector<double> &x, const std::vector<double> &u) {
    Results r;
    r.xdot.assign(plant->num_states(), 0.0);
    r.y.assign(plant->outputs().size(), 0.0);
    Instance for_derivatives(plant), for_outputs(plant);
    r.derivatives = for_derivatives.derivatives(t, x.data(), u.data(), r.xdot.data());
    r.outputs = for_outputs.outputs(t, x.data(), u.data(), r.y.data());
    return r;
}

class PipelineCase : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(PipelineCase, ReusedStagesEqualAFreshInstanceBitForBit) {
    const Case &c = GetParam();
    if (c.in_reference) SINEW_REQUIRE_REFERENCE(c.file);
    const auto plant = plant_with_every_output(c);
    ASSERT_EQ(plant->stages().kind(), c.kind);
    const int nx = plant->num_states(), nu = plant->num_inputs(), nc = plant->num_coordinates();
    Instance reused(plant);
    std::vector<double> x0(nx), x(nx), u(nu, 0.2);
    ASSERT_EQ(reused.initial_states(0.0, x0.data()), Status::Ok);
    {
        Instance start(plant);  // muscles at equilibrium, on another instance
        ASSERT_LT(start.equilibrate(0.0, x0.data(), u.data()), Status::Discard) << start.message();
    }
    x = x0;
    const Change sequence[] = {Change::Coordinates,  Change::Inputs, Change::Speeds,
                               Change::MuscleStates, Change::Time,   Change::Nothing,
                               Change::Equilibrium,  Change::Inputs, Change::Coordinates,
                               Change::Speeds,       Change::Speeds, Change::MuscleStates};
    double t = 0.0;
    int points = 0, values = 0;
    for (int k = 0; k < static_cast<int>(std::size(sequence)); ++k) {
        const Change change = sequence[k];
        switch (change) {
            case Change::Coordinates:
                for (int i = 0; i < nc; ++i) x[i] = x0[i] + 0.05 * std::sin(k + i);
                break;
            case Change::Inputs:
                for (int i = 0; i < nu; ++i) u[i] = std::fmod(0.17 * k + 0.09 * i, 1.0);
                break;
            case Change::Speeds:
                for (int i = nc; i < 2 * nc; ++i) x[i] = 0.3 * std::cos(k + i);
                break;
            case Change::MuscleStates:
                for (int i = 2 * nc; i < nx; ++i) x[i] = x0[i] * (1.0 + 0.02 * std::sin(k + i));
                break;
            case Change::Time:
                t += 0.01;
                break;
            case Change::Equilibrium:
                ASSERT_LT(reused.equilibrate(t, x.data(), u.data()), Status::Discard)
                    << reused.message();
                break;
            case Change::Nothing:
                break;
        }
        Results r;
        r.xdot.assign(nx, 0.0);
        r.y.assign(plant->outputs().size(), 0.0);
        // Alternately outputs first (a host's minor step) and derivatives first.
        if (k % 2) {
            r.outputs = reused.outputs(t, x.data(), u.data(), r.y.data());
            r.derivatives = reused.derivatives(t, x.data(), u.data(), r.xdot.data());
        } else {
            r.derivatives = reused.derivatives(t, x.data(), u.data(), r.xdot.data());
            r.outputs = reused.outputs(t, x.data(), u.data(), r.y.data());
        }
        ASSERT_LT(r.derivatives, Status::Discard)
            << change_name(change) << ": " << reused.message();
        const Results fresh = fresh_results(plant, t, x, u);
        EXPECT_EQ(r.derivatives, fresh.derivatives) << change_name(change);
        EXPECT_EQ(r.outputs, fresh.outputs) << change_name(change);
        EXPECT_TRUE(same_bits(r.xdot, fresh.xdot))
            << c.name << " step " << k << ", " << change_name(change) << ": derivatives";
        EXPECT_TRUE(same_bits(r.y, fresh.y))
            << c.name << " step " << k << ", " << change_name(change) << ": outputs";
        ++points;
        values += nx + static_cast<int>(r.y.size());
    }
    std::printf("%-26s %d points, %d values compared bitwise\n", c.name, points, values);
    EXPECT_EQ(points, static_cast<int>(std::size(sequence)));
    EXPECT_GT(values, points * nx);  // outputs were compared too
}

INSTANTIATE_TEST_SUITE_P(Models, PipelineCase, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case> &i) { return i.param.name; });

// Markers on own kinematics come from Sinew's own body poses (no Simbody realize); they equal
// Simbody's findStationLocationInGround (dynamics=simbody) to rounding at moved poses.
TEST(EvaluationPipeline, OwnKinematicsMarkersEqualSimbodysToRounding) {
    constexpr double kTolerance = 1e-14;  // m, a few ulps of the ~0.5 m positions
    const ModelSpec spec = read_model_file(test::source_path("models/arm26_pole.osim"));
    const std::string markers = "outputs=wrist.x,wrist.y,wrist.z";
    const auto own = Plant::build(spec, parse_load_options(markers));
    const auto simbody = Plant::build(spec, parse_load_options("dynamics=simbody;" + markers));
    ASSERT_EQ(own->stages().kind(), EvaluationStages::Kind::OwnTree);
    Instance a(own), b(simbody);
    const int nx = own->num_states(), nc = own->num_coordinates();
    std::vector<double> x0(nx), x(nx), u(own->num_inputs(), 0.1), ya(3), yb(3);
    ASSERT_EQ(a.initial_states(0.0, x0.data()), Status::Ok);
    int compared = 0;
    for (int k = 0; k < 20; ++k) {
        x = x0;
        for (int i = 0; i < nc; ++i) x[i] += 0.3 * std::sin(1.7 * k + i);
        ASSERT_LT(a.outputs(0.0, x.data(), u.data(), ya.data()), Status::Discard) << a.message();
        ASSERT_LT(b.outputs(0.0, x.data(), u.data(), yb.data()), Status::Discard) << b.message();
        for (int i = 0; i < 3; ++i, ++compared) EXPECT_NEAR(ya[i], yb[i], kTolerance) << k;
    }
    EXPECT_EQ(compared, 60);
}
