// Chi-square cdf / survival / quantile through the regularised incomplete gamma function
// ([NR07] sec. 6.2: series and Lentz continued fraction), see chi_square.hpp.
#include "uwb/core/chi_square.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "uwb/core/check.hpp"

namespace uwb {
namespace {

/// Series / continued fraction stop when a term changes the sum by less than this (relative).
constexpr double kGammaEps = 1e-16;
/// Iteration cap of both expansions (they converge in well under 100 terms where used).
constexpr int kGammaMaxTerms = 1000;
/// Floor that keeps Lentz's continued fraction away from a zero denominator ([NR07]).
constexpr double kLentzTiny = 1e-300;
/// Newton steps of the quantile; each step roughly doubles the digits from the Wilson-Hilferty start.
constexpr int kQuantileMaxSteps = 100;
/// Relative step size at which the quantile iteration stops.
constexpr double kQuantileTol = 1e-14;

/// log Gamma(dof / 2) by the recurrence Gamma(a + 1) = a Gamma(a) from Gamma(1) = 1 or
/// Gamma(1/2) = sqrt(pi): exact for the half-integers gating needs and free of lgamma's
/// global `signgam` (not thread-safe).
double log_gamma_half(int dof) {
  double a = (dof % 2 == 0) ? 1.0 : 0.5;
  double lg = (dof % 2 == 0) ? 0.0 : 0.5 * std::log(std::numbers::pi);
  for (; a < 0.5 * dof - 0.25; a += 1.0) lg += std::log(a);
  return lg;
}

/// Regularised P(a, x) and Q(a, x) = 1 - P(a, x) for x > 0.
void incomplete_gamma(double a, double x, double lg, double& P, double& Q) {
  const double log_prefactor = a * std::log(x) - x - lg;
  if (x < a + 1.0) {
    double ap = a, del = 1.0 / a, sum = del;
    for (int n = 0; n < kGammaMaxTerms; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * kGammaEps) break;
    }
    P = sum * std::exp(log_prefactor);
    if (P > 1.0) P = 1.0;
    Q = 1.0 - P;
    return;
  }
  double b = x + 1.0 - a, c = 1.0 / kLentzTiny, d = 1.0 / b, h = d;
  for (int i = 1; i <= kGammaMaxTerms; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kLentzTiny) d = kLentzTiny;
    c = b + an / c;
    if (std::abs(c) < kLentzTiny) c = kLentzTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kGammaEps) break;
  }
  Q = std::exp(log_prefactor) * h;
  if (Q > 1.0) Q = 1.0;
  P = 1.0 - Q;
}

}  // namespace

double chi_square_cdf(double x, int dof) {
  UWB_CHECK(dof >= 1, "chi_square_cdf: dof must be >= 1");
  if (!(x > 0)) return 0.0;
  if (std::isinf(x)) return 1.0;
  double P = 0, Q = 0;
  incomplete_gamma(0.5 * dof, 0.5 * x, log_gamma_half(dof), P, Q);
  return P;
}

double chi_square_sf(double x, int dof) {
  UWB_CHECK(dof >= 1, "chi_square_sf: dof must be >= 1");
  if (!(x > 0)) return 1.0;
  if (std::isinf(x)) return 0.0;
  double P = 0, Q = 0;
  incomplete_gamma(0.5 * dof, 0.5 * x, log_gamma_half(dof), P, Q);
  return Q;
}

double chi_square_quantile(double p, int dof) {
  UWB_CHECK(dof >= 1, "chi_square_quantile: dof must be >= 1");
  UWB_CHECK(p > 0 && p < 1, "chi_square_quantile: p must be in (0, 1)");
  const double a = 0.5 * dof, lg = log_gamma_half(dof);
  const bool upper = p > 0.5;
  const double target = upper ? 1.0 - p : p;  // solve the smaller tail for its digits
  // Wilson-Hilferty: (X / k)^(1/3) ~ N(1 - 2/(9k), 2/(9k)). The normal quantile by a few Newton
  // steps on erfc (accurate enough for a start).
  double zq = 0;
  {
    const double pz = 1.0 - p;  // P[Z > z] = 1 - p
    double z = 0;
    for (int i = 0; i < 50; ++i) {
      const double f = 0.5 * std::erfc(z / std::numbers::sqrt2) - pz;
      const double fp = -std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
      const double step = f / fp;
      z -= step;
      if (std::abs(step) < 1e-12) break;
    }
    zq = z;
  }
  const double h = 2.0 / (9.0 * dof);
  double x = dof * std::pow(std::max(1.0 - h + zq * std::sqrt(h), 1e-3), 3.0);
  // Bracket [lo, hi] kept for the safeguard: cdf is increasing in x.
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kQuantileMaxSteps; ++it) {
    double P = 0, Q = 0;
    incomplete_gamma(a, 0.5 * x, lg, P, Q);
    const double f = upper ? target - Q : P - target;  // increasing in x either way
    if (f > 0) hi = std::min(hi, x); else lo = std::max(lo, x);
    const double log_pdf = (a - 1.0) * std::log(0.5 * x) - 0.5 * x - lg - std::log(2.0);
    const double pdf = std::exp(log_pdf);
    double next = pdf > 0 ? x - f / pdf : x;
    if (!(next > lo && next < hi)) next = std::isinf(hi) ? 2.0 * std::max(x, 1.0) : 0.5 * (lo + hi);
    if (std::abs(next - x) <= kQuantileTol * x) return next;
    x = next;
  }
  return x;
}

}  // namespace uwb
