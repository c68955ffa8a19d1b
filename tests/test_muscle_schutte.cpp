// Schutte1993Muscle_Deprecated (OpenSim 2.x equations) against its definitions: activation
// dynamics, the inverse force-velocity relation against its forward (Hill-type) form, the
// tendon force from its curve, and the isometric equilibrium's force balance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "muscle/schutte1993_muscle.h"

using namespace sinew;
using namespace sinew::muscle;

namespace {

Schutte1993Params wrist_like() {  // wrist.osim's FCR, with the class's default curves
    Schutte1993Params p;
    p.max_isometric_force = 59.7;
    p.optimal_fiber_length = 0.0628;
    p.tendon_slack_length = 0.2185;
    p.pennation_angle_at_optimal = 0.05410521;
    p.damping = 0.05;
    return p;
}

}  // namespace

TEST(Schutte1993, ActivationRisesWithAnExcitationDependentRateAndFallsAtAConstantOne) {
    const Schutte1993Muscle m("fcr", wrist_like());
    int compared = 0;
    for (double a : {0.02, 0.3, 0.9})
        for (double u : {0.0, 0.1, 0.5, 1.0}) {
            // In time units of time_scale (0.1 s): (u - a)(activation1 u + activation2) when
            // rising, (u - a) activation2 when falling.
            const double rate = u >= a ? (u - a) * (7.667 * u + 1.459854) : (u - a) * 1.459854;
            EXPECT_NEAR(m.activation_rate(a, u), rate / 0.1, 1e-12) << a << " " << u;
            ++compared;
        }
    EXPECT_EQ(compared, 12);
}

TEST(Schutte1993, FiberVelocityInvertsTheForceVelocityRelation) {
    const Schutte1993Muscle m("fcr", wrist_like());
    const double d = 0.05, kv = 0.15, k = 0.13 * kv / (kv + 1);
    // The relation the inverse solves (velocity v in optimal lengths per time_scale, active
    // isometric force Fa = a f_L): shortening (F < Fa), Hill's hyperbola of curvature 0.15
    // plus damping, F = Fa kv (1 + v) / (kv - v) + d v; lengthening, a hyperbola rising to
    // 1.4 Fa, F = Fa (1.4 v + k) / (v + k) + d v, k = 0.13 kv / (kv + 1).
    const double kTolerance = 1e-12;
    int shortening = 0, lengthening = 0;
    double worst = 0;
    for (double a : {0.05, 0.5, 1.0})
        for (double fa : {0.3, 1.0})
            for (double ratio : {0.0, 0.2, 0.7, 0.999, 1.0, 1.01, 1.2, 1.39, 2.0}) {
                const double Fa = a * fa, F = ratio * Fa;
                const double v = m.normalized_fiber_velocity(a, fa, F);
                const double back = F < Fa ? Fa * kv * (1 + v) / (kv - v) + d * v
                                           : Fa * (1.4 * v + k) / (v + k) + d * v;
                EXPECT_NEAR(back, F, kTolerance * (1 + F)) << a << " " << fa << " " << ratio;
                EXPECT_TRUE(F < Fa ? v < 0 : v >= 0);
                worst = std::max(worst, std::fabs(back - F));
                (F < Fa ? shortening : lengthening)++;
            }
    std::printf(
        "Schutte force-velocity: %d shortening, %d lengthening cases, largest force "
        "error %.2e (tolerance %.0e)\n",
        shortening, lengthening, worst, kTolerance);
    EXPECT_GT(shortening, 10);
    EXPECT_GT(lengthening, 10);
}

TEST(Schutte1993, EvaluateUsesTheTendonCurveAndTheVelocityRelation) {
    const Schutte1993Params p = wrist_like();
    const Schutte1993Muscle m("fcr", p);
    const auto tendon_curve = schutte_default_tendon_curve();
    int compared = 0;
    for (double lM : {0.055, 0.0628, 0.07})
        for (double L : {0.275, 0.28, 0.285}) {
            const double z[2] = {0.4, lM};
            double zdot[2];
            MuscleOutputs out;
            ASSERT_EQ(m.evaluate(z, 0.6, L, 0.01, out, zdot), EvalStatus::Ok);
            const double lceN = lM / p.optimal_fiber_length;
            const double ca = std::cos(std::asin(std::sin(p.pennation_angle_at_optimal) / lceN));
            const double strain = (L - lM * ca - p.tendon_slack_length) / p.tendon_slack_length;
            const double fT = strain < 0 ? 0 : tendon_curve->value(strain);
            EXPECT_NEAR(out.tendon_force, fT * p.max_isometric_force, 1e-12);
            // The fiber velocity is the relation's inverse at F = f_T / cos - f_P (>= 0).
            const double F = std::max(0.0, fT / ca - m.passive_force(lceN));
            const double vN = m.normalized_fiber_velocity(0.4, m.active_force(lceN), F);
            EXPECT_NEAR(zdot[1], vN * p.optimal_fiber_length / 0.1, 1e-12);
            EXPECT_NEAR(zdot[0], m.activation_rate(0.4, 0.6), 1e-12);
            ++compared;
        }
    EXPECT_EQ(compared, 9);
    // Without a passive curve the passive force is the exponential exp(8 (l - 1)) / exp(4).
    EXPECT_NEAR(m.passive_force(1.5), 1.0, 1e-12);
    EXPECT_NEAR(m.passive_force(1.0), std::exp(-4.0), 1e-15);
}

TEST(Schutte1993, EquilibriumBalancesTendonAndFiberForces) {
    const Schutte1993Params p = wrist_like();
    const Schutte1993Muscle m("fcr", p);
    const auto tendon_curve = schutte_default_tendon_curve();
    int compared = 0;
    double worst = 0;
    for (double a : {0.01, 0.2, 1.0})
        for (double L : {0.27, 0.28, 0.29}) {
            double z[2] = {a, p.optimal_fiber_length};
            m.equilibrate(z, a, L, 0.0);
            const double lceN = z[1] / p.optimal_fiber_length;
            const double ca = std::cos(m.pennation(lceN));
            const double strain =
                (L - z[1] * ca) / p.tendon_slack_length - 1.0;  // as OpenSim's iteration
            const double tendon =
                tendon_curve->value(std::max(0.0, strain)) * p.max_isometric_force;
            const double fiber = (m.active_force(lceN) * a + std::max(0.0, m.passive_force(lceN))) *
                                 p.max_isometric_force * ca;
            // OpenSim's iteration stops at 0.01 N.
            EXPECT_LE(std::fabs(tendon - fiber), 0.01) << a << " " << L;
            EXPECT_GT(tendon, 0.0);
            worst = std::max(worst, std::fabs(tendon - fiber));
            ++compared;
        }
    std::printf("Schutte equilibrium: %d cases, largest force imbalance %.2e N (tolerance 0.01)\n",
                compared, worst);
    EXPECT_EQ(compared, 9);
}

TEST(Schutte1993, ValidationNamesTheProperty) {
    Schutte1993Params p = wrist_like();
    p.damping = 0;
    EXPECT_EQ(validate(p), "damping must be > 0, got 0");
    p = wrist_like();
    p.time_scale = -1;
    EXPECT_EQ(validate(p), "time_scale must be > 0, got -1");
}
