// The stub host's solvers on ODEs with known solutions: errors within bounds scaled by the
// tolerances, Simulink's step-size defaults, FSAL, breakpoints, restarts and retries.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "host_error.h"
#include "solvers.h"

using namespace sinew::stub;

namespace {

// A linear or nonlinear ODE given by a lambda, counting calls and recording major times.
class Ode : public OdeSystem {
  public:
    using Rhs = std::function<int(double, const double *, double *)>;
    Ode(int n, Rhs f) : n_(n), f_(std::move(f)) {}
    int size() const override { return n_; }
    bool major_step(double t, double *x) override {
        majors.push_back(t);
        if (on_major) return on_major(t, x);
        return false;
    }
    int derivatives(double t, const double *x, double *dx, bool outputs_current) override {
        ++evals;
        if (outputs_current) ++current_evals;
        return f_(t, x, dx);
    }
    double next_breakpoint(double t) const override {
        for (double b : breakpoints)
            if (b > t) return b;
        return std::numeric_limits<double>::infinity();
    }
    std::vector<double> majors;
    std::vector<double> breakpoints;
    std::function<bool(double, double *)> on_major;
    long evals = 0, current_evals = 0;

  private:
    int n_;
    Rhs f_;
};

SolverOptions opts(SolverKind kind, double reltol, double abstol) {
    SolverOptions o;
    o.kind = kind;
    o.reltol = reltol;
    if (abstol > 0) o.abstol = {abstol};
    return o;
}

const SolverKind kVariable[] = {SolverKind::DormandPrince45, SolverKind::CvodeBdf,
                                SolverKind::CvodeAdams};
// The one-step stiff solvers (ode23s, ode23tb).
const SolverKind kStiffOneStep[] = {SolverKind::Rosenbrock23, SolverKind::TrBdf2};

}  // namespace

TEST(StubhostSolvers, SimulinkToleranceDefaults) {
    SolverOptions o;
    EXPECT_EQ(o.kind, SolverKind::DormandPrince45);
    EXPECT_DOUBLE_EQ(o.reltol, 1e-3);
    EXPECT_TRUE(o.abstol.empty());  // auto
    EXPECT_DOUBLE_EQ(absolute_tolerance_auto(1e-3), 1e-6);
    EXPECT_DOUBLE_EQ(absolute_tolerance_auto(1e-4), 1e-7);
    EXPECT_DOUBLE_EQ(absolute_tolerance_auto(1e-2), 1e-6);
    EXPECT_EQ(parse_solver_kind("ode45"), SolverKind::DormandPrince45);
    EXPECT_EQ(parse_solver_kind("ode15s"), SolverKind::CvodeBdf);
    EXPECT_EQ(parse_solver_kind("ode113"), SolverKind::CvodeAdams);
    EXPECT_EQ(parse_solver_kind("ode4"), SolverKind::Rk4);
    EXPECT_EQ(parse_solver_kind("ode23s"), SolverKind::Rosenbrock23);
    EXPECT_EQ(parse_solver_kind("ode23tb"), SolverKind::TrBdf2);
    EXPECT_STREQ(solver_kind_name(SolverKind::Rosenbrock23), "ode23s");
    EXPECT_STREQ(solver_kind_name(SolverKind::TrBdf2), "ode23tb");
    EXPECT_THROW(parse_solver_kind("ode23t"), HostError);
}

// x' = -x, x(0) = 1 on [0, 2]: the end value within a bound proportional to the tolerances.
TEST(StubhostSolvers, ExponentialDecayVariableStep) {
    for (SolverKind kind : kVariable) {
        for (double rtol : {1e-3, 1e-6}) {
            Ode ode(1, [](double, const double *x, double *dx) {
                dx[0] = -x[0];
                return 0;
            });
            std::vector<double> x = {1.0};
            SolveStats s = solve(ode, 0, 2, x, opts(kind, rtol, rtol * 1e-3));
            const double exact = std::exp(-2.0);
            // Global error bound: 20 x (reltol |x| + abstol), generous for the three methods.
            const double bound = 20 * (rtol * exact + rtol * 1e-3);
            EXPECT_NEAR(x[0], exact, bound) << solver_kind_name(kind) << " rtol " << rtol;
            EXPECT_DOUBLE_EQ(ode.majors.back(), 2.0) << solver_kind_name(kind);
            EXPECT_DOUBLE_EQ(ode.majors.front(), 0.0);
            EXPECT_EQ(static_cast<long>(ode.majors.size()), s.steps + 1);
            EXPECT_GT(s.steps, 0);
        }
    }
}

