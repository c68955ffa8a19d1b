// sinew_linearize and the reduced linearisation through the C ABI: the pendulum against its
// exact A and B, arm26 against the response of its nonlinear simulation, arm26_pole's
// independent coordinates on the constraint manifold, and the documented statuses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sinew/sinew.h"
#include "test_support.h"

namespace {

using sinew::test::source_path;

struct Block {
    sinew_model *model = nullptr;
    sinew_instance *inst = nullptr;
    int nx = 0, nu = 0, ny = 0;
    std::vector<double> x, u;
    Block(const char *file, const char *options) {
        char err[1024] = "";
        EXPECT_EQ(sinew_model_load_ex(source_path(file).c_str(), options, &model, err, sizeof err),
                  SINEW_OK)
            << err;
        if (!model) return;
        EXPECT_EQ(sinew_instance_new(model, &inst), SINEW_OK);
        nx = sinew_num_states(model);
        nu = sinew_num_inputs(model);
        ny = sinew_num_outputs(model);
        x.assign(nx, 0.0);
        u.assign(nu, 0.0);
        if (inst) {
            EXPECT_EQ(sinew_initial_states(inst, 0.0, x.data()), SINEW_OK);
        }
    }
    ~Block() {
        sinew_instance_free(inst);
        sinew_model_free(model);
    }
    bool ok() const { return model && inst; }
};

struct Matrices {
    std::vector<double> A, B, C, D;
    Matrices(int rows, int cols, int nu, int ny, double fill = 0.0)
        : A(static_cast<size_t>(rows) * cols, fill),
          B(static_cast<size_t>(rows) * nu, fill),
          C(static_cast<size_t>(ny) * cols, fill),
          D(static_cast<size_t>(ny) * nu, fill) {}
};

// ---- the pendulum: A and B in closed form ------------------------------------------------

TEST(Linearize, PendulumMatchesItsExactAandB) {
    // A 1 kg bob 1 m below a pin (inertia 1e-6 about its centre), with a force at the bob in
    // ground axes and a torque on it: theta'' = (-m g l sin th + l (cos th Fx + sin th Fy) + Tz) /
    // I.
    Block b("models/pendulum.osim", "external_force=bob@0,-1,0@ground@torque");
    ASSERT_TRUE(b.ok());
    ASSERT_EQ(b.nx, 2);
    ASSERT_EQ(b.nu, 6);
    b.x = {1.0, 0.3};
    b.u = {2.0, -1.0, 0.5, 0.0, 0.0, 0.7};
    Matrices m(2, 2, 6, b.ny);
    ASSERT_EQ(sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), m.A.data(), m.B.data(),
                              m.C.data(), m.D.data()),
              SINEW_OK)
        << sinew_last_error(b.inst);
    const double g = 9.80665, inertia = 1.0 + 1e-6, th = b.x[0];
    const double Fx = b.u[0], Fy = b.u[1];
    const double a10 = (-g * std::cos(th) - std::sin(th) * Fx + std::cos(th) * Fy) / inertia;
    const std::vector<double> b1 = {
        std::cos(th) / inertia, std::sin(th) / inertia, 0, 0, 0, 1 / inertia};
    // The rate row qdot = u is exact; the acceleration row is differenced.
    EXPECT_EQ(m.A[0], 0.0);
    EXPECT_EQ(m.A[1], 1.0);
    for (int j = 0; j < 6; ++j) EXPECT_EQ(m.B[j], 0.0) << j;
    const double tolerance = 1e-8;  // relative, central differences of a smooth function
    EXPECT_NEAR(m.A[2], a10, tolerance * std::fabs(a10));
    EXPECT_NEAR(m.A[3], 0.0, tolerance);  // no damping, no speed dependence
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(m.B[6 + j], b1[j], tolerance) << j;
    // Outputs are the states: C = I, D = 0, exactly.
    ASSERT_EQ(b.ny, 2);
    EXPECT_EQ(m.C, (std::vector<double>{1, 0, 0, 1}));
    EXPECT_EQ(m.D, std::vector<double>(12, 0.0));
}

