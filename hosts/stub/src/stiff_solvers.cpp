// The one-step stiff solvers: the modified Rosenbrock 2(3) pair of Shampine & Reichelt (1997),
// as MATLAB's ode23s, and the TR-BDF2 of Bank et al. with Hosea & Shampine's (1996) error
// estimate, as MATLAB's ode23tb. Both carry nothing but (t, x, f) and the step size from one
// step to the next, so an input's jump (a breakpoint) restarts them without a cost. The
// Jacobian is the system's own (OdeSystem::jacobian) or forward differences of its derivatives.
#include <algorithm>
#include <cmath>
#include <vector>

#include "solver_support.h"

namespace sinew::stub::detail {

namespace {

// n x n row-major matrices and an LU factorisation with partial pivoting for W = I - c J.
class NewtonMatrix {
  public:
    explicit NewtonMatrix(size_t n) : n_(n), lu_(n * n), pivot_(n) {}
    // Factors I - c J; false if singular.
    bool factor(double c, const std::vector<double> &J) {
        for (size_t i = 0; i < n_ * n_; ++i) lu_[i] = -c * J[i];
        for (size_t i = 0; i < n_; ++i) lu_[i * n_ + i] += 1.0;
        for (size_t k = 0; k < n_; ++k) {
            size_t p = k;
            for (size_t i = k + 1; i < n_; ++i)
                if (std::fabs(lu_[i * n_ + k]) > std::fabs(lu_[p * n_ + k])) p = i;
            pivot_[k] = p;
            if (lu_[p * n_ + k] == 0.0) return false;
            if (p != k)
                for (size_t j = 0; j < n_; ++j) std::swap(lu_[k * n_ + j], lu_[p * n_ + j]);
            const double inverse = 1.0 / lu_[k * n_ + k];
            for (size_t i = k + 1; i < n_; ++i) {
                double &l = lu_[i * n_ + k];
                l *= inverse;
                if (l == 0.0) continue;
                for (size_t j = k + 1; j < n_; ++j) lu_[i * n_ + j] -= l * lu_[k * n_ + j];
            }
        }
        return true;
    }
    // b := W^-1 b.
    void solve(double *b) const {
        for (size_t k = 0; k < n_; ++k) std::swap(b[k], b[pivot_[k]]);
        for (size_t i = 1; i < n_; ++i) {
            double sum = b[i];
            for (size_t j = 0; j < i; ++j) sum -= lu_[i * n_ + j] * b[j];
            b[i] = sum;
        }
        for (size_t i = n_; i-- > 0;) {
            double sum = b[i];
            for (size_t j = i + 1; j < n_; ++j) sum -= lu_[i * n_ + j] * b[j];
            b[i] = sum / lu_[i * n_ + i];
        }
    }

  private:
    size_t n_;
    std::vector<double> lu_;
    std::vector<size_t> pivot_;
};

// What both solvers share: counted evaluations, the Jacobian, the error norm, step control.
class StiffStepper {
  public:
    StiffStepper(OdeSystem &sys, const SolverOptions &o, std::vector<double> &x, const char *name)
        : sys_(sys), o_(o), tol(o, x), n(x.size()), J(n * n), W(n), name_(name), xp_(n), fp_(n) {}

    // f(t, x); false when x cannot be evaluated.
    bool f(double t, const double *x, double *dx, bool outputs_current) {
        ++stats.derivative_evals;
        return sys_.derivatives(t, x, dx, outputs_current) <= 0;
    }
    // J at (t, x), where f(t, x) = fx; false when some x cannot be evaluated.
    bool jacobian(double t, const double *x, const double *fx) {
        if (sys_.provides_jacobian()) return sys_.jacobian(t, x, J.data()) == 0;
        std::copy(x, x + n, xp_.begin());
        for (size_t j = 0; j < n; ++j) {
            const double typical = tol.atol()[j] / tol.reltol();
            const double moved = x[j] + std::sqrt(kEps) * std::max(std::fabs(x[j]), typical);
            const double h = moved - x[j];
            xp_[j] = moved;
            const bool ok = f(t, xp_.data(), fp_.data(), false);
            xp_[j] = x[j];
            if (!ok) return false;
            for (size_t i = 0; i < n; ++i) J[i * n + j] = (fp_[i] - fx[i]) / h;
        }
        return true;
    }
    // The largest error relative to its tolerance, between x and xnew.
    double error_norm(const double *e, const double *x, const double *xnew) const {
        double worst = 0;
        for (size_t i = 0; i < n; ++i) {
            const double scale = std::max(
                tol.reltol() * std::max(std::fabs(x[i]), std::fabs(xnew[i])), tol.atol()[i]);
            worst = std::max(worst, std::fabs(e[i]) / scale);
        }
        return worst;
    }
    // The first step, as MATLAB's stiff solvers choose it, from the scaled size of f(t0, x0).
    double initial_step(const double *x, const double *fx, double hmax, double t0, double tf,
                        double hmin) const {
        if (o_.initial_step > 0) return std::min(o_.initial_step, hmax);
        double rh = 0;
        for (size_t i = 0; i < n; ++i) {
            const double scale = std::max(std::fabs(x[i]), tol.atol()[i] / tol.reltol());
            rh = std::max(rh, std::fabs(fx[i]) / scale);
        }
        rh /= 0.8 * std::cbrt(tol.reltol());
        double h = std::min(hmax, tf - t0);
        if (h * rh > 1) h = 1 / rh;
        return std::max(h, hmin);
    }
    void check_budget(double tf) const {
        if (stats.steps + stats.rejected > o_.max_steps)
            throw HostError(std::string(name_) + ": more than " + std::to_string(o_.max_steps) +
                            " steps before t = " + time_text(tf));
    }
    [[noreturn]] void fail_min_step(bool discarded, double hmin, double t) const {
        throw HostError(std::string(name_) + ": " +
                        (discarded ? "the model cannot be evaluated (DISCARD) "
                                   : "unable to meet the integration tolerances ") +
                        "without reducing the step below the minimum " + time_text(hmin) +
                        " at t = " + time_text(t));
    }

