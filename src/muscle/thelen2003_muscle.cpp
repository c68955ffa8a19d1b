// Thelen 2003 muscle, OpenSim 3.0+ formulation. See thelen2003_muscle.h.
#include "muscle/thelen2003_muscle.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/constants.h"
#include "model/error.h"
#include "muscle/format.h"

namespace sinew::muscle {

namespace {

// Simbody's numerical constants, which OpenSim's thresholds are written in.
const double kEps = DBL_EPSILON;
const double kSignificant = std::pow(DBL_EPSILON, 0.875);
const double kSqrtEps = std::sqrt(DBL_EPSILON);

// Thelen's toe region: force 0.33 F_max at the toe strain, exponential shape factor 3. The
// toe strain and the linear stiffness follow from continuity of the force and its slope:
// e_toe = 99 e0 e^3 / (166 e^3 - 67), k_lin = 0.67 / (e0 - e_toe).
const double kToeForce = 0.33;
const double kToeShape = 3.0;

double sign_of(double x) {
    return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

}  // namespace

std::string validate(const Thelen2003Params &p) {
    auto positive = [](const char *name, double v) -> std::string {
        if (!(v > 0)) return std::string(name) + " must be > 0, got " + fmt(v);
        return {};
    };
    std::string e;
    if (!(p.max_isometric_force >= 0))
        return "max_isometric_force must be >= 0, got " + fmt(p.max_isometric_force);
    if (!(e = positive("optimal_fiber_length", p.optimal_fiber_length)).empty()) return e;
    if (!(e = positive("tendon_slack_length", p.tendon_slack_length)).empty()) return e;
    if (!(p.pennation_angle_at_optimal >= 0 &&
          p.pennation_angle_at_optimal < kPi / 2 - kSignificant))
        return "pennation_angle_at_optimal must be in [0, pi/2), got " +
               fmt(p.pennation_angle_at_optimal);
    if (!(e = positive("max_contraction_velocity", p.max_contraction_velocity)).empty()) return e;
    if (!(e = positive("FmaxTendonStrain", p.FmaxTendonStrain)).empty()) return e;
    if (!(e = positive("FmaxMuscleStrain", p.FmaxMuscleStrain)).empty()) return e;
    if (!(e = positive("KshapeActive", p.KshapeActive)).empty()) return e;
    if (!(e = positive("KshapePassive", p.KshapePassive)).empty()) return e;
    if (!(e = positive("Af", p.Af)).empty()) return e;
    if (!(p.Flen > 1.0)) return "Flen must be > 1, got " + fmt(p.Flen);
    if (!(p.fv_linear_extrap_threshold > 1.0 / p.Flen && p.fv_linear_extrap_threshold < 1.0))
        return "fv_linear_extrap_threshold must be in (1/Flen, 1), got " +
               fmt(p.fv_linear_extrap_threshold);
    if (!(p.maximum_pennation_angle >= 0 && p.maximum_pennation_angle <= kPi / 2))
        return "maximum_pennation_angle must be in [0, pi/2], got " +
               fmt(p.maximum_pennation_angle);
    if (!(p.activation_time_constant >= kSignificant))
        return "activation_time_constant must be > 0, got " + fmt(p.activation_time_constant);
    if (!(p.deactivation_time_constant >= kSignificant))
        return "deactivation_time_constant must be > 0, got " + fmt(p.deactivation_time_constant);
    if (!(p.minimum_activation >= 0.01 && p.minimum_activation < 1.0 - kSignificant))
        return "minimum_activation must be in [0.01, 1), got " + fmt(p.minimum_activation);
    if (!(p.min_control >= p.minimum_activation))
        return "min_control (" + fmt(p.min_control) + ") cannot be less than minimum_activation (" +
               fmt(p.minimum_activation) + ")";
    if (!(p.max_control >= p.min_control))
        return "max_control (" + fmt(p.max_control) + ") is less than min_control (" +
               fmt(p.min_control) + ")";
    if (!std::isfinite(p.default_activation))
        return "default_activation must be finite, got " + fmt(p.default_activation);
    if (!std::isfinite(p.default_fiber_length))
        return "default_fiber_length must be finite, got " + fmt(p.default_fiber_length);
    return {};
}

Thelen2003Muscle::Thelen2003Muscle(std::string name, const Thelen2003Params &p)
    : ActivationFiberMuscle(std::move(name), basics_of(p)), p_(p) {
    height_ = p_.optimal_fiber_length * std::sin(p_.pennation_angle_at_optimal);
    max_sin_pennation_ = std::sin(p_.maximum_pennation_angle);
    // The fiber cannot be shorter than the length at which it reaches the maximum pennation
    // angle (zero for an unpennated muscle); with no pennation limit, 1% of optimal.
    if (p_.maximum_pennation_angle > kSignificant)
        min_fiber_length_ = height_ / max_sin_pennation_;
    else
        min_fiber_length_ = 0.01 * p_.optimal_fiber_length;
    min_fiber_length_along_tendon_ = min_fiber_length_ * std::cos(p_.maximum_pennation_angle);
    const double e0 = p_.FmaxTendonStrain;
    const double e3 = std::exp(3.0);
    toe_strain_ = 99.0 * e0 * e3 / (166.0 * e3 - 67.0);
    linear_stiffness_ = 0.67 / (e0 - toe_strain_);
}

void Thelen2003Muscle::default_states(double *z) const {
    z[0] = p_.default_activation;
    z[1] = p_.default_fiber_length;
}

// ---- Curves -------------------------------------------------------------------------------

double Thelen2003Muscle::active_force_length(double lceN) const {
    const double d = lceN - 1.0;
    return std::exp(-d * d / p_.KshapeActive);
}

double Thelen2003Muscle::active_force_length_slope(double lceN) const {
    const double d = lceN - 1.0;
    return -2.0 * d / p_.KshapeActive * std::exp(-d * d / p_.KshapeActive);
}

double Thelen2003Muscle::passive_force_length(double lceN) const {
    if (lceN <= 1.0) return 0.0;
    const double k = p_.KshapePassive;
    return (std::exp(k * (lceN - 1.0) / p_.FmaxMuscleStrain) - 1.0) / (std::exp(k) - 1.0);
}

double Thelen2003Muscle::passive_force_length_slope(double lceN) const {
    if (lceN <= 1.0) return 0.0;
    const double k = p_.KshapePassive;
    const double e0 = p_.FmaxMuscleStrain;
    return k / e0 * std::exp(k * (lceN - 1.0) / e0) / (std::exp(k) - 1.0);
}

double Thelen2003Muscle::tendon_force_length(double tlN) const {
    const double strain = tlN - 1.0;
    if (strain > toe_strain_) return linear_stiffness_ * (strain - toe_strain_) + kToeForce;
    if (strain > 0.0)
        return kToeForce / (std::exp(kToeShape) - 1.0) *
               (std::exp(kToeShape * strain / toe_strain_) - 1.0);
    return 0.0;
}

double Thelen2003Muscle::tendon_force_length_slope(double tlN) const {
    const double strain = tlN - 1.0;
    if (strain > toe_strain_) return linear_stiffness_;
    if (strain > 0.0)
        return kToeForce / (std::exp(kToeShape) - 1.0) * (kToeShape / toe_strain_) *
               std::exp(kToeShape * strain / toe_strain_);
    return 0.0;
}

// Thelen 2003 eqs. 6-7 solved for velocity. With F = a f_L f_V the velocity-dependent force
// and A = a f_L: concentric (F <= A) b = A + F / Af; eccentric b = (2 + 2/Af)(A Flen - F) /
// (Flen - 1); v = (0.25 + 0.75 a)(F - A) / b. Outside 0 < F < threshold * A * Flen the curve
// continues as the tangent line at the nearer end.
double Thelen2003Muscle::normalized_fiber_velocity(double a, double fal,
                                                   double active_force) const {
    const double Af = p_.Af, Flen = p_.Flen;
    const double A = a * fal;
    const double F = active_force;
    const double ecc_limit = A * Flen;
    const double thr = p_.fv_linear_extrap_threshold;
    const double scale = 0.25 + 0.75 * a;
    if (F > 0.0 && F < ecc_limit * thr) {
        const double b = (F <= A) ? A + F / Af : (2.0 + 2.0 / Af) * (A * Flen - F) / (Flen - 1.0);
        return scale * (F - A) / b;
    }
    double F0, b, db;
    if (F <= 0.0) {
        F0 = 0.0;
        b = A + F0 / Af;
        db = 1.0 / Af;
    } else {
        F0 = thr * ecc_limit;
        b = (2.0 + 2.0 / Af) * (A * Flen - F0) / (Flen - 1.0);
        db = -(2.0 + 2.0 / Af) / (Flen - 1.0);
    }
    const double v0 = scale * (F0 - A) / b;
    const double slope = scale / b - scale * (F0 - A) / (b * b) * db;
    return v0 + slope * (F - F0);
}

double Thelen2003Muscle::normalized_fiber_velocity_slope(double a, double fal,
                                                         double active_force) const {
    const double Af = p_.Af, Flen = p_.Flen;
    const double A = a * fal;
    const double ecc_limit = A * Flen;
    const double thr = p_.fv_linear_extrap_threshold;
    const double scale = 0.25 + 0.75 * a;
    double F = active_force;
    if (!(F > 0.0 && F < ecc_limit * thr)) F = (F <= 0.0) ? 0.0 : thr * ecc_limit;
    double b, db;
    if (F <= A) {
        b = A + F / Af;
        db = 1.0 / Af;
    } else {
        b = (2.0 + 2.0 / Af) * (A * Flen - F) / (Flen - 1.0);
        db = -(2.0 + 2.0 / Af) / (Flen - 1.0);
    }
    return scale / b - scale * (F - A) / (b * b) * db;
}

double Thelen2003Muscle::force_velocity_multiplier(double a, double fal, double dlceN,
                                                   double tolerance, int max_iterations) const {
    // Newton on the active force, starting from the isometric value. The velocity residual is
    // checked before each update, so the returned force is one step past the last check (as
    // in OpenSim).
    double force = a * fal;
    double err = 1.0;
    int iter = 0;
    while (std::fabs(err) >= tolerance && iter < max_iterations) {
        err = normalized_fiber_velocity(a, fal, force) - dlceN;
        const double slope = normalized_fiber_velocity_slope(a, fal, force);
        if (std::fabs(slope) > kSignificant) force -= err / slope;
        ++iter;
    }
    if (std::fabs(err) < tolerance) return std::max(0.0, force / (a * fal));
    return std::nan("");
}

double Thelen2003Muscle::pennation_angle(double fiber_length) const {
    if (!(p_.pennation_angle_at_optimal > kEps)) return 0.0;
    if (fiber_length > min_fiber_length_) {
        const double s = height_ / fiber_length;
        return s < max_sin_pennation_ ? std::asin(s) : p_.maximum_pennation_angle;
    }
    return p_.maximum_pennation_angle;
}

double Thelen2003Muscle::clamp_activation(double a) const {
    return std::min(1.0, std::max(p_.minimum_activation, a));
}

double Thelen2003Muscle::activation_rate(double activation, double excitation) const {
    // OpenSim clamps the activation here but passes the excitation through unclamped.
    const double a = clamp_activation(activation);
    const double tau = excitation > a ? p_.activation_time_constant * (0.5 + 1.5 * a)
                                      : p_.deactivation_time_constant / (0.5 + 1.5 * a);
    return (excitation - a) / tau;
}

// ---- Evaluation ---------------------------------------------------------------------------

EvalStatus Thelen2003Muscle::evaluate(const double *z, double excitation, double mt_length,
                                      double mt_speed, MuscleOutputs &out, double *zdot) const {
    const double lopt = p_.optimal_fiber_length;
    const double fiso = p_.max_isometric_force;
    const double fiber_state = z[1];

    // Position level, with the fiber length clamped at its floor.
    const double lce = std::max(min_fiber_length_, fiber_state);
    const double lceN = lce / lopt;
    const double phi = pennation_angle(lce);
    const double cosphi = std::cos(phi);
    const double tl = mt_length - lce * cosphi;
    const double fal = active_force_length(lceN);
    const double fpe = passive_force_length(lceN);
    const double fse = tendon_force_length(tl / p_.tendon_slack_length);

    // Velocity level: invert force-velocity for the fiber velocity.
    const double a = clamp_activation(z[0]);
    const double active = fse / cosphi - fpe;  // a f_L f_V
    double fv = active / (a * fal);
    double dlceN = normalized_fiber_velocity(a, fal, active);
    double dlce = dlceN * p_.max_contraction_velocity * lopt;
    bool clamped = false;
    if (fiber_state <= min_fiber_length_ && dlceN <= 0) {
        // At the floor and still shortening: the fiber holds (OpenSim's switching condition).
        dlce = 0;
        dlceN = 0;
        fv = 1.0;
        clamped = true;
    }

    out.tendon_force = fse * fiso;
    out.activation = a;
    out.fiber_length = lce;
    out.fiber_velocity = dlce;
    out.normalized_fiber_length = lceN;
    out.pennation_angle = phi;
    out.tendon_length = tl;
    out.active_fiber_force = clamped ? 0.0 : a * fal * fv * fiso;
    out.passive_fiber_force = fpe * fiso;
    out.fiber_force = clamped ? 0.0 : (a * fal * fv + fpe) * fiso;
    out.excitation = excitation;

    zdot[0] = activation_rate(z[0], excitation);
    zdot[1] = dlce;
    (void)mt_speed;  // the fiber velocity follows from the force balance alone

    if (!std::isfinite(zdot[0]) || !std::isfinite(zdot[1]) || !std::isfinite(out.tendon_force))
        return EvalStatus::NotFinite;
    return EvalStatus::Ok;
}

// ---- Equilibrium --------------------------------------------------------------------------

// OpenSim's equilibrium search: Newton's method on the fiber length with a backtracking line
// search. Each update_* recomputes what depends on the quantity that changed.
struct Thelen2003Muscle::EquilibriumSearch {
    const Thelen2003Muscle &m;
    const double ma;   // OpenSim uses the state's activation as is here
    const double ml;   // path length
    const double dml;  // path lengthening speed
    const double tsl, ofl, fiso, vmax, h;
    const double tol;
    double tl = 0, lce = 0, phi = 0, cosphi = 1, lceN = 0, tlN = 0;
    double fse = 0, fal = 0, fpe = 0, fv = 0;
    double Fm = 0, ferr = 0;
    double dFm_dlce = 0, dFmAT_dlce = 0, dFmAT_dlceAT = 0, dFt_dtl = 0, dFt_dlce = 0;
    bool fv_failed = false;

