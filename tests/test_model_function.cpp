// Function evaluators: values, derivatives against central differences, OpenSim's end
// conditions and extrapolation rules.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "model/error.h"
#include "model/function.h"

using namespace sinew;

namespace {

// Central differences of f's value (order 1) and first derivative (order 2).
void expect_derivatives_match_differences(const Function &f, double x, double tol) {
    const double h = 1e-6;
    const double d1 = (f.value(x + h) - f.value(x - h)) / (2 * h);
    const double d2 = (f.derivative(x + h, 1) - f.derivative(x - h, 1)) / (2 * h);
    EXPECT_NEAR(f.derivative(x, 1), d1, tol) << f.kind() << " at x = " << x;
    EXPECT_NEAR(f.derivative(x, 2), d2, tol) << f.kind() << " at x = " << x;
}

double cubic(double x) {
    return x * x * x - 2 * x * x + x + 1;
}

}  // namespace

TEST(Function, Constant) {
    auto f = make_constant(2.5);
    EXPECT_EQ(f->value(-3), 2.5);
    EXPECT_EQ(f->value(7), 2.5);
    EXPECT_EQ(f->derivative(1, 1), 0.0);
    EXPECT_EQ(f->derivative(1, 2), 0.0);
}

TEST(Function, Linear) {
    auto f = make_linear(-1.5, 0.25);
    EXPECT_DOUBLE_EQ(f->value(2), -2.75);
    EXPECT_EQ(f->derivative(2, 1), -1.5);
    EXPECT_EQ(f->derivative(2, 2), 0.0);
}

// OpenSim's SimmSpline uses end conditions that match the third derivative of the cubic
// through the 4 end knots, so a cubic is reproduced exactly (a natural spline would not).
TEST(Function, SplineReproducesACubic) {
    std::vector<double> x{0, 0.5, 1.3, 2, 3}, y;
    for (double v : x) y.push_back(cubic(v));
    auto f = make_natural_cubic_spline(x, y);
    int compared = 0;
    for (double t = 0; t <= 3.0; t += 0.05, ++compared) {
        EXPECT_NEAR(f->value(t), cubic(t), 1e-12) << t;
        EXPECT_NEAR(f->derivative(t, 1), 3 * t * t - 4 * t + 1, 1e-11) << t;
        EXPECT_NEAR(f->derivative(t, 2), 6 * t - 4, 1e-10) << t;
    }
    EXPECT_GT(compared, 50);
    // Not a natural spline: the second derivative at the ends is not zero.
    EXPECT_NEAR(f->derivative(0, 2), -4, 1e-10);
    EXPECT_NEAR(f->derivative(3, 2), 14, 1e-10);
}

TEST(Function, SplineThreeKnotsIsAParabola) {
    // Zero third derivative at both ends with 3 knots: the parabola through them.
    auto q = [](double x) { return 2 * x * x - x + 0.5; };
    auto f = make_natural_cubic_spline({-1, 0.2, 2}, {q(-1), q(0.2), q(2)});
    for (double t = -1; t <= 2; t += 0.1) EXPECT_NEAR(f->value(t), q(t), 1e-12) << t;
}

TEST(Function, SplineTwoKnotsIsALine) {
    auto f = make_natural_cubic_spline({1, 3}, {2, 6});
    EXPECT_DOUBLE_EQ(f->value(2), 4);
    EXPECT_DOUBLE_EQ(f->value(5), 10);   // extrapolated
    EXPECT_DOUBLE_EQ(f->value(-1), -2);  // extrapolated
    EXPECT_DOUBLE_EQ(f->derivative(2, 1), 2);
    EXPECT_EQ(f->derivative(2, 2), 0.0);
}

