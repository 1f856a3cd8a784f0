/// @file controlled_trajectory.hpp
/// A body moved by velocity set-points instead of a script: the closed-loop follower of thesis
/// 3.1 (a velocity-limited point mass with yaw, as a multicopter's velocity controller looks
/// from outside). The flight dynamics, per integration step h:
///
///     a   = clamp_norm((v_cmd - v) / tau, a_max)        (first-order velocity response)
///     v  <- v + a h,  |v_xy| <= v_max,  |v_z| <= v_max
///     p  <- p + v h + a h^2 / 2                          (exact for piecewise-constant a)
///     yaw_rate = clamp(yaw_rate_cmd, +-yaw_rate_max),  yaw <- yaw + yaw_rate h
///
/// Set-points arrive with `command(t_apply, ...)` and act from the first step starting at or
/// after t_apply. The motion is integrated lazily, only as far as someone asks (`at(t)`), so a
/// controller that reacts to the simulated radios can steer the body while the simulator runs:
/// positions are a pure function of time for every t up to the integration horizon, and a
/// set-point for an instant the body has already been integrated past is a logic error (thrown,
/// since it would change a past that was already observed). A controller with a latency longer
/// than the simulator's look-ahead (a frame's airtime, a TWR slot) never trips it.
///
/// Not thread-safe: one simulation at a time.
#pragma once

#include <vector>

#include "uwb/sim/trajectory.hpp"

namespace uwb::sim {

struct PointMassParams {
  double v_max_mps = 2.0;         ///< speed limit, horizontal and vertical [m/s]; > 0
  double a_max_mps2 = 4.0;        ///< acceleration limit [m/s^2]; > 0
  double tau_s = 0.3;             ///< velocity response time constant [s]; > 0
  double yaw_rate_max_rps = 1.5;  ///< [rad/s]; > 0
  double step_s = 1e-3;           ///< integration step h [s]; in (0, 0.1]
};

/// Throws std::invalid_argument naming the field ("tau_s: must be > 0").
void validate(const PointMassParams& p);

class ControlledTrajectory final : public Trajectory {
 public:
  /// Starts at rest at `start.p` with yaw `start.yaw_rad` (the velocities of `start` are used
  /// as the initial velocity and yaw rate, and as the first set-point).
  ControlledTrajectory(const Pose& start, const PointMassParams& params);

  /// Velocity set-point (site frame) and yaw-rate set-point (about +z) from t_apply on.
  /// Throws std::logic_error when t_apply is before the integration horizon, or when t_apply
  /// is before the previous set-point's; std::invalid_argument for non-finite values.
  void command(double t_apply, const Vec3& v_cmd_mps, double yaw_rate_cmd_rps);

  Pose at(double t) const override;
  Vec3 position(double t) const override { return at(t).p; }

  /// The time up to which the motion is fixed (integrated).
  double horizon() const noexcept;
  const PointMassParams& params() const noexcept { return params_; }

 private:
  struct Sample {
    Pose pose;    // at the start of the step; pose.a is the step's acceleration
  };
  struct Command {
    double t;
    Vec3 v;
    double yaw_rate;
  };
  void integrate_to(double t) const;

  PointMassParams params_;
  mutable std::vector<Sample> samples_;  // samples_[k] at t = k h
  std::vector<Command> commands_;
  mutable std::size_t next_command_ = 0;  // first command not yet in force
  mutable Command current_{};
};

}  // namespace uwb::sim
