// Thelen 2003 muscle models (OpenSim 3+ form and the 2.x "_Deprecated" form): curves against
// the published equations, force-velocity inversion, pennation, activation dynamics,
// equilibrium, property parsing and errors, and a fixed-length integration sanity check.
// Muscle parameters are arm26's BIClong (unpennated) and TRIlong (pennated).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "model/error.h"
#include "muscle/muscle_model.h"
#include "muscle/thelen2003_muscle.h"
#include "test_support.h"

using namespace sinew;
using namespace sinew::muscle;

namespace {

const double kPi = 3.14159265358979323846;

// arm26.osim (4.0) muscle properties, as text the way the reader stores them.
ForceSpec arm26_spec(const std::string &name) {
    ForceSpec s;
    s.type = "Thelen2003Muscle";
    s.name = name;
    s.is_muscle = true;
    s.where = {"arm26.osim", 1278};
    auto &p = s.properties;
    if (name == "BIClong") {
        p["max_isometric_force"] = "624.29999999999995";
        p["optimal_fiber_length"] = "0.1157";
        p["tendon_slack_length"] = "0.27229999999999999";
        p["pennation_angle_at_optimal"] = "0";
    } else {  // TRIlong
        p["max_isometric_force"] = "798.51999999999998";
        p["optimal_fiber_length"] = "0.13400000000000001";
        p["tendon_slack_length"] = "0.14299999999999999";
        p["pennation_angle_at_optimal"] = "0.20943951";
    }
    p["max_contraction_velocity"] = "10";
    p["FmaxTendonStrain"] = "0.033000000000000002";
    p["FmaxMuscleStrain"] = "0.59999999999999998";
    p["KshapeActive"] = "0.5";
    p["KshapePassive"] = "4";
    p["Af"] = "0.29999999999999999";
    p["Flen"] = "1.8";
    p["activation_time_constant"] = "0.01";
    p["deactivation_time_constant"] = "0.040000000000000001";
    return s;
}

// The same muscle in the 2.x file layout (Vmax, Vmax0, damping present).
ForceSpec arm26_deprecated_spec(const std::string &name) {
    ForceSpec s = arm26_spec(name);
    s.type = "Thelen2003Muscle_Deprecated";
    s.properties["Vmax"] = "10";
    s.properties["Vmax0"] = "5";
    s.properties["damping"] = "0.05";
    s.properties["min_control"] = "0";
    return s;
}

std::shared_ptr<const Thelen2003Muscle> modern(const std::string &name) {
    auto m = std::dynamic_pointer_cast<const Thelen2003Muscle>(
        make_muscle(arm26_spec(name), MuscleBuildOptions{}));
    EXPECT_TRUE(m);
    return m;
}

std::shared_ptr<const Thelen2003MuscleDeprecated> deprecated(const std::string &name) {
    auto m = std::dynamic_pointer_cast<const Thelen2003MuscleDeprecated>(
        make_muscle(arm26_deprecated_spec(name), MuscleBuildOptions{}));
    EXPECT_TRUE(m);
    return m;
}

double central_difference(const std::function<double(double)> &f, double x, double h = 1e-6) {
    return (f(x + h) - f(x - h)) / (2 * h);
}

// Expects an Error whose message contains every given fragment.
void expect_error(const std::function<void()> &f, std::initializer_list<const char *> parts) {
    try {
        f();
        ADD_FAILURE() << "no exception";
    } catch (const Error &e) {
        const std::string msg = e.what();
        for (const char *p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
}

// Classic RK4 over a muscle at a fixed path length and constant excitation.
void integrate(const MuscleModel &m, double *z, double u, double lmt, double t_end, double dt) {
    MuscleOutputs out;
    double k[4][2], y[2];
    for (double t = 0; t < t_end - 1e-12; t += dt) {
        const double c[4] = {0, 0.5, 0.5, 1};
        for (int s = 0; s < 4; ++s) {
            for (int i = 0; i < 2; ++i) y[i] = z[i] + (s ? c[s] * dt * k[s - 1][i] : 0);
            ASSERT_EQ(m.evaluate(y, u, lmt, 0.0, out, k[s]), EvalStatus::Ok);
        }
        for (int i = 0; i < 2; ++i)
            z[i] += dt / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
}

// The first `nrows` rows of a .sto file, by column label.
std::map<std::string, std::vector<double>> read_sto(const std::string &path, int nrows) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line) && line.rfind("endheader", 0) != 0) {
    }
    std::getline(in, line);
    std::vector<std::string> labels;
    std::istringstream ls(line);
    for (std::string l; std::getline(ls, l, '\t');) labels.push_back(l);
    std::map<std::string, std::vector<double>> cols;
    for (int r = 0; r < nrows && std::getline(in, line); ++r) {
        std::istringstream vs(line);
        double v;
        for (size_t c = 0; c < labels.size() && (vs >> v); ++c) cols[labels[c]].push_back(v);
    }
    return cols;
}

}  // namespace