TEST(Function, SplineKnotsDerivativesExtrapolation) {
    // The leg6dof9musc knee translation2 table.
    std::vector<double> x{-2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944};
    std::vector<double> y{-0.496039, -0.479137, -0.468338, -0.466695,
                          -0.465521, -0.463953, -0.464817};
    auto f = make_natural_cubic_spline(x, y);
    for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(f->value(x[i]), y[i], 1e-15);
    int compared = 0;
    for (double t = -2.05; t < 2.05; t += 0.0931, ++compared)
        expect_derivatives_match_differences(*f, t, 1e-6);
    EXPECT_GT(compared, 40);
    // Continuity of value and slope at an interior knot.
    const double k = x[3], e = 1e-9;
    EXPECT_NEAR(f->value(k - e), f->value(k + e), 1e-10);
    EXPECT_NEAR(f->derivative(k - e, 1), f->derivative(k + e, 1), 1e-7);
    // Outside: straight line with the end slope, zero curvature.
    const double b0 = f->derivative(x.front(), 1), bn = f->derivative(x.back(), 1);
    EXPECT_NEAR(f->value(x.front() - 0.5), y.front() - 0.5 * b0, 1e-15);
    EXPECT_NEAR(f->value(x.back() + 0.7), y.back() + 0.7 * bn, 1e-15);
    EXPECT_EQ(f->derivative(x.front() - 0.5, 1), b0);
    EXPECT_EQ(f->derivative(x.back() + 0.5, 1), bn);
    EXPECT_EQ(f->derivative(x.back() + 0.5, 2), 0.0);
    EXPECT_TRUE(std::isnan(f->value(std::nan(""))));
}

TEST(Function, SplineRejectsBadTables) {
    EXPECT_THROW(make_natural_cubic_spline({0, 1, 2}, {0, 1}), Error);
    EXPECT_THROW(make_natural_cubic_spline({0}, {0}), Error);
    EXPECT_THROW(make_natural_cubic_spline({0, 2, 1}, {0, 1, 2}), Error);
    EXPECT_THROW(make_piecewise_linear({0, 1}, {0, INFINITY}), Error);
}

TEST(Function, PiecewiseLinear) {
    auto f = make_piecewise_linear({0, 1, 3}, {0, 2, 3});
    EXPECT_DOUBLE_EQ(f->value(0.5), 1.0);
    EXPECT_DOUBLE_EQ(f->value(2), 2.5);
    EXPECT_DOUBLE_EQ(f->value(1), 2.0);
    EXPECT_DOUBLE_EQ(f->value(-1), -2.0);  // first segment continued
    EXPECT_DOUBLE_EQ(f->value(5), 4.0);    // last segment continued
    EXPECT_DOUBLE_EQ(f->derivative(0.5, 1), 2.0);
    EXPECT_DOUBLE_EQ(f->derivative(2, 1), 0.5);
    EXPECT_DOUBLE_EQ(f->derivative(-3, 1), 2.0);
    EXPECT_DOUBLE_EQ(f->derivative(9, 1), 0.5);
    EXPECT_EQ(f->derivative(0.5, 2), 0.0);
}

TEST(Function, Polynomial) {
    // 2x^3 - x + 4, coefficients highest power first.
    auto f = make_polynomial({2, 0, -1, 4});
    EXPECT_DOUBLE_EQ(f->value(1.5), 2 * 3.375 - 1.5 + 4);
    EXPECT_DOUBLE_EQ(f->derivative(1.5, 1), 6 * 2.25 - 1);
    EXPECT_DOUBLE_EQ(f->derivative(1.5, 2), 12 * 1.5);
    EXPECT_EQ(f->derivative(1.5, 4), 0.0);
    expect_derivatives_match_differences(*f, -0.7, 1e-6);
}

TEST(Function, Multiplier) {
    auto inner = make_natural_cubic_spline({0, 0.5, 1.3, 2, 3}, {1, 0, 2, 1, 3});
    auto f = make_multiplier(inner, -2);
    for (double t : {-1.0, 0.2, 1.7, 3.5}) {
        EXPECT_DOUBLE_EQ(f->value(t), -2 * inner->value(t));
        EXPECT_DOUBLE_EQ(f->derivative(t, 1), -2 * inner->derivative(t, 1));
        EXPECT_DOUBLE_EQ(f->derivative(t, 2), -2 * inner->derivative(t, 2));
    }
    EXPECT_EQ(f->kind(), "MultiplierFunction");
}