// ---- arm26: against the nonlinear simulation ----------------------------------------------

// x(tau) from x0 under constant u by classical Runge-Kutta with n steps.
std::vector<double> simulate(Block &b, std::vector<double> x, const std::vector<double> &u,
                             double tau, int n) {
    const size_t nx = x.size();
    std::vector<double> k1(nx), k2(nx), k3(nx), k4(nx), xs(nx);
    const double h = tau / n;
    double t = 0;
    auto f = [&](double tt, const std::vector<double> &xx, std::vector<double> &k) {
        EXPECT_LT(sinew_derivatives(b.inst, tt, xx.data(), u.data(), k.data()), SINEW_DISCARD)
            << sinew_last_error(b.inst);
    };
    for (int s = 0; s < n; ++s, t += h) {
        f(t, x, k1);
        for (size_t i = 0; i < nx; ++i) xs[i] = x[i] + 0.5 * h * k1[i];
        f(t + 0.5 * h, xs, k2);
        for (size_t i = 0; i < nx; ++i) xs[i] = x[i] + 0.5 * h * k2[i];
        f(t + 0.5 * h, xs, k3);
        for (size_t i = 0; i < nx; ++i) xs[i] = x[i] + h * k3[i];
        f(t + h, xs, k4);
        for (size_t i = 0; i < nx; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    return x;
}

// L = ((x+(tau) - x-(tau)) / 2 eps - d) / tau for the simulated responses to state or input
// column j moved by +-eps: the rate at which that change moves the state over tau.
std::vector<double> simulated_rate(Block &b, int j, double eps, double tau, int steps) {
    const bool state = j < b.nx;
    std::vector<double> xp = b.x, xm = b.x, up = b.u, um = b.u;
    (state ? xp[j] : up[j - b.nx]) += eps;
    (state ? xm[j] : um[j - b.nx]) -= eps;
    const std::vector<double> plus = simulate(b, xp, up, tau, steps);
    const std::vector<double> minus = simulate(b, xm, um, tau, steps);
    std::vector<double> L(b.nx);
    for (int i = 0; i < b.nx; ++i)
        L[i] = ((plus[i] - minus[i]) / (2 * eps) - (i == j ? 1.0 : 0.0)) / tau;
    return L;
}

TEST(Linearize, Arm26MatchesTheResponseOfItsNonlinearSimulation) {
    Block b("models/arm26.osim", nullptr);
    ASSERT_TRUE(b.ok());
    b.u = {0.1, 0.1, 0.1, 0.3, 0.3, 0.3};
    // Fibers 0.1 % off their equilibrium: none is at zero velocity, where Thelen's
    // force-velocity curve has a kink and the derivative is only one-sided
    // (docs/linearization.md); and moving.
    ASSERT_EQ(sinew_equilibrate(b.inst, 0.0, b.x.data(), b.u.data()), SINEW_OK);
    for (int i = 5; i < b.nx; i += 2) b.x[i] *= 1.001;
    b.x[2] = 0.5;
    b.x[3] = -1.0;
    Matrices m(b.nx, b.nx, b.nu, b.ny);
    ASSERT_EQ(sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), m.A.data(), m.B.data(),
                              m.C.data(), m.D.data()),
              SINEW_OK)
        << sinew_last_error(b.inst);
    // L -> A d + B e as tau and eps -> 0, first order in tau. The Richardson value
    // 2 L(tau/2) - L(tau) must match column j of [A B] within the simulated difference's own
    // error: L(tau) - L(tau/2) (the step) plus L(tau/2, 2 eps) - L(tau/2, eps) (the size).
    // tau is well below the fastest time constant (the fibers', ~0.1 ms), so that the first
    // order term tau/2 A^2 d stays a small part of A d; RK4 at tau/10.
    const double tau = 1e-5;
    const int steps = 10;
    int compared = 0;
    for (int j = 0; j < b.nx + b.nu; ++j) {
        const double eps = 1e-6 * (j < b.nx ? std::max(std::fabs(b.x[j]), 1.0) : 1.0);
        const std::vector<double> L = simulated_rate(b, j, eps, tau, steps);
        const std::vector<double> Lh = simulated_rate(b, j, eps, tau / 2, steps / 2);
        const std::vector<double> Lh2 = simulated_rate(b, j, 2 * eps, tau / 2, steps / 2);
        double own_error = 0, largest = 0, worst = 0;
        for (int i = 0; i < b.nx; ++i) {
            const double lin = j < b.nx ? m.A[i * b.nx + j] : m.B[i * b.nu + (j - b.nx)];
            largest = std::max(largest, std::fabs(lin));
            own_error = std::max(own_error, std::fabs(L[i] - Lh[i]) + std::fabs(Lh2[i] - Lh[i]));
            worst = std::max(worst, std::fabs(2 * Lh[i] - L[i] - lin));
        }
        if (largest == 0) {
            ADD_FAILURE() << "column " << j << " is zero";
            continue;
        }
        ++compared;
        const double floor = 1e-6 * largest;  // rounding of the simulated difference
        EXPECT_LE(worst, own_error + floor)
            << "column " << j << ": largest entry " << largest << ", own error " << own_error;
        // The comparison is sharp: the simulated difference's error is a small part of it.
        EXPECT_LT(own_error, 0.05 * largest) << "column " << j;
    }
    EXPECT_EQ(compared, b.nx + b.nu);
}

