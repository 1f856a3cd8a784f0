/// @file relative_motion.hpp
/// The leader-follower relative-motion model of thesis eq. (3.6) (section 3.1.1, "Kalman filter
/// for tracking"): the leader's planar position p_f = [x, y] [m] in the follower UAV's frame <U>
/// stays put between steps except for the UAV's change of yaw, which rotates it:
///     p_{f,k+1} = C_k p_{f,k} + eps_k,
///     C_k = [cos(theta_{k-1} - theta_k)  -sin(theta_{k-1} - theta_k);
///            sin(theta_{k-1} - theta_k)   cos(theta_{k-1} - theta_k)],
///     eps_k ~ N(0, Q),  Q = (v_m dt)^2 I,  v_m = 2.0 m/s the speed bound of a walking human.
/// The thesis initialises P_0 = R (the covariance of the trilateration fix that starts it).
///
/// Assumptions where the thesis is terse:
///  - Yaw sign. We take `dyaw_rad` = theta_k - theta_{k-1} (the UAV's yaw increment over the
///    step, known from the flight controller) and C = Rot(-dyaw_rad), which is the thesis's C_k:
///    a point fixed in the world turns by -dyaw in the frame of a body that turned by +dyaw.
///    The thesis indexes the increment as that of the step before (theta_{k-1} - theta_k); we
///    read it as "the latest known increment", the same rotation with one index shift.
///  - Q. The thesis uses (v_m dt)^2 although both the UAV and the leader move at up to v_m, so
///    the relative speed can reach 2 v_m; we keep the thesis's Q (set v_max_mps = 4.0 for the
///    conservative bound). dt is the KF step, "tens of milliseconds" in the thesis.
///  - Translation. (3.6) has no input: the UAV's own translation is left to eps. As an
///    extension, `uav_step_m` (the UAV's displacement over the step, in the frame <U> at the
///    start of the step; default zero, which is exactly (3.6)) is subtracted before rotating:
///    p_{k+1} = C (p_k - uav_step_m). It does not change the Jacobian.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace uwb::model {

struct RelativeMotion2D {
  static constexpr int kDim = 2;
  using State = Eigen::Vector2d;
  using Matrix = Eigen::Matrix2d;

  /// The thesis's speed bound v_m for a walking leader [m/s] (3.1.1).
  static constexpr double kThesisSpeedBound_mps = 2.0;

  double dt_s = 0.05;                         ///< KF step delta_t [s]; >= 0
  double dyaw_rad = 0;                        ///< UAV yaw increment theta_k - theta_{k-1} [rad]
  double v_max_mps = kThesisSpeedBound_mps;   ///< v_m of Q [m/s]; >= 0
  Eigen::Vector2d uav_step_m = Eigen::Vector2d::Zero();  ///< extension, see the file comment

  /// C_k of eq. (3.6).
  Matrix transition() const {
    const double c = std::cos(-dyaw_rad), s = std::sin(-dyaw_rad);
    Matrix C;
    C << c, -s, s, c;
    return C;
  }

  /// Eq. (3.6) without eps: C (p - uav_step_m); J_f_x (when given) = C.
  State predict(const State& p, Matrix* J_f_x = nullptr) const {
    const Matrix C = transition();
    if (J_f_x) *J_f_x = C;
    return C * (p - uav_step_m);
  }

  /// Q of eq. (3.6): (v_m dt)^2 I.
  Matrix noise() const {
    const double s = v_max_mps * dt_s;
    return (s * s) * Matrix::Identity();
  }
};

}  // namespace uwb::model
