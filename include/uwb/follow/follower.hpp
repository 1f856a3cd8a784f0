/// @file follower.hpp
/// The follower's on-board loop of thesis 3.1.1: ranges -> leader fix -> relative Kalman filter
/// (3.6) -> desired point p_d behind the leader (Fig. 3.4) -> velocity set-point, with the stop
/// rule. Pure computation: the caller feeds the radios' ranges and the flight controller's own
/// pose, and sends the returned set-point to the flight controller.
///
/// Frames. <U> is the UAV frame of anchor_triangle.hpp (X_u forward, Y_u right, Z_u down). The
/// odometry frame <O> is a local level frame with Z down too (e.g. north-east-down): the UAV's
/// pose is p_o = [x, y] and yaw psi, positive clockwise seen from above, so that a vector v_u
/// in <U> is Rot(psi) v_u in <O>. Any other level frame with Z down works: only differences
/// between consecutive poses are used.
///
/// One step (`step()`), once every anchor has `repeats` ranges since the last step:
///  1. the fix: locate_leader with the m_i = `repeats` ranges of each anchor and z = h (h =
///     the UAV's height above the leader's tag, given by the caller);
///  2. predict, eq. (3.6): model::RelativeMotion2D with dt = time since the last step,
///     dyaw = psi_k - psi_{k-1}, Q = (v_m dt)^2 I, and (extension, `predict_motion`) the input
///     s_k - v_leader dt: the UAV's own displacement over the step from the odometry, less the
///     leader's estimated displacement, so that neither motion is left to the noise;
///  3. update with the fix as a position measurement of covariance R (`fix_cov_m2`, from a
///     Monte Carlo of the fix error as in 3.1.2; or each fix's own solver covariance), gated by
///     the filter's chi-square gate and re-open rule; P_0 = R at the first fix (thesis);
///  4. the leader's velocity in <U> from two consecutive estimates (Fig. 3.4): with the UAV's
///     motion removed, p_{f,k+1} - C_k (p_{f,k} - s_k) is the leader's own displacement over
///     the step; optionally smoothed (`velocity_smoothing_s`, 0 = the thesis's raw difference);
///  5. p_d = p_f - d* u, u the leader's direction of motion (the line of sight when the leader
///     is slower than `min_leader_speed_mps`, where its direction is noise);
///  6. set-point v = k_p p_d + v_leader (thesis: "approach p_d plus the estimated target
///     velocity"), saturated at `max_speed_mps`; zero when the detected distance |p_f| is
///     smaller than d* (thesis: "the UAV stops"); a yaw rate k_yaw * bearing that turns the
///     UAV towards the leader ("a change of direction can be entirely devoted to the yaw").
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/types.hpp"
#include "uwb/filter/kalman_filter.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/filter/update.hpp"
#include "uwb/follow/leader_fix.hpp"
#include "uwb/model/range_model.hpp"

