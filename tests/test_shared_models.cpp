// Every model of ../shared/reference/models/ (OpenSim's example models): it loads; its moment
// arms equal -dL/dq; a 0.5 s forward run with constant excitation 0.2 completes at tolerance
// 1e-5; energy is conserved with muscles off and gravity on; leg6dof9musc's coordinate coupler
// holds during the run; gait10dof18musc's muscles balance the kinetic energy without gravity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "io/control_set.h"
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

struct SharedModel {
    const char *file;
    int muscles, actuators, coordinates;
};

const SharedModel kModels[] = {
    {"models/leg6dof9musc.osim", 9, 0, 7},
    {"models/gait10dof18musc.osim", 18, 0, 10},
    {"models/gait2392_millard2012muscle.osim", 92, 0, 23},
    {"models/Tug_of_War_Millard.osim", 2, 0, 1},
    {"models/double_pendulum.osim", 0, 2, 2},
};

std::string stem(const std::string &file) {
    std::string s = file.substr(file.find_last_of('/') + 1);
    return s.substr(0, s.find('.'));
}

std::shared_ptr<const Plant> load(const SharedModel &m, const std::string &options = "") {
    return Plant::build(read_model_file(test::reference_path(m.file)), parse_load_options(options));
}

// Sets the dependent coordinate of every coupler from its independent one.
void satisfy_couplers(const Plant &plant, std::vector<double> &q) {
    for (const auto &c : plant.spec().constraints)
        if (c.type == ConstraintType::CoordinateCoupler && c.enabled)
            q[c.dependent_coordinate] = c.coupler_function->value(q[c.independent_coordinates[0]]);
}

// Forward run of the model with every input held at `control`; with `speed` != 0 every
// coordinate starts at its default value with that speed (rad/s or m/s).
ForwardResult run(const SharedModel &m, const std::string &load_options, double control,
                  double tolerance, double final_time, const std::string &name, double speed = 0,
                  double constraint_tolerance = 0) {
    auto plant = load(m, load_options);
    ForwardOptions o;
    o.model_file = test::reference_path(m.file);
    o.load = parse_load_options(load_options);
    o.name = name;
    o.results_directory = test::scratch_dir("shared_models");
    o.final_time = final_time;
    o.tolerance = tolerance;
    o.quiet = true;
    o.precision = 17;  // full precision, for the energy and constraint checks
    o.equilibrate = plant->num_muscles() > 0;
    o.constraint_tolerance = constraint_tolerance;
    if (speed != 0) {
        Storage st;
        st.name = name + "_initial";
        st.labels.push_back("time");
        std::vector<double> row{0.0};
        for (const auto &c : plant->spec().coordinates) {
            st.labels.push_back(c.name);
            row.push_back(c.default_value);
        }
        for (const auto &c : plant->spec().coordinates) {
            st.labels.push_back(c.name + "_u");
            row.push_back(speed);
        }
        st.rows.push_back(row);
        o.states_file = o.results_directory + "/" + name + "_initial.sto";
        write_storage(o.states_file, st, kRoundTripPrecision);
    }
    if (plant->num_excitations() > 0) {
        std::vector<std::string> names(plant->input_names().begin(),
                                       plant->input_names().begin() + plant->num_excitations());
        o.controls_file = o.results_directory + "/" + name + "_controls.xml";
        write_constant_control_set(o.controls_file, name + "_controls", names,
                                   std::vector<double>(names.size(), control), 0.0, final_time);
    }
    return run_forward(o);
}

class SharedModels : public ::testing::TestWithParam<SharedModel> {};

}  // namespace

TEST_P(SharedModels, LoadsWithItsStatesAndEvaluates) {
    const SharedModel &m = GetParam();
    SINEW_REQUIRE_REFERENCE(m.file);
    auto plant = load(m);
    EXPECT_EQ(plant->num_muscles(), m.muscles);
    EXPECT_EQ(plant->num_actuators(), m.actuators);
    ASSERT_EQ(plant->num_coordinates(), m.coordinates);
    EXPECT_EQ(plant->num_inputs(), m.muscles + m.actuators);
    EXPECT_EQ(plant->num_states(), 2 * m.coordinates + 2 * m.muscles);
    for (int c = 0; c < m.coordinates; ++c) {
        const std::string &name = plant->spec().coordinates[c].name;
        EXPECT_EQ(plant->state_names()[c], name);
        EXPECT_EQ(plant->state_names()[m.coordinates + c], name + "_u");
    }
    // Inputs are named after their actuators, in ForceSet order.
    int k = 0;
    for (const auto &f : plant->spec().forces)
        if (f.applies_force) {
            EXPECT_EQ(plant->input_names()[k++], f.name);
        }
    Instance inst(plant);
    std::vector<double> x(plant->num_states()), xdot(plant->num_states()),
        u(plant->num_inputs(), 0.2);
    ASSERT_EQ(inst.initial_states(0.0, x.data()), Status::Ok) << inst.message();
    for (int c = 0; c < m.coordinates; ++c)
        EXPECT_EQ(x[c], plant->spec().coordinates[c].default_value) << plant->state_names()[c];
    ASSERT_EQ(inst.equilibrate(0.0, x.data(), u.data()), Status::Ok) << inst.message();
    ASSERT_EQ(inst.derivatives(0.0, x.data(), u.data(), xdot.data()), Status::Ok) << inst.message();
    for (int i = 0; i < plant->num_states(); ++i)
        EXPECT_TRUE(std::isfinite(xdot[i])) << plant->state_names()[i];
    std::printf("%s: %d states, %d inputs, %d muscles, %d other actuators\n", m.file,
                plant->num_states(), plant->num_inputs(), plant->num_muscles(),
                plant->num_actuators());
}

