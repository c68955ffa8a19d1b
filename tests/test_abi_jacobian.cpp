// sinew_jacobian against the pendulum's analytic Jacobian and against central differences of
// sinew_derivatives on arm26; the grouped columns need fewer evaluations than one per state,
// and after the first call a Jacobian allocates no more than its evaluations' derivatives do.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "allocation_counter.h"
#include "io/model_reader.h"
#include "sinew/sinew.h"
#include "test_support.h"

namespace {

struct Loaded {
    sinew_model *model = nullptr;
    sinew_instance *instance = nullptr;
    int nx = 0, nu = 0;
    std::vector<double> x, u;
    explicit Loaded(const std::string &path) {
        char err[1024] = "";
        EXPECT_EQ(sinew_model_load(path.c_str(), &model, err, sizeof err), SINEW_OK) << err;
        if (!model) return;
        EXPECT_EQ(sinew_instance_new(model, &instance), SINEW_OK);
        nx = sinew_num_states(model);
        nu = sinew_num_inputs(model);
        x.assign(static_cast<size_t>(nx), 0.0);
        u.assign(static_cast<size_t>(std::max(nu, 1)), 0.0);
        EXPECT_EQ(sinew_initial_states(instance, 0.0, x.data()), SINEW_OK);
    }
    ~Loaded() {
        sinew_instance_free(instance);
        sinew_model_free(model);
    }
};

// Central differences of sinew_derivatives, column by column (row-major, as sinew_jacobian).
std::vector<double> central_jacobian(Loaded &m, double t) {
    const size_t n = static_cast<size_t>(m.nx);
    std::vector<double> J(n * n), xp = m.x, fp(n), fm(n);
    for (size_t j = 0; j < n; ++j) {
        const double h = 1e-6 * std::max(std::fabs(m.x[j]), 1e-2);
        xp[j] = m.x[j] + h;
        EXPECT_EQ(sinew_derivatives(m.instance, t, xp.data(), m.u.data(), fp.data()), SINEW_OK);
        xp[j] = m.x[j] - h;
        EXPECT_EQ(sinew_derivatives(m.instance, t, xp.data(), m.u.data(), fm.data()), SINEW_OK);
        xp[j] = m.x[j];
        for (size_t i = 0; i < n; ++i) J[i * n + j] = (fp[i] - fm[i]) / (2 * h);
    }
    return J;
}

}  // namespace

TEST(AbiJacobian, PendulumMatchesAnalytic) {
    const std::string path = sinew::test::source_path("models/pendulum.osim");
    const sinew::ModelSpec spec = sinew::read_model_file(path);
    const auto &bob = spec.bodies[1];
    const double g = std::fabs(spec.gravity[1]);
    const double d = std::fabs(bob.mass_center[1]);
    const double I_pivot = bob.inertia[2] + bob.mass * d * d;
    Loaded m(path);
    ASSERT_EQ(m.nx, 2);
    int compared = 0;
    for (double theta : {-2.0, -0.3, 0.0, 0.7, 1.5}) {
        m.x = {theta, 0.4};
        std::vector<double> J(4, -1.0);
        ASSERT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), nullptr, J.data()), SINEW_OK)
            << sinew_last_error(m.instance);
        // theta' = omega, omega' = -(m g d / I) sin theta.
        const double k = bob.mass * g * d / I_pivot;
        const double expected[4] = {0.0, 1.0, -k * std::cos(theta), 0.0};
        for (int i = 0; i < 4; ++i) {
            // Forward differences: error about sqrt(eps) times the scale (|k| ~ 10).
            EXPECT_NEAR(J[i], expected[i], 1e-6 * (1.0 + k)) << "theta " << theta << " entry " << i;
            ++compared;
        }
    }
    EXPECT_EQ(compared, 20);
}

