/// @file multilateration.hpp
/// Position from ranges to known anchors: linear LS by differencing against a reference anchor
/// (thesis eq. (3.3)-(3.4), multi-measurement form after (3.5)), weighted LS with the
/// distance-dependent covariance (3.11)-(3.12) and its position covariance (3.13), and
/// non-linear LS (3.5) by Gauss-Newton or Levenberg-Marquardt started from the linear solution.
///
/// All functions take the measurements in any order (an anchor may repeat), honour
/// Options::dim / known_height_m, and return a Result with a status, never NaN.
/// For problems of up to kFixedCapacity measurements they run on fixed-capacity Eigen storage
/// and allocate nothing while solving except the Result's residual/weight vectors
/// (see fixed_multilateration.hpp for the fully allocation-free path).
#pragma once

#include <span>

#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// Linear LS, eq. (3.4): differences of squared ranges against the first measurement's anchor.
Result solve_linear(std::span<const RangeObs> obs, const Options& opts = {});

/// Weighted linear LS, eq. (3.11), with N of eq. (3.12) built from each measurement's sigma and
/// the current range (the measured range, then one refinement at the estimate); cov is (3.13).
Result solve_wls(std::span<const RangeObs> obs, const Options& opts = {});

/// Gauss-Newton on eq. (3.5), weighted by 1/sigma^2; starts from `initial` or solve_linear.
Result solve_gauss_newton(std::span<const RangeObs> obs, const Options& opts = {},
                          const Vec3* initial = nullptr);

/// Levenberg-Marquardt on eq. (3.5) (Marquardt's diagonal scaling); same start rule.
Result solve_levenberg_marquardt(std::span<const RangeObs> obs, const Options& opts = {},
                                 const Vec3* initial = nullptr);

}  // namespace uwb::solve
