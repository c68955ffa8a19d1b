// Function evaluators matching OpenSim's evaluation rules (see function.h for the behaviour
// each one reproduces). Everything is computed at construction; value() and derivative() only
// read precomputed coefficients and never allocate.
#include "model/function.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "model/error.h"

namespace sinew {
namespace {

// OpenSim's tabulated functions treat knot spacings below this as this (so repeated abscissae
// do not divide by zero), and abscissae within kAtEnd of an end knot as the end knot itself.
constexpr double kMinSpacing = 1e-7;
constexpr double kAtEnd = 2e-13;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_table(const char *what, const std::vector<double> &x, const std::vector<double> &y) {
    std::ostringstream msg;
    if (x.size() != y.size()) {
        msg << what << ": x has " << x.size() << " values but y has " << y.size();
        throw Error(msg.str());
    }
    if (x.size() < 2) {
        msg << what << ": needs at least 2 points, got " << x.size();
        throw Error(msg.str());
    }
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
            msg << what << ": point " << i << " is not finite (" << x[i] << ", " << y[i] << ")";
            throw Error(msg.str());
        }
        if (i > 0 && x[i] < x[i - 1]) {
            msg << what << ": x must be nondecreasing, but x[" << i << "] = " << x[i] << " < x["
                << i - 1 << "] = " << x[i - 1];
            throw Error(msg.str());
        }
    }
}

// Index k of the interval [x[k], x[k+1]] holding t, for x[0] < t < x[n-1]. Bisects the same way
// OpenSim does, so that at an interior knot the same neighbouring interval is chosen (this
// matters for the derivative of a piecewise linear function there).
std::size_t find_interval(const std::vector<double> &x, double t) {
    std::size_t lo = 0, hi = x.size();
    for (;;) {
        std::size_t k = (lo + hi) / 2;
        if (t < x[k]) {
            hi = k;
        } else if (t > x[k + 1]) {
            lo = k;
        } else {
            return k;
        }
    }
}

class ConstantFunction final : public Function {
  public:
    explicit ConstantFunction(double v) : v_(v) {}
    double value(double) const override { return v_; }
    double derivative(double, int) const override { return 0.0; }
    std::string kind() const override { return "Constant"; }

  private:
    double v_;
};

class LinearFunction final : public Function {
  public:
    LinearFunction(double slope, double intercept) : slope_(slope), intercept_(intercept) {}
    double value(double x) const override { return slope_ * x + intercept_; }
    double derivative(double, int order) const override { return order == 1 ? slope_ : 0.0; }
    std::string kind() const override { return "LinearFunction"; }

  private:
    double slope_, intercept_;
};

// Cubic spline in the Forsythe-Malcolm-Moler form: on [x_k, x_k+1],
// y = y_k + b_k dx + c_k dx^2 + d_k dx^3. End conditions: the third derivative at each end
// equals that of the cubic through the four nearest knots (zero for three knots; a straight
// line for two). Outside the knots: the line through the end knot with the end slope.
class CubicSpline final : public Function {
  public:
    CubicSpline(std::vector<double> x, std::vector<double> y) : x_(std::move(x)), y_(std::move(y)) {
        check_table("spline", x_, y_);
        fit();
    }

    double value(double t) const override {
        if (std::isnan(t)) return kNaN;
        const std::size_t n = x_.size();
        if (t < x_[0]) return y_[0] + (t - x_[0]) * b_[0];
        if (t > x_[n - 1]) return y_[n - 1] + (t - x_[n - 1]) * b_[n - 1];
        if (std::fabs(t - x_[0]) <= kAtEnd) return y_[0];
        if (std::fabs(t - x_[n - 1]) <= kAtEnd) return y_[n - 1];
        const std::size_t k = n < 3 ? 0 : find_interval(x_, t);
        const double dx = t - x_[k];
        return y_[k] + dx * (b_[k] + dx * (c_[k] + dx * d_[k]));
    }

