/// @file range_measurement.hpp
/// A two-way range to a known anchor as an EKF measurement: z = |p - a| + eta, eta ~ N(0, s^2)
/// (thesis eq. (3.1), bias already compensated as the thesis assumes after (3.2); use
/// model::RangeModel::correct() first). The geometry and its Jacobian are model::TwrRange's; this
/// type places them in a filter's state: the position is the first D entries (D = 3, or D = 2
/// with the tag at the fixed height `height_m`, thesis 3.1.1's z = h). J_z_x = [u^T 0], u the
/// unit vector from the anchor to p; at p == anchor the Jacobian is zero (TwrRange's rule), so
/// S = R and the update leaves the state alone instead of dividing by zero.
#pragma once

#include <Eigen/Core>

#include "uwb/core/types.hpp"
#include "uwb/model/range_model.hpp"

namespace uwb::filter {

template <int N, int D = 3>
struct RangeMeasurement {
  static_assert(D == 2 || D == 3, "RangeMeasurement: D must be 2 or 3");
  static_assert(N >= D, "RangeMeasurement: the state must hold the position");
  static constexpr int kDim = 1;
  using State = Eigen::Matrix<double, N, 1>;
  using Vector = Eigen::Matrix<double, 1, 1>;
  using Jacobian = Eigen::Matrix<double, 1, N>;
  using Noise = Eigen::Matrix<double, 1, 1>;

  Vec3 anchor = Vec3::Zero();  ///< anchor position, same frame as the state [m]
  double sigma_m = 0.1;        ///< range standard deviation [m]; > 0
  double height_m = 0;         ///< D == 2: the tag's fixed z [m]

  /// Predicted range |p - anchor|; J_z_x (when given) = dh/dx.
  Vector predict(const State& x, Jacobian* J_z_x = nullptr) const {
    Vec3 p(0, 0, height_m);
    p.head<D>() = x.template head<D>();
    Eigen::Matrix<double, 1, 3> J3;
    const double r = model::TwrRange{anchor}.predict(p, J_z_x ? &J3 : nullptr);
    if (J_z_x) {
      J_z_x->setZero();
      J_z_x->template leftCols<D>() = J3.leftCols<D>();
    }
    return Vector(r);
  }
  Noise noise() const { return Noise(sigma_m * sigma_m); }
};

}  // namespace uwb::filter
