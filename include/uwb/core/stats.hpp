/// Descriptive statistics shared by every study, summary and scoring step, so that "p95" or
/// "sd" means one thing everywhere in uwbkit. No I/O.
///
///  - quantile: linear interpolation between order statistics (Hyndman & Fan type 7, the
///    numpy and R default): the q-quantile of sorted x_0..x_{n-1} sits at position q (n - 1).
///  - sd: the sample standard deviation (n - 1 in the denominator); population_sd divides by n.
///  - mad: the median absolute deviation from the median, unscaled; mad_sigma scales it by
///    1.4826 so that it estimates sigma for Gaussian data.
///
/// Empty inputs give 0 (sd of fewer than two values is 0); NaN inputs are the caller's to remove.
#pragma once

#include <span>
#include <vector>

namespace uwb {

/// Arithmetic mean; 0 for an empty input.
double mean(std::span<const double> x);

/// Sample standard deviation (n - 1); 0 for fewer than two values.
double sd(std::span<const double> x);

/// Population standard deviation (n); 0 for an empty input.
double population_sd(std::span<const double> x);

/// Root mean square; 0 for an empty input.
double rms(std::span<const double> x);

/// The q-quantile, q in [0, 1], interpolating linearly between order statistics (type 7).
/// 0 for an empty input. Takes a copy; use quantile_sorted on data already sorted ascending.
double quantile(std::vector<double> x, double q);

/// quantile() on `sorted` (ascending, checked only in debug builds), without copying.
double quantile_sorted(std::span<const double> sorted, double q);

/// The median (quantile 0.5).
double median(std::vector<double> x);

/// Median absolute deviation from the median (unscaled); 0 for an empty input.
double mad(std::vector<double> x);

/// 1.4826 * mad(x): a robust estimate of sigma for Gaussian data.
double mad_sigma(std::vector<double> x);

}  // namespace uwb