TEST_P(SharedModels, MomentArmsEqualMinusDLdqAtRandomPoses) {
    const SharedModel &m = GetParam();
    SINEW_REQUIRE_REFERENCE(m.file);
    auto plant = load(m);
    if (plant->num_muscles() == 0) {
        std::printf("%s: no muscles, no moment arms to check\n", m.file);
        return;
    }
    const int nc = plant->num_coordinates();
    const double h = 1e-6, tolerance = 1e-6;  // rad (or m); m
    // Conditional path points switch at their range ends: keep poses 1e-4 away from them.
    std::vector<std::pair<int, double>> switches;
    for (const auto &mu : plant->muscles())
        for (const auto &p : mu.path.spec().points)
            if (p.type == PathPointType::Conditional && p.coordinate >= 0) {
                switches.push_back({p.coordinate, p.range_min});
                switches.push_back({p.coordinate, p.range_max});
            }
    std::mt19937 rng(20);
    std::vector<double> q(nc), arms(nc);
    auto length_at = [&](SimTK::State &s, int mu) {
        plant->system().realize(s, SimTK::Stage::Velocity);
        double length = 0, speed = 0;
        plant->path_length_and_speed(s, mu, length, speed);
        return length;
    };
    double worst = 0;
    int compared = 0, rejected = 0;
    std::string worst_what;
    for (int pose = 0; pose < 20; ++pose) {
        bool near_switch = true;
        while (near_switch) {
            for (int c = 0; c < nc; ++c) {
                const auto &cs = plant->spec().coordinates[c];
                std::uniform_real_distribution<double> d(cs.range_min, cs.range_max);
                q[c] = d(rng);
            }
            satisfy_couplers(*plant, q);
            near_switch = false;
            for (const auto &[c, at] : switches) near_switch |= std::fabs(q[c] - at) < 1e-4;
            rejected += near_switch;
        }
        SimTK::State s = plant->default_state();
        for (int c = 0; c < nc; ++c) s.updQ()[plant->coordinate_q_index(c)] = q[c];
        for (int mu = 0; mu < plant->num_muscles(); ++mu) {
            plant->system().realize(s, SimTK::Stage::Velocity);
            plant->moment_arms(s, mu, arms.data());
            for (int c = 0; c < nc; ++c) {
                SimTK::State sp = s, sm = s;
                sp.updQ()[plant->coordinate_q_index(c)] = q[c] + h;
                sm.updQ()[plant->coordinate_q_index(c)] = q[c] - h;
                const double dLdq = (length_at(sp, mu) - length_at(sm, mu)) / (2 * h);
                const double err = std::fabs(arms[c] + dLdq);
                if (err > worst) {
                    worst = err;
                    worst_what = plant->muscles()[mu].model->name() + " about " +
                                 plant->spec().coordinates[c].name;
                }
                EXPECT_LT(err, tolerance) << plant->muscles()[mu].model->name() << " about "
                                          << plant->spec().coordinates[c].name << " at pose "
                                          << pose << ": r = " << arms[c] << ", -dL/dq = " << -dLdq;
                ++compared;
            }
        }
    }
    std::printf(
        "%s: moment arms vs -dL/dq, 20 poses (%d redrawn near switch points), %d "
        "compared, max |r + dL/dq| = %.2e m (%s), tolerance %.0e m\n",
        m.file, rejected, compared, worst, worst_what.c_str(), tolerance);
    EXPECT_EQ(compared, 20 * plant->num_muscles() * nc);
}

