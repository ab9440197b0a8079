// The chi-squared upper tail against closed forms: for an even number of
// degrees of freedom 2k, Q(k, x) = e^-x sum_{i<k} x^i / i! exactly; for one
// degree of freedom, P(X >= c) = erfc(sqrt(c / 2)); and the 5% points of the
// tables (Abramowitz and Stegun, table 26.8). Both branches of the evaluation
// (series below a + 1, continued fraction above) are crossed.
#include <gtest/gtest.h>

#include <cmath>

#include "study/chi_squared.hpp"

using sinterdem::chi2_survival;

namespace {

double even_dof_tail(double chi2, int dof) {
    const double x = 0.5 * chi2;
    double term = 1, sum = 1;
    for (int i = 1; i < dof / 2; ++i) sum += (term *= x / i);
    return std::exp(-x) * sum;
}

}  // namespace

TEST(chi_squared, the_tail_matches_its_closed_forms) {
    for (int dof : {2, 4, 10, 40, 100})
        for (double c : {0.01, 0.5, 1.0, 3.0, 10.0, 40.0, 100.0, 250.0}) {
            const double exact = even_dof_tail(c, dof);
            EXPECT_NEAR(chi2_survival(c, dof), exact, 1e-12 * std::max(exact, 1e-300) + 1e-300)
                << "dof " << dof << ", chi2 " << c;
        }
    for (double c : {1e-4, 0.2, 1.0, 3.84, 9.0, 30.0})
        EXPECT_NEAR(chi2_survival(c, 1), std::erfc(std::sqrt(c / 2)), 1e-12) << c;
}

TEST(chi_squared, the_five_percent_points_of_the_tables) {
    EXPECT_NEAR(chi2_survival(3.841459, 1), 0.05, 1e-6);
    EXPECT_NEAR(chi2_survival(7.814728, 3), 0.05, 1e-6);
    EXPECT_NEAR(chi2_survival(11.0705, 5), 0.05, 1e-5);
    EXPECT_NEAR(chi2_survival(18.30704, 10), 0.05, 1e-6);
    EXPECT_EQ(chi2_survival(0, 3), 1.0);
    EXPECT_TRUE(std::isnan(chi2_survival(1, 0)));
}
