/// @file gating.hpp
/// Chi-square innovation gating with a re-open rule (used by every Kalman filter of the module).
///
/// Gate. An update with innovation y = z - h(x^-) and innovation covariance S = H P H^T + R is
/// accepted when its squared Mahalanobis distance d^2 = y^T S^-1 y is at most the chi-square
/// quantile chi2_M(p) for the measurement's dimension M at probability `probability` (a
/// measurement the filter explains is rejected with probability 1 - p; under the filter's model
/// d^2 ~ chi2_M, [BLK01] ch. 5). Otherwise the update is gated: the state and covariance are
/// left as they are.
///
/// Re-open. Gating alone can lock a filter out for ever: after a true jump of the target (or a
/// wrong initialisation) every later measurement is also far from the prediction. So the
/// `reopen_after`-th consecutive gated update is applied anyway with the prior covariance
/// inflated, P <- alpha P, alpha the smallest of reopen_inflation, reopen_inflation^2, ... (at
/// most max_inflation) for which that measurement passes the gate, and reports kReopened. The
/// count is the filter's (any accepted update resets it), so one faulty sensor among good ones
/// keeps being rejected while a filter that has lost the target re-opens within reopen_after
/// updates. A caller that prefers to re-initialise from the measurement (e.g. from a
/// trilateration fix, as thesis 3.1.1 initialises P_0 = R) does so on kReopened with reset().
#pragma once

#include <array>
#include <string>

#include "uwb/filter/chi_square.hpp"

namespace uwb::filter {

/// Largest measurement dimension the gate table holds (a fixed-size filter's M is far below it).
inline constexpr int kMaxGateDim = 16;

struct GateOptions {
  bool enabled = true;              ///< false: every finite, non-degenerate update is accepted
  double probability = 0.999;       ///< chi-square probability of the gate, in (0, 1)
  int reopen_after = 5;             ///< the K-th consecutive gated update re-opens; >= 1
  double reopen_inflation = 100.0;  ///< covariance factor per re-open trial; > 1
  double max_inflation = 1e12;      ///< largest total factor of a re-open; >= reopen_inflation

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// chi2_M(p) for M = 1..kMaxGateDim, computed once per filter (not per update).
class GateTable {
 public:
  explicit GateTable(double probability = 0.999) {
    for (int m = 1; m <= kMaxGateDim; ++m) threshold_[m - 1] = chi_square_quantile(probability, m);
  }
  /// The gate for a measurement of dimension m (1 <= m <= kMaxGateDim).
  double operator()(int m) const { return threshold_[static_cast<std::size_t>(m - 1)]; }

 private:
  std::array<double, kMaxGateDim> threshold_{};
};

}  // namespace uwb::filter
