// Millard2012EquilibriumMuscle on real model files: every Millard muscle of
// gait2392_millard2012muscle.osim, gait10dof18musc.osim and Tug_of_War_Millard.osim is built
// from the reader's properties and brought to fiber equilibrium at a plausible path length
// (l_opt cos(phi_opt) + l_ts, scaled a little so the tendon carries load; the real path
// lengths come with the plant test). Equilibrium must converge, balance the tendon force with
// the fiber force along the tendon, and give zero fiber velocity when the path is still.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "io/osim_reader.h"
#include "model/model_spec.h"
#include "muscle/millard2012_muscle.h"
#include "muscle/muscle_model.h"
#include "test_support.h"

using namespace sinew;
using namespace sinew::muscle;

namespace {

void check_model(const std::string &file, int expected_muscles, int &checked) {
    const ModelSpec spec = read_osim_file(test::reference_path(file));
    checked = 0;
    for (const ForceSpec &fs : spec.forces) {
        if (fs.type != "Millard2012EquilibriumMuscle") continue;
        SCOPED_TRACE(file + ": " + fs.name);
        MusclePtr base;
        ASSERT_NO_THROW(base = make_muscle(fs, MuscleBuildOptions{}));
        auto m = std::dynamic_pointer_cast<const Millard2012Muscle>(base);
        ASSERT_TRUE(m);
        const double lopt = m->optimal_fiber_length(), tsl = m->tendon_slack_length();
        const double pen = m->params().pennation_angle_at_optimal;
        const double fiso = m->max_isometric_force();
        for (double scale : {1.0, 1.02}) {
            const double lmt = scale * (lopt * std::cos(pen) + tsl);
            double z[2];
            m->default_states(z);
            const int nz = m->num_states();
            ASSERT_NO_THROW(m->equilibrate(z, z[0], lmt, 0.0));
            const auto r = m->solve_equilibrium(m->clamp_activation(z[0]), lmt, 0.0);
            EXPECT_EQ(r.status, Millard2012Muscle::EquilibriumStatus::Converged);
            MuscleOutputs out;
            double zdot[2];
            ASSERT_EQ(m->evaluate(z, z[0], lmt, 0.0, out, zdot), EvalStatus::Ok);
            // Balance at zero fiber velocity, from the curves (equilibrium tolerance 1e-8 F_max).
            const double lceN = out.fiber_length / lopt;
            const double a = out.activation;
            const double static_fiber = fiso *
                                        (a * m->active_force_length_curve().value(lceN) +
                                         m->fiber_force_length_curve().value(lceN)) *
                                        std::cos(out.pennation_angle);
            EXPECT_NEAR(static_fiber, out.tendon_force, 1e-8 * fiso);
            EXPECT_NEAR(out.fiber_force * std::cos(out.pennation_angle), out.tendon_force,
                        1e-9 * fiso);
            EXPECT_GT(out.tendon_force, 0.0);
            // Still path: the fiber does not move (normalized velocity).
            EXPECT_NEAR(zdot[nz - 1] / (lopt * m->params().max_contraction_velocity), 0.0, 1e-6);
        }
        ++checked;
    }
    EXPECT_EQ(checked, expected_muscles) << file;
}

}  // namespace

TEST(MillardModels, Gait2392AllMusclesEquilibrate) {
    SINEW_REQUIRE_REFERENCE("models/gait2392_millard2012muscle.osim");
    int checked = 0;
    check_model("models/gait2392_millard2012muscle.osim", 92, checked);
    EXPECT_EQ(checked, 92);
}

TEST(MillardModels, Gait10dof18AllMusclesEquilibrate) {
    SINEW_REQUIRE_REFERENCE("models/gait10dof18musc.osim");
    int checked = 0;
    check_model("models/gait10dof18musc.osim", 18, checked);
    EXPECT_EQ(checked, 18);
}

TEST(MillardModels, TugOfWarMusclesEquilibrate) {
    SINEW_REQUIRE_REFERENCE("models/Tug_of_War_Millard.osim");
    int checked = 0;
    check_model("models/Tug_of_War_Millard.osim", 2, checked);
    EXPECT_EQ(checked, 2);
}