    double derivative(double t, int order) const override {
        if (std::isnan(t)) return kNaN;
        if (order != 1 && order != 2) return 0.0;
        const std::size_t n = x_.size();
        if (t < x_[0]) return order == 1 ? b_[0] : 0.0;
        if (t > x_[n - 1]) return order == 1 ? b_[n - 1] : 0.0;
        if (std::fabs(t - x_[0]) <= kAtEnd) return order == 1 ? b_[0] : 2.0 * c_[0];
        if (std::fabs(t - x_[n - 1]) <= kAtEnd) return order == 1 ? b_[n - 1] : 2.0 * c_[n - 1];
        const std::size_t k = n < 3 ? 0 : find_interval(x_, t);
        const double dx = t - x_[k];
        if (order == 1) return b_[k] + dx * (2.0 * c_[k] + 3.0 * dx * d_[k]);
        return 2.0 * c_[k] + 6.0 * dx * d_[k];
    }

    std::string kind() const override { return "SimmSpline"; }

  private:
    void fit() {
        const std::size_t n = x_.size();
        b_.assign(n, 0.0);
        c_.assign(n, 0.0);
        d_.assign(n, 0.0);
        if (n == 2) {
            const double slope = (y_[1] - y_[0]) / std::max(kMinSpacing, x_[1] - x_[0]);
            b_[0] = b_[1] = slope;
            return;
        }
        const std::size_t last = n - 1;
        // h: knot spacings; slope: first divided differences.
        std::vector<double> h(last), slope(last);
        for (std::size_t i = 0; i < last; ++i) {
            h[i] = std::max(kMinSpacing, x_[i + 1] - x_[i]);
            slope[i] = (y_[i + 1] - y_[i]) / h[i];
        }
        // Symmetric tridiagonal system for s_i = S''(x_i) / 6: diagonal `diag`, off-diagonal
        // h[i] between rows i and i+1, right-hand side `rhs`.
        std::vector<double> diag(n), rhs(n), s(n);
        for (std::size_t i = 1; i < last; ++i) {
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            rhs[i] = slope[i] - slope[i - 1];
        }
        diag[0] = -h[0];
        diag[last] = -h[last - 1];
        rhs[0] = rhs[last] = 0.0;
        if (n > 3) {
            // Third divided differences of the first and last four knots.
            const double dd3_first = (rhs[2] / std::max(kMinSpacing, x_[3] - x_[1]) -
                                      rhs[1] / std::max(kMinSpacing, x_[2] - x_[0])) /
                                     std::max(kMinSpacing, x_[3] - x_[0]);
            const double dd3_last = (rhs[last - 1] / std::max(kMinSpacing, x_[last] - x_[n - 3]) -
                                     rhs[n - 3] / std::max(kMinSpacing, x_[last - 1] - x_[n - 4])) /
                                    std::max(kMinSpacing, x_[last] - x_[n - 4]);
            rhs[0] = h[0] * h[0] * dd3_first;
            rhs[last] = -h[last - 1] * h[last - 1] * dd3_last;
        }
        // Gaussian elimination without pivoting, then back substitution.
        for (std::size_t i = 1; i < n; ++i) {
            const double factor = h[i - 1] / diag[i - 1];
            diag[i] -= factor * h[i - 1];
            rhs[i] -= factor * rhs[i - 1];
        }
        s[last] = rhs[last] / diag[last];
        for (std::size_t i = last; i-- > 0;) s[i] = (rhs[i] - h[i] * s[i + 1]) / diag[i];
        // Polynomial coefficients of each interval.
        for (std::size_t i = 0; i < last; ++i) {
            b_[i] = slope[i] - h[i] * (s[i + 1] + 2.0 * s[i]);
            c_[i] = 3.0 * s[i];
            d_[i] = (s[i + 1] - s[i]) / h[i];
        }
        b_[last] = slope[last - 1] + h[last - 1] * (s[last - 1] + 2.0 * s[last]);
        c_[last] = 3.0 * s[last];
        d_[last] = d_[last - 1];
    }

    std::vector<double> x_, y_, b_, c_, d_;
};

// Straight segments between knots; outside, the end segments continue.
class PiecewiseLinear final : public Function {
  public:
    PiecewiseLinear(std::vector<double> x, std::vector<double> y)
        : x_(std::move(x)), y_(std::move(y)) {
        check_table("PiecewiseLinearFunction", x_, y_);
        const std::size_t n = x_.size();
        slope_.resize(n);
        for (std::size_t i = 0; i + 1 < n; ++i)
            slope_[i] = (y_[i + 1] - y_[i]) / std::max(kMinSpacing, x_[i + 1] - x_[i]);
        slope_[n - 1] = slope_[n - 2];
    }

