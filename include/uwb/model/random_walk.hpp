/// @file random_walk.hpp
/// Random-walk process model of thesis eq. (2.27) (the particles' motion of the bistatic radar
/// tracker, 2.4.1): each coordinate moves by dt * eta over a step, eta ~ N(0, sigma_eta^2), so
///     x_{k+1} = x_k + dt * eta,   F = I,   Q = (dt * sigma_eta)^2 I.
/// sigma_eta is a speed [units/s]: the step's standard deviation grows linearly with dt, as in
/// (2.27), not with sqrt(dt) as for Brownian motion (use dt = 1 and sigma_eta = sqrt(q) for a
/// unit-step walk of variance q). N is any state size (2 for the radar's [x_p, y_p]).
#pragma once

#include <Eigen/Core>

namespace uwb::model {

template <int N>
struct RandomWalk {
  static_assert(N >= 1, "RandomWalk: N must be >= 1");
  static constexpr int kDim = N;
  using State = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  double dt_s = 0.1;         ///< step [s]; >= 0
  double sigma_eta = 1.0;    ///< eq. (2.27): standard deviation of eta [state units / s]; >= 0

  /// Eq. (2.27) without the noise: x_{k+1} = x_k; J_f_x (when given) = I.
  State predict(const State& x, Matrix* J_f_x = nullptr) const {
    if (J_f_x) J_f_x->setIdentity();
    return x;
  }
  Matrix transition() const { return Matrix::Identity(); }
  /// Q = (dt sigma_eta)^2 I.
  Matrix noise() const {
    const double s = dt_s * sigma_eta;
    return (s * s) * Matrix::Identity();
  }
};

}  // namespace uwb::model
