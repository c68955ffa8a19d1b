// Schutte 1993 muscle, OpenSim 2.x form. See schutte1993_muscle.h.
#include "muscle/schutte1993_muscle.h"

#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/constants.h"
#include "model/error.h"
#include "muscle/format.h"

namespace sinew::muscle {

namespace {

// The "equal within round-off" threshold of OpenSim's SIMM-era code.
const double kRoundoff = 2e-13;
// Constants of the inverse force-velocity relation (Schutte and Raasch): the shortening
// curvature, the lengthening slope factor and the lengthening force asymptote.
const double kCurvature = 0.15;
const double kSlope = 0.13;
const double kEccentricMax = 1.4;

}  // namespace

FunctionPtr schutte_default_tendon_curve() {
    return make_natural_cubic_spline(
        {-10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103,
         0.0118, 0.0123, 9.2, 9.201, 9.202, 20.0},
        {0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227,
         345.0, 345.0, 345.0, 345.0});
}

FunctionPtr schutte_default_active_curve() {
    return make_natural_cubic_spline(
        {-5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538,
         0.52725,   0.62875,   0.71875,   0.86125,   1.045,     1.2175,   1.43875,
         1.5,       1.615385,  2.0,       2.961538,  3.692308,  5.461538, 9.901902},
        {0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859,
         0.226667, 0.636667, 0.856667, 0.95,     0.993333, 0.77,     0.246667,
         0.193821, 0.133252, 0.072683, 0.044417, 0.036341, 0.021899, 0.007332});
}

std::string validate(const Schutte1993Params &p) {
    auto positive = [](const char *name, double v) -> std::string {
        if (!(v > 0)) return std::string(name) + " must be > 0, got " + fmt(v);
        return {};
    };
    std::string e = validate_hill_basics(p.max_isometric_force, p.optimal_fiber_length,
                                         p.tendon_slack_length, p.pennation_angle_at_optimal);
    if (!e.empty()) return e;
    if (!(e = positive("time_scale", p.time_scale)).empty()) return e;
    if (!(p.activation1 >= 0)) return "activation1 must be >= 0, got " + fmt(p.activation1);
    if (!(e = positive("activation2", p.activation2)).empty()) return e;
    // The force-velocity inverse divides by the damping.
    if (!(e = positive("damping", p.damping)).empty()) return e;
    if (!(p.max_control >= p.min_control))
        return "max_control (" + fmt(p.max_control) + ") is less than min_control (" +
               fmt(p.min_control) + ")";
    if (!std::isfinite(p.default_activation))
        return "default_activation must be finite, got " + fmt(p.default_activation);
    if (!std::isfinite(p.default_fiber_length))
        return "default_fiber_length must be finite, got " + fmt(p.default_fiber_length);
    return {};
}

Schutte1993Muscle::Schutte1993Muscle(std::string name, Schutte1993Params p)
    : ActivationFiberMuscle(std::move(name), basics_of(p)), p_(std::move(p)) {
    if (!p_.tendon_force_length) p_.tendon_force_length = schutte_default_tendon_curve();
    if (!p_.active_force_length) p_.active_force_length = schutte_default_active_curve();
}

void Schutte1993Muscle::default_states(double *z) const {
    z[0] = p_.default_activation;
    z[1] = p_.default_fiber_length < 0 ? p_.optimal_fiber_length : p_.default_fiber_length;
}

double Schutte1993Muscle::activation_rate(double a, double u) const {
    // In normalized time: rising at (u - a)(activation1 u + activation2), falling at
    // (u - a) activation2.
    const double rate =
        u >= a ? (u - a) * (p_.activation1 * u + p_.activation2) : (u - a) * p_.activation2;
    return rate / p_.time_scale;
}

double Schutte1993Muscle::tendon_force(double strain) const {
    return strain < 0.0 ? 0.0 : p_.tendon_force_length->value(strain);
}

double Schutte1993Muscle::active_force(double lceN) const {
    const double f = p_.active_force_length->value(lceN);
    return f < 0.0 ? 0.0 : f;
}

double Schutte1993Muscle::passive_force(double lceN) const {
    if (p_.passive_force_length) return p_.passive_force_length->value(lceN);
    return std::exp(8.0 * (lceN - 1.0)) / std::exp(4.0);
}

double Schutte1993Muscle::pennation(double lceN) const {
    if (lceN < DBL_EPSILON) return 0.0;
    const double s = std::sin(p_.pennation_angle_at_optimal) / lceN;
    if (std::isnan(s) || s <= 0.0) return 0.0;
    if (s >= 1.0) return kPi / 2.0;
    return std::asin(s);
}

double Schutte1993Muscle::normalized_fiber_velocity(double a, double fa, double F) const {
    const double d = p_.damping;
    const double Fa = a * fa;  // isometric active force at this activation and length
    if (F < -d) return F / d;
    if (F < Fa) {
        // Shortening: the smaller root of v^2 + b v + c = 0.
        const double c = kCurvature * (F - Fa) / d;
        const double b = -kCurvature * (F / kCurvature + Fa + d) / d;
        return (-b - std::sqrt(b * b - 4.0 * c)) / 2.0;
    }
    // Lengthening: the larger root, the force rising toward kEccentricMax * Fa.
    const double k = kSlope * kCurvature / (kCurvature + 1.0);
    const double c = -(k / d) * (F - Fa);
    const double b = -(F / d - kEccentricMax * Fa / d - k);
    return (-b + std::sqrt(b * b - 4.0 * c)) / 2.0;
}

EvalStatus Schutte1993Muscle::evaluate(const double *z, double excitation, double mt_length,
                                       double mt_speed, MuscleOutputs &out, double *zdot) const {
    const double lopt = p_.optimal_fiber_length, T = p_.time_scale;
    const double a = z[0], lM = z[1];
    if (!std::isfinite(a) || !std::isfinite(lM)) return EvalStatus::NotFinite;
    if (!(lM > 0)) return EvalStatus::FiberTooShort;
    const double lceN = lM / lopt;
    const double phi = pennation(lceN);
    const double ca = std::cos(phi);
    const double mtN = mt_length / lopt;
    const double tN = mtN - lceN * ca;
    const double restN = p_.tendon_slack_length / lopt;
    const double fT = tendon_force((tN - restN) / restN);
    const double fP = passive_force(lceN);
    const double fA = active_force(lceN);

    double vN;  // optimal fiber lengths per time_scale
    if (std::fabs(ca) <= kRoundoff) {
        // Fibers at 90 degrees: still until the tendon pulls, then the stiff-tendon estimate.
        // (As in OpenSim, the height mixes the normalized path length with the slack length
        // in meters; the branch is only reached at full pennation.)
        if (std::fabs(fT) <= kRoundoff) {
            vN = 0.0;
        } else {
            const double h = mtN - p_.tendon_slack_length;
            const double w = lopt * std::sin(p_.pennation_angle_at_optimal);
            const double new_ca = std::cos(pennation(std::sqrt(h * h + w * w) / lopt));
            vN = mt_speed * T / lopt * new_ca;
        }
    } else {
        double F = fT / ca - fP;
        if (F < 0.0) F = 0.0;
        vN = normalized_fiber_velocity(a, fA, F);
    }

    const double tendon = fT * p_.max_isometric_force;
    out.tendon_force = tendon;
    out.activation = a;
    out.fiber_length = lM;
    out.fiber_velocity = vN * lopt / T;
    out.normalized_fiber_length = lceN;
    out.pennation_angle = phi;
    out.tendon_length = mt_length - lM * ca;
    out.passive_fiber_force = fP * p_.max_isometric_force;
    out.fiber_force = ca > kRoundoff ? tendon / ca : out.passive_fiber_force;
    out.active_fiber_force = out.fiber_force - out.passive_fiber_force;
    out.excitation = excitation;

    zdot[0] = activation_rate(a, excitation);
    zdot[1] = vN * lopt / T;
    if (!std::isfinite(zdot[0]) || !std::isfinite(zdot[1]) || !std::isfinite(tendon))
        return EvalStatus::NotFinite;
    return EvalStatus::Ok;
}

void Schutte1993Muscle::equilibrate(double *z, double excitation, double mt_length,
                                    double mt_speed) const {
    (void)excitation;
    (void)mt_speed;  // the 2.x equilibrium is isometric
    const int max_iterations = 100;
    const double error_limit = 0.01;  // N
    const double a = z[0], L = mt_length;
    const double lopt = p_.optimal_fiber_length, lts = p_.tendon_slack_length;
    const double fmax = p_.max_isometric_force;
    const double width = lopt * std::sin(p_.pennation_angle_at_optimal);
    auto cos_pennation = [&](double fiber_length) {
        return std::cos(pennation(fiber_length / lopt));
    };
    double fiber_length;
    if (L < lts) {
        fiber_length = width;  // slack: fibers across the muscle's width, no force
    } else {
        fiber_length = lopt;
        double cos_factor = cos_pennation(fiber_length);
        double tendon_length = L - fiber_length * cos_factor;
        // A tendon never shorter than its slack length: the fibers take the rest.
        auto keep_tendon_taut = [&] {
            if (tendon_length >= lts) return;
            tendon_length = lts;
            cos_factor = std::cos(std::atan(width / (L - tendon_length)));
            fiber_length = (L - tendon_length) / cos_factor;
        };
        keep_tendon_taut();
        if (fiber_length < width) fiber_length = width;
        double error_force = 0.0, old_fiber_length = fiber_length;
        for (int i = 0; i < max_iterations; ++i) {
            const double lceN = fiber_length / lopt;
            const double active = active_force(lceN) * a;
            double passive = passive_force(lceN);
            if (passive < 0.0) passive = 0.0;
            const double fiber_force = (active + passive) * fmax * cos_factor;
            const double strain = tendon_length / lts - 1.0;
            const double tendon = tendon_force(strain) * fmax;
            const double old_error = i == 0 ? tendon - fiber_force : error_force;
            error_force = tendon - fiber_force;
            if (std::fabs(error_force) <= error_limit) break;
            if ((error_force >= 0.0) != (old_error >= 0.0)) {
                // Bracketed: interpolate between the last two fiber lengths.
                const double fraction =
                    std::fabs(error_force) / (std::fabs(error_force) + std::fabs(old_error));
                const double previous = old_fiber_length;
                old_fiber_length = fiber_length;
                fiber_length += fraction * (previous - fiber_length);
            } else {
                // Step by the force error over the combined stiffness, the tendon's kept above
                // a floor scaled by the current normalized force (elastic modulus 1200,
                // maximum stress 32), and the step within half an optimal length.
                double tendon_stiffness = tendon_force(strain) * fmax / lts;
                const double min_stiffness = (active + passive) * 1200.0 * fmax / (32.0 * lts);
                if (tendon_stiffness < min_stiffness) tendon_stiffness = min_stiffness;
                const double fiber_stiffness =
                    fmax / lopt * (p_.active_force_length->value(lceN) + passive_force(lceN));
                double change =
                    std::fabs(error_force / (fiber_stiffness / cos_factor + tendon_stiffness));
                if (std::fabs(change / lopt) > 0.5) change = 0.5 * lopt;
                old_fiber_length = fiber_length;
                fiber_length += error_force > 0.0 ? change : -change;
            }
            cos_factor = cos_pennation(fiber_length);
            tendon_length = L - fiber_length * cos_factor;
            keep_tendon_taut();
        }
    }
    if (!std::isfinite(fiber_length) || !(fiber_length > 0)) {
        std::ostringstream s;
        s << "Schutte1993Muscle_Deprecated '" << name_
          << "': fiber equilibrium gave an invalid fiber length " << fiber_length << " (activation "
          << a << ", path length " << mt_length << " m)";
        throw Error(s.str());
    }
    z[1] = fiber_length;
}

}  // namespace sinew::muscle
