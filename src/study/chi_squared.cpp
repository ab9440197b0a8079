#include "study/chi_squared.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinterdem {
namespace {

constexpr double tolerance = 1e-14;
constexpr int max_terms = 10000;

// P(a, x) by its series: e^-x x^a / Gamma(a + 1) sum x^n / ((a + 1)...(a + n)).
double lower_by_series(double a, double x) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < max_terms; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::abs(term) < std::abs(sum) * tolerance) break;
    }
    return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) by its continued fraction, evaluated with the modified Lentz method.
double upper_by_fraction(double a, double x) {
    constexpr double tiny = std::numeric_limits<double>::min() / tolerance;
    double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
    for (int n = 1; n < max_terms; ++n) {
        const double an = -n * (n - a);
        b += 2;
        d = an * d + b;
        if (std::abs(d) < tiny) d = tiny;
        c = b + an / c;
        if (std::abs(c) < tiny) c = tiny;
        d = 1 / d;
        const double step = d * c;
        h *= step;
        if (std::abs(step - 1) < tolerance) break;
    }
    return h * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

}  // namespace

double upper_regularised_gamma(double a, double x) {
    if (!(a > 0) || !(x >= 0)) return std::numeric_limits<double>::quiet_NaN();
    if (x == 0) return 1;
    if (std::isinf(x)) return 0;
    return x < a + 1 ? 1 - lower_by_series(a, x) : upper_by_fraction(a, x);
}

double chi2_survival(double chi2, int dof) {
    if (dof < 1 || std::isnan(chi2)) return std::numeric_limits<double>::quiet_NaN();
    return upper_regularised_gamma(0.5 * dof, 0.5 * std::max(0.0, chi2));
}

}  // namespace sinterdem
