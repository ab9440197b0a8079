#include "study/ergun.hpp"

#include <cmath>

namespace sinterdem {
namespace {

// dP/L = a U + b U^2: the viscous and inertial coefficients of one cell.
void coefficients(double e, double d, const Air& air, double& a, double& b) {
    if (e >= 1) {
        a = b = 0;
        return;
    }
    const double e3 = e * e * e;
    a = 150 * air.viscosity * (1 - e) * (1 - e) / (e3 * d * d);
    b = 1.75 * air.density * (1 - e) / (e3 * d);
}

}  // namespace

double ergun_gradient(double porosity, double velocity, double diameter, const Air& air) {
    double a, b;
    coefficients(porosity, diameter, air, a, b);
    return a * velocity + b * velocity * velocity;
}

double column_pressure_drop(const std::vector<double>& porosities, double cell, double velocity,
                            double diameter, const Air& air) {
    double dp = 0;
    for (double e : porosities) dp += cell * ergun_gradient(e, velocity, diameter, air);
    return dp;
}

double column_velocity(const std::vector<double>& porosities, double cell, double dp,
                       double diameter, const Air& air) {
    double a_sum = 0, b_sum = 0;
    for (double e : porosities) {
        double a, b;
        coefficients(e, diameter, air, a, b);
        a_sum += cell * a;
        b_sum += cell * b;
    }
    if (b_sum == 0) return a_sum > 0 ? dp / a_sum : INFINITY;
    // b U^2 + a U - dp = 0, the root without cancellation.
    return 2 * dp / (a_sum + std::sqrt(a_sum * a_sum + 4 * b_sum * dp));
}

}  // namespace sinterdem
