// The auto absolute tolerances and CVODE error weights shared by the forward tool's CVODE and
// the stub host's solvers (src/numerics/auto_tolerances.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "numerics/auto_tolerances.h"

using namespace sinew;

TEST(AutoTolerances, StartAtSimulinksAutoValue) {
    EXPECT_DOUBLE_EQ(numerics::initial_auto_abstol(1e-3), 1e-6);
    EXPECT_DOUBLE_EQ(numerics::initial_auto_abstol(1e-5), 1e-8);
    EXPECT_DOUBLE_EQ(numerics::initial_auto_abstol(1e-2), 1e-6);
}

TEST(AutoTolerances, GrowToTheLargestMagnitudeReached) {
    const double reltol = 1e-3;
    std::vector<double> atol(3, numerics::initial_auto_abstol(reltol));
    const double big[3] = {-2, 1e-4, 0};
    EXPECT_TRUE(numerics::grow_auto_abstol(reltol, big, atol));
    EXPECT_DOUBLE_EQ(atol[0], 2e-3);
    EXPECT_DOUBLE_EQ(atol[1], 1e-6);  // reltol |x| below the start: kept
    EXPECT_DOUBLE_EQ(atol[2], 1e-6);
    const double smaller[3] = {1, 0, std::nan("")};
    EXPECT_FALSE(numerics::grow_auto_abstol(reltol, smaller, atol)) << "never shrinks";
    EXPECT_DOUBLE_EQ(atol[0], 2e-3);
    EXPECT_DOUBLE_EQ(atol[2], 1e-6) << "a NaN state leaves its tolerance";
}

TEST(AutoTolerances, WeightsScaleByTheSquareRootOfTheStateCount) {
    const std::vector<double> atol = {1e-6, 2e-6, 1e-6, 1e-6};
    const double y[4] = {1, -1, 0, 3};
    double w[4];
    ASSERT_TRUE(numerics::cvode_error_weights(1e-3, atol, y, w));
    for (int i = 0; i < 4; ++i)
        EXPECT_DOUBLE_EQ(w[i], 2.0 / (1e-3 * std::fabs(y[i]) + atol[i])) << i;
    const std::vector<double> zero = {1e-6, 1e-6, 0, 1e-6};  // with y[2] = 0: no weight
    EXPECT_FALSE(numerics::cvode_error_weights(1e-3, zero, y, w)) << "a 1 / 0 weight accepted";
}
