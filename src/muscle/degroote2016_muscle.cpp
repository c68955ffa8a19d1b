// De Groote-Fregly 2016 muscle, OpenSim 4 formulation. See degroote2016_muscle.h.
#include "muscle/degroote2016_muscle.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/constants.h"
#include "model/error.h"
#include "muscle/format.h"

namespace sinew::muscle {

namespace {

const double kSignificant = std::pow(DBL_EPSILON, 0.875);

// Active force-length: three Gaussian-like terms b1 exp(-(x - b2)^2 / (2 (b3 + b4 x)^2)).
// Coefficients as OpenSim uses them (b11 adjusted so that f_L(1) = 1).
struct Gauss {
    double b1, b2, b3, b4;
};
const Gauss kActive[3] = {
    {0.8150671134243542, 1.055033428970575, 0.162384573599574, 0.063303448465465},
    {0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188},
    {0.1, 1.0, 0.353553390593274, 0.0},  // b33 = sqrt(0.5) / 2
};
// Passive force-length exponential shape, and the normalized length where it is zero.
const double kPassiveShape = 4.0;
const double kMinNormFiberLength = 0.2;
// Tendon: f_T = c1 exp(kT (l~T - c2)) - c3 (c2 = 1, c3 = c1: zero force at slack length).
const double kC1 = 0.2, kC2 = 1.0, kC3 = 0.2;
// Force-velocity: f_V = d1 ln(d2 v + d3 + sqrt((d2 v + d3)^2 + 1)) + d4, with d1 and d4 solved
// so that the curve passes through (-1, 0) and (0, 1).
const double kD1 = -0.3211346127989808, kD2 = -8.149, kD3 = -0.374, kD4 = 0.8825327733249912;
const double kMinNormTendonForce = 0.0, kMaxNormTendonForce = 5.0;

}  // namespace

std::string validate(const DeGroote2016Params &p) {
    if (!(p.max_isometric_force >= 0))
        return "max_isometric_force must be >= 0, got " + fmt(p.max_isometric_force);
    if (!(p.optimal_fiber_length > 0))
        return "optimal_fiber_length must be > 0, got " + fmt(p.optimal_fiber_length);
    if (!(p.tendon_slack_length > 0))
        return "tendon_slack_length must be > 0, got " + fmt(p.tendon_slack_length);
    if (!(p.pennation_angle_at_optimal >= 0 &&
          p.pennation_angle_at_optimal <= kPi / 2 - kSignificant))
        return "pennation_angle_at_optimal must be in [0, pi/2), got " +
               fmt(p.pennation_angle_at_optimal);
    if (!(p.max_contraction_velocity > 0))
        return "max_contraction_velocity must be > 0, got " + fmt(p.max_contraction_velocity);
    if (!(p.activation_time_constant > 0))
        return "activation_time_constant must be > 0, got " + fmt(p.activation_time_constant);
    if (!(p.deactivation_time_constant > 0))
        return "deactivation_time_constant must be > 0, got " + fmt(p.deactivation_time_constant);
    if (!(p.activation_dynamics_smoothing > 0))
        return "activation_dynamics_smoothing must be > 0, got " +
               fmt(p.activation_dynamics_smoothing);
    if (!(p.default_activation > 0))
        return "default_activation must be > 0, got " + fmt(p.default_activation);
    if (!(p.default_normalized_tendon_force >= 0 && p.default_normalized_tendon_force <= 5))
        return "default_normalized_tendon_force must be in [0, 5], got " +
               fmt(p.default_normalized_tendon_force);
    if (!(p.active_force_width_scale >= 1))
        return "active_force_width_scale must be >= 1, got " + fmt(p.active_force_width_scale);
    if (!(p.fiber_damping >= 0)) return "fiber_damping must be >= 0, got " + fmt(p.fiber_damping);
    if (!(p.passive_fiber_strain_at_one_norm_force > 0))
        return "passive_fiber_strain_at_one_norm_force must be > 0, got " +
               fmt(p.passive_fiber_strain_at_one_norm_force);
    if (!(p.tendon_strain_at_one_norm_force > 0))
        return "tendon_strain_at_one_norm_force must be > 0, got " +
               fmt(p.tendon_strain_at_one_norm_force);
    if (!(p.max_control >= p.min_control))
        return "max_control (" + fmt(p.max_control) + ") is less than min_control (" +
               fmt(p.min_control) + ")";
    return {};
}

DeGroote2016Muscle::DeGroote2016Muscle(std::string name, const DeGroote2016Params &p)
    : MuscleModel(std::move(name), basics_of(p)), p_(p) {
    num_states_ = (p_.ignore_activation_dynamics ? 0 : 1) + (p_.ignore_tendon_compliance ? 0 : 1);
    width_ = p_.optimal_fiber_length * std::sin(p_.pennation_angle_at_optimal);
    // f_T(1 + strain) = 1 fixes the exponential shape.
    kT_ = std::log((1.0 + kC3) / kC1) / (1.0 + p_.tendon_strain_at_one_norm_force - kC2);
    const double e0 = p_.passive_fiber_strain_at_one_norm_force;
    passive_offset_ = std::exp(kPassiveShape * (kMinNormFiberLength - 1.0) / e0);
    passive_denom_ = std::exp(kPassiveShape) - passive_offset_;
    vmax_mps_ = p_.max_contraction_velocity * p_.optimal_fiber_length;
}

const char *DeGroote2016Muscle::state_suffix(int i) const {
    if (i < 0 || i >= num_states_) return "";
    if (!p_.ignore_activation_dynamics && i == 0) return "activation";
    return "normalized_tendon_force";
}

void DeGroote2016Muscle::default_states(double *z) const {
    int k = 0;
    if (!p_.ignore_activation_dynamics) z[k++] = p_.default_activation;
    if (!p_.ignore_tendon_compliance) z[k] = p_.default_normalized_tendon_force;
}

// ---- Curves -------------------------------------------------------------------------------

double DeGroote2016Muscle::active_force_length(double lceN) const {
    // Widen about the peak at 1 by the width scale.
    const double x = (lceN - 1.0) / p_.active_force_width_scale + 1.0;
    double f = 0;
    for (const Gauss &g : kActive) {
        const double s = g.b3 + g.b4 * x;
        const double d = x - g.b2;
        f += g.b1 * std::exp(-0.5 * d * d / (s * s));
    }
    return f;
}

double DeGroote2016Muscle::active_force_length_slope(double lceN) const {
    const double scale = p_.active_force_width_scale;
    const double x = (lceN - 1.0) / scale + 1.0;
    double df = 0;
    for (const Gauss &g : kActive) {
        const double s = g.b3 + g.b4 * x;
        const double d = x - g.b2;
        const double e = g.b1 * std::exp(-0.5 * d * d / (s * s));
        // d/dx of -(d^2) / (2 s^2) = -d / s^2 + d^2 b4 / s^3 = -d (b3 + b2 b4) / s^3
        df += e * (-d * (g.b3 + g.b2 * g.b4)) / (s * s * s);
    }
    return df / scale;
}

double DeGroote2016Muscle::passive_force_length(double lceN) const {
    if (p_.ignore_passive_fiber_force) return 0.0;
    const double e0 = p_.passive_fiber_strain_at_one_norm_force;
    return (std::exp(kPassiveShape * (lceN - 1.0) / e0) - passive_offset_) / passive_denom_;
}

double DeGroote2016Muscle::passive_force_length_slope(double lceN) const {
    if (p_.ignore_passive_fiber_force) return 0.0;
    const double e0 = p_.passive_fiber_strain_at_one_norm_force;
    return kPassiveShape / e0 * std::exp(kPassiveShape * (lceN - 1.0) / e0) / passive_denom_;
}

double DeGroote2016Muscle::tendon_force_length(double tlN) const {
    return kC1 * std::exp(kT_ * (tlN - kC2)) - kC3;
}

double DeGroote2016Muscle::tendon_force_length_slope(double tlN) const {
    return kC1 * kT_ * std::exp(kT_ * (tlN - kC2));
}

double DeGroote2016Muscle::tendon_length_for_force(double ftN) const {
    return std::log((ftN + kC3) / kC1) / kT_ + kC2;
}

double DeGroote2016Muscle::force_velocity(double vN) {
    const double t = kD2 * vN + kD3;
    return kD1 * std::log(t + std::sqrt(t * t + 1.0)) + kD4;
}

double DeGroote2016Muscle::force_velocity_inverse(double fv) {
    // asinh inverted (the published supplement omits the "- d3").
    return (std::sinh((fv - kD4) / kD1) - kD3) / kD2;
}

double DeGroote2016Muscle::activation_rate(double a, double u) const {
    // A smooth switch between activation (u > a) and deactivation time constants.
    const double z = 0.5 + 1.5 * a;
    const double f = 0.5 * std::tanh(p_.activation_dynamics_smoothing * (u - a));
    const double rate = (f + 0.5) / (p_.activation_time_constant * z) +
                        (0.5 - f) * z / p_.deactivation_time_constant;
    return rate * (u - a);
}

// ---- Evaluation ---------------------------------------------------------------------------

EvalStatus DeGroote2016Muscle::evaluate(const double *z, double excitation, double mt_length,
                                        double mt_speed, MuscleOutputs &out, double *zdot) const {
    const double fiso = p_.max_isometric_force;
    const double tsl = p_.tendon_slack_length;
    const double lopt = p_.optimal_fiber_length;
    const bool elastic = !p_.ignore_tendon_compliance;

    int k = 0;
    const double a = p_.ignore_activation_dynamics ? excitation : z[k++];
    const double ftN = elastic ? z[k] : 0.0;

    // Position level: the tendon length follows from the tendon force.
    if (elastic && !(ftN + kC3 > 0)) return EvalStatus::NotFinite;
    const double tlN = elastic ? tendon_length_for_force(ftN) : 1.0;
    const double tl = tsl * tlN;
    const double along = mt_length - tl;
    if (!std::isfinite(along) || !std::isfinite(a)) return EvalStatus::NotFinite;
    if (!(along > 0)) return EvalStatus::FiberTooShort;
    const double lce = std::sqrt(along * along + width_ * width_);
    const double lceN = lce / lopt;
    const double cosphi = along / lce;
    const double phi = std::asin(width_ / lce);
    const double fal = active_force_length(lceN);
    const double fpe = passive_force_length(lceN);

    // Velocity level.
    double vN, v, fv, dftN = 0;
    if (elastic) {
        // Explicit form: the force-velocity multiplier that balances the tendon (OpenSim
        // leaves the damping term out of this inversion).
        fv = (ftN / cosphi - fpe) / (a * fal);
        vN = force_velocity_inverse(fv);
        v = vN * vmax_mps_;
        const double v_along = v / cosphi;
        const double tendon_speed = mt_speed - v_along;
        dftN = tendon_speed / tsl * tendon_force_length_slope(tlN);
    } else {
        v = mt_speed * cosphi;
        vN = v / vmax_mps_;
        fv = force_velocity(vN);
    }

    const double fa = fiso * a * fal * fv;
    const double fp1 = fiso * fpe;
    const double fp2 = fiso * p_.fiber_damping * vN;
    const double fm = fa + fp1 + fp2;

    out.tendon_force = elastic ? ftN * fiso : fm * cosphi;
    out.activation = a;
    out.fiber_length = lce;
    out.fiber_velocity = v;
    out.normalized_fiber_length = lceN;
    out.pennation_angle = phi;
    out.tendon_length = tl;
    out.active_fiber_force = fa;
    out.passive_fiber_force = fp1 + fp2;
    out.fiber_force = fm;
    out.excitation = excitation;

    k = 0;
    if (!p_.ignore_activation_dynamics) zdot[k++] = activation_rate(a, excitation);
    if (elastic) zdot[k] = dftN;
    for (int i = 0; i < num_states_; ++i)
        if (!std::isfinite(zdot[i])) return EvalStatus::NotFinite;
    if (!std::isfinite(out.tendon_force) || !std::isfinite(v)) return EvalStatus::NotFinite;
    return EvalStatus::Ok;
}

// ---- Equilibrium --------------------------------------------------------------------------

double DeGroote2016Muscle::equilibrium_residual(double a, double ftN, double mt_length,
                                                double mt_speed) const {
    const double fiso = p_.max_isometric_force;
    const double tlN = tendon_length_for_force(ftN);
    const double along = mt_length - p_.tendon_slack_length * tlN;
    const double lce = std::sqrt(along * along + width_ * width_);
    const double lceN = lce / p_.optimal_fiber_length;
    const double cosphi = along / lce;
    // Tendon force constant: the whole path speed goes to the fiber.
    const double vN = mt_speed * cosphi / vmax_mps_;
    const double fm = fiso * (a * active_force_length(lceN) * force_velocity(vN) +
                              passive_force_length(lceN) + p_.fiber_damping * vN);
    return ftN * fiso - fm * cosphi;
}

void DeGroote2016Muscle::equilibrate(double *z, double excitation, double mt_length,
                                     double mt_speed) const {
    if (p_.ignore_tendon_compliance) return;
    const int k = p_.ignore_activation_dynamics ? 0 : 1;
    const double a = p_.ignore_activation_dynamics ? excitation : z[0];
    double left = kMinNormTendonForce, right = kMaxNormTendonForce;
    double r_left = equilibrium_residual(a, left, mt_length, mt_speed);
    const double r_right = equilibrium_residual(a, right, mt_length, mt_speed);
    if (!(r_left * r_right < 0)) {
        std::ostringstream s;
        s << "DeGrooteFregly2016Muscle '" << name_ << "': no fiber equilibrium found: the "
          << "force balance has the same sign (" << r_left << " N, " << r_right
          << " N) at normalized tendon forces 0 and 5 (activation " << a << ", path length "
          << mt_length << " m, lengthening speed " << mt_speed << " m/s)";
        throw Error(s.str());
    }
    const double tol = 1e-10;
    double mid = left;
    for (int iter = 0; iter < 100 && (right - left) >= tol; ++iter) {
        mid = 0.5 * (left + right);
        const double r_mid = equilibrium_residual(a, mid, mt_length, mt_speed);
        if (r_mid * r_left < 0) {
            right = mid;
        } else {
            left = mid;
            r_left = r_mid;
        }
    }
    z[k] = mid;
}

}  // namespace sinew::muscle