    EquilibriumSearch(const Thelen2003Muscle &muscle, double activation, double mt_length,
                      double mt_speed)
        : m(muscle),
          ma(activation),
          ml(mt_length),
          dml(mt_speed),
          tsl(muscle.p_.tendon_slack_length),
          ofl(muscle.p_.optimal_fiber_length),
          fiso(muscle.p_.max_isometric_force),
          vmax(muscle.p_.max_contraction_velocity),
          h(muscle.height_),
          tol(std::max(1e-8 * fiso, kSignificant * 10.0)) {
        // Initial guess: tendon 1% longer than slack.
        tl = tsl * 1.01;
        const double along = ml - tl;
        lce = along >= m.min_fiber_length_along_tendon_ ? std::sqrt(h * h + along * along)
                                                        : m.min_fiber_length_;
        lceN = lce / ofl;
        tlN = tl / tsl;
    }

    void update_position() {
        phi = m.pennation_angle(lce);
        cosphi = std::cos(phi);
        tl = ml - lce * cosphi;
        lceN = lce / ofl;
        tlN = tl / tsl;
    }
    void update_multipliers() {
        fse = m.tendon_force_length(tlN);
        fal = m.active_force_length(lceN);
        fpe = m.passive_force_length(lceN);
    }
    void update_error() {
        Fm = (ma * fal * fv + fpe) * fiso;
        ferr = Fm * cosphi - fse * fiso;
    }
    void update_partials() {
        dFm_dlce =
            ((ma * fv) * m.active_force_length_slope(lceN) + m.passive_force_length_slope(lceN)) *
            fiso / ofl;
        // d(cos phi)/dlce for the constant-height parallelogram.
        const double h2 = h * h, l2 = lce * lce;
        const double dcos_dlce = h2 / (l2 * lce * std::sqrt(1.0 - h2 / l2));
        dFmAT_dlce = dFm_dlce * cosphi + Fm * dcos_dlce;
        dFmAT_dlceAT = dFmAT_dlce * cosphi;
        const double dfse = m.tendon_force_length_slope(tlN);
        dFt_dtl = dfse * fiso / tsl;
        const double r = h / lce;
        const double dphi_dlce = -h / (lce * lce * std::sqrt(1.0 - r * r));
        const double dtl_dlce = -std::cos(phi) + lce * std::sin(phi) * dphi_dlce;
        dFt_dlce = dfse * dtl_dlce * fiso / tsl;
    }
    void update_velocity() {
        // Share the path's lengthening between tendon and fiber by their stiffnesses.
        double dtl;
        if (std::fabs(dFmAT_dlceAT + dFt_dtl) > kSignificant && tl > tsl)
            dtl = dFmAT_dlceAT / (dFmAT_dlceAT + dFt_dtl) * dml;
        else
            dtl = dml;
        const double dlce = (dml - dtl) * cosphi;
        const double dlceN = dlce / (vmax * ofl);
        fv = m.force_velocity_multiplier(ma, fal, dlceN, tol, 100);
        if (std::isnan(fv)) fv_failed = true;
    }
    void start() {
        update_position();
        update_multipliers();
        fv = 1.0;
        update_partials();
        update_velocity();
        update_error();
        update_partials();
    }
    // One Newton step from (lce_prev, ferr_prev), halved until the error magnitude decreases.
    void backtracking_step(double lce_prev, double ferr_prev) {
        const double slope = dFmAT_dlce - dFt_dlce;
        double step = 1.0;
        while (std::fabs(ferr) >= std::fabs(ferr_prev)) {
            const double delta = -step * ferr_prev / slope;
            if (std::fabs(delta) > kSignificant) {
                lce = lce_prev + delta;
            } else {
                // Stalled: nudge from the other side and let the partials update.
                lce = lce_prev - sign_of(delta) * kSqrtEps;
                step = 0;
            }
            if (lce < m.min_fiber_length_) lce = m.min_fiber_length_;
            update_position();
            update_multipliers();
            update_error();
            if (step <= kSqrtEps) break;
            step *= 0.5;
        }
    }
    // Iterates to the tolerance; returns the number of iterations.
    int iterate(int max_iter) {
        double ferr_prev = ferr;
        double lce_prev = lce;
        int iter = 0;
        while (std::fabs(ferr) > tol && iter < max_iter && !fv_failed) {
            backtracking_step(lce_prev, ferr_prev);
            ferr_prev = ferr;
            lce_prev = lce;
            update_partials();
            update_velocity();
            ++iter;
        }
        return iter;
    }
};

Thelen2003Muscle::EquilibriumResult Thelen2003Muscle::solve_equilibrium(double activation,
                                                                        double mt_length,
                                                                        double mt_speed) const {
    EquilibriumSearch search(*this, activation, mt_length, mt_speed);
    search.start();
    EquilibriumResult r;
    r.iterations = search.iterate(20);
    r.residual = search.ferr;
    r.tolerance = search.tol;
    if (!search.fv_failed && std::fabs(search.ferr) < search.tol) {
        r.status = EquilibriumStatus::Converged;
        r.fiber_length = search.lce;
        r.tendon_force = search.fse * search.fiso;
        return r;
    }
    if (search.lce <= min_fiber_length_) {
        const double lce = min_fiber_length_;
        const double tl = mt_length - lce * std::cos(pennation_angle(lce));
        r.status = EquilibriumStatus::AtLowerBound;
        r.fiber_length = lce;
        r.tendon_force = tendon_force_length(tl / search.tsl) * search.fiso;
        return r;
    }
    r.status = EquilibriumStatus::MaxIterations;
    r.fiber_length = std::nan("");
    r.tendon_force = std::nan("");
    return r;
}

void Thelen2003Muscle::equilibrate(double *z, double excitation, double mt_length,
                                   double mt_speed) const {
    (void)excitation;
    const EquilibriumResult r = solve_equilibrium(z[0], mt_length, mt_speed);
    if (r.status == EquilibriumStatus::MaxIterations || !std::isfinite(r.fiber_length)) {
        std::ostringstream s;
        s << "Thelen2003Muscle '" << name_ << "': no fiber equilibrium found: force error "
          << std::fabs(r.residual) << " N exceeds tolerance " << r.tolerance << " N after "
          << r.iterations << " iterations (activation " << z[0] << ", path length " << mt_length
          << " m, lengthening speed " << mt_speed << " m/s)";
        throw Error(s.str());
    }
    // AtLowerBound: OpenSim warns and keeps the floor length.
    z[1] = r.fiber_length;
}

}  // namespace sinew::muscle