    double value(double t) const override {
        if (std::isnan(t)) return kNaN;
        const std::size_t n = x_.size();
        if (t < x_[0]) return y_[0] + (t - x_[0]) * slope_[0];
        if (t > x_[n - 1]) return y_[n - 1] + (t - x_[n - 1]) * slope_[n - 1];
        if (std::fabs(t - x_[0]) <= kAtEnd) return y_[0];
        if (std::fabs(t - x_[n - 1]) <= kAtEnd) return y_[n - 1];
        const std::size_t k = find_interval(x_, t);
        return y_[k] + (t - x_[k]) * slope_[k];
    }

    double derivative(double t, int order) const override {
        if (std::isnan(t)) return kNaN;
        if (order != 1) return 0.0;
        const std::size_t n = x_.size();
        if (t < x_[0] || std::fabs(t - x_[0]) <= kAtEnd) return slope_[0];
        if (t > x_[n - 1] || std::fabs(t - x_[n - 1]) <= kAtEnd) return slope_[n - 1];
        return slope_[find_interval(x_, t)];
    }

    std::string kind() const override { return "PiecewiseLinearFunction"; }

  private:
    std::vector<double> x_, y_, slope_;
};

class Polynomial final : public Function {
  public:
    explicit Polynomial(std::vector<double> coefficients) : a_(std::move(coefficients)) {
        if (a_.empty()) throw Error("PolynomialFunction: needs at least one coefficient");
        for (double a : a_)
            if (!std::isfinite(a)) throw Error("PolynomialFunction: coefficient not finite");
    }

    double value(double x) const override {
        double v = 0;
        for (double a : a_) v = v * x + a;
        return v;
    }

    double derivative(double x, int order) const override {
        if (order < 1) return value(x);
        // a_[i] multiplies x^p with p = degree - i; its order-th derivative is
        // a_[i] p (p-1) ... (p-order+1) x^(p-order).
        const int degree = static_cast<int>(a_.size()) - 1;
        double v = 0;
        for (int i = 0; i <= degree - order; ++i) {
            const int p = degree - i;
            double factor = 1;
            for (int j = 0; j < order; ++j) factor *= p - j;
            v = v * x + a_[i] * factor;
        }
        return v;
    }

    std::string kind() const override { return "PolynomialFunction"; }

  private:
    std::vector<double> a_;  // highest power first
};

class Multiplier final : public Function {
  public:
    Multiplier(FunctionPtr inner, double scale) : inner_(std::move(inner)), scale_(scale) {
        if (!inner_) throw Error("MultiplierFunction: no function to scale");
        if (!std::isfinite(scale_)) throw Error("MultiplierFunction: scale not finite");
    }
    double value(double x) const override { return scale_ * inner_->value(x); }
    double derivative(double x, int order) const override {
        return scale_ * inner_->derivative(x, order);
    }
    std::string kind() const override { return "MultiplierFunction"; }

  private:
    FunctionPtr inner_;
    double scale_;
};

// Constant between knots: the left knot's value; outside, the end values.
class PiecewiseConstant final : public Function {
  public:
    PiecewiseConstant(std::vector<double> x, std::vector<double> y)
        : x_(std::move(x)), y_(std::move(y)) {
        check_table("PiecewiseConstantFunction", x_, y_);
    }

    double value(double t) const override {
        if (std::isnan(t)) return kNaN;
        const std::size_t n = x_.size();
        if (t < x_[0] || std::fabs(t - x_[0]) <= kAtEnd) return y_[0];
        if (t > x_[n - 1] || std::fabs(t - x_[n - 1]) <= kAtEnd) return y_[n - 1];
        return y_[find_interval(x_, t)];
    }
    double derivative(double t, int) const override { return std::isnan(t) ? kNaN : 0.0; }
    std::string kind() const override { return "PiecewiseConstantFunction"; }

  private:
    std::vector<double> x_, y_;
};

