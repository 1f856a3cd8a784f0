/// @file follow_loop.hpp
/// The closed-loop leader-follower simulation of thesis 3.1: the radio simulator runs the
/// scenario's DS-TWR between the leader's tag and the UAV's three anchors; every range goes to
/// the on-board follow::Follower; its velocity and yaw-rate set-points steer the UAV, a
/// ControlledTrajectory (velocity-limited point mass with yaw), with a controller latency; the
/// anchors ride on the UAV, so the next ranges come from where the UAV has flown.
///
/// The scenario is an ordinary one (docs/scenarios.md) with a TWR protocol, a body for the UAV
/// carrying the anchors and a tag for the leader (e.g. scenarios/leader-follower.yaml); the
/// UAV body's scripted trajectory only gives the start pose (its pose at t = 0) and is replaced.
///
/// Frames: the simulator's site frame is z up with yaw counter-clockwise; the follower works in
/// <U> (X forward, Y right, Z down) and a Z-down odometry frame (follower.hpp). A mounting
/// offset [x, y, z] (body frame, y left, z up) is the anchor [x, -y, -z] in <U>.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/follow/follower.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/sim/controlled_trajectory.hpp"
#include "uwb/sim/scenario.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwb::sim {

struct FollowLoopOptions {
  std::string uav = "uav";            ///< body that carries the anchors
  std::string leader_tag;             ///< tag the follower ranges to (empty: the only tag)
  follow::FollowerOptions follower;   ///< the on-board loop
  /// Calibration of the UAV's anchors (in anchor order, or one for all): the bias and sigma of
  /// eq. (3.2) the follower compensates. Empty: uncompensated (zero bias, 0.1 m sigma).
  std::vector<model::RangeModel> models;
  PointMassParams dynamics;           ///< the UAV's flight dynamics
  double command_latency_s = 0.02;    ///< set-point to motion [s]; > the simulator look-ahead
  /// Height of the leader's tag above the floor (site.floor_z) the follower assumes for the
  /// z = h projection: h = UAV height - this. 0 is the thesis's "tag on the ground".
  double assumed_tag_height_m = 0;
  /// R of the follower's KF from a Monte Carlo of this rig's fix error (thesis 3.1.2, the
  /// issue's "R from a Monte-Carlo estimate"): with this many trials (> 0) run_follow_loop
  /// replaces follower.fix_cov_m2 by follow::fix_error_covariance for b = the anchors' mean
  /// distance from the UAV centre, h = the UAV's start height above the assumed tag plane, the
  /// leader ahead (bearing within +-30 deg of X_u) at d* to d* + 1 m, the calibration's models as
  /// both the radios and the compensation, and the follower's m_i and method; seeded from the
  /// run's seed. 0 keeps follower.fix_cov_m2.
  std::int64_t fix_cov_trials = 0;
  /// A step is taken when every anchor has m_i ranges, or at the latest this long after the
  /// previous one (with what arrived; too few gives an unusable fix and a prediction) [s].
  double fix_timeout_s = 0.5;
  std::optional<std::uint64_t> seed;  ///< overrides the scenario's seed
  std::function<void(double t)> progress;
  /// Every record the simulator emits (ranges, twr, truth of the flown UAV, imu), in order.
  std::function<void(const Record&)> on_record;

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// One follower step, with the truth beside it.
struct FollowLoopStep {
  follow::FollowerStep step;     ///< what the UAV computed (in <U>)
  Vec3 uav_p = Vec3::Zero();     ///< UAV position, site frame [m]
  double uav_yaw_rad = 0;        ///< site frame (counter-clockwise)
  Vec3 leader_p = Vec3::Zero();  ///< the leader tag's true position, site frame [m]
  Vec2 true_uav_p_leader = Vec2::Zero();  ///< the tag's true [x, y] in <U> [m]
  double true_distance_m = 0;    ///< horizontal UAV-tag distance [m]
  int ranges_used = 0;           ///< ranges that went into the fix
};

struct FollowLoopResult {
  std::vector<FollowLoopStep> steps;
  std::vector<std::string> anchor_ids;        ///< in the follower's anchor order
  std::vector<Vec3> uav_p_anchor;             ///< the anchors in <U>
  std::string leader_tag;
  Mat2 fix_cov_m2 = Mat2::Zero();             ///< R the follower used
  follow::FollowerCounters counters;
  SimStats stats;
  std::uint64_t ranges = 0;                   ///< leader-anchor ranges delivered
};

/// The rig a scenario gives the follower: the UAV's anchors (mounted devices with role anchor on
/// the UAV body, in file order) and the leader's tag. Throws std::invalid_argument as
/// run_follow_loop does (everything but the options).
struct FollowRig {
  int uav_body = -1;                      ///< index into Scenario::bodies
  int leader = -1;                        ///< index into Scenario::devices
  std::vector<std::string> anchor_ids;
  std::vector<Vec3> uav_p_anchor;         ///< in <U>
};
FollowRig follow_rig(const Scenario& s, const std::string& uav, const std::string& leader_tag);

/// Runs the closed loop. Throws std::invalid_argument naming what is wrong with the scenario
/// ("bodies: no body 'uav'", "protocol: the follower needs a twr protocol", "devices: the
/// follower needs at least 3 anchors on 'uav'") or the options ("options: command_latency_s:
/// must be > 0").
FollowLoopResult run_follow_loop(Scenario scenario, const FollowLoopOptions& opts);

/// Tracking-error summary over the steps with an estimate at or after `t_from` [s] (the thesis's
/// Fig. 3.10 is the histogram of x - x_f and y - y_f).
struct FollowLoopSummary {
  std::size_t n = 0;                          ///< steps counted
  Vec2 track_mean_m = Vec2::Zero();           ///< mean of (true - KF) per axis [m]
  Vec2 track_sigma_m = Vec2::Zero();          ///< its standard deviation per axis [m]
  double track_rmse_m = 0;                    ///< sqrt(mean |true - KF|^2) [m]
  double track_p95_m = 0;                     ///< 95th percentile of |true - KF| [m]
  double fix_rmse_m = 0;                      ///< same for the raw fixes (usable ones) [m]
  double distance_mean_m = 0, distance_min_m = 0, distance_max_m = 0;  ///< UAV-tag, horizontal
  double stopped_fraction = 0;                ///< steps where the stop rule held the UAV
};
FollowLoopSummary summarize(const FollowLoopResult& r, double t_from = 0);

}  // namespace uwb::sim
