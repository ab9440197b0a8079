#pragma once
// The chi-squared distribution's upper tail, for the verdicts of compare and
// diagnose: the probability that noise alone gives a chi-squared at least
// `chi2` over `dof` degrees of freedom, Q(dof/2, chi2/2), the regularised
// upper incomplete gamma function (Abramowitz and Stegun 26.4.19). Evaluated
// by its power series below a + 1 and by its continued fraction (modified
// Lentz) above, both to 1e-14 relative (Press et al., Numerical Recipes,
// section 6.2).
namespace sinterdem {

// Q(a, x) for a > 0, x >= 0.
double upper_regularised_gamma(double a, double x);

// P(X >= chi2) for X ~ chi-squared with `dof` >= 1 degrees of freedom.
double chi2_survival(double chi2, int dof);

}  // namespace sinterdem
