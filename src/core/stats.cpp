// Descriptive statistics (stats.hpp).
#include "uwb/core/stats.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "uwb/core/check.hpp"

namespace uwb {

double mean(std::span<const double> x) {
  if (x.empty()) return 0;
  double sum = 0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

namespace {

double sum_sq_dev(std::span<const double> x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s;
}

}  // namespace

double sd(std::span<const double> x) {
  if (x.size() < 2) return 0;
  return std::sqrt(sum_sq_dev(x) / static_cast<double>(x.size() - 1));
}

double population_sd(std::span<const double> x) {
  if (x.empty()) return 0;
  return std::sqrt(sum_sq_dev(x) / static_cast<double>(x.size()));
}

double rms(std::span<const double> x) {
  if (x.empty()) return 0;
  double s = 0;
  for (double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

double quantile_sorted(std::span<const double> v, double q) {
  UWB_CHECK(q >= 0 && q <= 1, "quantile: q must be in [0, 1]");
  assert(std::is_sorted(v.begin(), v.end()));
  if (v.empty()) return 0;
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  if (v[hi] == v[lo]) return v[lo];  // also keeps two infinite neighbours from giving NaN
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double quantile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  return quantile_sorted(x, q);
}

double median(std::vector<double> x) { return quantile(std::move(x), 0.5); }

double mad(std::vector<double> x) {
  if (x.empty()) return 0;
  const double m = median(x);
  for (double& v : x) v = std::abs(v - m);
  return median(std::move(x));
}

double mad_sigma(std::vector<double> x) { return 1.4826 * mad(std::move(x)); }

}  // namespace uwb