// ---- Modern form: curves ------------------------------------------------------------------

TEST(Thelen2003, ActiveForceLengthIsGaussian) {
    auto m = modern("BIClong");
    EXPECT_DOUBLE_EQ(m->active_force_length(1.0), 1.0);
    // f_L = exp(-(l-1)^2 / gamma), gamma = KshapeActive = 0.5 (Thelen eq. 2).
    EXPECT_NEAR(m->active_force_length(1.0 + std::sqrt(0.5)), std::exp(-1.0), 1e-15);
    EXPECT_NEAR(m->active_force_length(0.5), std::exp(-0.25 / 0.5), 1e-15);
    for (double l : {0.4, 0.8, 1.0, 1.3, 1.7})
        EXPECT_NEAR(m->active_force_length_slope(l),
                    central_difference([&](double x) { return m->active_force_length(x); }, l),
                    1e-7);
}

TEST(Thelen2003, PassiveForceLength) {
    auto m = modern("BIClong");
    EXPECT_EQ(m->passive_force_length(0.9), 0.0);
    EXPECT_EQ(m->passive_force_length(1.0), 0.0);
    // Reaches 1 at FmaxMuscleStrain (Thelen eq. 3 with the -1 offset of OpenSim 3+).
    EXPECT_NEAR(m->passive_force_length(1.6), 1.0, 1e-14);
    const double k = 4, e0 = 0.6, l = 1.3;
    EXPECT_NEAR(m->passive_force_length(l), (std::exp(k * (l - 1) / e0) - 1) / (std::exp(k) - 1),
                1e-15);
    for (double x : {1.1, 1.4, 1.8})
        EXPECT_NEAR(m->passive_force_length_slope(x),
                    central_difference([&](double y) { return m->passive_force_length(y); }, x),
                    1e-6);
}

TEST(Thelen2003, TendonForceLength) {
    auto m = modern("BIClong");
    const double e0 = 0.033;
    const double e3 = std::exp(3.0);
    const double etoe = 99 * e0 * e3 / (166 * e3 - 67);
    EXPECT_NEAR(m->toe_strain(), etoe, 1e-16);
    EXPECT_NEAR(m->toe_strain() / e0, 0.609, 5e-4);  // the paper's rounded 0.609 e0
    EXPECT_EQ(m->tendon_force_length(1.0), 0.0);
    EXPECT_EQ(m->tendon_force_length(0.98), 0.0);
    EXPECT_NEAR(m->tendon_force_length(1.0 + etoe), 0.33, 1e-14);
    EXPECT_NEAR(m->tendon_force_length(1.0 + e0), 1.0, 1e-14);  // f_T(e0) = 1
    // Toe region, Thelen eq. 4: F_toe (exp(k e / e_toe) - 1) / (exp(k) - 1).
    const double e = 0.5 * etoe;
    EXPECT_NEAR(m->tendon_force_length(1 + e), 0.33 * (std::exp(3 * e / etoe) - 1) / (e3 - 1),
                1e-15);
    // Slope continuous at the toe, and matching finite differences.
    EXPECT_NEAR(m->tendon_force_length_slope(1 + etoe - 1e-12),
                m->tendon_force_length_slope(1 + etoe + 1e-12), 1e-6);
    for (double x : {1.005, 1.015, 1.03, 1.05})
        EXPECT_NEAR(
            m->tendon_force_length_slope(x),
            central_difference([&](double y) { return m->tendon_force_length(y); }, x, 1e-8), 1e-4);
}

// ---- Modern form: force-velocity ----------------------------------------------------------

