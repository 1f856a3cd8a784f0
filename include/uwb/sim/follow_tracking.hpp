/// @file follow_tracking.hpp
/// The table of thesis Fig. 3.10 (`uwbkit study follow-tracking`): the Kalman filter's tracking
/// error x - x_f, y - y_f of the closed leader-follower loop (follow_loop.hpp), pooled over
/// seeded runs of three leaders:
///  - kScenarioPath: the scenario's own leader path (scenarios/leader-follower.yaml: 90- and
///    135-degree turns);
///  - kWalker: the simulator's walking model (make_walker: 1.2 m/s, heading noise 1 rad/s^0.5,
///    a fresh random path per seed, 3 m inside the site's bounds), the UAV starting 2.5 m behind;
///  - kWalkerRetreat: the same walker with the follower's retreat extension
///    (FollowerOptions::retreat_gain_per_s).
/// Every run uses Table 3.1's radios as its calibration, R of the KF by a Monte Carlo of the
/// rig's fix error, and depends only on its seed; a caller that wants threads runs
/// run_follow_tracking for each seed on its own threads and hands the results, in seed order,
/// to follow_tracking_row. Order statistics are type-7 quantiles (uwb/core/stats.hpp). No I/O.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "uwb/core/histogram.hpp"
#include "uwb/sim/follow_loop.hpp"

namespace uwb::sim {

enum class TrackingLeader { kScenarioPath, kWalker, kWalkerRetreat };

struct FollowTrackingOptions {
  double duration_s = 120;            ///< simulated seconds per run (> from_s)
  double from_s = 5;                  ///< steps scored from this time [s]
  std::int64_t fix_cov_trials = 4000; ///< Monte-Carlo trials of R (FollowLoopOptions)
  double retreat_gain_per_s = 2.0;    ///< kWalkerRetreat's retreat gain [1/s]
  /// Fig. 3.10's histograms: `hist_bins` bins over [-hist_half_width_m, +hist_half_width_m).
  double hist_half_width_m = 0.6;
  int hist_bins = 60;

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// The scenario with the leader (body "leader" and the devices it carries) on the walking model
/// seeded from `seed`, and the UAV (body "uav") standing 2.5 m behind its start, facing its
/// heading. Throws std::invalid_argument when the scenario lacks either body.
Scenario with_walker(Scenario s, std::uint64_t seed);

/// One closed-loop run of `leader` with `seed`. Throws std::invalid_argument as
/// run_follow_loop and with_walker do.
FollowLoopResult run_follow_tracking(const Scenario& base, TrackingLeader leader,
                                     const FollowTrackingOptions& o, std::uint64_t seed);

/// The KF's tracking errors true - estimate in <U> [m] of the steps with an estimate at or after
/// `t_from` [s], in step order (Fig. 3.10's samples; FollowLoopSummary summarizes the same).
std::vector<Vec2> tracking_errors(const FollowLoopResult& r, double t_from);

/// One row of the table: runs of one leader pooled (in the order given).
struct FollowTrackingRow {
  std::size_t steps = 0;              ///< steps scored, all runs
  Vec2 mean_m = Vec2::Zero();         ///< mean of (true - KF) per axis [m]
  Vec2 sd_m = Vec2::Zero();           ///< sample sd per axis [m]
  double rmse_m = 0;                  ///< sqrt(mean |true - KF|^2) [m]
  double p95_m = 0;                   ///< 95 % quantile of |true - KF| [m]
  double distance_mean_m = 0;         ///< UAV-leader horizontal distance over the scored steps
  double distance_p5_m = 0, distance_p95_m = 0;
  std::vector<FollowLoopSummary> runs;  ///< summarize(run, from_s) per run
  Histogram ex_hist, ey_hist;         ///< of x - x_f and y - y_f
};

FollowTrackingRow follow_tracking_row(std::span<const FollowLoopResult> runs,
                                      const FollowTrackingOptions& o);

}  // namespace uwb::sim