// ---- arm26_pole: independent coordinates ---------------------------------------------------

struct PoleBlock : Block {
    PoleBlock() : Block("models/arm26_pole.osim", "outputs=wrist.x,wrist.y") {}
};

TEST(LinearizeReduced, PoleBasisStaysOnTheConstraintManifold) {
    PoleBlock b;
    ASSERT_TRUE(b.ok());
    ASSERT_EQ(sinew_num_constraints(b.model), 2);  // a point on a line: two equations, rank 1
    std::fill(b.u.begin(), b.u.end(), 0.05);
    const int nc = 3;   // shoulder, elbow, pole
    b.x[nc + 0] = 0.4;  // moving: the dependent speed follows the positions too
    b.x[nc + 1] = -0.3;
    ASSERT_EQ(sinew_project(b.inst, 0.0, b.x.data(), 1e-12), SINEW_OK) << sinew_last_error(b.inst);
    int nz = -1;
    ASSERT_EQ(sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), &nz, nullptr, nullptr),
              SINEW_OK)
        << sinew_last_error(b.inst);
    ASSERT_EQ(nz, b.nx - 2);  // one independent constraint row: one coordinate, one speed
    std::vector<int> states(nz);
    std::vector<double> T(static_cast<size_t>(b.nx) * nz);
    ASSERT_EQ(
        sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), &nz, states.data(), T.data()),
        SINEW_OK);
    for (int k = 0; k < nz; ++k) EXPECT_EQ(T[states[k] * nz + k], 1.0) << k;
    // x0 + h T_k is on the manifold to second order: projecting it moves it by O(h^2).
    const double h = 1e-4;
    for (int k = 0; k < nz; ++k) {
        std::vector<double> xk = b.x;
        for (int i = 0; i < b.nx; ++i) xk[i] += h * T[i * nz + k];
        std::vector<double> projected = xk;
        ASSERT_EQ(sinew_project(b.inst, 0.0, projected.data(), 1e-13), SINEW_OK);
        double moved = 0;
        for (int i = 0; i < 2 * nc; ++i) moved = std::max(moved, std::fabs(projected[i] - xk[i]));
        EXPECT_LT(moved, 100 * h * h)
            << "reduced state " << k << " '" << sinew_state_name(b.model, states[k]) << "'";
    }
}

