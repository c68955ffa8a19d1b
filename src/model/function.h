// Scalar functions of one variable as OpenSim's model files define them (Constant,
// LinearFunction, SimmSpline, NaturalCubicSpline, PiecewiseLinearFunction,
// PiecewiseConstantFunction, Polynomial, MultiplierFunction, Sine, StepFunction), with their first
// and second derivatives. Immutable after construction.
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace sinew {

class Function {
  public:
    virtual ~Function() = default;
    virtual double value(double x) const = 0;
    // Derivative of the given order (1 or 2; higher orders return 0 for splines).
    virtual double derivative(double x, int order) const = 0;
    virtual std::string kind() const = 0;
};

using FunctionPtr = std::shared_ptr<const Function>;

FunctionPtr make_constant(double value);
// f(x) = slope * x + intercept (OpenSim LinearFunction coefficients "slope intercept").
FunctionPtr make_linear(double slope, double intercept);
// Cubic spline through (x, y) as OpenSim evaluates SimmSpline and NaturalCubicSpline (both use
// the same Forsythe-Malcolm-Moler fit, despite the second one's name): the third derivative at
// each end matches the cubic through the four nearest knots (three knots: zero third
// derivative; two knots: a straight line). Outside [x0, xn] it extrapolates linearly with the
// end slope (second derivative 0 there). Knot spacings below 1e-7 count as 1e-7, and points
// within 2e-13 of an end knot evaluate as that knot, as in OpenSim. Throws sinew::Error for
// fewer than 2 points, size mismatch, decreasing x or non-finite values.
FunctionPtr make_natural_cubic_spline(std::vector<double> x, std::vector<double> y);
// Piecewise linear through (x, y); outside the knots the end segments continue (OpenSim's
// PiecewiseLinearFunction). First derivative: the segment slope (at an interior knot, the
// segment OpenSim's bisection picks); second derivative 0.
FunctionPtr make_piecewise_linear(std::vector<double> x, std::vector<double> y);
// Polynomial with coefficients from the highest power down (OpenSim's order).
FunctionPtr make_polynomial(std::vector<double> coefficients);
// scale * inner(x).
FunctionPtr make_multiplier(FunctionPtr inner, double scale);
// Constant steps (OpenSim's PiecewiseConstantFunction): y[0] up to and at x[0], y[n-1] from
// x[n-1] on, and between knots the value of the interval's left knot (OpenSim's bisection picks
// the interval at an interior knot). Derivatives 0.
FunctionPtr make_piecewise_constant(std::vector<double> x, std::vector<double> y);
// amplitude * sin(omega x + phase) + offset (OpenSim's Sine).
FunctionPtr make_sine(double amplitude, double omega, double phase, double offset);
// OpenSim's StepFunction (Simbody's Function::Step): start_value until x = start, end_value from
// x = end, between them start_value + (end_value - start_value) s(u) with u the fraction of the
// way and s(u) = 10u^3 - 15u^4 + 6u^5 (continuous second derivative). start and end may come in
// either order; they must differ (throws sinew::Error).
FunctionPtr make_step(double start, double end, double start_value, double end_value);

}  // namespace sinew