// x'' = -(2 pi)^2 x over one period: back to (1, 0).
TEST(StubhostSolvers, HarmonicOscillatorOnePeriod) {
    const double w = 2 * M_PI;
    for (SolverKind kind : kVariable) {
        Ode ode(2, [w](double, const double *x, double *dx) {
            dx[0] = x[1];
            dx[1] = -w * w * x[0];
            return 0;
        });
        std::vector<double> x = {1.0, 0.0};
        const double rtol = 1e-7;
        solve(ode, 0, 1, x, opts(kind, rtol, 1e-9));
        // Amplitudes 1 and 2 pi; bound 200 x reltol x amplitude (global error over a period).
        EXPECT_NEAR(x[0], 1.0, 200 * rtol * 1.0) << solver_kind_name(kind);
        EXPECT_NEAR(x[1], 0.0, 200 * rtol * w) << solver_kind_name(kind);
    }
}

// RK4 with a fixed step: fourth order (the error drops ~16x when h halves).
TEST(StubhostSolvers, Rk4FixedStepOrder) {
    auto run = [](double h) {
        Ode ode(2, [](double, const double *x, double *dx) {
            dx[0] = x[1];
            dx[1] = -x[0];
            return 0;
        });
        std::vector<double> x = {1.0, 0.0};
        SolverOptions o;
        o.kind = SolverKind::Rk4;
        o.fixed_step = h;
        SolveStats s = solve(ode, 0, 2, x, o);
        EXPECT_EQ(s.steps, std::lround(2 / h));
        EXPECT_EQ(ode.evals, 4 * s.steps);
        return std::fabs(x[0] - std::cos(2.0));
    };
    double e1 = run(0.1), e2 = run(0.05);
    EXPECT_LT(e1, 1e-5);
    EXPECT_GT(e1 / e2, 13.0);
    EXPECT_LT(e1 / e2, 19.0);
}

// Simulink's automatic step bounds: max step (tf - t0) / 50, ode4 fixed step (tf - t0) / 50.
TEST(StubhostSolvers, AutoMaxStepIsOneFiftieth) {
    for (SolverKind kind : {SolverKind::DormandPrince45, SolverKind::Rk4}) {
        Ode ode(1, [](double, const double *, double *dx) {
            dx[0] = 0;
            return 0;
        });
        std::vector<double> x = {1.0};
        SolveStats s = solve(ode, 0, 5, x, opts(kind, 1e-3, 0));
        EXPECT_EQ(s.steps, 50) << solver_kind_name(kind);
        for (size_t i = 1; i < ode.majors.size(); ++i)
            EXPECT_LE(ode.majors[i] - ode.majors[i - 1], 0.1 + 1e-12);
    }
}

// Dormand-Prince with FSAL: 6 new evaluations per attempted step, plus one at the start.
TEST(StubhostSolvers, DormandPrinceFirstSameAsLast) {
    Ode ode(1, [](double t, const double *, double *dx) {
        dx[0] = std::cos(10 * t);
        return 0;
    });
    std::vector<double> x = {0.0};
    SolveStats s = solve(ode, 0, 3, x, opts(SolverKind::DormandPrince45, 1e-6, 1e-9));
    EXPECT_EQ(ode.evals, 6 * (s.steps + s.rejected) + 1);
    EXPECT_EQ(ode.current_evals, 1);  // only the first k1 is taken at a major step
    EXPECT_NEAR(x[0], std::sin(30.0) / 10, 20 * (1e-6 * 0.1 + 1e-9));
}

// A stiff linear system (eigenvalues -1 and -1000): BDF takes far fewer steps than ode45 and
// still meets the tolerance. x = e^-t (1, 1) + e^-1000t (1, -1).
TEST(StubhostSolvers, StiffLinearSystemBdf) {
    auto f = [](double, const double *x, double *dx) {
        dx[0] = -500.5 * x[0] + 499.5 * x[1];
        dx[1] = 499.5 * x[0] - 500.5 * x[1];
        return 0;
    };
    const double rtol = 1e-5, atol = 1e-8;
    Ode bdf(2, f);
    std::vector<double> xb = {2.0, 0.0};
    SolveStats sb = solve(bdf, 0, 10, xb, opts(SolverKind::CvodeBdf, rtol, atol));
    Ode dp(2, f);
    std::vector<double> xd = {2.0, 0.0};
    SolverOptions o = opts(SolverKind::DormandPrince45, rtol, atol);
    o.max_step = 10;  // let stability, not the max step, limit ode45
    SolveStats sd = solve(dp, 0, 10, xd, o);
    const double exact = std::exp(-10.0);
    EXPECT_NEAR(xb[0], exact, 50 * (rtol * exact + atol));
    EXPECT_NEAR(xb[1], exact, 50 * (rtol * exact + atol));
    EXPECT_NEAR(xd[0], exact, 50 * (rtol * exact + atol));
    EXPECT_LT(sb.steps, 400) << "BDF steps";
    EXPECT_GT(sd.steps, 1000) << "ode45 steps (stability-limited, h < 3.3e-3)";
    EXPECT_GT(sd.steps, 5 * sb.steps);
}

