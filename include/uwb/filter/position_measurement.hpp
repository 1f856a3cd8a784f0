/// @file position_measurement.hpp
/// A direct position measurement (a trilateration fix fed to a filter, as in thesis 3.1.1
/// "Kalman filter for tracking"): z = H x + nu, nu ~ N(0, R), with H = [I_D 0] picking the first
/// D state entries (the position of a [p; v] state, or all of RelativeMotion2D's state).
#pragma once

#include <Eigen/Core>

namespace uwb::filter {

template <int N, int D>
struct PositionMeasurement {
  static_assert(D >= 1 && D <= N, "PositionMeasurement: need 1 <= D <= N");
  static constexpr int kDim = D;
  using State = Eigen::Matrix<double, N, 1>;
  using Vector = Eigen::Matrix<double, D, 1>;
  using Jacobian = Eigen::Matrix<double, D, N>;
  using Noise = Eigen::Matrix<double, D, D>;

  Noise cov_m2 = Noise::Identity();  ///< R [m^2]: symmetric positive definite

  /// h(x) = the first D entries; J_z_x (when given) = H.
  Vector predict(const State& x, Jacobian* J_z_x = nullptr) const {
    if (J_z_x) *J_z_x = observation();
    return x.template head<D>();
  }
  /// H = [I_D 0].
  Jacobian observation() const {
    Jacobian H = Jacobian::Zero();
    H.template leftCols<D>().setIdentity();
    return H;
  }
  Noise noise() const { return cov_m2; }
};

/// The thesis's R for the leader fix (3.1.2, "Consistency of the position algorithms"): the
/// Monte-Carlo covariance of the NLLS position error with b = 20 cm, m_i = 5 [m^2].
inline Eigen::Matrix2d thesis_leader_fix_cov_m2() {
  Eigen::Matrix2d R;
  R << 0.627, 0.001, 0.001, 0.630;
  return R;
}

}  // namespace uwb::filter