TEST(LinearizeReduced, PoleEqualsTheFullLinearisationInItsBasis) {
    PoleBlock b;
    ASSERT_TRUE(b.ok());
    std::fill(b.u.begin(), b.u.end(), 0.05);
    ASSERT_EQ(sinew_project(b.inst, 0.0, b.x.data(), 1e-12), SINEW_OK);
    int nz = 0;
    ASSERT_EQ(sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), &nz, nullptr, nullptr),
              SINEW_OK);
    std::vector<int> states(nz);
    std::vector<double> T(static_cast<size_t>(b.nx) * nz);
    ASSERT_EQ(
        sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), &nz, states.data(), T.data()),
        SINEW_OK);
    Matrices full(b.nx, b.nx, b.nu, b.ny), red(nz, nz, b.nu, b.ny);
    ASSERT_EQ(sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), full.A.data(), full.B.data(),
                              full.C.data(), full.D.data()),
              SINEW_OK);
    ASSERT_EQ(sinew_linearize_reduced(b.inst, 0.0, b.x.data(), b.u.data(), red.A.data(),
                                      red.B.data(), red.C.data(), red.D.data()),
              SINEW_OK)
        << sinew_last_error(b.inst);
    // A_r = P A T (P selecting `states`), C_r = C T, B_r = P B, D_r = D; the reduced one is
    // differenced along T's columns, so they agree to the differences' error.
    const double tolerance = 1e-5;  // relative to each column's largest entry
    for (int k = 0; k < nz; ++k) {
        double largest = 0, worst = 0;
        for (int r = 0; r < nz; ++r) {
            double pat = 0;
            for (int i = 0; i < b.nx; ++i) pat += full.A[states[r] * b.nx + i] * T[i * nz + k];
            largest = std::max(largest, std::fabs(pat));
            worst = std::max(worst, std::fabs(pat - red.A[r * nz + k]));
        }
        EXPECT_LE(worst, tolerance * largest) << "column " << k;
    }
    for (int r = 0; r < nz; ++r)
        for (int j = 0; j < b.nu; ++j)
            EXPECT_NEAR(red.B[r * b.nu + j], full.B[states[r] * b.nu + j],
                        tolerance * (1 + std::fabs(full.B[states[r] * b.nu + j])));
    // wrist.y is held by the constraint: no reduced state moves it.
    for (int k = 0; k < nz; ++k) EXPECT_NEAR(red.C[1 * nz + k], 0.0, 1e-8) << k;
    EXPECT_EQ(red.D, full.D);
}

TEST(LinearizeReduced, WithoutConstraintsKeepsEveryState) {
    Block b("models/double_pendulum.osim", nullptr);
    ASSERT_TRUE(b.ok());
    int nz = 0;
    ASSERT_EQ(sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), &nz, nullptr, nullptr),
              SINEW_OK);
    EXPECT_EQ(nz, b.nx);
}

// ---- statuses ---------------------------------------------------------------------------