TEST(Thelen2003, ForceVelocityInverse) {
    auto m = modern("BIClong");
    for (double a : {0.05, 0.5, 1.0}) {
        for (double fal : {0.6, 1.0}) {
            const double A = a * fal;
            // Isometric force -> zero velocity.
            EXPECT_NEAR(m->normalized_fiber_velocity(a, fal, A), 0.0, 1e-15);
            // Zero force -> the maximum shortening speed scaled by (0.25 + 0.75 a).
            EXPECT_NEAR(m->normalized_fiber_velocity(a, fal, 0.0), -(0.25 + 0.75 * a), 1e-14);
        }
    }
    // Thelen eq. 6-7 at a = 1, f_L = 1, F = 0.5 (concentric): b = 1 + 0.5/Af.
    EXPECT_NEAR(m->normalized_fiber_velocity(1.0, 1.0, 0.5), (0.5 - 1.0) / (1.0 + 0.5 / 0.3),
                1e-15);
    // Eccentric F = 1.3: b = (2 + 2/Af)(Flen - F)/(Flen - 1).
    const double b = (2 + 2 / 0.3) * (1.8 - 1.3) / 0.8;
    EXPECT_NEAR(m->normalized_fiber_velocity(1.0, 1.0, 1.3), 0.3 / b, 1e-15);
    // Linear extrapolation: continuous at both ends, slope matches at the threshold.
    const double F0 = 0.95 * 1.8 * 0.7;
    EXPECT_NEAR(m->normalized_fiber_velocity(0.7, 1.0, F0 - 1e-10),
                m->normalized_fiber_velocity(0.7, 1.0, F0 + 1e-10), 1e-8);
    EXPECT_NEAR(m->normalized_fiber_velocity(0.7, 1.0, -1e-12),
                m->normalized_fiber_velocity(0.7, 1.0, 1e-12), 1e-10);
    EXPECT_GT(m->normalized_fiber_velocity(0.7, 1.0, 2.0),
              m->normalized_fiber_velocity(0.7, 1, F0));
    // Newton inverse: f_V for a velocity reproduces that velocity.
    int checked = 0;
    for (double a : {0.1, 0.6, 1.0})
        for (double v : {-0.9, -0.3, -0.01, 0.0, 0.05, 0.4, 1.5}) {
            const double fv = m->force_velocity_multiplier(a, 0.9, v, 1e-12, 100);
            ASSERT_TRUE(std::isfinite(fv)) << a << " " << v;
            if (v > -(0.25 + 0.75 * a))
                EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, a * 0.9 * fv), v, 1e-10);
            else  // faster than the zero-force speed: OpenSim clamps f_V at 0
                EXPECT_EQ(fv, 0.0) << a << " " << v;
            ++checked;
        }
    EXPECT_EQ(checked, 21);
    EXPECT_NEAR(m->force_velocity_multiplier(0.3, 1.0, 0.0, 1e-10, 100), 1.0, 1e-12);
}

// ---- Modern form: pennation and activation ------------------------------------------------

TEST(Thelen2003, FixedWidthPennation) {
    auto tri = modern("TRIlong");
    const double lopt = 0.134, pen = 0.20943951;
    const double h = lopt * std::sin(pen);
    EXPECT_NEAR(tri->pennation_angle(lopt), pen, 1e-12);
    EXPECT_NEAR(tri->pennation_angle(2 * lopt), std::asin(h / (2 * lopt)), 1e-15);
    EXPECT_NEAR(tri->minimum_fiber_length(), h / std::sin(std::acos(0.1)), 1e-15);
    EXPECT_NEAR(tri->pennation_angle(0.5 * tri->minimum_fiber_length()), std::acos(0.1), 1e-15);
    auto bic = modern("BIClong");
    EXPECT_EQ(bic->pennation_angle(0.05), 0.0);
    EXPECT_EQ(bic->minimum_fiber_length(), 0.0);  // h = 0: no floor above zero
}

TEST(Thelen2003, ActivationDynamics) {
    auto m = modern("BIClong");
    const double ta = 0.01, td = 0.04;
    // Rising: tau = ta (0.5 + 1.5 a); falling: tau = td / (0.5 + 1.5 a) (Thelen eq. 1).
    EXPECT_NEAR(m->activation_rate(0.2, 0.7), 0.5 / (ta * (0.5 + 1.5 * 0.2)), 1e-12);
    EXPECT_NEAR(m->activation_rate(0.6, 0.1), -0.5 * (0.5 + 1.5 * 0.6) / td, 1e-12);
    EXPECT_EQ(m->activation_rate(0.3, 0.3), 0.0);
    // The activation is clamped to [0.01, 1] first; the excitation is not.
    EXPECT_NEAR(m->activation_rate(0.0, 0.5), m->activation_rate(0.01, 0.5), 1e-12);
    EXPECT_NEAR(m->activation_rate(1.2, 1.0), m->activation_rate(1.0, 1.0), 1e-12);
    EXPECT_NEAR(m->activation_rate(0.5, 1.5), 1.0 / (ta * (0.5 + 1.5 * 0.5)), 1e-12);
    EXPECT_DOUBLE_EQ(m->min_control(), 0.01);
    EXPECT_DOUBLE_EQ(m->max_control(), 1.0);
}

// ---- Modern form: equilibrium and evaluation ----------------------------------------------

