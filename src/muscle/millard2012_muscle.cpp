// Millard 2012 equilibrium muscle, OpenSim 4 formulation. See millard2012_muscle.h.
#include "muscle/millard2012_muscle.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/constants.h"
#include "model/error.h"
#include "muscle/format.h"

namespace sinew::muscle {

namespace {

const double kEps = DBL_EPSILON;
const double kSignificant = std::pow(DBL_EPSILON, 0.875);
// Below this damping coefficient the model counts as undamped (OpenSim's threshold).
const double kMinDamping = 0.001;

double clamp(double lo, double x, double hi) {
    return std::min(hi, std::max(lo, x));
}

// The curve parameters the muscle actually uses. OpenSim's buildMuscle adjusts them to keep
// away from singularities: an undamped elastic tendon needs a nonzero active-force floor and
// nonzero force-velocity slopes at vmax (both raised to 0.1 if either is smaller); damped or
// rigid-tendon muscles have neither (set to 0). The inverse force-velocity curve always has
// slopes >= 0.1 at vmax.
struct CurvesInUse {
    ActiveForceLengthParams fal;
    ForceVelocityParams fv;
    ForceVelocityParams fv_inverse;
    double minimum_activation;
};

CurvesInUse curves_in_use(const Millard2012Params &p) {
    CurvesInUse c;
    c.fal = p.active_force_length;
    c.fv = p.force_velocity;
    const bool damped = p.fiber_damping >= kMinDamping;
    const double con = p.force_velocity.concentric_slope_at_vmax;
    const double ecc = p.force_velocity.eccentric_slope_at_vmax;
    if (!p.ignore_tendon_compliance && !damped) {
        c.minimum_activation = clamp(0.01, p.minimum_activation, 1.0);
        if (c.fal.minimum_value < 0.1) c.fal.minimum_value = 0.1;
        if (con < 0.1 || ecc < 0.1) {
            c.fv.concentric_slope_at_vmax = 0.1;
            c.fv.eccentric_slope_at_vmax = 0.1;
        }
    } else {
        c.minimum_activation = clamp(0.0, p.minimum_activation, 1.0);
        c.fal.minimum_value = 0.0;
        c.fv.concentric_slope_at_vmax = 0.0;
        c.fv.eccentric_slope_at_vmax = 0.0;
    }
    c.fv_inverse = p.force_velocity;
    if (con < 0.1 || ecc < 0.1) {
        c.fv_inverse.concentric_slope_at_vmax = 0.1;
        c.fv_inverse.eccentric_slope_at_vmax = 0.1;
    }
    return c;
}

}  // namespace

std::string validate(const Millard2012Params &p) {
    if (!(p.max_isometric_force >= 0))
        return "max_isometric_force must be >= 0, got " + fmt(p.max_isometric_force);
    if (!(p.optimal_fiber_length > 0))
        return "optimal_fiber_length must be > 0, got " + fmt(p.optimal_fiber_length);
    if (!(p.tendon_slack_length > 0))
        return "tendon_slack_length must be > 0, got " + fmt(p.tendon_slack_length);
    if (!(p.pennation_angle_at_optimal >= 0 && p.pennation_angle_at_optimal < kPi / 2))
        return "pennation_angle_at_optimal must be in [0, pi/2), got " +
               fmt(p.pennation_angle_at_optimal);
    if (!(p.max_contraction_velocity > 0))
        return "max_contraction_velocity must be > 0, got " + fmt(p.max_contraction_velocity);
    if (!(p.fiber_damping >= 0)) return "fiber_damping must be >= 0, got " + fmt(p.fiber_damping);
    if (!(p.activation_time_constant > 0))
        return "activation_time_constant must be > 0, got " + fmt(p.activation_time_constant);
    if (!(p.deactivation_time_constant > 0))
        return "deactivation_time_constant must be > 0, got " + fmt(p.deactivation_time_constant);
    if (!(p.minimum_activation >= 0 && p.minimum_activation < 1))
        return "minimum_activation must be in [0, 1), got " + fmt(p.minimum_activation);
    if (!std::isfinite(p.default_activation))
        return "default_activation must be finite, got " + fmt(p.default_activation);
    if (!std::isfinite(p.default_fiber_length))
        return "default_fiber_length must be finite, got " + fmt(p.default_fiber_length);
    if (!(p.max_control >= p.min_control))
        return "max_control (" + fmt(p.max_control) + ") is less than min_control (" +
               fmt(p.min_control) + ")";
    const CurvesInUse c = curves_in_use(p);
    std::string e;
    if (!(e = validate(c.fal)).empty()) return e;
    if (!(e = validate(c.fv, false)).empty()) return e;
    if (!(e = validate(c.fv_inverse, true)).empty()) return e;
    if (!(e = validate(p.fiber_force_length)).empty()) return e;
    if (!(e = validate(p.tendon_force_length)).empty()) return e;
    return {};
}

Millard2012Muscle::Millard2012Muscle(std::string name, const Millard2012Params &p, CurvePool *pool)
    : MuscleModel(std::move(name), basics_of(p)), p_(p) {
    num_states_ = (p_.ignore_activation_dynamics ? 0 : 1) + (p_.ignore_tendon_compliance ? 0 : 1);
    damped_ = p_.fiber_damping >= kMinDamping;
    const CurvesInUse c = curves_in_use(p_);
    min_activation_ = c.minimum_activation;
    CurvePool own;
    CurvePool &curves = pool ? *pool : own;
    fal_ = curves.share(make_active_force_length_curve(c.fal));
    fv_ = curves.share(make_force_velocity_curve(c.fv));
    fv_inv_ = curves.share(make_force_velocity_inverse_curve(c.fv_inverse));
    fpe_ = curves.share(make_fiber_force_length_curve(p_.fiber_force_length));
    fse_ = curves.share(make_tendon_force_length_curve(p_.tendon_force_length));

    // Fixed-width pennation model with OpenSim's cap on the pennation angle.
    const double lopt = p_.optimal_fiber_length;
    height_ = lopt * std::sin(p_.pennation_angle_at_optimal);
    max_pennation_ = std::acos(0.1);
    max_sin_pennation_ = std::sin(max_pennation_);
    cos_max_pennation_ = std::cos(max_pennation_);
    pen_min_fiber_length_ =
        max_pennation_ > kSignificant ? height_ / max_sin_pennation_ : 0.01 * lopt;
    pen_min_fiber_length_along_tendon_ = pen_min_fiber_length_ * std::cos(max_pennation_);
    min_fiber_length_ = std::max(c.fal.min_norm_active_fiber_length * lopt, pen_min_fiber_length_);
}

const char *Millard2012Muscle::state_suffix(int i) const {
    if (i < 0 || i >= num_states_) return "";
    if (!p_.ignore_activation_dynamics && i == 0) return "activation";
    return "fiber_length";
}

void Millard2012Muscle::default_states(double *z) const {
    int k = 0;
    if (!p_.ignore_activation_dynamics) z[k++] = clamp_activation(p_.default_activation);
    if (!p_.ignore_tendon_compliance) z[k] = std::max(p_.default_fiber_length, min_fiber_length_);
}

double Millard2012Muscle::pennation_angle(double lce) const {
    if (!(p_.pennation_angle_at_optimal > kEps)) return 0.0;
    if (lce > pen_min_fiber_length_) {
        const double s = height_ / lce;
        return s < max_sin_pennation_ ? std::asin(s) : max_pennation_;
    }
    return max_pennation_;
}

void Millard2012Muscle::pennation(double lce, double &phi, double &cosphi) const {
    // As pennation_angle, with cos(asin(s)) as sqrt(1 - s^2): no cosine in the hot path.
    phi = 0.0;
    cosphi = 1.0;
    if (!(p_.pennation_angle_at_optimal > kEps)) return;
    if (lce > pen_min_fiber_length_) {
        const double s = height_ / lce;
        if (s < max_sin_pennation_) {
            phi = std::asin(s);
            cosphi = std::sqrt(1.0 - s * s);
            return;
        }
    }
    phi = max_pennation_;
    cosphi = cos_max_pennation_;
}

double Millard2012Muscle::fiber_length_for(double mt_length, double tendon_length) const {
    const double along = mt_length - tendon_length;
    if (along >= pen_min_fiber_length_along_tendon_)
        return std::sqrt(height_ * height_ + along * along);
    return pen_min_fiber_length_;
}

double Millard2012Muscle::dphi_dlce(double lce) const {
    const double r = height_ / lce;
    return (-r / lce) / std::sqrt(1.0 - r * r);
}

double Millard2012Muscle::clamp_activation(double a) const {
    return clamp(min_activation_, a, 1.0);
}

double Millard2012Muscle::activation_rate(double activation, double excitation) const {
    // Both are clamped to [minimum_activation, 1], which keeps the steady state at the
    // clamped excitation.
    const double u = clamp(min_activation_, excitation, 1.0);
    const double a = clamp(min_activation_, activation, 1.0);
    const double tau = u > a ? p_.activation_time_constant * (0.5 + 1.5 * a)
                             : p_.deactivation_time_constant / (0.5 + 1.5 * a);
    return (u - a) / tau;
}

bool Millard2012Muscle::damped_velocity(double a, double fal, double fpe, double fse, double cosphi,
                                        double &dlceN, double *fv_out) const {
    const double fiso = p_.max_isometric_force;
    const double beta = p_.fiber_damping;
    const double tol = std::max(1e-10 * fiso, kSignificant * 100);
    // Start from the undamped inverse with guarded denominators; it is poor beyond vmax.
    const double fv_guess =
        (fse / std::max(cosphi, 0.01) - fpe) / (std::max(a, 0.01) * std::max(fal, 0.01));
    double v = clamp(-1.0, fv_inv_->value(fv_guess), 1.0);
    double err = 1e10, fv = 1.0;
    for (int iter = 0; iter < 20 && std::fabs(err) > tol; ++iter) {
        double dfv;
        fv_->evaluate(v, fv, dfv);
        err = fiso * (a * fal * fv + fpe + beta * v) * cosphi - fse * fiso;
        const double derr = fiso * (a * fal * dfv + beta) * cosphi;
        if (std::fabs(err) > tol) {
            if (!(std::fabs(derr) > kSignificant)) break;
            v -= err / derr;
        }
    }
    dlceN = v;
    // Converged means the last evaluation was at v: its fv spares the caller another one.
    if (fv_out) *fv_out = fv;
    return std::fabs(err) <= tol && std::isfinite(v);
}

EvalStatus Millard2012Muscle::evaluate(const double *z, double excitation, double mt_length,
                                       double mt_speed, MuscleOutputs &out, double *zdot) const {
    const double lopt = p_.optimal_fiber_length;
    const double tsl = p_.tendon_slack_length;
    const double fiso = p_.max_isometric_force;
    const double vmax = p_.max_contraction_velocity;
    const double beta = p_.fiber_damping;
    const bool elastic = !p_.ignore_tendon_compliance;

    int k = 0;
    const double a_state = p_.ignore_activation_dynamics ? excitation : z[k++];
    const double a = clamp_activation(a_state);

    // Position level.
    const double lce = elastic ? std::max(z[k], min_fiber_length_)
                               : std::max(fiber_length_for(mt_length, tsl), min_fiber_length_);
    if (!std::isfinite(lce) || !std::isfinite(mt_length) || !std::isfinite(a))
        return EvalStatus::NotFinite;
    const double lceN = lce / lopt;
    double phi, cosphi;
    pennation(lce, phi, cosphi);
    const double tl = mt_length - lce * cosphi;
    const double tlN = tl / tsl;
    const double fpe = fpe_->value(lceN);
    const double fal = fal_->value(lceN);
    double fse = elastic ? fse_->value(tlN) : 0.0;

    // Velocity level.
    double dlce, dlceN, fv;
    if (!elastic) {
        if (tl < tsl - kSignificant) {  // the tendon is slack: the fiber does not move
            dlce = 0;
            dlceN = 0;
            fv = 1;
        } else {
            dlce = mt_speed * cosphi;
            dlceN = dlce / (lopt * vmax);
            fv = fv_->value(dlceN);
        }
    } else if (!damped_) {
        if (!(cosphi > kSignificant && a > kSignificant && fal > kSignificant))
            return EvalStatus::NotFinite;  // OpenSim: a singularity
        fv = (fse / cosphi - fpe) / (a * fal);
        dlceN = fv_inv_->value(fv);
        dlce = dlceN * vmax * lopt;
    } else {
        if (!damped_velocity(a, fal, fpe, fse, cosphi, dlceN, &fv)) return EvalStatus::NotFinite;
        dlce = dlceN * lopt * vmax;
    }

    // At the fiber-length floor and shortening, the fiber holds and develops no force.
    const bool clamped = (lce <= min_fiber_length_ && dlce <= 0) || lce < min_fiber_length_;
    double fa = 0, fp1 = 0, fp2 = 0, fm = 0;
    if (clamped) {
        dlce = 0;
        dlceN = 0;
        fv = 1;
    } else {
        fa = fiso * a * fal * fv;
        fp1 = fiso * fpe;
        fp2 = fiso * beta * dlceN;
        fm = fa + fp1 + fp2;
        if (!elastic && fm < 0) {  // a rigid tendon cannot push: saturate the damping force
            fm = 0;
            fp2 = -fa - fp1;
        }
    }
    if (!elastic) fse = fm * cosphi / fiso;

    out.tendon_force = fse * fiso;
    out.activation = a;
    out.fiber_length = lce;
    out.fiber_velocity = dlce;
    out.normalized_fiber_length = lceN;
    out.pennation_angle = phi;
    out.tendon_length = tl;
    out.active_fiber_force = fa;
    out.passive_fiber_force = fp1 + fp2;
    out.fiber_force = fm;
    out.excitation = excitation;

    k = 0;
    if (!p_.ignore_activation_dynamics) {
        zdot[0] = activation_rate(z[0], excitation);
        if (!std::isfinite(zdot[0])) return EvalStatus::NotFinite;
        k = 1;
    }
    if (elastic) zdot[k] = dlce;
    if (!std::isfinite(dlce) || !std::isfinite(out.tendon_force)) return EvalStatus::NotFinite;
    return EvalStatus::Ok;
}

// ---- Equilibrium --------------------------------------------------------------------------

namespace {

// How much of the path's lengthening speed the tendon takes, fiber and tendon sharing it as
// two springs in series (a linearisation); all of it where the stiffnesses do not decide.
double tendon_share_of_speed(double dFmAT_dlceAT, double dFt_dtl, double tlN, double dml) {
    if (std::fabs(dFmAT_dlceAT + dFt_dtl) > kSignificant && tlN > 1.0) {
        const double Ke = (dFmAT_dlceAT * dFt_dtl) / (dFmAT_dlceAT + dFt_dtl);
        return Ke * dml / dFt_dtl;
    }
    return dml;
}

}  // namespace

Millard2012Muscle::EquilibriumResult Millard2012Muscle::solve_equilibrium(double activation,
                                                                          double mt_length,
                                                                          double mt_speed) const {
    const double ma = activation;
    const double ml = mt_length;
    const double dml = mt_speed;
    const double tsl = p_.tendon_slack_length;
    const double ofl = p_.optimal_fiber_length;
    const double fiso = p_.max_isometric_force;
    const double vmax = p_.max_contraction_velocity;
    const double beta = p_.fiber_damping;
    const double tol = std::max(1e-8 * fiso, kSignificant * 10);
    const int max_iter = 200;
    const bool static_solution = std::fabs(dml) < kSignificant;

    // Start with the tendon 1% beyond slack, the path's rest in the fiber.
    double tl = tsl * 1.01;
    double lce = std::max(fiber_length_for(ml, tl), min_fiber_length_);
    double phi = pennation_angle(lce);
    double cosphi = std::cos(phi), sinphi = std::sin(phi);
    double tlN = tl / tsl, lceN = lce / ofl;
    double dtl = 0;
    double dlce = static_solution ? 0.0 : (dml - dtl) * cosphi;
    double dlceN = static_solution ? 0.0 : dlce / (vmax * ofl);

    double fse = 0, ferr = 10.0;
    int iter = 0, floor_hits = 0, stalls = 0;
    while (std::fabs(ferr) > tol && iter < max_iter && floor_hits < 10) {
        double fal, dfal, fpe, dfpe, dfse;
        fal_->evaluate(lceN, fal, dfal);
        fpe_->evaluate(lceN, fpe, dfpe);
        fse_->evaluate(tlN, fse, dfse);
        const double fv = static_solution ? 1.0 : fv_->value(dlceN);

        const double Fm = fiso * (ma * fal * fv + fpe + beta * dlceN);
        ferr = Fm * cosphi - fse * fiso;

        // Partial derivatives with respect to the fiber length.
        const double dphi = height_ > 0 ? dphi_dlce(lce) : 0.0;
        const double dFm_dlce = fiso * (ma * dfal * fv + dfpe) / ofl;
        const double dFmAT_dlce = dFm_dlce * cosphi - Fm * sinphi * dphi;
        const double dFmAT_dlceAT = dFmAT_dlce / (cosphi - lce * sinphi * dphi);
        const double dFt_dtl = dfse * fiso / tsl;
        const double dFt_dlce = dFt_dtl * (lce * sinphi * dphi - cosphi);
        const double derr = dFmAT_dlce - dFt_dlce;

        if (std::fabs(ferr) > tol) {
            if (std::fabs(derr) > kSignificant) {
                lce -= ferr / derr;
            } else {
                // Stalled on a flat spot: nudge the fiber (OpenSim uses a random nudge of up
                // to half an optimal length; this alternates deterministically).
                lce += 0.25 * ofl * ((stalls++ % 2) ? -1.0 : 1.0);
            }
            const bool at_floor =
                (lce <= min_fiber_length_ && dlceN <= 0) || lce < min_fiber_length_;
            if (at_floor) {
                ++floor_hits;
                lce = min_fiber_length_;
            }
            phi = pennation_angle(lce);
            sinphi = std::sin(phi);
            cosphi = std::cos(phi);
            tl = ml - lce * cosphi;
            lceN = lce / ofl;
            tlN = tl / tsl;
            if (!static_solution) {
                dtl = tendon_share_of_speed(dFmAT_dlceAT, dFt_dtl, tlN, dml);
                dlce = (dml - dtl) * cosphi;
                dlceN = dlce / (vmax * ofl);
            }
        }
        ++iter;
    }

    EquilibriumResult r;
    r.iterations = iter;
    r.residual = ferr;
    r.tolerance = tol;
    if (std::fabs(ferr) < tol) {
        r.status = EquilibriumStatus::Converged;
        r.fiber_length = lce;
        r.fiber_velocity = dlce;
        r.tendon_force = fse * fiso;
    } else if (iter < max_iter) {
        at_lower_bound(ml, r);
    } else {
        r.status = EquilibriumStatus::Diverged;
        r.fiber_length = std::nan("");
        r.fiber_velocity = std::nan("");
        r.tendon_force = std::nan("");
    }
    return r;
}

void Millard2012Muscle::at_lower_bound(double mt_length, EquilibriumResult &r) const {
    const double lce = min_fiber_length_;
    const double tl = mt_length - lce * std::cos(pennation_angle(lce));
    r.status = EquilibriumStatus::AtLowerBound;
    r.fiber_length = lce;
    r.fiber_velocity = 0;
    r.tendon_force = fse_->value(tl / p_.tendon_slack_length) * p_.max_isometric_force;
}

void Millard2012Muscle::equilibrate(double *z, double excitation, double mt_length,
                                    double mt_speed) const {
    if (p_.ignore_tendon_compliance) return;  // no fiber state
    int k = 0;
    double a;
    if (p_.ignore_activation_dynamics) {
        a = clamp_activation(excitation);
    } else {
        a = clamp_activation(z[0]);
        z[0] = a;
        k = 1;
    }
    const EquilibriumResult r = solve_equilibrium(a, mt_length, mt_speed);
    if (r.status == EquilibriumStatus::Diverged || !std::isfinite(r.fiber_length)) {
        std::ostringstream s;
        s << "Millard2012EquilibriumMuscle '" << name_ << "': no fiber equilibrium found: force "
          << "error " << std::fabs(r.residual) << " N exceeds tolerance " << r.tolerance
          << " N after " << r.iterations << " iterations (activation " << a << ", path length "
          << mt_length << " m, lengthening speed " << mt_speed << " m/s)";
        throw Error(s.str());
    }
    // AtLowerBound: OpenSim reports it and keeps the floor length.
    z[k] = std::max(r.fiber_length, min_fiber_length_);
}

}  // namespace sinew::muscle