TEST(LinearizeStatus, BadArgumentsAreErrorsAndLeaveTheMatrices) {
    Block b("models/arm26.osim", nullptr);
    ASSERT_TRUE(b.ok());
    Matrices m(b.nx, b.nx, b.nu, b.ny, 7.0);
    const Matrices untouched = m;
    EXPECT_EQ(
        sinew_linearize(b.inst, 0.0, nullptr, b.u.data(), m.A.data(), nullptr, nullptr, nullptr),
        SINEW_ERROR);
    EXPECT_NE(std::string(sinew_last_error(b.inst)).find("null x"), std::string::npos);
    EXPECT_EQ(
        sinew_linearize(b.inst, 0.0, b.x.data(), nullptr, m.A.data(), nullptr, nullptr, nullptr),
        SINEW_ERROR);
    std::vector<double> bad = b.x;
    bad[2] = std::nan("");
    EXPECT_EQ(sinew_linearize(b.inst, 0.0, bad.data(), b.u.data(), m.A.data(), m.B.data(),
                              m.C.data(), m.D.data()),
              SINEW_ERROR);
    EXPECT_NE(std::string(sinew_last_error(b.inst)).find("not finite"), std::string::npos)
        << sinew_last_error(b.inst);
    EXPECT_EQ(
        sinew_linearize(b.inst, NAN, b.x.data(), b.u.data(), m.A.data(), nullptr, nullptr, nullptr),
        SINEW_ERROR);
    // A state that cannot be evaluated: DISCARD, naming where.
    bad = b.x;
    bad[sinew_state_index(b.model, "BIClong.fiber_length")] = 10.0;
    EXPECT_EQ(sinew_linearize(b.inst, 0.0, bad.data(), b.u.data(), m.A.data(), m.B.data(),
                              m.C.data(), m.D.data()),
              SINEW_DISCARD);
    EXPECT_NE(std::string(sinew_last_error(b.inst)).find("at the operating point"),
              std::string::npos)
        << sinew_last_error(b.inst);
    EXPECT_EQ(m.A, untouched.A);
    EXPECT_EQ(m.B, untouched.B);
    EXPECT_EQ(m.C, untouched.C);
    EXPECT_EQ(m.D, untouched.D);
    EXPECT_EQ(sinew_reduced_basis(b.inst, 0.0, b.x.data(), b.u.data(), nullptr, nullptr, nullptr),
              SINEW_ERROR);
    // The instance is still usable.
    std::fill(b.u.begin(), b.u.end(), 0.2);
    EXPECT_EQ(
        sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), m.A.data(), nullptr, nullptr, nullptr),
        SINEW_OK);
    EXPECT_NE(m.A, untouched.A);
}

TEST(LinearizeStatus, ExcitationsAtTheirBoundsAreDifferencedInside) {
    Block b("models/arm26.osim", nullptr);
    ASSERT_TRUE(b.ok());
    b.u = {0.0, 0.0, 0.0, 1.0, 1.0, 1.0};  // at the bounds: no WARNING, nothing clamped
    Matrices m(b.nx, b.nx, b.nu, b.ny);
    ASSERT_EQ(sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), m.A.data(), m.B.data(), nullptr,
                              nullptr),
              SINEW_OK)
        << sinew_last_error(b.inst);
    // d(activation')/d(excitation) is the activation time constant's reciprocal: positive.
    for (int j = 0; j < b.nu; ++j) {
        const int a = sinew_state_index(
            b.model, (std::string(sinew_input_name(b.model, j)) + ".activation").c_str());
        ASSERT_GE(a, 0);
        EXPECT_GT(m.B[a * b.nu + j], 0.0) << sinew_input_name(b.model, j);
    }
    b.u[0] = -0.5;  // outside: clamped, as sinew_derivatives reports it
    EXPECT_EQ(
        sinew_linearize(b.inst, 0.0, b.x.data(), b.u.data(), m.A.data(), nullptr, nullptr, nullptr),
        SINEW_WARNING);
}

TEST(LinearizeStatus, HandlesAreChecked) {
    Block b("models/pendulum.osim", nullptr);
    ASSERT_TRUE(b.ok());
    std::vector<double> A(4);
    EXPECT_EQ(
        sinew_linearize(nullptr, 0.0, b.x.data(), nullptr, A.data(), nullptr, nullptr, nullptr),
        SINEW_FATAL);
    sinew_instance *fresh = nullptr;
    ASSERT_EQ(sinew_instance_new(b.model, &fresh), SINEW_OK);
    EXPECT_EQ(sinew_linearize(fresh, 0.0, b.x.data(), nullptr, A.data(), nullptr, nullptr, nullptr),
              SINEW_ERROR);  // before sinew_initial_states
    sinew_instance_free(fresh);
    EXPECT_EQ(sinew_linearize_reduced(fresh, 0.0, b.x.data(), nullptr, A.data(), nullptr, nullptr,
                                      nullptr),
              SINEW_FATAL);  // freed
}

}  // namespace
