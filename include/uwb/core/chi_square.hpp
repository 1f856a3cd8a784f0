/// @file chi_square.hpp
/// Chi-square distribution function and quantile, for innovation gating (filter/gating.hpp),
/// residual consistency tests (solve/robust.hpp) and NEES / NIS checks. Implemented here so that the numerical core stays on Eigen
/// alone (STYLE.md habit 1); the tests check it against Boost.Math.
///
/// cdf(x; k) = P(k/2, x/2), the regularised lower incomplete gamma function, by its power series
/// for x < k/2 + 1 and by Lentz's continued fraction of the upper function otherwise
/// (Press et al., Numerical Recipes, 3rd ed., sec. 6.2, short key [NR07]). The quantile solves
/// cdf(x) = p by safeguarded Newton steps from the Wilson-Hilferty approximation, on the upper
/// tail 1 - p when p > 1/2 so that probabilities such as 0.999999 keep their digits.
#pragma once

namespace uwb {

/// P[X <= x] for X ~ chi-square with `dof` degrees of freedom; 0 for x <= 0. dof >= 1.
double chi_square_cdf(double x, int dof);

/// P[X > x], computed directly (not as 1 - cdf) to keep the upper tail's digits.
double chi_square_sf(double x, int dof);

/// The x with cdf(x; dof) = p, for p in (0, 1) and dof >= 1 (relative accuracy about 1e-12).
/// Precondition (UWB_CHECK): p in (0, 1), dof >= 1.
double chi_square_quantile(double p, int dof);

}  // namespace uwb
