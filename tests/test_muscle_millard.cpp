// Millard 2012 equilibrium muscle: the quintic Bezier curves against their defining
// properties (end points, end slopes, C1 joins, exact inversion), the muscle's curve
// adjustments, the three velocity formulations (damped, undamped, rigid tendon), activation
// dynamics, equilibrium, state layout and property errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "model/error.h"
#include "muscle/millard2012_muscle.h"
#include "muscle/muscle_model.h"
#include "muscle/smooth_curves.h"

using namespace sinew;
using namespace sinew::muscle;

namespace {

const double kTight = 1e-10;  // exact-by-construction identities

// The value and slope on segment s at Bezier parameter u, by direct evaluation.
void segment_point(const SmoothCurve &c, int s, double u, double &x, double &y, double &dydx) {
    const auto &g = c.segment(s);
    x = SmoothCurve::bezier(g.x, u);
    y = SmoothCurve::bezier(g.y, u);
    dydx = SmoothCurve::bezier_d1(g.y, u) / SmoothCurve::bezier_d1(g.x, u);
}

// Checks the curve's inversion at many points: for u sampled on each segment, value(x(u))
// must equal y(u) and slope(x(u)) must equal dy/dx(u). Returns the number of points checked.
int check_inversion(const SmoothCurve &c, double tol) {
    int n = 0;
    for (int s = 0; s < c.num_segments(); ++s) {
        for (int i = 1; i < 200; ++i) {
            const double u = i / 200.0;
            double x, y, d;
            segment_point(c, s, u, x, y, d);
            EXPECT_NEAR(c.value(x), y, tol) << "segment " << s << " u " << u;
            EXPECT_NEAR(c.slope(x), d, tol * (1 + std::fabs(d)) * 1e3) << "segment " << s;
            ++n;
        }
    }
    return n;
}

// Slopes on either side of every join agree (C1), and the curve joins its linear extensions.
void check_c1(const SmoothCurve &c, double slope_lo, double slope_hi) {
    for (int s = 0; s + 1 < c.num_segments(); ++s) {
        double x0, y0, d0, x1, y1, d1;
        segment_point(c, s, 1.0, x0, y0, d0);
        segment_point(c, s + 1, 0.0, x1, y1, d1);
        EXPECT_NEAR(x0, x1, kTight);
        EXPECT_NEAR(y0, y1, kTight);
        EXPECT_NEAR(d0, d1, 1e-9 * (1 + std::fabs(d0)));
    }
    EXPECT_NEAR(c.slope(c.x_lo() - 0.01), slope_lo, kTight);
    EXPECT_NEAR(c.slope(c.x_hi() + 0.01), slope_hi, kTight);
    // Continuous across the domain ends (a step of 1e-9 moves the value by slope * 1e-9).
    EXPECT_NEAR(c.value(c.x_lo() - 1e-9), c.value(c.x_lo()), 1e-8 * (1 + std::fabs(slope_lo)));
    EXPECT_NEAR(c.value(c.x_hi() + 1e-9), c.value(c.x_hi()), 1e-8 * (1 + std::fabs(slope_hi)));
}

ForceSpec millard_spec(const std::string &name) {
    ForceSpec s;
    s.type = "Millard2012EquilibriumMuscle";
    s.name = name;
    s.is_muscle = true;
    s.where = {"gait.osim", 42};
    // gait10dof18musc.osim's bifemsh_r (pennated) with its curve properties.
    auto &p = s.properties;
    p["max_isometric_force"] = "804";
    p["optimal_fiber_length"] = "0.17299999999999999";
    p["tendon_slack_length"] = "0.088999999999999996";
    p["pennation_angle_at_optimal"] = "0.40142572999999998";
    p["max_contraction_velocity"] = "10";
    p["activation_time_constant"] = "0.01";
    p["deactivation_time_constant"] = "0.040000000000000001";
    p["minimum_activation"] = "0.01";
    p["ActiveForceLengthCurve.minimum_value"] = "0";
    p["ForceVelocityCurve.concentric_slope_at_vmax"] = "0";
    p["ForceVelocityCurve.concentric_slope_near_vmax"] = "0.25";
    p["ForceVelocityCurve.isometric_slope"] = "5";
    p["ForceVelocityCurve.eccentric_slope_at_vmax"] = "0";
    p["ForceVelocityCurve.eccentric_slope_near_vmax"] = "0.14999999999999999";
    p["ForceVelocityCurve.max_eccentric_velocity_force_multiplier"] = "1.3999999999999999";
    p["FiberForceLengthCurve"] = "";
    p["TendonForceLengthCurve"] = "";
    return s;
}

std::shared_ptr<const Millard2012Muscle> build(const ForceSpec &s) {
    auto m = std::dynamic_pointer_cast<const Millard2012Muscle>(make_muscle(s, MuscleBuildOptions{}));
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

// ---- Curves -------------------------------------------------------------------------------

TEST(MillardCurves, ActiveForceLengthDefiningPoints) {
    ActiveForceLengthParams p;  // OpenSim 4 defaults
    const SmoothCurve c = make_active_force_length_curve(p);
    EXPECT_EQ(c.num_segments(), 5);
    EXPECT_NEAR(c.value(1.0), 1.0, kTight);  // peak at optimal length
    EXPECT_NEAR(c.slope(1.0), 0.0, 1e-9);
    EXPECT_NEAR(c.value(p.min_norm_active_fiber_length), p.minimum_value, kTight);
    EXPECT_NEAR(c.value(p.max_norm_active_fiber_length), p.minimum_value, kTight);
    EXPECT_NEAR(c.value(0.2), p.minimum_value, kTight);  // flat extension below
    EXPECT_NEAR(c.value(2.5), p.minimum_value, kTight);  // and above
    EXPECT_NEAR(c.slope(p.min_norm_active_fiber_length), 0.0, 1e-9);
    // The shallow ascending part passes through the second join with the given slope.
    double x, y, d;
    segment_point(c, 2, 0.0, x, y, d);
    EXPECT_NEAR(c.slope(x), p.shallow_ascending_slope, 1e-9);
    EXPECT_NEAR(x, p.transition_norm_fiber_length + 0.5 * (0.95 - p.transition_norm_fiber_length),
                kTight);
    // Never above 1 and never below its minimum on a fine grid.
    int n = 0;
    for (double l = 0.3; l <= 2.0; l += 0.001, ++n) {
        EXPECT_LE(c.value(l), 1.0 + 1e-12);
        EXPECT_GE(c.value(l), p.minimum_value - 1e-12);
    }
    EXPECT_GT(n, 1000);
    EXPECT_GT(check_inversion(c, 1e-12), 900);
    check_c1(c, 0.0, 0.0);
}

TEST(MillardCurves, ForceVelocityDefiningPoints) {
    ForceVelocityParams p;
    p.concentric_slope_at_vmax = 0.1;  // nonzero so the end slopes are checkable
    p.eccentric_slope_at_vmax = 0.1;
    const SmoothCurve c = make_force_velocity_curve(p);
    EXPECT_NEAR(c.value(0.0), 1.0, kTight);  // isometric
    EXPECT_NEAR(c.slope(0.0), p.isometric_slope, 1e-8);
    EXPECT_NEAR(c.value(-1.0), 0.0, kTight);  // no force at -vmax
    EXPECT_NEAR(c.slope(-1.0), p.concentric_slope_at_vmax, 1e-8);
    EXPECT_NEAR(c.value(1.0), p.max_eccentric_velocity_force_multiplier, kTight);
    EXPECT_NEAR(c.slope(1.0), p.eccentric_slope_at_vmax, 1e-8);
    // Near-vmax points at +-0.9, placed with the mean of the near and end slopes.
    EXPECT_NEAR(c.value(-0.9), 0.5 * (0.25 + 0.1) * 0.1, kTight);
    EXPECT_NEAR(c.slope(-0.9), p.concentric_slope_near_vmax, 1e-8);
    EXPECT_NEAR(c.value(0.9), 1.4 - 0.5 * (0.15 + 0.1) * 0.1, kTight);
    EXPECT_NEAR(c.slope(0.9), p.eccentric_slope_near_vmax, 1e-8);
    // Linear beyond the limits.
    EXPECT_NEAR(c.value(-1.5), -0.05, kTight);
    EXPECT_NEAR(c.value(1.5), 1.45, kTight);
    EXPECT_GT(check_inversion(c, 1e-12), 700);
    check_c1(c, 0.1, 0.1);
    // Monotone increasing.
    for (double v = -1.2; v < 1.2; v += 0.001) EXPECT_GT(c.value(v + 0.001), c.value(v));
}

TEST(MillardCurves, ForceVelocityInverseIsTheInverse) {
    ForceVelocityParams p;
    p.concentric_slope_at_vmax = 0.1;
    p.eccentric_slope_at_vmax = 0.1;
    const SmoothCurve fv = make_force_velocity_curve(p);
    const SmoothCurve inv = make_force_velocity_inverse_curve(p);
    int n = 0;
    for (double v = -1.3; v <= 1.3; v += 0.01, ++n) {
        EXPECT_NEAR(inv.value(fv.value(v)), v, 1e-10) << "v " << v;
        EXPECT_NEAR(inv.slope(fv.value(v)) * fv.slope(v), 1.0, 1e-8) << "v " << v;
    }
    EXPECT_GT(n, 250);
}

TEST(MillardCurves, FiberForceLengthDefiningPoints) {
    FiberForceLengthParams p;  // e0 = 0, e1 = 0.7; k_iso = 2/0.7, k_low = 0.2, c = 0.75
    const SmoothCurve c = make_fiber_force_length_curve(p);
    EXPECT_NEAR(c.value(1.0), 0.0, kTight);
    EXPECT_NEAR(c.value(0.8), 0.0, kTight);  // slack below
    EXPECT_NEAR(c.value(1.7), 1.0, kTight);
    EXPECT_NEAR(c.slope(1.7), 2.0 / 0.7, 1e-8);
    EXPECT_NEAR(c.value(1.8), 1.0 + 0.1 * 2.0 / 0.7, kTight);  // linear beyond
    // The low-force join: x_low = 1 + min(0.1/k_iso, 0.07) with slope k_low.
    double x, y, d;
    segment_point(c, 1, 0.0, x, y, d);
    EXPECT_NEAR(x, 1.0 + std::min(0.1 / (2.0 / 0.7), 0.07), kTight);
    EXPECT_NEAR(c.slope(x), 0.2, 1e-8);
    EXPECT_NEAR(y, 0.2 * 0.5 * (x - 1.0), kTight);
    EXPECT_GT(check_inversion(c, 1e-12), 300);
    check_c1(c, 0.0, 2.0 / 0.7);
}

TEST(MillardCurves, TendonForceLengthDefiningPoints) {
    TendonForceLengthParams p;  // e0 = 0.049, k = 1.375/0.049, f_toe = 2/3, c = 0.5
    const SmoothCurve c = make_tendon_force_length_curve(p);
    const double k = 1.375 / 0.049;
    EXPECT_NEAR(c.value(1.0), 0.0, kTight);
    EXPECT_NEAR(c.value(0.95), 0.0, kTight);
    EXPECT_NEAR(c.value(1.049), 1.0, kTight);  // 1 at strain_at_one_norm_force
    EXPECT_NEAR(c.slope(1.049), k, 1e-8);
    const double x_toe = (2.0 / 3.0 - 1.0) / k + 1.049;
    EXPECT_NEAR(c.value(x_toe), 2.0 / 3.0, kTight);
    EXPECT_NEAR(c.slope(x_toe), k, 1e-7);
    EXPECT_GT(check_inversion(c, 1e-12), 300);
    check_c1(c, 0.0, k);
    for (double x = 1.0; x < 1.06; x += 1e-4) EXPECT_GE(c.value(x + 1e-4), c.value(x));
}

TEST(MillardCurves, BadCornerIsAnError) {
    // Tangents that meet far outside the chord: no C-shaped corner.
    EXPECT_THROW(corner_segment(0, 0, 10.0, 1, 1, 10.0, 0.5, "test"), Error);
    EXPECT_NO_THROW(corner_segment(0, 0, 0.0, 1, 1, 10.0, 0.5, "test"));
}

// The table-guided inversion against plain bisection of x(u), run to adjacent doubles, over
// many x on every segment of every curve a muscle builds (damped and undamped adjustments,
// given optional properties). It must stop where the iteration it replaced stopped,
// |x(u) - x| <= 100 eps max(1, |x|), and the guess must almost always need one step only.
TEST(MillardCurves, FastInversionMatchesBisection) {
    ForceSpec undamped = millard_spec("m");
    undamped.properties["fiber_damping"] = "0";
    ForceSpec stiff = millard_spec("m");
    stiff.properties["FiberForceLengthCurve.strain_at_zero_force"] = "0.1";
    stiff.properties["FiberForceLengthCurve.strain_at_one_norm_force"] = "0.4";
    stiff.properties["FiberForceLengthCurve.stiffness_at_low_force"] = "0.5";
    stiff.properties["FiberForceLengthCurve.stiffness_at_one_norm_force"] = "30";
    stiff.properties["FiberForceLengthCurve.curviness"] = "0.0";
    stiff.properties["TendonForceLengthCurve.strain_at_one_norm_force"] = "0.1";
    stiff.properties["TendonForceLengthCurve.stiffness_at_one_norm_force"] = "40";
    stiff.properties["TendonForceLengthCurve.norm_force_at_toe_end"] = "0.9";
    stiff.properties["TendonForceLengthCurve.curviness"] = "1.0";
    int checked = 0, most_evaluations = 0, repeated = 0;
    double worst_residual = 0, worst_y = 0;
    for (const ForceSpec &spec : {millard_spec("m"), undamped, stiff}) {
        auto m = build(spec);
        ASSERT_TRUE(m);
        for (const SmoothCurve *c :
             {&m->active_force_length_curve(), &m->force_velocity_curve(),
              &m->force_velocity_inverse_curve(), &m->fiber_force_length_curve(),
              &m->tendon_force_length_curve()}) {
            for (int s = 0; s < c->num_segments(); ++s) {
                const auto &g = c->segment(s);
                const int n = 3001;
                for (int i = 0; i < n; ++i) {
                    const double x = g.x[0] + (g.x[5] - g.x[0]) * i / (n - 1);
                    double lo = 0, hi = 1;
                    for (int it = 0; it < 200; ++it) {
                        const double mid = 0.5 * (lo + hi);
                        if (mid <= lo || mid >= hi) break;
                        (SmoothCurve::bezier(g.x, mid) < x ? lo : hi) = mid;
                    }
                    const double u_ref = 0.5 * (lo + hi);
                    int evaluations = 0;
                    const double u = c->parameter(s, x, &evaluations);
                    most_evaluations = std::max(most_evaluations, evaluations);
                    if (evaluations > 1) ++repeated;
                    const double residual = std::fabs(SmoothCurve::bezier(g.x, u) - x);
                    worst_residual = std::max(worst_residual, residual / std::max(1.0, x));
                    // The curve's value, against y at the bisected u (x_last belongs to the
                    // next segment).
                    if (i < n - 1 || s == c->num_segments() - 1) {
                        const double y_ref = SmoothCurve::bezier(g.y, u_ref);
                        worst_y = std::max(
                            worst_y, std::fabs(c->value(x) - y_ref) / (1 + std::fabs(c->slope(x))));
                    }
                    ++checked;
                }
            }
        }
    }
    std::printf(
        "fast inversion: %d points; largest |x(u) - x| / max(1, x) %.1e, |y - "
        "y_bisection| / (1 + |dy/dx|) %.1e; %d needed more than one evaluation of "
        "x(u) (at most %d)\n",
        checked, worst_residual, worst_y, repeated, most_evaluations);
    EXPECT_LE(worst_residual, 110 * DBL_EPSILON);  // + rounding of x(u) itself
    EXPECT_LT(worst_y, 1e-13);
    EXPECT_LT(repeated, checked / 50);
    EXPECT_LE(most_evaluations, 8);
}

// ---- The muscle ---------------------------------------------------------------------------

TEST(MillardMuscle, StatesAndDefaults) {
    ForceSpec s = millard_spec("bifemsh_r");
    auto m = build(s);
    ASSERT_TRUE(m);
    EXPECT_STREQ(m->type_name(), "Millard2012EquilibriumMuscle");
    ASSERT_EQ(m->num_states(), 2);
    EXPECT_STREQ(m->state_suffix(0), "activation");
    EXPECT_STREQ(m->state_suffix(1), "fiber_length");
    double z[2];
    m->default_states(z);
    EXPECT_DOUBLE_EQ(z[0], 0.05);
    EXPECT_DOUBLE_EQ(z[1], 0.1);  // class default, not the file's optimal length
    EXPECT_TRUE(m->uses_damping());
    // Damped: the active force-length floor and the slopes at vmax are 0, whatever the file.
    EXPECT_NEAR(m->active_force_length_curve().value(0.3), 0.0, kTight);
    EXPECT_NEAR(m->force_velocity_curve().slope(-1.0), 0.0, 1e-9);
    // Minimum fiber length: max(0.4441 l_opt, h / sin(acos(0.1))).
    const double lopt = 0.173, h = lopt * std::sin(0.40142573);
    EXPECT_NEAR(m->minimum_fiber_length(), std::max(0.4441 * lopt, h / std::sin(std::acos(0.1))),
                1e-12);

    s.properties["ignore_tendon_compliance"] = "true";
    auto rigid = build(s);
    ASSERT_EQ(rigid->num_states(), 1);
    EXPECT_STREQ(rigid->state_suffix(0), "activation");
    s.properties["ignore_activation_dynamics"] = "true";
    EXPECT_EQ(build(s)->num_states(), 0);
    s.properties["ignore_tendon_compliance"] = "false";
    auto no_act = build(s);
    ASSERT_EQ(no_act->num_states(), 1);
    EXPECT_STREQ(no_act->state_suffix(0), "fiber_length");
}

// Muscles built through one pool share the curves their parameters make equal; a muscle with
// another tendon strain gets its own tendon curve and shares the rest.
TEST(MillardMuscle, CurvesSharedThroughAPool) {
    CurvePool pool;
    ForceSpec s = millard_spec("a");
    auto a =
        std::dynamic_pointer_cast<const Millard2012Muscle>(make_muscle(s, MuscleBuildOptions{}, &pool));
    s.name = "b";
    auto b =
        std::dynamic_pointer_cast<const Millard2012Muscle>(make_muscle(s, MuscleBuildOptions{}, &pool));
    ASSERT_TRUE(a && b);
    EXPECT_EQ(pool.size(), 5u);
    EXPECT_EQ(&a->active_force_length_curve(), &b->active_force_length_curve());
    EXPECT_EQ(&a->tendon_force_length_curve(), &b->tendon_force_length_curve());
    s.name = "c";
    s.properties["TendonForceLengthCurve.strain_at_one_norm_force"] = "0.06";
    auto c =
        std::dynamic_pointer_cast<const Millard2012Muscle>(make_muscle(s, MuscleBuildOptions{}, &pool));
    ASSERT_TRUE(c);
    EXPECT_EQ(pool.size(), 6u);
    EXPECT_NE(&a->tendon_force_length_curve(), &c->tendon_force_length_curve());
    EXPECT_EQ(&a->fiber_force_length_curve(), &c->fiber_force_length_curve());
    // A pooled muscle computes what its own-curves twin computes.
    auto own = build(s);
    for (double x : {0.9, 1.0, 1.03, 1.08})
        EXPECT_EQ(c->tendon_force_length_curve().value(x),
                  own->tendon_force_length_curve().value(x));
}

TEST(MillardMuscle, UndampedAdjustsCurves) {
    ForceSpec s = millard_spec("m");
    s.properties["fiber_damping"] = "0";
    auto m = build(s);
    EXPECT_FALSE(m->uses_damping());
    EXPECT_NEAR(m->active_force_length_curve().value(0.3), 0.1, kTight);  // raised to 0.1
    EXPECT_NEAR(m->force_velocity_curve().slope(-1.0), 0.1, 1e-8);
    EXPECT_NEAR(m->force_velocity_curve().slope(1.0), 0.1, 1e-8);
}

TEST(MillardMuscle, ActivationDynamics) {
    auto m = build(millard_spec("m"));
    // tau_act (0.5 + 1.5 a) when rising, tau_deact / (0.5 + 1.5 a) when falling.
    EXPECT_NEAR(m->activation_rate(0.2, 0.8), 0.6 / (0.01 * (0.5 + 0.3)), 1e-9);
    EXPECT_NEAR(m->activation_rate(0.8, 0.2), -0.6 / (0.04 / (0.5 + 1.2)), 1e-9);
    EXPECT_NEAR(m->activation_rate(0.3, 0.3), 0.0, 1e-15);
    // Excitation below the minimum activation is clamped: steady at the minimum.
    EXPECT_NEAR(m->activation_rate(0.01, 0.0), 0.0, 1e-15);
    // OpenSim clamps the activation as well: below the floor it counts as the floor.
    EXPECT_NEAR(m->activation_rate(0.0, 0.0), 0.0, 1e-15);
    EXPECT_NEAR(m->activation_rate(0.0, 0.5), 0.49 / (0.01 * (0.5 + 0.015)), 1e-9);
}

namespace {

// Equilibrium at a plausible path length, then evaluate at zero path speed.
void check_equilibrium(const Millard2012Muscle &m, double activation, double mt_length) {
    double z[2] = {activation, 0.0};
    m.default_states(z);
    z[0] = activation;
    m.equilibrate(z, activation, mt_length, 0.0);
    MuscleOutputs out;
    double zdot[2];
    ASSERT_EQ(m.evaluate(z, activation, mt_length, 0.0, out, zdot), EvalStatus::Ok);
    const double fiso = m.max_isometric_force();
    // Force balance at zero fiber velocity, from the curves directly.
    const double lceN = out.fiber_length / m.optimal_fiber_length();
    const double a = m.clamp_activation(activation);
    const double static_fiber =
        fiso *
        (a * m.active_force_length_curve().value(lceN) + m.fiber_force_length_curve().value(lceN)) *
        std::cos(out.pennation_angle);
    EXPECT_NEAR(static_fiber, out.tendon_force, 1e-8 * fiso);
    EXPECT_NEAR(out.fiber_force * std::cos(out.pennation_angle), out.tendon_force, 1e-9 * fiso);
    EXPECT_NEAR(zdot[1] / (m.optimal_fiber_length() * 10.0), 0.0, 1e-6);  // normalized
    EXPECT_GT(out.tendon_force, 0.0);
}

}  // namespace

TEST(MillardMuscle, EquilibriumDampedElastic) {
    auto m = build(millard_spec("bifemsh_r"));
    const double lopt = 0.173, tsl = 0.089, pen = 0.40142573;
    for (double a : {0.05, 0.5, 1.0})
        for (double stretch : {0.9, 1.0, 1.1})
            check_equilibrium(*m, a, stretch * lopt * std::cos(pen) + tsl * 1.02);
}

TEST(MillardMuscle, EquilibriumUndampedElastic) {
    ForceSpec s = millard_spec("m");
    s.properties["fiber_damping"] = "0";
    auto m = build(s);
    check_equilibrium(*m, 0.3, 0.173 * std::cos(0.40142573) + 0.089 * 1.01);
}

TEST(MillardMuscle, DampedVelocityBalancesForces) {
    auto m = build(millard_spec("m"));
    const double fiso = 804;
    double z[2] = {0.6, 0.15};
    MuscleOutputs out;
    double zdot[2];
    // A path long enough to stretch the tendon beyond the fiber's isometric force.
    ASSERT_EQ(m->evaluate(z, 0.6, 0.15 * std::cos(0.35) + 0.089 * 1.03, 0.0, out, zdot),
              EvalStatus::Ok);
    const double vN = out.fiber_velocity / (0.173 * 10);
    const double lceN = out.fiber_length / 0.173;
    const double fm = fiso * (0.6 * m->active_force_length_curve().value(lceN) *
                                  m->force_velocity_curve().value(vN) +
                              m->fiber_force_length_curve().value(lceN) + 0.1 * vN);
    EXPECT_NEAR(fm * std::cos(out.pennation_angle), out.tendon_force, 1e-9 * fiso);
    EXPECT_GT(vN, 0.0);  // the tendon pulls harder than the isometric fiber: lengthening
    EXPECT_DOUBLE_EQ(zdot[1], out.fiber_velocity);
}

TEST(MillardMuscle, UndampedVelocityInvertsForceVelocity) {
    ForceSpec s = millard_spec("m");
    s.properties["fiber_damping"] = "0";
    auto m = build(s);
    double z[2] = {0.6, 0.16};
    MuscleOutputs out;
    double zdot[2];
    ASSERT_EQ(m->evaluate(z, 0.6, 0.16 * std::cos(0.4) + 0.089 * 1.02, 0.0, out, zdot),
              EvalStatus::Ok);
    const double lceN = out.fiber_length / 0.173;
    const double vN = out.fiber_velocity / 1.73;
    const double fv = m->force_velocity_curve().value(vN);
    const double ft = 804 *
                      (0.6 * m->active_force_length_curve().value(lceN) * fv +
                       m->fiber_force_length_curve().value(lceN)) *
                      std::cos(out.pennation_angle);
    EXPECT_NEAR(ft, out.tendon_force, 1e-9 * 804);
}

TEST(MillardMuscle, RigidTendon) {
    ForceSpec s = millard_spec("m");
    s.properties["ignore_tendon_compliance"] = "true";
    auto m = build(s);
    const double lopt = 0.173, tsl = 0.089, h = lopt * std::sin(0.40142572999999998);
    const double lmt = 0.16 + tsl;
    double z[1] = {0.5};
    MuscleOutputs out;
    double zdot[1];
    ASSERT_EQ(m->evaluate(z, 0.5, lmt, -0.1, out, zdot), EvalStatus::Ok);
    EXPECT_NEAR(out.fiber_length, std::sqrt(h * h + 0.16 * 0.16), 1e-12);
    EXPECT_NEAR(out.tendon_length, tsl, 1e-12);
    EXPECT_NEAR(out.fiber_velocity, -0.1 * std::cos(out.pennation_angle), 1e-12);
    EXPECT_NEAR(out.tendon_force, out.fiber_force * std::cos(out.pennation_angle), 1e-9);
    const double lceN = out.fiber_length / lopt, vN = out.fiber_velocity / (10 * lopt);
    EXPECT_NEAR(out.fiber_force,
                804 * (0.5 * m->active_force_length_curve().value(lceN) *
                           m->force_velocity_curve().value(vN) +
                       m->fiber_force_length_curve().value(lceN) + 0.1 * vN),
                1e-9);
    EXPECT_NEAR(zdot[0], m->activation_rate(0.5, 0.5), 1e-15);
    // Equilibrate has no fiber state to set.
    m->equilibrate(z, 0.5, lmt, 0.0);
    EXPECT_DOUBLE_EQ(z[0], 0.5);
    // Ignoring activation dynamics too: activation is the clamped excitation.
    s.properties["ignore_activation_dynamics"] = "true";
    auto m0 = build(s);
    ASSERT_EQ(m0->evaluate(nullptr, 0.0, lmt, 0.0, out, nullptr), EvalStatus::Ok);
    EXPECT_DOUBLE_EQ(out.activation, 0.01);
}

TEST(MillardMuscle, FiberFloorClamps) {
    auto m = build(millard_spec("m"));
    double z[2] = {0.5, 0.01};  // far below the floor
    MuscleOutputs out;
    double zdot[2];
    // Short path: the tendon is slack, so the fiber would shorten; it is held instead.
    ASSERT_EQ(m->evaluate(z, 0.5, 0.089, 0.0, out, zdot), EvalStatus::Ok);
    EXPECT_DOUBLE_EQ(out.fiber_length, m->minimum_fiber_length());
    EXPECT_DOUBLE_EQ(zdot[1], 0.0);
    EXPECT_DOUBLE_EQ(out.fiber_force, 0.0);
}

TEST(MillardMuscle, IgnoreActivationDynamicsUsesExcitation) {
    ForceSpec s = millard_spec("m");
    s.properties["ignore_activation_dynamics"] = "true";
    auto m = build(s);
    double z[1] = {0.15};
    MuscleOutputs out;
    double zdot[1];
    ASSERT_EQ(m->evaluate(z, 0.7, 0.15 * std::cos(0.4) + 0.09, 0.0, out, zdot), EvalStatus::Ok);
    EXPECT_DOUBLE_EQ(out.activation, 0.7);
    m->equilibrate(z, 0.7, 0.173 * std::cos(0.4) + 0.09, 0.0);
    ASSERT_EQ(m->evaluate(z, 0.7, 0.173 * std::cos(0.4) + 0.09, 0.0, out, zdot), EvalStatus::Ok);
    EXPECT_NEAR(zdot[0] / 1.73, 0.0, 1e-6);
}

TEST(MillardMuscle, TugOfWarStyleEmptyOptionalsTakeDefaults) {
    ForceSpec s = millard_spec("RightMuscle");
    s.properties["FiberForceLengthCurve.strain_at_one_norm_force"] = "0.6";
    s.properties["FiberForceLengthCurve.stiffness_at_one_norm_force"] = "";
    s.properties["FiberForceLengthCurve.curviness"] = "";
    s.properties["TendonForceLengthCurve.stiffness_at_one_norm_force"] = "";
    s.properties["TendonForceLengthCurve.norm_force_at_toe_end"] = "";
    s.properties["TendonForceLengthCurve.curviness"] = "";
    auto m = build(s);
    EXPECT_NEAR(m->fiber_force_length_curve().slope(1.6), 2.0 / 0.6, 1e-8);
    EXPECT_NEAR(m->tendon_force_length_curve().value(1.049), 1.0, kTight);
}

TEST(MillardMuscle, GivenOptionalsAreUsed) {
    ForceSpec s = millard_spec("m");
    s.properties["TendonForceLengthCurve.strain_at_one_norm_force"] = "0.1";
    s.properties["TendonForceLengthCurve.stiffness_at_one_norm_force"] = "20";
    s.properties["TendonForceLengthCurve.norm_force_at_toe_end"] = "0.5";
    s.properties["TendonForceLengthCurve.curviness"] = "0.3";
    auto m = build(s);
    EXPECT_NEAR(m->tendon_force_length_curve().value(1.1), 1.0, kTight);
    EXPECT_NEAR(m->tendon_force_length_curve().slope(1.1), 20.0, 1e-8);
    EXPECT_NEAR(m->tendon_force_length_curve().value(1.1 - 0.5 / 20), 0.5, kTight);
}

TEST(MillardMuscle, PropertyErrorsNameFileMuscleAndProperty) {
    ForceSpec s = millard_spec("bifemsh_r");
    s.properties["ActiveForceLengthCurve.transition_norm_fiber_length"] = "0.3";
    std::string e = error_of(s);
    EXPECT_NE(e.find("gait.osim:42"), std::string::npos) << e;
    EXPECT_NE(e.find("'bifemsh_r'"), std::string::npos) << e;
    EXPECT_NE(e.find("ActiveForceLengthCurve.transition_norm_fiber_length"), std::string::npos)
        << e;

    s = millard_spec("bifemsh_r");
    s.properties["TendonForceLengthCurve.strain_at_one_norm_force"] = "-0.1";
    e = error_of(s);
    EXPECT_NE(e.find("TendonForceLengthCurve.strain_at_one_norm_force"), std::string::npos) << e;
    EXPECT_NE(e.find("-0.1"), std::string::npos) << e;

    s = millard_spec("bifemsh_r");
    s.properties["TendonForceLengthCurve.curviness"] = "0.5";  // only one of three
    e = error_of(s);
    EXPECT_NE(e.find("all together"), std::string::npos) << e;

    s = millard_spec("bifemsh_r");
    s.properties["optimal_fiber_length"] = "abc";
    e = error_of(s);
    EXPECT_NE(e.find("optimal_fiber_length"), std::string::npos) << e;

    s = millard_spec("bifemsh_r");
    s.properties["ForceVelocityCurve.isometric_slope"] = "0.5";
    e = error_of(s);
    EXPECT_NE(e.find("ForceVelocityCurve.isometric_slope"), std::string::npos) << e;
}

TEST(MillardMuscle, RegisteredInFactory) {
    EXPECT_TRUE(is_supported_muscle_type("Millard2012EquilibriumMuscle"));
    EXPECT_TRUE(is_supported_muscle_type("DeGrooteFregly2016Muscle"));
    EXPECT_TRUE(is_supported_muscle_type("Thelen2003Muscle"));
    EXPECT_FALSE(is_supported_muscle_type("RigidTendonMuscle"));
}

TEST(MillardMuscle, EvaluateDoesNotThrowOnBadInput) {
    auto m = build(millard_spec("m"));
    double z[2] = {0.5, std::nan("")};
    MuscleOutputs out;
    double zdot[2];
    EXPECT_NE(m->evaluate(z, 0.5, 0.3, 0.0, out, zdot), EvalStatus::Ok);
    z[1] = 0.15;
    EXPECT_NE(m->evaluate(z, 0.5, std::nan(""), 0.0, out, zdot), EvalStatus::Ok);
}