TEST(Thelen2003, EquilibriumNearOptimal) {
    for (const char *name : {"BIClong", "TRIlong"}) {
        auto m = modern(name);
        const Thelen2003Params &p = m->params();
        const double lmt =
            p.optimal_fiber_length * std::cos(p.pennation_angle_at_optimal) + p.tendon_slack_length;
        for (double a : {0.01, 0.05, 0.5, 1.0}) {
            auto r = m->solve_equilibrium(a, lmt, 0.0);
            ASSERT_EQ(r.status, Thelen2003Muscle::EquilibriumStatus::Converged) << name << a;
            EXPECT_LT(std::fabs(r.residual), 1e-8 * p.max_isometric_force);
            EXPECT_LE(r.iterations, 20);
            // The tendon stretches (3.3% at F_max, BIClong's is 2.4 l_opt long), so the fiber
            // ends up a little shorter than optimal, more so the higher the activation.
            EXPECT_NEAR(r.fiber_length / p.optimal_fiber_length, 1.0, 0.1) << name << " " << a;
            EXPECT_LE(r.fiber_length, p.optimal_fiber_length * (1 + 1e-6));
            // The state evaluates to the same balance: tendon = fiber force along the tendon,
            // and the fiber is (nearly) isometric.
            double z[2] = {a, 0}, zdot[2];
            m->equilibrate(z, a, lmt, 0.0);
            EXPECT_EQ(z[1], r.fiber_length);
            MuscleOutputs out;
            ASSERT_EQ(m->evaluate(z, a, lmt, 0.0, out, zdot), EvalStatus::Ok);
            EXPECT_NEAR(out.fiber_force * std::cos(out.pennation_angle), out.tendon_force,
                        1e-6 * p.max_isometric_force);
            EXPECT_NEAR(zdot[1], 0.0, 1e-6);
            if (a == 0.5)
                std::printf("%s a=0.5: lM/lopt = %.9f, F_T = %.6f N, %d iterations\n", name,
                            r.fiber_length / p.optimal_fiber_length, r.tendon_force, r.iterations);
        }
    }
}

TEST(Thelen2003, EquilibriumWithLengtheningSpeed) {
    auto m = modern("TRIlong");
    const double lmt = 0.134 * std::cos(0.20943951) + 0.143 + 0.004;
    auto r = m->solve_equilibrium(0.3, lmt, 0.05);
    ASSERT_EQ(r.status, Thelen2003Muscle::EquilibriumStatus::Converged);
    EXPECT_LT(std::fabs(r.residual), r.tolerance);
    // Lengthening: the eccentric force-velocity multiplier lowers the needed fiber length...
    auto r0 = m->solve_equilibrium(0.3, lmt, 0.0);
    EXPECT_NE(r.fiber_length, r0.fiber_length);
    // ... and the evaluated fiber velocity is lengthening, below the path speed / cos(phi).
    double z[2] = {0.3, r.fiber_length}, zdot[2];
    MuscleOutputs out;
    ASSERT_EQ(m->evaluate(z, 0.3, lmt, 0.05, out, zdot), EvalStatus::Ok);
    EXPECT_GT(zdot[1], 0.0);
    EXPECT_LT(zdot[1], 0.05 / std::cos(out.pennation_angle) + 1e-9);
}

TEST(Thelen2003, EquilibriumAtFiberFloor) {
    auto m = modern("TRIlong");
    // Path shorter than the tendon slack length: the fiber ends at its minimum length.
    auto r = m->solve_equilibrium(0.5, 0.10, 0.0);
    EXPECT_EQ(r.status, Thelen2003Muscle::EquilibriumStatus::AtLowerBound);
    EXPECT_DOUBLE_EQ(r.fiber_length, m->minimum_fiber_length());
    // At the floor and shortening: the fiber velocity is held at zero.
    double z[2] = {0.5, m->minimum_fiber_length()}, zdot[2];
    MuscleOutputs out;
    ASSERT_EQ(m->evaluate(z, 0.5, 0.10, 0.0, out, zdot), EvalStatus::Ok);
    EXPECT_EQ(zdot[1], 0.0);
    EXPECT_EQ(out.active_fiber_force, 0.0);
}

TEST(Thelen2003, EvaluateClampsActivationForForce) {
    auto m = modern("BIClong");
    const double lmt = 0.1157 + 0.2723 + 0.002;
    double z1[2] = {0.0, 0.11}, z2[2] = {0.01, 0.11}, d1[2], d2[2];
    MuscleOutputs o1, o2;
    ASSERT_EQ(m->evaluate(z1, 0.2, lmt, 0, o1, d1), EvalStatus::Ok);
    ASSERT_EQ(m->evaluate(z2, 0.2, lmt, 0, o2, d2), EvalStatus::Ok);
    EXPECT_EQ(o1.activation, 0.01);
    EXPECT_EQ(d1[1], d2[1]);
    EXPECT_EQ(d1[0], d2[0]);
    // Velocity in m/s: normalized velocity * Vmax * l_opt.
    const double tlN = (lmt - 0.11) / 0.2723;
    const double lceN = 0.11 / 0.1157;
    const double fal = m->active_force_length(lceN);
    const double F = m->tendon_force_length(tlN) - m->passive_force_length(lceN);
    EXPECT_NEAR(d1[1], m->normalized_fiber_velocity(0.01, fal, F) * 10 * 0.1157, 1e-12);
}

