// Thelen 2003 muscle, OpenSim 2.x formulation (Thelen2003Muscle_Deprecated). See
// thelen2003_muscle.h.
#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/constants.h"
#include "model/error.h"
#include "muscle/format.h"
#include "muscle/thelen2003_muscle.h"

namespace sinew::muscle {

namespace {

// The "equal within round-off" threshold of OpenSim's SIMM-era code.
const double kRoundoff = 2e-13;
// Tendon toe region of the 2.x code: rounded constants (toe at 0.609 e0, force 0.333333,
// linear stiffness 1.712 / e0, shape factor 3).
const double kToeStrainFactor = 0.609;
const double kToeForce = 0.333333;
const double kLinearStiffnessFactor = 1.712;
const double kToeShape = 3.0;

}  // namespace

std::string validate(const Thelen2003DeprecatedParams &p) {
    auto positive = [](const char *name, double v) -> std::string {
        if (!(v > 0)) return std::string(name) + " must be > 0, got " + fmt(v);
        return {};
    };
    std::string e = validate_hill_basics(p.max_isometric_force, p.optimal_fiber_length,
                                         p.tendon_slack_length, p.pennation_angle_at_optimal);
    if (!e.empty()) return e;
    if (!(e = positive("activation_time_constant", p.activation_time_constant)).empty()) return e;
    if (!(e = positive("deactivation_time_constant", p.deactivation_time_constant)).empty())
        return e;
    if (!(e = positive("Vmax", p.Vmax)).empty()) return e;
    if (!(e = positive("Vmax0", p.Vmax0)).empty()) return e;
    if (!(e = positive("FmaxTendonStrain", p.FmaxTendonStrain)).empty()) return e;
    if (!(e = positive("FmaxMuscleStrain", p.FmaxMuscleStrain)).empty()) return e;
    if (!(e = positive("KshapeActive", p.KshapeActive)).empty()) return e;
    if (!(e = positive("KshapePassive", p.KshapePassive)).empty()) return e;
    if (!(p.damping >= 0)) return "damping must be >= 0, got " + fmt(p.damping);
    if (!(e = positive("Af", p.Af)).empty()) return e;
    if (!(p.Flen > 1.0)) return "Flen must be > 1, got " + fmt(p.Flen);
    if (!(p.max_control >= p.min_control))
        return "max_control (" + fmt(p.max_control) + ") is less than min_control (" +
               fmt(p.min_control) + ")";
    if (!std::isfinite(p.default_activation))
        return "default_activation must be finite, got " + fmt(p.default_activation);
    if (!std::isfinite(p.default_fiber_length))
        return "default_fiber_length must be finite, got " + fmt(p.default_fiber_length);
    return {};
}

Thelen2003MuscleDeprecated::Thelen2003MuscleDeprecated(std::string name,
                                                       const Thelen2003DeprecatedParams &p)
    : ActivationFiberMuscle(std::move(name), basics_of(p)), p_(p) {}

void Thelen2003MuscleDeprecated::default_states(double *z) const {
    z[0] = p_.default_activation;
    z[1] = p_.default_fiber_length < 0 ? p_.optimal_fiber_length : p_.default_fiber_length;
}

double Thelen2003MuscleDeprecated::active_force_length(double lceN) const {
    const double d = lceN - 1.0;
    return std::exp(-d * d / p_.KshapeActive);
}

// exp(k (l - 1) / e0) / exp(k): nonzero below optimal length, and continued by its tangent
// above l = 1 + e0 (where it reaches 1).
double Thelen2003MuscleDeprecated::passive_force_length(double lceN) const {
    const double k = p_.KshapePassive, e0 = p_.FmaxMuscleStrain;
    if (lceN > 1.0 + e0) {
        const double slope = (k / e0) * std::exp(k * (1.0 + e0 - 1.0) / e0) / std::exp(k);
        return 1.0 + slope * (lceN - (1.0 + e0));
    }
    return std::exp(k * (lceN - 1.0) / e0) / std::exp(k);
}

double Thelen2003MuscleDeprecated::tendon_force(double tendon_length_over_lopt) const {
    const double rest = p_.tendon_slack_length / p_.optimal_fiber_length;
    const double strain = (tendon_length_over_lopt - rest) / rest;
    const double toe = kToeStrainFactor * p_.FmaxTendonStrain;
    const double klin = kLinearStiffnessFactor / p_.FmaxTendonStrain;
    double f;
    if (strain > toe)
        f = klin * (strain - toe) + kToeForce;
    else if (strain > 0)
        f = kToeForce * (std::exp(kToeShape * strain / toe) - 1.0) / (std::exp(kToeShape) - 1.0);
    else
        f = 0.0;
    // A small stiffness everywhere, so the tendon never goes fully slack.
    return f + 0.001 * (1.0 + strain);
}

double Thelen2003MuscleDeprecated::normalized_fiber_velocity(double activation, double fal,
                                                             double force) const {
    const double eps = 1e-6;
    const double a = activation < eps ? eps : activation;
    const double Fa = a * fal;
    const double Fv = force;
    const double Af = p_.Af, Flen = p_.Flen, damp = p_.damping;
    auto eccentric_b = [&](double F) { return (2.0 + 2.0 / Af) * (Fa * Flen - F) / (Flen - 1.0); };
    if (Fv < Fa) {
        if (Fv < 0) {
            // Below zero force: the secant through F = 0 and F = eps, continued linearly.
            const double F0 = 0, F1 = eps;
            const double v0 = (F0 - Fa) / (Fa + F0 / Af + damp);
            const double v1 = (F1 - Fa) / (Fa + F1 / Af + damp);
            const double inv_slope = (F1 - F0) / (v1 - v0);
            return v0 + (Fv - F0) / inv_slope;
        }
        return (Fv - Fa) / (Fa + Fv / Af + damp);
    }
    if (Fv < 0.95 * Fa * Flen) return (Fv - Fa) / (eccentric_b(Fv) + damp);
    // Near the eccentric asymptote: the secant through 0.95 and 0.95 + eps of it, continued.
    const double F0 = 0.95 * Fa * Flen;
    const double F1 = (0.95 + eps) * Fa * Flen;
    const double v0 = (F0 - Fa) / (eccentric_b(F0) + damp);
    const double v1 = (F1 - Fa) / (eccentric_b(F1) + damp);
    return v0 + (v1 - v0) / (F1 - F0) * (Fv - F0);
}

double Thelen2003MuscleDeprecated::pennation_angle_normalized(double lceN) const {
    if (lceN < DBL_EPSILON) return 0.0;
    const double s = std::sin(p_.pennation_angle_at_optimal) / lceN;
    if (std::isnan(s) || s <= 0.0) return 0.0;
    if (s >= 1.0) return kPi / 2.0;
    return std::asin(s);
}

double Thelen2003MuscleDeprecated::activation_rate(double activation, double excitation) const {
    // Neither activation nor excitation is clamped in the 2.x form.
    const double tau =
        excitation >= activation ? p_.activation_time_constant : p_.deactivation_time_constant;
    return (excitation - activation) / tau;
}

double Thelen2003MuscleDeprecated::max_velocity(double activation) const {
    double vmax = p_.Vmax;
    if (activation < 1.0) vmax = p_.Vmax0 + activation * (p_.Vmax - p_.Vmax0);
    return vmax * p_.optimal_fiber_length;
}

EvalStatus Thelen2003MuscleDeprecated::evaluate(const double *z, double excitation,
                                                double mt_length, double mt_speed,
                                                MuscleOutputs &out, double *zdot) const {
    const double lopt = p_.optimal_fiber_length;
    const double a = z[0];
    const double lM = z[1];
    if (!std::isfinite(a) || !std::isfinite(lM)) return EvalStatus::NotFinite;
    if (!(lM > 0)) return EvalStatus::FiberTooShort;
    const double lceN = lM / lopt;
    const double vmax = max_velocity(a);

    const double phi = pennation_angle_normalized(lceN);
    const double ca = std::cos(phi);
    const double mtN = mt_length / lopt;
    const double tN = mtN - lceN * ca;  // tendon length over l_opt
    const double fT = tendon_force(tN);
    const double fPE = passive_force_length(lceN);
    const double fAL = active_force_length(lceN);

    double vN;
    if (std::fabs(ca) <= kRoundoff) {
        // Fibers at 90 degrees: no velocity until the tendon pulls, then a stiff-tendon
        // estimate. (The 2.x code mixes a normalized path length with the slack length in
        // meters here; kept as is, this branch is only reached at full pennation.)
        if (std::fabs(fT) <= kRoundoff) {
            vN = 0.0;
        } else {
            const double hgt = mtN - p_.tendon_slack_length;
            const double w = lopt * std::sin(p_.pennation_angle_at_optimal);
            const double new_lceN = std::sqrt(hgt * hgt + w * w) / lopt;
            const double new_ca = std::cos(pennation_angle_normalized(new_lceN));
            vN = mt_speed / (vmax * new_ca);
        }
    } else {
        vN = normalized_fiber_velocity(a, fAL, fT / ca - fPE);
    }

    const double tendon = fT * p_.max_isometric_force;
    out.tendon_force = tendon;
    out.activation = a;
    out.fiber_length = lM;
    out.fiber_velocity = vN * vmax;
    out.normalized_fiber_length = lceN;
    out.pennation_angle = phi;
    out.tendon_length = mt_length - lM * ca;
    out.passive_fiber_force = fPE * p_.max_isometric_force;
    out.fiber_force = tendon / ca;
    out.active_fiber_force = out.fiber_force - out.passive_fiber_force;
    out.excitation = excitation;

    zdot[0] = activation_rate(a, excitation);
    zdot[1] = vN * vmax;
    if (!std::isfinite(zdot[0]) || !std::isfinite(zdot[1]) || !std::isfinite(tendon))
        return EvalStatus::NotFinite;
    return EvalStatus::Ok;
}

Thelen2003MuscleDeprecated::EquilibriumResult Thelen2003MuscleDeprecated::solve_equilibrium(
    double activation, double mt_length) const {
    const int max_iterations = 100;
    const double error_limit = 0.01;  // N
    const double lopt = p_.optimal_fiber_length;
    const double lts = p_.tendon_slack_length;
    const double fmax = p_.max_isometric_force;
    const double pen0 = p_.pennation_angle_at_optimal;
    const double width = lopt * std::sin(pen0);
    auto cos_pennation = [&](double fiber_length) {
        return std::cos(pennation_angle_normalized(fiber_length / lopt));
    };
    auto clamp0 = [](double v) { return v < 0.0 ? 0.0 : v; };

    EquilibriumResult r;
    const double length = mt_length;
    double fiber_length, tendon_length, cos_factor;
    if (length < lts) {
        // Slack: fibers at the muscle width (90 degrees), no force.
        r.fiber_length = width;
        return r;
    }
    fiber_length = lopt;
    cos_factor = cos_pennation(fiber_length);
    tendon_length = length - fiber_length * cos_factor;
    if (tendon_length < lts) {
        tendon_length = lts;
        cos_factor = std::cos(std::atan(width / (length - tendon_length)));
        fiber_length = (length - tendon_length) / cos_factor;
        if (fiber_length < width) fiber_length = width;
    }

    double error_force = 0.0, old_fiber_length = 0.0, tendon_newtons = 0.0;
    int i = 0;
    for (; i < max_iterations; ++i) {
        const double active = clamp0(active_force_length(fiber_length / lopt) * activation);
        const double passive = clamp0(passive_force_length(fiber_length / lopt));
        const double fiber_force = (active + passive) * fmax * cos_factor;
        const double tN = tendon_length / lopt;
        tendon_newtons = tendon_force(tN) * fmax;
        double old_error = error_force;
        error_force = tendon_newtons - fiber_force;
        if (std::fabs(error_force) <= error_limit) break;
        if (i == 0) old_error = error_force;
        const int sign_now = error_force >= 0.0 ? 1 : -1;
        const int sign_old = old_error >= 0.0 ? 1 : -1;
        if (sign_now != sign_old) {
            // Bracketed: interpolate between the last two fiber lengths.
            const double fraction =
                std::fabs(error_force) / (std::fabs(error_force) + std::fabs(old_error));
            const double previous = old_fiber_length;
            old_fiber_length = fiber_length;
            fiber_length = fiber_length + fraction * (previous - fiber_length);
        } else {
            // Step by the force error over the combined stiffness; the tendon stiffness is
            // kept above a floor scaled by the current normalized force (elastic modulus
            // 1200, maximum stress 32), and the step below half an optimal length.
            double tendon_stiffness = tendon_force(tN) * fmax / lts;
            const double min_tendon_stiffness = (active + passive) * 1200.0 * fmax / (32.0 * lts);
            if (tendon_stiffness < min_tendon_stiffness) tendon_stiffness = min_tendon_stiffness;
            const double fiber_stiffness = fmax / lopt *
                                           (active_force_length(fiber_length / lopt) +
                                            passive_force_length(fiber_length / lopt));
            double change =
                std::fabs(error_force / (fiber_stiffness / cos_factor + tendon_stiffness));
            if (std::fabs(change / lopt) > 0.5) change = 0.5 * lopt;
            old_fiber_length = fiber_length;
            fiber_length += error_force > 0.0 ? change : -change;
        }
        cos_factor = cos_pennation(fiber_length);
        tendon_length = length - fiber_length * cos_factor;
        if (tendon_length < lts) {
            tendon_length = lts;
            cos_factor = std::cos(std::atan(width / (length - tendon_length)));
            fiber_length = (length - tendon_length) / cos_factor;
        }
    }
    r.iterations = i;
    r.residual = error_force;
    r.fiber_length = fiber_length;
    r.tendon_force = tendon_newtons;
    return r;
}

void Thelen2003MuscleDeprecated::equilibrate(double *z, double excitation, double mt_length,
                                             double mt_speed) const {
    (void)excitation;
    (void)mt_speed;  // the 2.x equilibrium is isometric
    const EquilibriumResult r = solve_equilibrium(z[0], mt_length);
    if (!std::isfinite(r.fiber_length) || !(r.fiber_length >= 0)) {
        std::ostringstream s;
        s << "Thelen2003Muscle_Deprecated '" << name_
          << "': fiber equilibrium gave an invalid fiber length " << r.fiber_length
          << " (activation " << z[0] << ", path length " << mt_length << " m)";
        throw Error(s.str());
    }
    z[1] = r.fiber_length;
}

}  // namespace sinew::muscle
