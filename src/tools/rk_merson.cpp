#include "tools/rk_merson.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace sinew {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kErrorOrder = 4;  // the estimate behaves as h^4

std::string time_text(double t) {
    char text[40];
    std::snprintf(text, sizeof text, "%.9g", t);
    return text;
}

}  // namespace

RkMerson::RkMerson(OdeFunction &f, ErrorWeights weights, const RkMersonSettings &settings)
    : f_(f),
      weights_(std::move(weights)),
      settings_(settings),
      n_(static_cast<int>(weights_.weight.size())),
      x_(n_),
      x_prev_(n_),
      f_now_(n_),
      f_prev_(n_),
      scale_(n_),
      fa_(n_),
      fb_(n_),
      stage_(n_),
      x_save_(n_),
      error_(n_),
      group_sum_(weights_.num_groups),
      group_size_(weights_.num_groups, 0) {
    for (int g : weights_.group) ++group_size_[g];
    h_ = std::clamp(settings_.initial_step, settings_.min_step, settings_.max_step);
}

bool RkMerson::evaluate(double t, const double *x, double *xdot) {
    ++evaluations_;
    return f_.derivatives(t, x, xdot);
}

bool RkMerson::initialize(double t0, const double *x0) {
    t_ = t_prev_ = t0;
    std::copy(x0, x0 + n_, x_.begin());
    if (evaluate(t_, x_.data(), f_now_.data())) return true;
    failure_ = "the derivative cannot be evaluated at the start, t = " + time_text(t0) + ": " +
               f_.message();
    return false;
}

// Merson's tableau (Hairer, Norsett & Wanner I, table 4.1): stages at 0, h/3, h/3, h/2, h; the
// 4th-order result y1 = y0 + h/6 (f0 + 4 f3 + f4); the 4th stage's point differs from y1 by
// 5 times the embedded estimate's error.
bool RkMerson::attempt(double t1) {
    const double t0 = t_prev_, h = t1 - t0;
    const double *y0 = x_prev_.data(), *f0 = f_prev_.data();
    for (int i = 0; i < n_; ++i) stage_[i] = y0[i] + h / 3 * f0[i];
    if (!evaluate(t0 + h / 3, stage_.data(), fa_.data())) return false;  // f1
    for (int i = 0; i < n_; ++i) stage_[i] = y0[i] + h / 6 * (f0[i] + fa_[i]);
    if (!evaluate(t0 + h / 3, stage_.data(), fa_.data())) return false;  // f2
    for (int i = 0; i < n_; ++i) stage_[i] = y0[i] + h / 8 * (f0[i] + 3 * fa_[i]);
    if (!evaluate(t0 + h / 2, stage_.data(), fb_.data())) return false;  // f3
    for (int i = 0; i < n_; ++i) x_save_[i] = y0[i] + h / 2 * (f0[i] - 3 * fa_[i] + 4 * fb_[i]);
    if (!evaluate(t1, x_save_.data(), fa_.data())) return false;  // f4
    for (int i = 0; i < n_; ++i) {
        x_[i] = y0[i] + h / 6 * (f0[i] + 4 * fb_[i] + fa_[i]);
        error_[i] = std::fabs(x_[i] - x_save_[i]) / 5;
    }
    return true;
}

double RkMerson::error_norm() {
    std::vector<double> &sum = group_sum_;
    std::fill(sum.begin(), sum.end(), 0.0);
    for (int i = 0; i < n_; ++i) {
        const double e = error_[i] * scale_[i];
        sum[weights_.group[i]] += e * e;
    }
    double norm = 0;
    for (int g = 0; g < weights_.num_groups; ++g) {
        if (group_size_[g] == 0) continue;
        const double rms = std::sqrt(sum[g] / group_size_[g]);
        if (!std::isfinite(rms)) return kInfinity;  // std::max would drop a NaN
        norm = std::max(norm, rms);
    }
    return norm;
}