    OdeSystem &sys_;
    const SolverOptions &o_;
    Tolerances tol;
    size_t n;
    std::vector<double> J;
    NewtonMatrix W;
    SolveStats stats;

  private:
    const char *name_;
    std::vector<double> xp_, fp_;
};

// Step size after an accepted step of an order-2 method whose estimate is O(h^3).
double grown_step(double h, double err) {
    return err > 0 ? h * std::min(5.0, 0.8 * std::cbrt(1.0 / err)) : 5.0 * h;
}

// Where a step from t may end: the end, the next breakpoint, or t + h; `hit` when it is one of
// the first two (then the step is shortened or stretched up to 10% to land on it).
double step_end(OdeSystem &sys, double t, double tf, double &h, bool &hit, double &bp) {
    bp = sys.next_breakpoint(t);
    const double tend = std::min(tf, bp);
    hit = false;
    if (1.1 * h >= tend - t) {
        h = tend - t;
        hit = true;
    }
    return hit ? tend : t + h;
}

}  // namespace

// ---- ode23s ---------------------------------------------------------------------------------
// Per step, with W = I - h d J and T = df/dt:
//   k1 = W^-1 (F0 + h d T),         F1 = f(t + h/2, x + h/2 k1)
//   k2 = W^-1 (F1 - k1) + k1,       x_new = x + h k2,   F2 = f(t + h, x_new)
//   k3 = W^-1 (F2 - e32 (k2 - F1) - 2 (k1 - F0) + h d T)
//   error = h/6 (k1 - 2 k2 + k3),   d = 1 / (2 + sqrt 2), e32 = 6 + sqrt 2.
// The second-order result keeps its order with any J (a W-method), so a Jacobian from finite
// differences costs accuracy only in the error estimate. J and T are evaluated once per step.
SolveStats solve_rosenbrock23(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                              const SolverOptions &o) {
    const double d = 1.0 / (2.0 + std::sqrt(2.0));
    const double e32 = 6.0 + std::sqrt(2.0);
    StiffStepper s(sys, o, x, "ode23s");
    const size_t n = x.size();
    std::vector<double> F0(n), F1(n), F2(n), T(n), k1(n), k2(n), k3(n), stage(n), xnew(n), e(n);
    const double hmax = auto_max_step(o, t0, tf);
    double t = t0;
    if (sys.major_step(t, x.data())) s.tol.observe(x.data());
    bool need_f0 = true;
    double h = 0;
    while (t < tf) {
        if (need_f0) {
            if (!s.f(t, x.data(), F0.data(), true))
                throw HostError(
                    "ode23s: the states cannot be evaluated at the start of the step, "
                    "t = " +
                    time_text(t));
            need_f0 = false;
        }
        const double hmin = min_step_at(o, t);
        if (h <= 0) h = s.initial_step(x.data(), F0.data(), hmax, t0, tf, hmin);
        h = std::min(h, hmax);
        // J and T at (t, x), kept through rejected attempts from the same point.
        bool have_jacobian = s.jacobian(t, x.data(), F0.data());
        const double dt = std::sqrt(kEps) * std::max(std::fabs(t), 1e-3 * hmax);
        if (have_jacobian) {
            have_jacobian = s.f(t + dt, x.data(), F1.data(), false);
            for (size_t i = 0; i < n; ++i) T[i] = (F1[i] - F0[i]) / dt;
        }
        if (!have_jacobian)
            throw HostError("ode23s: the Jacobian cannot be evaluated at t = " + time_text(t));
        bool hit = false, failed_this_step = false;
        double bp = 0;
        for (;;) {
            const double tnew = step_end(sys, t, tf, h, hit, bp);
            bool discarded = !s.W.factor(h * d, s.J);
            double err = 0;
            if (!discarded) {
                for (size_t i = 0; i < n; ++i) k1[i] = F0[i] + h * d * T[i];
                s.W.solve(k1.data());
                for (size_t i = 0; i < n; ++i) stage[i] = x[i] + 0.5 * h * k1[i];
                discarded = !s.f(t + 0.5 * h, stage.data(), F1.data(), false);
            }
            if (!discarded) {
                for (size_t i = 0; i < n; ++i) k2[i] = F1[i] - k1[i];
                s.W.solve(k2.data());
                for (size_t i = 0; i < n; ++i) {
                    k2[i] += k1[i];
                    xnew[i] = x[i] + h * k2[i];
                }
                discarded = !s.f(tnew, xnew.data(), F2.data(), false);
            }
            if (!discarded) {
                for (size_t i = 0; i < n; ++i)
                    k3[i] = F2[i] - e32 * (k2[i] - F1[i]) - 2.0 * (k1[i] - F0[i]) + h * d * T[i];
                s.W.solve(k3.data());
                for (size_t i = 0; i < n; ++i) e[i] = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]);
                err = s.error_norm(e.data(), x.data(), xnew.data());
            }
            if (!discarded && err <= 1.0) {
                x = xnew;
                std::swap(F0, F2);  // f at the new point
                ++s.stats.steps;
                if (!failed_this_step) h = grown_step(h, err);
                t = tnew;
                const bool reset = sys.major_step(t, x.data());
                s.tol.observe(x.data());
                if (reset || (hit && t >= bp)) need_f0 = true;
                break;
            }
            ++s.stats.rejected;
            s.check_budget(tf);
            if (discarded)
                h *= 0.25;
            else if (!failed_this_step)
                h *= std::max(0.5, 0.8 * std::cbrt(1.0 / err));
            else
                h *= 0.5;
            failed_this_step = true;
            if (!(h >= hmin)) s.fail_min_step(discarded, hmin, t);
        }
        s.check_budget(tf);
    }
    s.stats.t_end = t;
    return s.stats;
}