TEST_P(SharedModels, ForwardRunWithConstantExcitationCompletes) {
    const SharedModel &m = GetParam();
    SINEW_REQUIRE_REFERENCE(m.file);
    ForwardResult r = run(m, "", 0.2, 1e-5, 0.5, stem(m.file) + "_u02");
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_FALSE(r.states.rows.empty());
    EXPECT_NEAR(r.states.rows.back()[0], 0.5, 1e-12);
    for (const auto &row : r.states.rows)
        for (double v : row) ASSERT_TRUE(std::isfinite(v));
    std::printf(
        "%s: 0.5 s at tolerance 1e-5 with excitation 0.2: %d steps, %ld evaluations, "
        "%.2f s wall\n",
        m.file, r.steps, r.derivative_evaluations, r.wall_seconds);
    if (std::string(m.file) == "models/leg6dof9musc.osim") {
        // The knee's coordinate coupler holds along the run (forward tool's projection).
        auto plant = load(m);
        double worst = 0;
        int rows = 0;
        for (const auto &c : plant->spec().constraints) {
            if (c.type != ConstraintType::CoordinateCoupler) continue;
            for (const auto &row : r.states.rows) {
                const double dep = row[1 + c.dependent_coordinate];
                const double ind = row[1 + c.independent_coordinates[0]];
                worst = std::max(worst, std::fabs(dep - c.coupler_function->value(ind)));
                ++rows;
            }
        }
        std::printf(
            "  coordinate coupler: %d rows, max |q_dep - f(q_ind)| = %.2e rad "
            "(tolerance 1e-8)\n",
            rows, worst);
        ASSERT_GT(rows, 10);
        EXPECT_LT(worst, 1e-8);
    }
}

TEST_P(SharedModels, EnergyIsConservedWithMusclesOffAndGravityOn) {
    const SharedModel &m = GetParam();
    SINEW_REQUIRE_REFERENCE(m.file);
    // Gravity and workless joints and constraints only (other actuators held at control 0). A
    // tree at rest in uniform gravity falls rigidly: start every coordinate at 1 rad/s (or m/s)
    // so the joints move and exchange energy with gravity.
    ForwardResult r = run(m, "muscles=off", 0.0, 1e-8, 0.5, stem(m.file) + "_energy", 1.0);
    ASSERT_TRUE(r.ok) << r.message;
    auto plant = load(m, "muscles=off");
    Instance inst(plant);
    std::vector<double> u(plant->num_inputs(), 0.0);
    double e0 = 0, worst = 0, ke_max = 0;
    for (size_t i = 0; i < r.states.rows.size(); ++i) {
        const auto &row = r.states.rows[i];
        ASSERT_NE(inst.load(row[0], row.data() + 1, u.data(), SimTK::Stage::Dynamics),
                  Status::Error);
        const double ke = plant->system().calcKineticEnergy(inst.state());
        const double e = ke + plant->system().calcPotentialEnergy(inst.state());
        if (i == 0) e0 = e;
        worst = std::max(worst, std::fabs(e - e0));
        ke_max = std::max(ke_max, ke);
    }
    // Integrated at 1e-8 (relative, per step): allow 1e-5 of the energy exchanged, plus 1e-9 J.
    const double tolerance = 1e-5 * ke_max + 1e-9;
    std::printf(
        "%s: energy with muscles off over %zu rows: max |E - E0| = %.2e J, max KE = "
        "%.3e J (tolerance %.1e J)\n",
        m.file, r.states.rows.size(), worst, ke_max, tolerance);
    ASSERT_GT(r.states.rows.size(), 1u);
    if (ke_max < 1e-9) {
        // Gravity does no work along the model's degrees of freedom (a horizontal slider).
        std::printf("  nothing moves without muscles: the energy check is E = E0 only\n");
    }
    EXPECT_LT(worst, tolerance);
}

INSTANTIATE_TEST_SUITE_P(AllModels, SharedModels, ::testing::ValuesIn(kModels),
                         [](const ::testing::TestParamInfo<SharedModel> &info) {
                             return stem(info.param.file);
                         });

TEST(SharedModelsPower, Gait10dof18muscKineticEnergyRateEqualsMusclePowerWithoutGravity) {
    // Without gravity the muscles are the only forces: u . (M udot + c(q, u)) must equal the
    // sum of tension x shortening speed (moving path points included).
    const SharedModel m{"models/gait10dof18musc.osim", 18, 0, 10};
    SINEW_REQUIRE_REFERENCE(m.file);
    ForwardResult r = run(m, "gravity=0,0,0", 0.2, 1e-6, 0.3, "gait10_power");
    ASSERT_TRUE(r.ok) << r.message;
    auto plant = load(m, "gravity=0,0,0");
    const test::PowerBalance b = test::power_balance(plant, r.states, 3, 0.2);
    std::printf(
        "gait10dof18musc power balance: %d states, max |dKE/dt - P| = %.2e W, max |P| = "
        "%.2e W (tolerance 1e-6 |P|max)\n",
        b.compared, b.worst, b.scale);
    ASSERT_GT(b.compared, 10);
    ASSERT_GT(b.scale, 1e-2);
    EXPECT_LT(b.worst, 1e-6 * b.scale);
}
