/// @file kalman_options.hpp
/// Options of the Kalman filters (KalmanFilter, ExtendedKalmanFilter), with documented defaults.
#pragma once

#include <string>

#include "uwb/filter/gating.hpp"

namespace uwb::filter {

/// Relative size of the smallest Cholesky pivot of S (squared) against S's largest diagonal
/// entry below which S is treated as singular: about a condition number of 1e12, where a double
/// solve keeps roughly four digits.
inline constexpr double kDefaultDegenerateRcond = 1e-12;

struct KalmanOptions {
  GateOptions gate;                                   ///< chi-square gate and re-open rule
  double degenerate_rcond = kDefaultDegenerateRcond;  ///< in (0, 1): see kDefaultDegenerateRcond

  /// Empty when valid, otherwise "field: rule" for the first broken field ("gate.probability: ...").
  std::string validate() const;
};

}  // namespace uwb::filter