// ---- ode23tb --------------------------------------------------------------------------------
// With gamma = 2 - sqrt 2 and d = gamma / 2, a trapezoidal stage to t + gamma h, then BDF2
// through t, t + gamma h and t + h; both stages solve z - d h f(z) = r with one Newton matrix
// W = I - d h J:
//   TR:   r1 = x + d h f(t, x)                              -> x_g
//   BDF2: r2 = (x_g - (1 - gamma)^2 x) / (gamma (2 - gamma)) -> x_new
// (for this gamma, (1 - gamma) / (2 - gamma) = d). The stage rates for the error estimate
// follow from the solved equations, f = (z - r) / (d h). The local
// error is C h^3 x''' with C = (-3 gamma^2 + 4 gamma - 2) / (12 (2 - gamma)); x''' from the
// three rates' second divided difference, filtered through W^-1 so that stiff components do
// not inflate it (Hosea & Shampine). The Jacobian is kept across steps and evaluated again
// when Newton's iteration fails to converge with an old one.
namespace {

// Newton's iteration on z - d h f(ts, z) = r from z's predicted value; fz receives f(z) from
// the solved equation. false when it diverges, fails to converge in 5 iterations, or an
// evaluation is discarded.
bool newton_stage(StiffStepper &s, double ts, double dh, const std::vector<double> &r,
                  std::vector<double> &z, std::vector<double> &fz, std::vector<double> &delta,
                  const std::vector<double> &x, double kappa) {
    const size_t n = z.size();
    double previous = 0, rate = 0;
    for (int iteration = 0; iteration < 5; ++iteration) {
        if (!s.f(ts, z.data(), fz.data(), false)) return false;
        for (size_t i = 0; i < n; ++i) delta[i] = r[i] - z[i] + dh * fz[i];
        s.W.solve(delta.data());
        for (size_t i = 0; i < n; ++i) z[i] += delta[i];
        const double norm = s.error_norm(delta.data(), x.data(), z.data());
        if (iteration > 0) {
            rate = norm / previous;
            if (rate >= 0.9) return false;
        }
        const double estimate = iteration > 0 ? norm * rate / (1.0 - rate) : norm;
        if (estimate <= kappa || norm <= 16 * kEps) {
            for (size_t i = 0; i < n; ++i) fz[i] = (z[i] - r[i]) / dh;
            return true;
        }
        previous = norm;
    }
    return false;
}

}  // namespace

