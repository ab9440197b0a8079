// Ergun's pressure drop: the equation's value at a hand-computed point, the
// inversion for the velocity, and the columns' behaviour (looser carries more air).
#include <gtest/gtest.h>

#include "study/ergun.hpp"

using namespace sinterdem;

TEST(ergun, gradient_matches_the_equation_by_hand) {
    // e = 0.4, d = 10 mm, U = 0.5 m/s, air 1.8e-5 Pa s and 1.2 kg/m^3:
    // 150 * 1.8e-5 * 0.5 * 0.36 / (0.064 * 1e-4) = 75.9375 Pa/m (viscous)
    // 1.75 * 1.2 * 0.25 * 0.6 / (0.064 * 0.01)   = 492.1875 Pa/m (inertial)
    EXPECT_NEAR(ergun_gradient(0.4, 0.5, 0.01, Air{}), 75.9375 + 492.1875, 1e-9);
    EXPECT_EQ(ergun_gradient(1.0, 0.5, 0.01, Air{}), 0.0);  // an empty cell
}

TEST(ergun, column_velocity_inverts_the_pressure_drop) {
    const std::vector<double> column = {0.42, 0.45, 0.5, 0.7, 1.0};
    for (double u : {0.01, 0.3, 2.0}) {
        const double dp = column_pressure_drop(column, 0.06, u, 0.016, Air{});
        EXPECT_NEAR(column_velocity(column, 0.06, dp, 0.016, Air{}), u, 1e-12 * (1 + u));
    }
}

TEST(ergun, a_looser_column_carries_more_air_at_the_same_pressure_drop) {
    const std::vector<double> dense = {0.45, 0.45, 0.45}, loose = {0.45, 0.6, 0.45};
    const double dp = column_pressure_drop(dense, 0.06, 0.5, 0.016, Air{});
    EXPECT_GT(column_velocity(loose, 0.06, dp, 0.016, Air{}), 0.5);
    EXPECT_LT(column_pressure_drop(loose, 0.06, 0.5, 0.016, Air{}), dp);
}