// ---- Deprecated (2.x) form ----------------------------------------------------------------

TEST(Thelen2003Deprecated, Curves) {
    auto m = deprecated("BIClong");
    const double lopt = 0.1157, lts = 0.2723, e0 = 0.033;
    const double rest = lts / lopt;
    // Tendon length is normalized by l_opt; strain relative to the slack length.
    EXPECT_NEAR(m->tendon_force(rest), 0.001, 1e-15);
    EXPECT_NEAR(m->tendon_force(rest * 0.9), 0.001 * 0.9, 1e-15);
    const double toe = 0.609 * e0;
    EXPECT_NEAR(m->tendon_force(rest * (1 + toe)), 0.333333 + 0.001 * (1 + toe), 1e-12);
    EXPECT_NEAR(m->tendon_force(rest * (1 + e0)),
                1.712 / e0 * (e0 - toe) + 0.333333 + 0.001 * (1 + e0), 1e-12);
    // Passive: exp(k(l-1)/e0)/exp(k), nonzero below optimal, 1 at 1 + e0M, then linear.
    const double k = 4, eM = 0.6;
    EXPECT_NEAR(m->passive_force_length(1.0), std::exp(-k), 1e-16);
    EXPECT_NEAR(m->passive_force_length(0.8), std::exp(k * -0.2 / eM) / std::exp(k), 1e-16);
    EXPECT_NEAR(m->passive_force_length(1.6), 1.0, 1e-14);
    EXPECT_NEAR(m->passive_force_length(1.7), 1.0 + k / eM * 0.1, 1e-12);
    EXPECT_DOUBLE_EQ(m->active_force_length(1.0), 1.0);
    EXPECT_NEAR(m->active_force_length(0.5), std::exp(-0.25 / 0.5), 1e-15);
}

TEST(Thelen2003Deprecated, ForceVelocityWithDamping) {
    auto m = deprecated("BIClong");
    const double Af = 0.3, Flen = 1.8, d = 0.05;
    for (double a : {0.02, 0.5, 1.0}) {
        const double Fa = a * 0.9;
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, Fa), 0.0, 1e-15);
        // No (0.25 + 0.75 a) factor; damping in the denominator.
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, 0.0), -Fa / (Fa + d), 1e-15);
        const double F = 0.5 * Fa;
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, F), (F - Fa) / (Fa + F / Af + d), 1e-15);
        const double Fe = 1.4 * Fa;
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, Fe),
                    (Fe - Fa) / ((2 + 2 / Af) * (Fa * Flen - Fe) / (Flen - 1) + d), 1e-13);
        // Continuous across both extrapolation boundaries.
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, -1e-12),
                    m->normalized_fiber_velocity(a, 0.9, 1e-12), 1e-9);
        const double F0 = 0.95 * Fa * Flen;
        EXPECT_NEAR(m->normalized_fiber_velocity(a, 0.9, F0 * (1 - 1e-12)),
                    m->normalized_fiber_velocity(a, 0.9, F0 * (1 + 1e-12)), 1e-7);
    }
    // Activation-scaled maximum velocity: Vmax0 + a (Vmax - Vmax0), times l_opt.
    EXPECT_NEAR(m->max_velocity(0.0), 5 * 0.1157, 1e-15);
    EXPECT_NEAR(m->max_velocity(0.5), 7.5 * 0.1157, 1e-15);
    EXPECT_NEAR(m->max_velocity(1.0), 10 * 0.1157, 1e-15);
}

TEST(Thelen2003Deprecated, ActivationDynamicsUnclamped) {
    auto m = deprecated("BIClong");
    EXPECT_NEAR(m->activation_rate(0.2, 0.7), 0.5 / 0.01, 1e-12);
    EXPECT_NEAR(m->activation_rate(0.6, 0.1), -0.5 / 0.04, 1e-12);
    EXPECT_NEAR(m->activation_rate(0.001, 0.0), -0.001 / 0.04, 1e-15);  // no lower clamp
    EXPECT_DOUBLE_EQ(m->min_control(), 0.0);
}