namespace uwb::follow {

struct FollowerOptions {
  int repeats = 5;                   ///< m_i ranges per anchor per fix (thesis 3.1.2: 5); >= 1
  LeaderMethod method = LeaderMethod::kGaussNewton;  ///< LLS (3.4) or NLLS (3.5)
  double desired_distance_m = 2.0;   ///< d* [m]; > 0
  double speed_bound_mps = 2.0;      ///< v_m of Q in (3.6) (thesis: 2.0 m/s); > 0
  double max_speed_mps = 2.0;        ///< the UAV's set-point limit (thesis: v_m); > 0
  /// R [m^2] of the fix in the KF. Default: the thesis's Monte-Carlo value (3.1.2); callers
  /// should pass their own (`fix_error_covariance` in fix_error.hpp). Symmetric positive definite.
  Mat2 fix_cov_m2 = (Mat2() << 0.627, 0.001, 0.001, 0.630).finished();
  bool use_solver_cov = false;       ///< use each fix's own covariance instead of R
  /// Predict with the UAV's displacement (odometry) and the leader's estimated velocity:
  /// p_{k+1} = C_k (p_k - s_k + v_leader dt) (extension); false is (3.6) as printed.
  bool predict_motion = true;
  double gain_per_s = 1.0;           ///< k_p of the set-point [1/s]; >= 0
  double yaw_gain_per_s = 1.5;       ///< k_yaw [1/s]; >= 0
  double max_yaw_rate_rps = 1.0;     ///< [rad/s]; > 0
  double min_leader_speed_mps = 0.3; ///< slower: p_d on the line of sight [m/s]; >= 0
  /// Extension of the stop rule: when closer than d*, back away along the line of sight at
  /// this gain times the shortfall (d* - |p_f|) [1/s]; 0 (default) only stops, as the thesis.
  double retreat_gain_per_s = 0;
  double velocity_smoothing_s = 0.5; ///< time constant of the leader-velocity average [s]; >= 0
  double max_gap_s = 1.0;            ///< a longer gap between steps restarts the filter; > 0
  filter::KalmanOptions kalman;      ///< gate and re-open rule of the KF

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// The flight controller's own pose in the odometry frame <O> (Z down, see the file comment).
struct UavPose {
  Vec2 p_m = Vec2::Zero();  ///< [m]
  double yaw_rad = 0;       ///< psi, clockwise from above [rad]
};

/// What one step produced. All vectors are in <U> at the step's time.
struct FollowerStep {
  double t = 0;                          ///< [s]
  LeaderFix fix;                         ///< this step's trilateration
  filter::UpdateStatus update = filter::UpdateStatus::kInvalidInput;
  bool tracking = false;                 ///< the filter has an estimate (else all zero below)
  bool restarted = false;                ///< the filter (re)started at this fix
  Vec2 uav_p_leader = Vec2::Zero();      ///< KF estimate p_f [m]
  Mat2 cov_m2 = Mat2::Zero();            ///< its covariance P
  Vec2 leader_v_mps = Vec2::Zero();      ///< the leader's estimated velocity [m/s]
  Vec2 uav_p_desired = Vec2::Zero();     ///< p_d [m]
  Vec2 v_cmd_mps = Vec2::Zero();         ///< velocity set-point [m/s]
  double yaw_rate_cmd_rps = 0;           ///< yaw-rate set-point, clockwise from above [rad/s]
  bool stopped = false;                  ///< the stop rule held the UAV (|p_f| < d*); with
                                         ///< retreat_gain_per_s > 0 it backs away instead
};

struct FollowerCounters {
  std::uint64_t steps = 0;     ///< steps taken
  std::uint64_t bad_fixes = 0; ///< fixes with an unusable status (the filter only predicted)
  std::uint64_t gated = 0;     ///< fixes the gate held out
  std::uint64_t reopened = 0;  ///< re-opens after a run of gated fixes
  std::uint64_t restarts = 0;  ///< (re)starts: the first good fix, and after a gap
  std::uint64_t stops = 0;     ///< steps where the stop rule held the UAV
  std::uint64_t dropped_ranges = 0;  ///< non-finite ranges or unknown anchors, not used
};

class Follower {
 public:
  /// `uav_p_anchor[i]` the anchors in <U>, `models` one per anchor (or one for all), as in
  /// locate_leader. Preconditions (UWB_CHECK): valid options, >= 3 anchors, 1 or n models.
  Follower(std::vector<Vec3> uav_p_anchor, std::vector<model::RangeModel> models,
           FollowerOptions opts = {});

  /// One range of anchor `anchor` (index into the anchors). Unknown indices and non-finite
  /// ranges are counted in `dropped_ranges` and ignored.
  void add_range(int anchor, double range_m);
  /// True when every anchor has at least `repeats` ranges since the last step.
  bool ready() const noexcept;
  /// One step at time `t` (see the file comment) with the UAV's pose and its height above the
  /// leader's tag `height_m` (h of the z = h projection). Clears the collected ranges.
  /// Preconditions: t finite and not before the previous step, height_m finite and >= 0.
  FollowerStep step(double t, const UavPose& pose, double height_m);

  bool initialised() const noexcept { return initialised_; }
  const FollowerCounters& counters() const noexcept { return counters_; }
  const FollowerOptions& options() const noexcept { return opts_; }
  std::span<const Vec3> anchors() const noexcept { return anchors_; }

 private:
  void control(FollowerStep& out) const;

  std::vector<Vec3> anchors_;
  std::vector<model::RangeModel> models_;
  FollowerOptions opts_;
  std::vector<std::vector<double>> ranges_;
  filter::KalmanFilter<2> kf_;
  bool initialised_ = false;
  double t_last_ = 0;
  UavPose pose_last_;
  Vec2 leader_v_ = Vec2::Zero();
  FollowerCounters counters_;
};

}  // namespace uwb::follow