// Breakpoints: every solver lands a major step exactly on them.
TEST(StubhostSolvers, MajorStepsLandOnBreakpoints) {
    for (SolverKind kind : {SolverKind::DormandPrince45, SolverKind::Rk4, SolverKind::CvodeBdf,
                            SolverKind::CvodeAdams, SolverKind::Rosenbrock23, SolverKind::TrBdf2}) {
        // The slope switches at a major step, as the host's step block does: minor steps keep
        // the value of the last major step.
        bool on = false;
        Ode ode(1, [&on](double, const double *, double *dx) {
            dx[0] = on ? 1.0 : 0.0;
            return 0;
        });
        ode.on_major = [&on](double t, double *) {
            on = t >= 0.3;
            return false;
        };
        ode.breakpoints = {0.3, 0.77};
        std::vector<double> x = {0.0};
        SolverOptions o = opts(kind, 1e-6, 1e-9);
        o.fixed_step = 0.1;
        solve(ode, 0, 1, x, o);
        for (double b : ode.breakpoints) {
            bool found = false;
            for (double t : ode.majors) found = found || t == b;
            EXPECT_TRUE(found) << solver_kind_name(kind) << " missed " << b;
        }
        EXPECT_NEAR(x[0], 0.7, 1e-6) << solver_kind_name(kind);
    }
}

// A system that cannot be evaluated far from the last accepted state (returns > 0, as the
// S-function does for SINEW_DISCARD): every variable-step solver retries with smaller steps.
TEST(StubhostSolvers, DiscardedEvaluationsAreRetried) {
    for (SolverKind kind : {SolverKind::DormandPrince45, SolverKind::CvodeBdf,
                            SolverKind::CvodeAdams, SolverKind::Rosenbrock23, SolverKind::TrBdf2}) {
        double last = 0;
        Ode ode(1, [&last](double, const double *x, double *dx) {
            if (std::fabs(x[0] - last) > 0.05) return 1;
            dx[0] = 1.0;
            return 0;
        });
        ode.on_major = [&last](double, double *x) {
            last = x[0];
            return false;
        };
        std::vector<double> x = {0.0};
        SolverOptions o = opts(kind, 1e-6, 1e-9);
        o.max_step = 1;
        o.initial_step = 0.5;
        SolveStats s = solve(ode, 0, 2, x, o);
        EXPECT_NEAR(x[0], 2.0, 1e-6) << solver_kind_name(kind);
        EXPECT_GE(s.steps, 40) << solver_kind_name(kind);
    }
    // RK4 cannot retry: it reports the failure.
    Ode ode(1, [](double, const double *, double *) { return 1; });
    std::vector<double> x = {0.0};
    SolverOptions o;
    o.kind = SolverKind::Rk4;
    EXPECT_THROW(solve(ode, 0, 1, x, o), HostError);
}

// A system that moves its state at a major step (a constraint projection) restarts the solver
// from the new state: x' = 1, x(0) = 0, set to 0 at the first major step after t = 0.5; then
// x(1) = 1 - t_reset.
TEST(StubhostSolvers, StateResetAtMajorStepRestarts) {
    for (SolverKind kind : {SolverKind::DormandPrince45, SolverKind::CvodeBdf,
                            SolverKind::CvodeAdams, SolverKind::Rosenbrock23, SolverKind::TrBdf2}) {
        Ode ode(1, [](double, const double *, double *dx) {
            dx[0] = 1.0;
            return 0;
        });
        double t_reset = -1;
        ode.on_major = [&t_reset](double t, double *x) {
            if (t >= 0.5 && t_reset < 0) {
                x[0] = 0.0;
                t_reset = t;
                return true;
            }
            return false;
        };
        std::vector<double> x = {0.0};
        solve(ode, 0, 1, x, opts(kind, 1e-6, 1e-9));
        ASSERT_GE(t_reset, 0.5) << solver_kind_name(kind);
        EXPECT_NEAR(x[0], 1.0 - t_reset, 1e-6) << solver_kind_name(kind);
    }
}

