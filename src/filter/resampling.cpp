// Systematic resampling and effective sample size (resampling.hpp).
#include "uwb/filter/resampling.hpp"

#include "uwb/core/check.hpp"

namespace uwb::filter {

void systematic_resample(std::span<const double> weights, double u, std::span<int> indices) {
  UWB_CHECK(!weights.empty(), "systematic_resample: weights must not be empty");
  UWB_CHECK(u >= 0 && u < 1, "systematic_resample: u must be in [0, 1)");
  const std::size_t n = indices.size();
  const std::size_t m = weights.size();
  if (n == 0) return;
  const double step = 1.0 / static_cast<double>(n);
  double cumulative = weights[0];
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double pointer = (static_cast<double>(i) + u) * step;
    while (pointer >= cumulative && j + 1 < m) cumulative += weights[++j];
    indices[i] = static_cast<int>(j);
  }
}

double effective_sample_size(std::span<const double> weights) {
  double s2 = 0;
  for (double w : weights) s2 += w * w;
  return s2 > 0 ? 1.0 / s2 : 0.0;
}

}  // namespace uwb::filter
