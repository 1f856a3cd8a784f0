/// @file range_model.hpp
/// Two-way range measurement model with distance-dependent bias and noise
/// (thesis eq. (3.2) and Table 3.4): rho = beta(rho_bar) + rho_bar + eta, eta ~ N(0, sigma(rho_bar)^2).
#pragma once

#include <cstddef>
#include <iterator>

#include "uwb/core/types.hpp"

namespace uwb::model {

/// Affine bias beta(rho) = b0_m + b1 * rho (thesis 3.2.4: "a simple linear fitting model").
struct RangeBias {
  double b0_m = 0;
  double b1 = 0;  ///< dimensionless slope
  double operator()(double rho_m) const noexcept { return b0_m + b1 * rho_m; }
  /// Inverts rho_meas = rho + beta(rho) for the true distance (requires b1 > -1).
  double correct(double measured_m) const noexcept { return (measured_m - b0_m) / (1.0 + b1); }
};

/// Affine noise sigma(rho) = s0_m + s1 * rho, floored at `floor_m`.
struct RangeSigma {
  double s0_m = 0.1;
  double s1 = 0;
  double floor_m = 1e-3;
  double operator()(double rho_m) const noexcept {
    const double s = s0_m + s1 * rho_m;
    return s > floor_m ? s : floor_m;
  }
};

/// Range from a point to an anchor. predict() returns |p - a| and, when asked, the 1x3 Jacobian
/// (unit vector from the anchor to p). At p == a the Jacobian is set to zero.
struct TwrRange {
  Vec3 anchor = Vec3::Zero();
  double predict(const Vec3& p, Eigen::Matrix<double, 1, 3>* J_z_p = nullptr) const;
};

/// Range difference d(p, b) - d(p, a), with optional 1x3 Jacobian.
struct TdoaRange {
  Vec3 anchor_a = Vec3::Zero();
  Vec3 anchor_b = Vec3::Zero();
  double predict(const Vec3& p, Eigen::Matrix<double, 1, 3>* J_z_p = nullptr) const;
};

/// A ranging device's calibrated model: bias beta(rho) and noise sigma(rho) (thesis eq. (3.2)).
/// correct() turns a measured range into the bias-compensated range of eq. (3.1) and its sigma,
/// evaluated at the corrected range. Per-anchor models are applied by the caller (one
/// RangeModel per anchor, e.g. from a site file's bias_m / sigma_m).
struct RangeModel {
  RangeBias bias;
  RangeSigma sigma;

  struct Corrected {
    double range_m = 0;
    double sigma_m = 0;
  };

  /// Bias-compensated range and its sigma for one measured range.
  Corrected correct(double measured_m) const noexcept {
    const double r = bias.correct(measured_m);
    return {r, sigma(r)};
  }

  /// The same for any observation with `range_m` and `sigma_m` members (e.g.
  /// uwb::solve::RangeObs; kept generic so `model` does not depend on `solve`).
  template <class Obs>
  Obs correct(Obs obs) const noexcept {
    const Corrected c = correct(obs.range_m);
    obs.range_m = c.range_m;
    obs.sigma_m = c.sigma_m;
    return obs;
  }
};

/// Applies `models[i]` to `obs[i]` in place (one model per observation, or one for all).
/// `Range` is any contiguous range of observations with `range_m` and `sigma_m`.
template <class Range, class Models>
void correct_all(Range& obs, const Models& models) {
  const auto n = std::size(obs);
  const auto m = std::size(models);
  for (std::size_t i = 0; i < n; ++i) obs[i] = models[m == 1 ? 0 : i].correct(obs[i]);
}

/// Thesis Table 3.4 (SS-TWR with DW1000 modules, 3.2.4) as a fitted linear model. Measured:
/// 1 m: bias 0.06 m, sigma 0.029 m; 3 m: 0.10 / 0.0231 m; 7 m: 0.18 / 0.16 m. The bias line
/// through them is exact: beta(rho) = 0.04 + 0.02 rho. The sigma line is the least-squares fit
/// sigma(rho) = -0.01585 + 0.023604 rho, whose intercept is negative, so it is floored at the
/// smallest measured sigma, 0.0231 m (assumption: the thesis gives no fitted values). At 1, 3
/// and 7 m it gives 0.0231, 0.0550 and 0.149 m.
inline RangeModel thesis_table_3_4_model() noexcept {
  RangeModel m;
  m.bias = RangeBias{0.04, 0.02};
  m.sigma = RangeSigma{-0.01585, 0.023604, 0.0231};
  return m;
}

}  // namespace uwb::model
