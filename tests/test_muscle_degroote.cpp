// De Groote-Fregly 2016 muscle: the published curves at their defining points (with OpenSim's
// corrected coefficients), analytic derivatives against finite differences, tanh activation
// dynamics per instance, explicit tendon dynamics, equilibrium, rigid tendon, and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "model/error.h"
#include "muscle/degroote2016_muscle.h"
#include "muscle/muscle_model.h"

using namespace sinew;
using namespace sinew::muscle;

namespace {

ForceSpec degroote_spec(const std::string &name) {
    ForceSpec s;
    s.type = "DeGrooteFregly2016Muscle";
    s.name = name;
    s.is_muscle = true;
    s.where = {"dgf.osim", 7};
    auto &p = s.properties;
    p["max_isometric_force"] = "800";
    p["optimal_fiber_length"] = "0.12";
    p["tendon_slack_length"] = "0.2";
    p["pennation_angle_at_optimal"] = "0.3";
    p["max_contraction_velocity"] = "10";
    return s;
}

std::shared_ptr<const DeGroote2016Muscle> build(const ForceSpec &s) {
    auto m = std::dynamic_pointer_cast<const DeGroote2016Muscle>(make_muscle(s, MuscleBuildOptions{}));
    EXPECT_TRUE(m != nullptr);
    return m;
}

std::string error_of(const ForceSpec &s) {
    try {
        make_muscle(s, MuscleBuildOptions{});
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(DeGrooteCurves, DefiningPoints) {
    DeGroote2016Params p;
    DeGroote2016Muscle m("m", p);
    // Active force-length peaks at 1 at optimal length (b11 chosen for it).
    EXPECT_NEAR(m.active_force_length(1.0), 1.0, 1e-6);
    // The fitted sum peaks slightly beyond optimal length, barely above 1.
    double peak = 0;
    for (double l = 0.5; l <= 1.5; l += 1e-4) peak = std::max(peak, m.active_force_length(l));
    EXPECT_GE(peak, 1.0);
    EXPECT_LT(peak, 1.02);
    EXPECT_LT(m.active_force_length(0.5), 0.5);
    EXPECT_LT(m.active_force_length(1.6), 0.3);
    // Passive: zero at the minimum normalized length 0.2, one at 1 + strain.
    EXPECT_NEAR(m.passive_force_length(0.2), 0.0, 1e-15);
    EXPECT_NEAR(m.passive_force_length(1.6), 1.0, 1e-14);
    // Tendon: zero at slack (c2 = 1, c3 = c1), one at 1 + strain_at_one_norm_force.
    EXPECT_NEAR(m.tendon_force_length(1.0), 0.0, 1e-15);
    EXPECT_NEAR(m.tendon_force_length(1.049), 1.0, 1e-13);
    EXPECT_NEAR(m.tendon_stiffness_shape(), std::log(6.0) / 0.049, 1e-12);
    EXPECT_NEAR(m.tendon_length_for_force(1.0), 1.049, 1e-13);
    EXPECT_NEAR(m.tendon_length_for_force(m.tendon_force_length(1.03)), 1.03, 1e-13);
    // Force-velocity through (-1, 0) and (0, 1); about 1.794 at +vmax (the stated range).
    EXPECT_NEAR(DeGroote2016Muscle::force_velocity(0.0), 1.0, 1e-12);
    EXPECT_NEAR(DeGroote2016Muscle::force_velocity(-1.0), 0.0, 1e-12);
    EXPECT_NEAR(DeGroote2016Muscle::force_velocity(1.0), 1.794, 1e-3);
    int n = 0;
    for (double v = -1.0; v <= 1.0; v += 0.01, ++n)
        EXPECT_NEAR(
            DeGroote2016Muscle::force_velocity_inverse(DeGroote2016Muscle::force_velocity(v)), v,
            1e-12);
    EXPECT_GT(n, 190);
}

TEST(DeGrooteCurves, SlopesMatchFiniteDifferences) {
    DeGroote2016Params p;
    p.active_force_width_scale = 1.5;
    DeGroote2016Muscle m("m", p);
    const double h = 1e-6;
    int n = 0;
    for (double l = 0.4; l <= 1.8; l += 0.05, ++n) {
        EXPECT_NEAR(m.active_force_length_slope(l),
                    (m.active_force_length(l + h) - m.active_force_length(l - h)) / (2 * h), 1e-6);
        EXPECT_NEAR(m.passive_force_length_slope(l),
                    (m.passive_force_length(l + h) - m.passive_force_length(l - h)) / (2 * h),
                    1e-6);
    }
    EXPECT_GT(n, 25);
    for (double t = 0.99; t <= 1.06; t += 0.005)
        EXPECT_NEAR(m.tendon_force_length_slope(t),
                    (m.tendon_force_length(t + h) - m.tendon_force_length(t - h)) / (2 * h), 1e-5);
    // Width scale 1.5: f_L(1 + 1.5 d) equals the unscaled f_L(1 + d).
    DeGroote2016Muscle unscaled("u", DeGroote2016Params{});
    EXPECT_NEAR(m.active_force_length(1.0 + 1.5 * 0.3), unscaled.active_force_length(1.3), 1e-14);
}

TEST(DeGrooteMuscle, StatesAndDefaults) {
    ForceSpec s = degroote_spec("soleus");
    auto m = build(s);
    EXPECT_STREQ(m->type_name(), "DeGrooteFregly2016Muscle");
    ASSERT_EQ(m->num_states(), 2);
    EXPECT_STREQ(m->state_suffix(0), "activation");
    EXPECT_STREQ(m->state_suffix(1), "normalized_tendon_force");
    double z[2];
    m->default_states(z);
    EXPECT_DOUBLE_EQ(z[0], 0.5);
    EXPECT_DOUBLE_EQ(z[1], 0.5);
    s.properties["ignore_activation_dynamics"] = "true";
    auto m1 = build(s);
    ASSERT_EQ(m1->num_states(), 1);
    EXPECT_STREQ(m1->state_suffix(0), "normalized_tendon_force");
    s.properties["ignore_tendon_compliance"] = "true";
    EXPECT_EQ(build(s)->num_states(), 0);
}

TEST(DeGrooteMuscle, ActivationDynamicsPerInstance) {
    ForceSpec s = degroote_spec("a");
    auto m = build(s);
    // da/dt = [(f + 1/2) / (tau_a z) + (1/2 - f) z / tau_d] (u - a), f = tanh(b (u - a)) / 2,
    // z = 1/2 + 3a/2, b = 0.1.
    const double a = 0.2, u = 0.9;
    const double z = 0.5 + 1.5 * a, f = 0.5 * std::tanh(0.1 * (u - a));
    const double expected = ((f + 0.5) / (0.015 * z) + (0.5 - f) * z / 0.060) * (u - a);
    EXPECT_NEAR(m->activation_rate(a, u), expected, 1e-12);
    EXPECT_DOUBLE_EQ(m->activation_rate(0.4, 0.4), 0.0);
    // Another instance with its own constants gives its own rate (no shared statics).
    ForceSpec s2 = degroote_spec("b");
    s2.properties["activation_time_constant"] = "0.03";
    s2.properties["deactivation_time_constant"] = "0.09";
    s2.properties["activation_dynamics_smoothing"] = "10";
    auto m2 = build(s2);
    const double f2 = 0.5 * std::tanh(10 * (u - a));
    EXPECT_NEAR(m2->activation_rate(a, u),
                ((f2 + 0.5) / (0.03 * z) + (0.5 - f2) * z / 0.09) * (u - a), 1e-12);
    EXPECT_NEAR(m->activation_rate(a, u), expected, 1e-12);  // the first is unchanged
}

TEST(DeGrooteMuscle, ExplicitTendonDynamics) {
    auto m = build(degroote_spec("m"));
    const double fiso = 800, lopt = 0.12, tsl = 0.2, w = 0.12 * std::sin(0.3);
    const double ftN = 0.4, a = 0.6, lmt = 0.31, vmt = 0.05;
    double z[2] = {a, ftN};
    MuscleOutputs out;
    double zdot[2];
    ASSERT_EQ(m->evaluate(z, 0.8, lmt, vmt, out, zdot), EvalStatus::Ok);
    const double tlN = m->tendon_length_for_force(ftN);
    const double along = lmt - tsl * tlN;
    const double lce = std::sqrt(along * along + w * w), cosphi = along / lce;
    EXPECT_NEAR(out.tendon_force, ftN * fiso, 1e-12);
    EXPECT_NEAR(out.fiber_length, lce, 1e-14);
    // The fiber develops the tendon force along the tendon (no damping).
    EXPECT_NEAR(out.fiber_force * cosphi, out.tendon_force, 1e-9);
    const double vN = out.fiber_velocity / (10 * lopt);
    EXPECT_NEAR(
        fiso * (a * m->active_force_length(lce / lopt) * DeGroote2016Muscle::force_velocity(vN) +
                m->passive_force_length(lce / lopt)),
        out.fiber_force, 1e-9);
    // d(ftN)/dt = f_T'(l~T) (v_MT - v_M / cos(phi)) / l_ts.
    EXPECT_NEAR(zdot[1],
                m->tendon_force_length_slope(tlN) * (vmt - out.fiber_velocity / cosphi) / tsl,
                1e-10);
    EXPECT_NEAR(zdot[0], m->activation_rate(a, 0.8), 1e-14);
}

TEST(DeGrooteMuscle, EquilibriumBalancesAndIsStatic) {
    auto m = build(degroote_spec("m"));
    const double lopt = 0.12, tsl = 0.2;
    int checked = 0;
    for (double a : {0.05, 0.5, 1.0}) {
        for (double stretch : {0.9, 1.0, 1.15}) {
            const double lmt = stretch * lopt * std::cos(0.3) + tsl * 1.01;
            double z[2] = {a, 0.5};
            m->equilibrate(z, a, lmt, 0.0);
            EXPECT_NEAR(m->equilibrium_residual(a, z[1], lmt, 0.0), 0.0, 1e-6);
            MuscleOutputs out;
            double zdot[2];
            ASSERT_EQ(m->evaluate(z, a, lmt, 0.0, out, zdot), EvalStatus::Ok);
            // At equilibrium with a still path, the fiber and tendon do not move.
            EXPECT_NEAR(out.fiber_velocity / (10 * lopt), 0.0, 1e-8);
            EXPECT_NEAR(zdot[1], 0.0, 1e-6);
            ++checked;
        }
    }
    EXPECT_EQ(checked, 9);
}

TEST(DeGrooteMuscle, RigidTendon) {
    ForceSpec s = degroote_spec("m");
    s.properties["ignore_tendon_compliance"] = "true";
    s.properties["fiber_damping"] = "0.05";
    auto m = build(s);
    const double w = 0.12 * std::sin(0.3), lmt = 0.32, vmt = -0.2;
    double z[1] = {0.7};
    MuscleOutputs out;
    double zdot[1];
    ASSERT_EQ(m->evaluate(z, 0.7, lmt, vmt, out, zdot), EvalStatus::Ok);
    const double along = lmt - 0.2, lce = std::sqrt(along * along + w * w), c = along / lce;
    EXPECT_NEAR(out.fiber_length, lce, 1e-14);
    EXPECT_NEAR(out.fiber_velocity, vmt * c, 1e-14);
    const double vN = vmt * c / 1.2, lN = lce / 0.12;
    const double fm =
        800 * (0.7 * m->active_force_length(lN) * DeGroote2016Muscle::force_velocity(vN) +
               m->passive_force_length(lN) + 0.05 * vN);
    EXPECT_NEAR(out.fiber_force, fm, 1e-9);
    EXPECT_NEAR(out.tendon_force, fm * c, 1e-9);
}

TEST(DeGrooteMuscle, IgnorePassiveFiberForce) {
    ForceSpec s = degroote_spec("m");
    s.properties["ignore_passive_fiber_force"] = "true";
    auto m = build(s);
    EXPECT_DOUBLE_EQ(m->passive_force_length(1.5), 0.0);
}

TEST(DeGrooteMuscle, Errors) {
    ForceSpec s = degroote_spec("vasti");
    s.properties["tendon_compliance_dynamics_mode"] = "implicit";
    std::string e = error_of(s);
    EXPECT_NE(e.find("not supported"), std::string::npos) << e;
    EXPECT_NE(e.find("dgf.osim:7"), std::string::npos) << e;
    EXPECT_NE(e.find("'vasti'"), std::string::npos) << e;

    s = degroote_spec("vasti");
    s.properties["active_force_width_scale"] = "0.5";
    e = error_of(s);
    EXPECT_NE(e.find("active_force_width_scale"), std::string::npos) << e;
    EXPECT_NE(e.find("0.5"), std::string::npos) << e;

    s = degroote_spec("vasti");
    s.properties["optimal_force"] = "2";
    e = error_of(s);
    EXPECT_NE(e.find("optimal_force"), std::string::npos) << e;

    s = degroote_spec("vasti");
    s.properties["activation_time_constant"] = "0";
    e = error_of(s);
    EXPECT_NE(e.find("activation_time_constant"), std::string::npos) << e;
}

TEST(DeGrooteMuscle, BadStateIsAStatusNotACrash) {
    auto m = build(degroote_spec("m"));
    double z[2] = {0.5, -0.5};  // below the tendon curve's asymptote
    MuscleOutputs out;
    double zdot[2];
    EXPECT_NE(m->evaluate(z, 0.5, 0.3, 0.0, out, zdot), EvalStatus::Ok);
    z[1] = 0.5;
    EXPECT_EQ(m->evaluate(z, 0.5, 0.1, 0.0, out, zdot), EvalStatus::FiberTooShort);
}
