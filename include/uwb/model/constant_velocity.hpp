/// @file constant_velocity.hpp
/// Constant-velocity process model in D = 2 or 3 dimensions, driven by continuous white
/// acceleration (the "continuous white-noise acceleration" model, Bar-Shalom, Li & Kirubarajan
/// 2001, ch. 6, short key [BLK01]). State x = [p; v] (D positions [m], then D velocities [m/s]).
///
/// Continuous time: dp/dt = v, dv/dt = w(t), with w white, E[w(t) w(s)^T] = q I delta(t - s),
/// q the spectral density of the acceleration [m^2/s^3], the same on every axis. Discretised
/// exactly over dt (no Euler step):
///     F  = [I  dt I; 0  I],
///     Q  = q [dt^3/3 I   dt^2/2 I;  dt^2/2 I   dt I]   (= int_0^dt e^(A s) G G^T e^(A s)^T q ds).
/// A rule of thumb from [BLK01]: sqrt(q dt) is about the velocity change expected over one step.
///
/// Interface shared by every process model (STYLE.md habit 3): a small value type with
/// `predict(x, J_f_x)` (the Jacobian, F here, only written when asked), `transition()` (F, for
/// the linear Kalman filter) and `noise()` (Q). No hidden state.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace uwb::model {

template <int D>
struct ConstantVelocity {
  static_assert(D == 2 || D == 3, "ConstantVelocity: D must be 2 or 3");
  static constexpr int kDim = 2 * D;
  using State = Eigen::Matrix<double, kDim, 1>;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;

  double dt_s = 0.1;        ///< step [s]; >= 0 (0 gives F = I, Q = 0)
  double q_m2ps3 = 1.0;     ///< spectral density of the white acceleration [m^2/s^3]; >= 0

  /// The model for a step given as integer nanoseconds (how uwbkit keeps time inside).
  static ConstantVelocity from_dt_ns(std::int64_t dt_ns, double q_m2ps3) {
    return ConstantVelocity{static_cast<double>(dt_ns) * 1e-9, q_m2ps3};
  }

  /// x_{k+1} = F x_k; J_f_x (when given) = F.
  State predict(const State& x, Matrix* J_f_x = nullptr) const {
    if (J_f_x) *J_f_x = transition();
    State out = x;
    out.template head<D>() += dt_s * x.template tail<D>();
    return out;
  }

  /// F of the exact discretisation.
  Matrix transition() const {
    Matrix F = Matrix::Identity();
    F.template topRightCorner<D, D>().diagonal().setConstant(dt_s);
    return F;
  }

  /// Q of the exact discretisation (see the file comment).
  Matrix noise() const {
    const double dt2 = dt_s * dt_s;
    Matrix Q = Matrix::Zero();
    Q.template topLeftCorner<D, D>().diagonal().setConstant(q_m2ps3 * dt2 * dt_s / 3.0);
    Q.template topRightCorner<D, D>().diagonal().setConstant(q_m2ps3 * dt2 / 2.0);
    Q.template bottomLeftCorner<D, D>().diagonal().setConstant(q_m2ps3 * dt2 / 2.0);
    Q.template bottomRightCorner<D, D>().diagonal().setConstant(q_m2ps3 * dt_s);
    return Q;
  }
};

using ConstantVelocity2D = ConstantVelocity<2>;
using ConstantVelocity3D = ConstantVelocity<3>;

}  // namespace uwb::model