TEST(Thelen2003Deprecated, Pennation) {
    auto m = deprecated("TRIlong");
    EXPECT_NEAR(m->pennation_angle_normalized(1.0), 0.20943951, 1e-12);
    EXPECT_NEAR(m->pennation_angle_normalized(std::sin(0.20943951) * 0.999), kPi / 2, 0);
    EXPECT_EQ(m->pennation_angle_normalized(0.0), 0.0);
}

TEST(Thelen2003Deprecated, EquilibriumAndEvaluate) {
    for (const char *name : {"BIClong", "TRIlong"}) {
        auto m = deprecated(name);
        const auto &p = m->params();
        const double lmt =
            p.optimal_fiber_length * std::cos(p.pennation_angle_at_optimal) + p.tendon_slack_length;
        for (double a : {0.01, 0.2, 1.0}) {
            auto r = m->solve_equilibrium(a, lmt);
            EXPECT_LE(std::fabs(r.residual), 0.01) << name << " " << a;
            EXPECT_LT(r.iterations, 100);
            EXPECT_NEAR(r.fiber_length / p.optimal_fiber_length, 1.0, 0.1);
            double z[2] = {a, 0}, zdot[2];
            m->equilibrate(z, a, lmt, 0.0);
            MuscleOutputs out;
            ASSERT_EQ(m->evaluate(z, a, lmt, 0.0, out, zdot), EvalStatus::Ok);
            // Tendon force vs (a f_L + f_PE) F_max cos(phi), to the 0.01 N iteration limit.
            const double lceN = z[1] / p.optimal_fiber_length;
            const double fiber =
                (a * m->active_force_length(lceN) + m->passive_force_length(lceN)) *
                p.max_isometric_force * std::cos(out.pennation_angle);
            EXPECT_NEAR(out.tendon_force, fiber, 0.0100001);
            // Balanced means isometric, up to the damping and the 0.01 N slack.
            EXPECT_NEAR(zdot[1], 0.0, 1e-3);
            if (a == 0.2)
                std::printf("%s (2.x) a=0.2: lM/lopt = %.9f, F_T = %.6f N, %d iterations\n", name,
                            lceN, out.tendon_force, r.iterations);
        }
    }
}