bool RkMerson::adjust_step(double error, bool limited) {
    const double safety = 0.9, min_shrink = 0.1, max_grow = 5;
    const double hysteresis_low = 0.9, hysteresis_high = 1.2;
    const double accuracy = settings_.accuracy;
    double next;
    if (!std::isfinite(error))
        next = min_shrink * h_;
    else if (error == 0)
        next = max_grow * h_;
    else
        next = safety * h_ * std::pow(accuracy / error, 1.0 / kErrorOrder);
    // Growth only from a step that was not cut short, and only when worth it.
    if (next > h_ && (limited || next < hysteresis_high * h_)) next = h_;
    // A step that met the accuracy is kept; one that failed shrinks by at least 10%.
    if (next < h_) next = error <= accuracy ? h_ : std::min(next, hysteresis_low * h_);
    next = std::clamp(next, min_shrink * h_, max_grow * h_);
    next = std::clamp(next, settings_.min_step, settings_.max_step);
    const bool accepted = std::isfinite(error) && next >= h_;  // never a NaN step
    h_ = next;
    return accepted;
}

bool RkMerson::step(double t_max) {
    t_prev_ = t_;
    std::swap(x_prev_, x_);
    std::swap(f_prev_, f_now_);
    for (int i = 0; i < n_; ++i) {
        const double w = weights_.weight[i], v = std::fabs(x_prev_[i]);
        scale_[i] = weights_.relative[i] && v * w > 1 ? 1 / v : w;
    }
    const double t0 = t_prev_;
    while (true) {
        bool limited = false;
        double t1 = t0 + h_;
        if (t_max < t0 + 0.95 * h_) {
            limited = true;
            t1 = t_max;
        } else if (!(t_max > t0 + 1.001 * h_)) {
            t1 = t_max;
        }
        if (!(t1 > t0)) {
            failure_ = "the step size fell below the resolution of time at t = " + time_text(t0);
            break;
        }
        bool converged = attempt(t1);
        double error = converged ? error_norm() : kInfinity;
        // Projection only for steps worth it: those a half step would have made accurate.
        if (converged && f_.has_constraints() &&
            error <= std::pow(2.0, kErrorOrder) * settings_.accuracy)
            converged = f_.project(t1, x_.data());
        if (!converged) error = kInfinity;
        const bool at_min_step = h_ <= settings_.min_step;
        if (!std::isfinite(error) && at_min_step) {
            failure_ = converged
                           ? "the error estimate of a step of the minimum size (" +
                                 time_text(settings_.min_step) + " s) from t = " + time_text(t0) +
                                 " is not finite (NaN or infinite state)"
                           : "the model could not be evaluated in a step of the minimum "
                             "size (" +
                                 time_text(settings_.min_step) + " s) from t = " + time_text(t0) +
                                 ": " + f_.message();
            break;
        }
        if (!adjust_step(error, limited)) continue;
        if (evaluate(t1, x_.data(), f_now_.data())) {
            t_ = t1;
            ++steps_;
            return true;
        }
        failure_ =
            "the derivative cannot be evaluated at the end of the step to t = " + time_text(t1) +
            ": " + f_.message();
        break;
    }
    // Nothing was advanced: the last accepted state stays current.
    t_ = t_prev_;
    std::swap(x_prev_, x_);
    std::swap(f_prev_, f_now_);
    return false;
}

bool RkMerson::interpolate(double t, double *x) {
    const double h = t_ - t_prev_;
    if (!(h > 0) || t >= t_) {
        std::copy(x_.begin(), x_.end(), x);
        return true;
    }
    const double s = (t - t_prev_) / h, s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
    const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    for (int i = 0; i < n_; ++i)
        x[i] = h00 * x_prev_[i] + h10 * h * f_prev_[i] + h01 * x_[i] + h11 * h * f_now_[i];
    return !f_.has_constraints() || f_.project(t, x);
}

}  // namespace sinew