class Sine final : public Function {
  public:
    Sine(double amplitude, double omega, double phase, double offset)
        : amplitude_(amplitude), omega_(omega), phase_(phase), offset_(offset) {
        if (!std::isfinite(amplitude) || !std::isfinite(omega) || !std::isfinite(phase) ||
            !std::isfinite(offset))
            throw Error("Sine: amplitude, omega, phase and offset must be finite");
    }
    double value(double x) const override {
        return amplitude_ * std::sin(omega_ * x + phase_) + offset_;
    }
    // The n-th derivative of sin is sin shifted by n quarter turns.
    double derivative(double x, int order) const override {
        if (order < 1) return value(x);
        const double arg = omega_ * x + phase_;
        const double scale = amplitude_ * std::pow(omega_, order);
        switch (order % 4) {
            case 1:
                return scale * std::cos(arg);
            case 2:
                return -scale * std::sin(arg);
            case 3:
                return -scale * std::cos(arg);
            default:
                return scale * std::sin(arg);
        }
    }
    std::string kind() const override { return "Sine"; }

  private:
    double amplitude_, omega_, phase_, offset_;
};

class Step final : public Function {
  public:
    Step(double start, double end, double start_value, double end_value)
        : start_(start), start_value_(start_value), rise_(end_value - start_value) {
        if (!std::isfinite(start) || !std::isfinite(end) || !std::isfinite(start_value) ||
            !std::isfinite(end_value))
            throw Error("StepFunction: times and values must be finite");
        if (start == end)
            throw Error(
                "StepFunction: transition_start_time and transition_end_time must "
                "differ, both are " +
                std::to_string(start));
        inverse_span_ = 1.0 / (end - start);
    }
    double value(double x) const override {
        if (std::isnan(x)) return kNaN;
        const double u = fraction(x);
        return start_value_ + rise_ * (u * u * u * (10 + u * (6 * u - 15)));
    }
    double derivative(double x, int order) const override {
        if (std::isnan(x)) return kNaN;
        if (order < 1) return value(x);
        const double u = fraction(x);
        if (u <= 0.0 || u >= 1.0) return 0.0;
        const double k = inverse_span_;
        if (order == 1) return rise_ * k * 30 * u * u * (u - 1) * (u - 1);
        if (order == 2) return rise_ * k * k * 60 * u * (1 + u * (2 * u - 3));
        if (order == 3) return rise_ * k * k * k * 60 * (1 + u * (6 * u - 6));
        return 0.0;
    }
    std::string kind() const override { return "StepFunction"; }

  private:
    // How far x is through the transition, in [0, 1].
    double fraction(double x) const {
        const double u = (x - start_) * inverse_span_;
        return u <= 0.0 ? 0.0 : u >= 1.0 ? 1.0 : u;
    }
    double start_, start_value_, rise_, inverse_span_ = 0;
};

}  // namespace

FunctionPtr make_constant(double value) {
    return std::make_shared<ConstantFunction>(value);
}

FunctionPtr make_linear(double slope, double intercept) {
    return std::make_shared<LinearFunction>(slope, intercept);
}

FunctionPtr make_natural_cubic_spline(std::vector<double> x, std::vector<double> y) {
    return std::make_shared<CubicSpline>(std::move(x), std::move(y));
}

FunctionPtr make_piecewise_linear(std::vector<double> x, std::vector<double> y) {
    return std::make_shared<PiecewiseLinear>(std::move(x), std::move(y));
}

FunctionPtr make_polynomial(std::vector<double> coefficients) {
    return std::make_shared<Polynomial>(std::move(coefficients));
}

FunctionPtr make_multiplier(FunctionPtr inner, double scale) {
    return std::make_shared<Multiplier>(std::move(inner), scale);
}

FunctionPtr make_piecewise_constant(std::vector<double> x, std::vector<double> y) {
    return std::make_shared<PiecewiseConstant>(std::move(x), std::move(y));
}

FunctionPtr make_sine(double amplitude, double omega, double phase, double offset) {
    return std::make_shared<Sine>(amplitude, omega, phase, offset);
}

FunctionPtr make_step(double start, double end, double start_value, double end_value) {
    return std::make_shared<Step>(start, end, start_value, end_value);
}

}  // namespace sinew