// OpenSim's PiecewiseConstantFunction: the left knot's value inside, the end values outside.
TEST(Function, PiecewiseConstantHoldsTheLeftKnotsValue) {
    auto f = make_piecewise_constant({0, 1, 2.5, 4}, {3, -1, 7, 2});
    const struct {
        double x, y;
    } cases[] = {{-5, 3},   {0, 3},   {0.3, 3},  {0.999, 3}, {1.2, -1},
                 {2.4, -1}, {2.6, 7}, {3.99, 7}, {4, 2},     {9, 2}};
    for (const auto &c : cases) {
        EXPECT_EQ(f->value(c.x), c.y) << c.x;
        EXPECT_EQ(f->derivative(c.x, 1), 0.0) << c.x;
        EXPECT_EQ(f->derivative(c.x, 2), 0.0) << c.x;
    }
    EXPECT_THROW(make_piecewise_constant({0, 1}, {1}), Error);
    EXPECT_THROW(make_piecewise_constant({1, 0}, {1, 2}), Error);
}

// Sine: amplitude sin(omega x + phase) + offset, derivatives from the definition.
TEST(Function, SineAgainstItsDefinition) {
    const double a = 0.7, w = 3.1, p = 0.4, o = -0.25;
    auto f = make_sine(a, w, p, o);
    int compared = 0;
    for (double x = -2; x <= 2; x += 0.1, ++compared) {
        EXPECT_NEAR(f->value(x), a * std::sin(w * x + p) + o, 1e-15) << x;
        EXPECT_NEAR(f->derivative(x, 1), a * w * std::cos(w * x + p), 1e-14) << x;
        EXPECT_NEAR(f->derivative(x, 2), -a * w * w * std::sin(w * x + p), 1e-13) << x;
        expect_derivatives_match_differences(*f, x, 1e-6);
    }
    EXPECT_GT(compared, 30);
    EXPECT_THROW(make_sine(NAN, 1, 0, 0), Error);
}

// StepFunction: the quintic 10u^3 - 15u^4 + 6u^5 between the two times (Simbody's Step).
TEST(Function, StepAgainstItsDefinition) {
    const double t0 = 0.2, t1 = 0.7, y0 = -1, y1 = 3;
    auto f = make_step(t0, t1, y0, y1);
    EXPECT_EQ(f->value(-1), y0);
    EXPECT_EQ(f->value(t0), y0);
    EXPECT_EQ(f->value(t1), y1);
    EXPECT_EQ(f->value(5), y1);
    EXPECT_EQ(f->derivative(0.1, 1), 0.0);
    EXPECT_EQ(f->derivative(0.9, 2), 0.0);
    int compared = 0;
    for (double x = 0.21; x < 0.7; x += 0.02, ++compared) {
        const double u = (x - t0) / (t1 - t0);
        const double s = 10 * u * u * u - 15 * u * u * u * u + 6 * u * u * u * u * u;
        EXPECT_NEAR(f->value(x), y0 + (y1 - y0) * s, 1e-14) << x;
        expect_derivatives_match_differences(*f, x, 1e-5);
    }
    EXPECT_GT(compared, 20);
    EXPECT_NEAR(f->value(0.5 * (t0 + t1)), 0.5 * (y0 + y1), 1e-14);
    // Times in either order: a step down in x.
    auto down = make_step(1.0, 0.0, 0.0, 1.0);
    EXPECT_EQ(down->value(1.5), 0.0);
    EXPECT_EQ(down->value(-0.5), 1.0);
    EXPECT_THROW(make_step(0.5, 0.5, 0, 1), Error);
}