SolveStats solve_trbdf2(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                        const SolverOptions &o) {
    const double gamma = 2.0 - std::sqrt(2.0);
    const double d = 0.5 * gamma;
    const double c_error = (-3.0 * gamma * gamma + 4.0 * gamma - 2.0) / (12.0 * (2.0 - gamma));
    const double bdf_new = 1.0 / (gamma * (2.0 - gamma));
    const double bdf_old = (1.0 - gamma) * (1.0 - gamma) / (gamma * (2.0 - gamma));
    // Newton converges to this fraction of the local error tolerance (as CVODE BDF's corrector
    // in solvers.cpp: 1e-6 of the states at loose tolerances, 0.1 of the tolerance at tight).
    const double kappa = std::min(0.1, 1e-6 / o.reltol);
    StiffStepper s(sys, o, x, "ode23tb");
    const size_t n = x.size();
    std::vector<double> f0(n), fg(n), f1(n), r(n), xg(n), xnew(n), delta(n), e(n);
    const double hmax = auto_max_step(o, t0, tf);
    double t = t0;
    if (sys.major_step(t, x.data())) s.tol.observe(x.data());
    bool need_f0 = true, jacobian_current = false, have_jacobian = false;
    double h = 0;
    while (t < tf) {
        if (need_f0) {
            if (!s.f(t, x.data(), f0.data(), true))
                throw HostError(
                    "ode23tb: the states cannot be evaluated at the start of the "
                    "step, t = " +
                    time_text(t));
            need_f0 = false;
        }
        const double hmin = min_step_at(o, t);
        if (h <= 0) h = s.initial_step(x.data(), f0.data(), hmax, t0, tf, hmin);
        h = std::min(h, hmax);
        bool hit = false, failed_this_step = false;
        double bp = 0;
        for (;;) {
            if (!have_jacobian) {
                if (!s.jacobian(t, x.data(), f0.data()))
                    throw HostError("ode23tb: the Jacobian cannot be evaluated at t = " +
                                    time_text(t));
                have_jacobian = jacobian_current = true;
            }
            const double tnew = step_end(sys, t, tf, h, hit, bp);
            const double dh = d * h;
            bool converged = s.W.factor(dh, s.J);
            if (converged) {
                for (size_t i = 0; i < n; ++i) {
                    r[i] = x[i] + dh * f0[i];
                    xg[i] = x[i] + gamma * h * f0[i];
                }
                converged = newton_stage(s, t + gamma * h, dh, r, xg, fg, delta, x, kappa);
            }
            if (converged) {
                for (size_t i = 0; i < n; ++i) {
                    r[i] = bdf_new * xg[i] - bdf_old * x[i];
                    xnew[i] = x[i] + (xg[i] - x[i]) / gamma;
                }
                converged = newton_stage(s, tnew, dh, r, xnew, f1, delta, x, kappa);
            }
            if (!converged) {
                ++s.stats.rejected;
                s.check_budget(tf);
                if (!jacobian_current) {
                    have_jacobian = false;  // a fresh Jacobian at the same step first
                    continue;
                }
                h *= 0.25;
                failed_this_step = true;
                if (!(h >= hmin)) s.fail_min_step(true, hmin, t);
                continue;
            }
            for (size_t i = 0; i < n; ++i)
                e[i] =
                    c_error * 2.0 * h * ((f1[i] - fg[i]) / (1.0 - gamma) - (fg[i] - f0[i]) / gamma);
            s.W.solve(e.data());
            const double err = s.error_norm(e.data(), x.data(), xnew.data());
            if (err <= 1.0) {
                x = xnew;
                ++s.stats.steps;
                if (!failed_this_step) h = grown_step(h, err);
                t = tnew;
                jacobian_current = false;
                sys.major_step(t, x.data());
                s.tol.observe(x.data());
                // f at the new point is evaluated afresh, with the major step's outputs: the
                // pole demo lands 0.04 deg off its reference at 1e-3 (and 0.06 deg at 1e-4)
                // when the step's implicit rate f = (z - r) / (d h) is carried over instead.
                need_f0 = true;
                break;
            }
            ++s.stats.rejected;
            s.check_budget(tf);
            h *= failed_this_step ? 0.5 : std::max(0.5, 0.8 * std::cbrt(1.0 / err));
            failed_this_step = true;
            if (!(h >= hmin)) s.fail_min_step(false, hmin, t);
        }
        s.check_budget(tf);
    }
    s.stats.t_end = t;
    return s.stats;
}

}  // namespace sinew::stub::detail