TEST(StubhostSolvers, BadTolerancesAreReported) {
    Ode ode(2, [](double, const double *, double *dx) {
        dx[0] = dx[1] = 0;
        return 0;
    });
    std::vector<double> x = {1.0, 1.0};
    SolverOptions o;
    o.abstol = {1e-6, 1e-6, 1e-6};
    EXPECT_THROW(solve(ode, 0, 1, x, o), HostError);
    o.abstol = {};
    o.reltol = -1;
    EXPECT_THROW(solve(ode, 0, 1, x, o), HostError);
}

// ---- The one-step stiff solvers --------------------------------------------------------------

namespace {

// An Ode with an analytic Jacobian, counting its calls.
class OdeWithJacobian : public Ode {
  public:
    using Jac = std::function<void(double, const double *, double *)>;
    OdeWithJacobian(int n, Rhs f, Jac j) : Ode(n, std::move(f)), j_(std::move(j)) {}
    bool provides_jacobian() const override { return true; }
    int jacobian(double t, const double *x, double *dfdx) override {
        ++jacobians;
        j_(t, x, dfdx);
        return 0;
    }
    long jacobians = 0;

  private:
    Jac j_;
};

// The complete elliptic integral of the first kind, K(k), by the arithmetic-geometric mean.
double elliptic_k(double k) {
    double a = 1.0, b = std::sqrt(1.0 - k * k);
    for (int i = 0; i < 40 && std::fabs(a - b) > 1e-16 * a; ++i) {
        const double m = 0.5 * (a + b);
        b = std::sqrt(a * b);
        a = m;
    }
    return M_PI / (2.0 * a);
}

}  // namespace

// A stiff linear system (eigenvalues -1 and -1000), as for BDF above: both stay stable with
// steps far beyond ode45's limit and meet the tolerance.
TEST(StubhostSolvers, StiffLinearSystemOneStep) {
    auto f = [](double, const double *x, double *dx) {
        dx[0] = -500.5 * x[0] + 499.5 * x[1];
        dx[1] = 499.5 * x[0] - 500.5 * x[1];
        return 0;
    };
    const double rtol = 1e-5, atol = 1e-8;
    const double exact = std::exp(-10.0);
    for (SolverKind kind : kStiffOneStep) {
        Ode ode(2, f);
        std::vector<double> x = {2.0, 0.0};
        SolverOptions o = opts(kind, rtol, atol);
        o.max_step = 10;
        SolveStats s = solve(ode, 0, 10, x, o);
        std::printf("stiff linear %s: %ld steps, %ld rejected, %ld evaluations\n",
                    solver_kind_name(kind), s.steps, s.rejected, s.derivative_evals);
        EXPECT_NEAR(x[0], exact, 50 * (rtol * exact + atol)) << solver_kind_name(kind);
        EXPECT_NEAR(x[1], exact, 50 * (rtol * exact + atol)) << solver_kind_name(kind);
        EXPECT_LT(s.steps, 1000) << solver_kind_name(kind) << " (ode45 needs > 1000)";
    }
}

// The pendulum theta'' = -(g / L) sin theta from 0.2 rad at rest, integrated for exactly a
// quarter of its exact period 4 sqrt(L / g) K(sin(theta0 / 2)): it is then at the bottom, so
// theta / omega there is the timing error. With finite-difference and analytic Jacobians.
TEST(StubhostSolvers, PendulumQuarterPeriodOneStep) {
    const double g = 9.80665, L = 0.8, theta0 = 0.2;
    const double period = 4.0 * std::sqrt(L / g) * elliptic_k(std::sin(theta0 / 2));
    auto f = [&](double, const double *x, double *dx) {
        dx[0] = x[1];
        dx[1] = -(g / L) * std::sin(x[0]);
        return 0;
    };
    auto jac = [&](double, const double *x, double *J) {
        J[0] = 0;
        J[1] = 1;
        J[2] = -(g / L) * std::cos(x[0]);
        J[3] = 0;
    };
    for (SolverKind kind : kStiffOneStep) {
        for (double rtol : {1e-4, 1e-7}) {
            for (bool analytic : {false, true}) {
                OdeWithJacobian ode(2, f, jac);
                Ode plain(2, f);
                OdeSystem &sys = analytic ? static_cast<OdeSystem &>(ode) : plain;
                std::vector<double> x = {theta0, 0.0};
                SolveStats s = solve(sys, 0, period / 4, x, opts(kind, rtol, rtol * 1e-3));
                const double relative = 4.0 * std::fabs(x[0] / x[1]) / period;
                std::printf(
                    "pendulum %s rtol %g (%s Jacobian): %ld steps, relative period "
                    "error %.2e\n",
                    solver_kind_name(kind), rtol, analytic ? "analytic" : "differenced", s.steps,
                    relative);
                // A second-order method's global error: a few hundred times the tolerance
                // over a quarter period of about 20 steps at 1e-4.
                EXPECT_LT(relative, 300 * rtol) << solver_kind_name(kind) << " rtol " << rtol;
                EXPECT_GT(s.steps, 3);
                if (analytic) {
                    EXPECT_GT(ode.jacobians, 0);
                }
            }
        }
    }
}