TEST(Thelen2003Deprecated, NonPositiveFiberIsDiscarded) {
    auto m = deprecated("BIClong");
    double z[2] = {0.1, -0.01}, zdot[2];
    MuscleOutputs out;
    EXPECT_EQ(m->evaluate(z, 0.1, 0.39, 0, out, zdot), EvalStatus::FiberTooShort);
    const std::string msg = m->describe_failure(EvalStatus::FiberTooShort, z, 0.39);
    EXPECT_NE(msg.find("BIClong"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-0.01"), std::string::npos) << msg;
}

// ---- Factory and properties ---------------------------------------------------------------

TEST(MuscleFactory, TypesAndDefaults) {
    EXPECT_TRUE(is_supported_muscle_type("Thelen2003Muscle"));
    EXPECT_TRUE(is_supported_muscle_type("Thelen2003Muscle_Deprecated"));
    EXPECT_FALSE(is_supported_muscle_type("Millard2012EquilibriumMuscle_X"));

    MuscleBuildOptions legacy;
    legacy.thelen_deprecated = true;
    auto d = make_muscle(arm26_spec("BIClong"), legacy);
    EXPECT_STREQ(d->type_name(), "Thelen2003Muscle_Deprecated");
    auto m = make_muscle(arm26_spec("BIClong"), MuscleBuildOptions{});
    EXPECT_STREQ(m->type_name(), "Thelen2003Muscle");
    EXPECT_EQ(m->num_states(), 2);
    EXPECT_STREQ(m->state_suffix(0), "activation");
    EXPECT_STREQ(m->state_suffix(1), "fiber_length");
    EXPECT_NEAR(m->max_isometric_force(), 624.3, 1e-9);
    double z[2];
    m->default_states(z);
    EXPECT_EQ(z[0], 0.05);
    EXPECT_EQ(z[1], 0.1);

    // Absent properties take OpenSim 4's class defaults.
    ForceSpec bare;
    bare.type = "Thelen2003Muscle";
    bare.name = "bare";
    auto b = std::dynamic_pointer_cast<const Thelen2003Muscle>(make_muscle(bare, MuscleBuildOptions{}));
    ASSERT_TRUE(b);
    const auto &p = b->params();
    EXPECT_EQ(p.max_isometric_force, 1000);
    EXPECT_EQ(p.optimal_fiber_length, 0.1);
    EXPECT_EQ(p.tendon_slack_length, 0.2);
    EXPECT_EQ(p.FmaxTendonStrain, 0.04);
    EXPECT_EQ(p.KshapeActive, 0.45);
    EXPECT_EQ(p.KshapePassive, 5.0);
    EXPECT_EQ(p.Af, 0.25);
    EXPECT_EQ(p.Flen, 1.4);
    EXPECT_EQ(p.activation_time_constant, 0.015);
    EXPECT_EQ(p.deactivation_time_constant, 0.05);
    EXPECT_NEAR(p.maximum_pennation_angle, std::acos(0.1), 1e-15);
    bare.type = "Thelen2003Muscle_Deprecated";
    auto bd = std::dynamic_pointer_cast<const Thelen2003MuscleDeprecated>(
        make_muscle(bare, MuscleBuildOptions{}));
    ASSERT_TRUE(bd);
    EXPECT_EQ(bd->params().KshapeActive, 0.5);
    EXPECT_EQ(bd->params().damping, 0.05);
    EXPECT_EQ(bd->params().Vmax0, 5.0);
}

TEST(MuscleFactory, BadPropertiesAreNamed) {
    auto with = [](const char *key, const char *value) {
        ForceSpec s = arm26_spec("BIClong");
        s.properties[key] = value;
        return s;
    };
    const MuscleBuildOptions o;
    expect_error([&] { make_muscle(with("optimal_fiber_length", "abc"), o); },
                 {"arm26.osim:1278", "Thelen2003Muscle 'BIClong'", "optimal_fiber_length", "abc"});
    expect_error([&] { make_muscle(with("optimal_fiber_length", "0.1x"), o); }, {"'0.1x'"});
    expect_error([&] { make_muscle(with("optimal_fiber_length", " "), o); }, {"empty"});
    expect_error([&] { make_muscle(with("optimal_fiber_length", "-0.1"), o); },
                 {"optimal_fiber_length must be > 0, got -0.1"});
    expect_error([&] { make_muscle(with("tendon_slack_length", "0"), o); },
                 {"tendon_slack_length must be > 0"});
    expect_error([&] { make_muscle(with("max_isometric_force", "-5"), o); },
                 {"max_isometric_force must be >= 0, got -5"});
    expect_error([&] { make_muscle(with("Flen", "1"), o); }, {"Flen must be > 1"});
    expect_error([&] { make_muscle(with("min_control", "0"), o); },
                 {"min_control", "minimum_activation"});
    expect_error([&] { make_muscle(with("minimum_activation", "0.001"), o); },
                 {"minimum_activation must be in [0.01, 1)"});
    expect_error([&] { make_muscle(with("pennation_angle_at_optimal", "2"), o); },
                 {"pennation_angle_at_optimal"});
    expect_error([&] { make_muscle(with("max_isometric_force", "nan"), o); }, {"finite"});
    expect_error([&] { make_muscle(with("ignore_tendon_compliance", "true"), o); },
                 {"ignore_tendon_compliance"});
    expect_error([&] { make_muscle(with("ignore_tendon_compliance", "maybe"), o); },
                 {"true or false", "maybe"});
    ForceSpec d = arm26_deprecated_spec("TRIlong");
    d.properties["damping"] = "-1";
    expect_error([&] { make_muscle(d, o); },
                 {"Thelen2003Muscle_Deprecated 'TRIlong'", "damping must be >= 0, got -1"});
    ForceSpec u = arm26_spec("BIClong");
    u.type = "FooMuscle";
    u.where = {"x.osim", 5};
    expect_error([&] { make_muscle(u, o); },
                 {"unsupported muscle type 'FooMuscle' for 'BIClong' (x.osim:5)"});
}

// ---- Sanity: a single muscle at a fixed path length ---------------------------------------

TEST(ThelenIntegration, FixedLengthSettlesToEquilibrium) {
    // From an equilibrium at a = 0.05, step the excitation to 0.5 and integrate 0.5 s: the
    // activation reaches the excitation and the fiber settles where the equilibrium solver
    // puts it for that activation.
    for (const char *name : {"BIClong", "TRIlong"}) {
        auto m = modern(name);
        const auto &p = m->params();
        const double lmt = p.optimal_fiber_length * std::cos(p.pennation_angle_at_optimal) +
                           p.tendon_slack_length + 0.003;
        double z[2] = {0.05, 0};
        m->equilibrate(z, 0.05, lmt, 0);
        integrate(*m, z, 0.5, lmt, 0.5, 1e-5);
        EXPECT_NEAR(z[0], 0.5, 1e-9) << name;
        const auto r = m->solve_equilibrium(0.5, lmt, 0);
        EXPECT_NEAR(z[1], r.fiber_length, 1e-7) << name;
        std::printf("%s: settled lM = %.9f, equilibrium %.9f\n", name, z[1], r.fiber_length);

        auto d = deprecated(name);
        double y[2] = {0.05, 0};
        d->equilibrate(y, 0.05, lmt, 0);
        integrate(*d, y, 0.5, lmt, 0.5, 1e-5);
        EXPECT_NEAR(y[0], 0.5, 1e-9) << name;
        const auto rd = d->solve_equilibrium(0.5, lmt);
        // The 2.x equilibrium stops at 0.01 N; convert through the combined stiffness.
        EXPECT_NEAR(y[1], rd.fiber_length, 2e-5) << name;
        std::printf("%s (2.x): settled lM = %.9f, equilibrium %.9f\n", name, y[1], rd.fiber_length);
    }
}

// ---- Both forms against the two OpenSim references, without the skeleton -----------------

TEST(ThelenReferences, DeprecatedVelocityAndModernEquilibriumAgree) {
    // At t = 0 both references sit at the default pose (q = 0), so each muscle has one path
    // length there. (1) The 2.x standard starts at a = 0.01, lM = l_opt: infer that path
    // length as the one whose 2.x fiber velocity matches the file's first steps (quadratic
    // fit through t = 0, 1e-8, 3e-8 s). (2) At that length the modern equilibrium at a = 0.05
    // must give OpenSim 4.1's initial fiber length. Tolerance 1e-7 m (the inferred path length
    // carries the finite-difference error; the 4.1 file prints 1e-10 m).
    const auto old_rows =
        read_sto(sinew::test::data_path("opensim-core/HEAD/Forward/std_arm26_states.sto"), 3);
    const auto new_rows =
        read_sto(sinew::test::data_path("opensim41/arm26_SO_tol1e-8_states.sto"), 1);
    struct M {
        const char *name;
        double fmax, lopt, lts, pen;
    };
    const M muscles[] = {
        {"TRIlong", 798.52, 0.134, 0.143, 0.20943951}, {"TRIlat", 624.3, 0.1138, 0.098, 0.15707963},
        {"TRImed", 624.3, 0.1138, 0.0908, 0.15707963}, {"BIClong", 624.3, 0.1157, 0.2723, 0},
        {"BICshort", 435.56, 0.1321, 0.1923, 0},       {"BRA", 987.26, 0.0858, 0.0535, 0}};
    auto text = [](double v) {
        std::ostringstream o;
        o.precision(17);
        o << v;
        return o.str();
    };
    int compared = 0;
    const auto &t = old_rows.at("time");
    ASSERT_EQ(t.size(), 3u);
    for (const M &m : muscles) {
        ForceSpec s = arm26_spec("BIClong");
        s.name = m.name;
        s.properties["max_isometric_force"] = text(m.fmax);
        s.properties["optimal_fiber_length"] = text(m.lopt);
        s.properties["tendon_slack_length"] = text(m.lts);
        s.properties["pennation_angle_at_optimal"] = text(m.pen);
        auto mod = std::dynamic_pointer_cast<const Thelen2003Muscle>(make_muscle(s, MuscleBuildOptions{}));
        s.type = "Thelen2003Muscle_Deprecated";
        auto dep = make_muscle(s, MuscleBuildOptions{});

        const auto &l = old_rows.at(std::string(m.name) + ".fiber_length");
        const auto &a = old_rows.at(std::string(m.name) + ".activation");
        ASSERT_EQ(l.size(), 3u);
        const double h = t[1];
        ASSERT_NEAR(t[2], 3 * h, 1e-15);
        const double v0 = (9 * (l[1] - l[0]) - (l[2] - l[0])) / (6 * h);
        // Bisection on the path length: the 2.x fiber velocity rises with it.
        double lo = 0.5 * m.lts, hi = m.lts + 2 * m.lopt;
        const double z[2] = {a[0], l[0]};
        double zdot[2];
        MuscleOutputs out;
        for (int i = 0; i < 200; ++i) {
            const double mid = 0.5 * (lo + hi);
            ASSERT_EQ(dep->evaluate(z, a[0], mid, 0, out, zdot), EvalStatus::Ok);
            (zdot[1] < v0 ? lo : hi) = mid;
        }
        const double lmt = 0.5 * (lo + hi);
        const std::string col = std::string("/forceset/") + m.name;
        ASSERT_EQ(new_rows.at(col + "/activation").at(0), 0.05);
        const double ref = new_rows.at(col + "/fiber_length").at(0);
        double y[2] = {0.05, 0};
        mod->equilibrate(y, 0.05, lmt, 0.0);
        EXPECT_NEAR(y[1], ref, 1e-7) << m.name;
        std::printf("%-8s path length at q=0 %.9f m: modern equilibrium %.10f, OpenSim 4.1 %.10f\n",
                    m.name, lmt, y[1], ref);
        ++compared;
    }
    EXPECT_EQ(compared, 6);
}
