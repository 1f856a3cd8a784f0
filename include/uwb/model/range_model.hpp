/// @file range_model.hpp
/// Two-way range measurement model with distance-dependent bias and noise
/// (thesis eq. (3.2) and Table 3.4): rho = beta(rho_bar) + rho_bar + eta, eta ~ N(0, sigma(rho_bar)^2).
#pragma once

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

}  // namespace uwb::model