// A passive double pendulum (two unit point masses on unit rods) conserves its energy: the
// drift over 3 s (chaotic from this start) stays within a bound scaled by the tolerance.
TEST(StubhostSolvers, DoublePendulumEnergyOneStep) {
    const double g = 9.80665;
    auto f = [g](double, const double *x, double *dx) {
        const double t1 = x[0], t2 = x[1], w1 = x[2], w2 = x[3];
        const double delta = t2 - t1, c = std::cos(delta), s = std::sin(delta);
        const double den = 2.0 - c * c;  // (m1 + m2) L1 - m2 L1 cos^2, unit masses and rods
        dx[0] = w1;
        dx[1] = w2;
        dx[2] =
            (w1 * w1 * s * c + g * std::sin(t2) * c + w2 * w2 * s - 2.0 * g * std::sin(t1)) / den;
        dx[3] = (-w2 * w2 * s * c + 2.0 * (g * std::sin(t1) * c - w1 * w1 * s - g * std::sin(t2))) /
                den;
        return 0;
    };
    auto energy = [g](const std::vector<double> &x) {
        const double t1 = x[0], t2 = x[1], w1 = x[2], w2 = x[3];
        const double kinetic =
            0.5 * w1 * w1 + 0.5 * (w1 * w1 + w2 * w2 + 2 * w1 * w2 * std::cos(t1 - t2));
        const double potential = -2.0 * g * std::cos(t1) - g * std::cos(t2);
        return kinetic + potential;
    };
    for (SolverKind kind : kStiffOneStep) {
        const double rtol = 1e-7;
        Ode ode(4, f);
        std::vector<double> x = {1.2, -0.5, 0.0, 0.0};
        const double e0 = energy(x);
        double worst = 0;
        ode.on_major = [&](double, double *xs) {
            worst = std::max(worst, std::fabs(energy({xs[0], xs[1], xs[2], xs[3]}) - e0));
            return false;
        };
        SolveStats s = solve(ode, 0, 3, x, opts(kind, rtol, rtol * 1e-3));
        const double relative = worst / std::fabs(e0);
        std::printf("double pendulum %s rtol %g: %ld steps, max |dE|/|E| = %.2e\n",
                    solver_kind_name(kind), rtol, s.steps, relative);
        EXPECT_LT(relative, 1e4 * rtol) << solver_kind_name(kind);
        EXPECT_GT(s.steps, 50);
        EXPECT_GT(ode.majors.size(), 50u);
    }
}

// CVODE BDF takes the system's Jacobian when it has one, and meets the tolerance with it.
TEST(StubhostSolvers, CvodeBdfUsesTheSystemJacobian) {
    auto f = [](double, const double *x, double *dx) {
        dx[0] = -500.5 * x[0] + 499.5 * x[1];
        dx[1] = 499.5 * x[0] - 500.5 * x[1];
        return 0;
    };
    auto jac = [](double, const double *, double *J) {
        J[0] = -500.5;
        J[1] = 499.5;
        J[2] = 499.5;
        J[3] = -500.5;
    };
    OdeWithJacobian ode(2, f, jac);
    std::vector<double> x = {2.0, 0.0};
    SolveStats s = solve(ode, 0, 5, x, opts(SolverKind::CvodeBdf, 1e-6, 1e-9));
    std::printf("CVODE BDF with the system's Jacobian: %ld steps, %ld Jacobians\n", s.steps,
                ode.jacobians);
    EXPECT_GT(ode.jacobians, 0);
    EXPECT_LT(ode.jacobians, s.steps) << "CVODE keeps its Jacobian over several steps";
    const double exact = std::exp(-5.0);
    // BDF's global error over 5 s: within 200 x the local tolerance.
    EXPECT_NEAR(x[0], exact, 200 * (1e-6 * exact + 1e-9));
    EXPECT_NEAR(x[1], exact, 200 * (1e-6 * exact + 1e-9));
}