TEST(AbiJacobian, Arm26MatchesCentralDifferencesWithFewerEvaluations) {
    Loaded m(sinew::test::source_path("models/arm26.osim"));
    ASSERT_EQ(m.nx, 16);
    std::fill(m.u.begin(), m.u.end(), 0.3);
    m.x[0] = 0.2;  // shoulder
    m.x[1] = 0.9;  // elbow
    m.x[2] = -0.4;
    m.x[3] = 1.1;
    ASSERT_EQ(sinew_equilibrate(m.instance, 0.0, m.x.data(), m.u.data()), SINEW_OK);
    for (int i = 4; i < 16; i += 2) m.x[static_cast<size_t>(i)] = 0.25;  // activations
    const size_t n = 16;
    std::vector<double> J(n * n);
    for (int call = 0; call < 2; ++call) {
        const long before = sinew_num_derivative_calls(m.instance);
        ASSERT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), m.u.data(), J.data()), SINEW_OK)
            << sinew_last_error(m.instance);
        const long evaluations = sinew_num_derivative_calls(m.instance) - before;
        std::printf("arm26 Jacobian call %d: %ld evaluations (%zu states)\n", call + 1, evaluations,
                    n);
        EXPECT_LT(evaluations, static_cast<long>(n) + 1);
    }
    const std::vector<double> C = central_jacobian(m, 0.0);
    // Each entry within 1e-4 of its row's largest entry (forward against central differences:
    // about sqrt(eps) relative, and the stiff fiber rows reach 1e4).
    int compared = 0;
    double worst = 0;
    for (size_t i = 0; i < n; ++i) {
        double row_scale = 0;
        for (size_t j = 0; j < n; ++j) row_scale = std::max(row_scale, std::fabs(C[i * n + j]));
        for (size_t j = 0; j < n; ++j) {
            const double e = std::fabs(J[i * n + j] - C[i * n + j]) / std::max(row_scale, 1e-12);
            worst = std::max(worst, e);
            EXPECT_LE(e, 1e-4) << "row " << i << " column " << j << ": " << J[i * n + j] << " vs "
                               << C[i * n + j];
            ++compared;
        }
    }
    std::printf("arm26 Jacobian: largest difference from central differences %.2e of the row\n",
                worst);
    EXPECT_EQ(compared, 256);
    // The structure the grouping relies on: an activation's column touches only its muscle's
    // two rows (its fiber length's rate), not the speeds'.
    for (size_t row = 2; row < 4; ++row) EXPECT_EQ(J[row * n + 4], 0.0) << "speed row " << row;
    EXPECT_NE(J[5 * n + 4], 0.0) << "activation into its own fiber rate";
    EXPECT_NE(J[2 * n + 5], 0.0) << "fiber length into a speed";
}

TEST(AbiJacobian, AllocatesNoMoreThanItsDerivatives) {
    Loaded m(sinew::test::source_path("models/arm26.osim"));
    ASSERT_EQ(m.nx, 16);
    std::fill(m.u.begin(), m.u.end(), 0.2);
    std::vector<double> J(256), xdot(16);
    ASSERT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), m.u.data(), J.data()), SINEW_OK);
    ASSERT_EQ(sinew_derivatives(m.instance, 0.0, m.x.data(), m.u.data(), xdot.data()), SINEW_OK);
    m.x[1] += 0.01;
    const long per_derivative = allocation_counter::during(
        [&] { sinew_derivatives(m.instance, 0.0, m.x.data(), m.u.data(), xdot.data()); });
    m.x[1] += 0.01;
    const long before = sinew_num_derivative_calls(m.instance);
    const long jacobian = allocation_counter::during(
        [&] { sinew_jacobian(m.instance, 0.0, m.x.data(), m.u.data(), J.data()); });
    const long evaluations = sinew_num_derivative_calls(m.instance) - before;
    std::printf("allocations: %ld per derivative, %ld per Jacobian of %ld evaluations\n",
                per_derivative, jacobian, evaluations);
    EXPECT_GT(evaluations, 0);
    EXPECT_LE(jacobian, evaluations * per_derivative);
}

TEST(AbiJacobian, BadArgumentsAreErrors) {
    Loaded m(sinew::test::source_path("models/arm26.osim"));
    std::vector<double> J(256);
    EXPECT_EQ(sinew_jacobian(m.instance, 0.0, nullptr, m.u.data(), J.data()), SINEW_ERROR);
    EXPECT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), m.u.data(), nullptr), SINEW_ERROR);
    EXPECT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), nullptr, J.data()), SINEW_ERROR);
    EXPECT_NE(std::string(sinew_last_error(m.instance)).find("sinew_jacobian"), std::string::npos);
    EXPECT_EQ(sinew_jacobian(nullptr, 0.0, m.x.data(), m.u.data(), J.data()), SINEW_FATAL);
    m.x[0] = std::nan("");
    EXPECT_EQ(sinew_jacobian(m.instance, 0.0, m.x.data(), m.u.data(), J.data()), SINEW_ERROR);
}
