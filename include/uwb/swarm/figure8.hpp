/// @file figure8.hpp
/// The dynamic validation of thesis Figs 3.23-3.24: q = 6 UAVs move along straight lines,
/// alternating hover / move roles (a mission, mission.hpp), while a ground entity follows a
/// figure-8 and fixes itself by DTDoA from the UAVs' broadcast estimates at every epoch.
///
/// Our choices (the thesis shows the trajectories only as a figure): the 8 is Gerono's
/// lemniscate x = a_x sin(w t), y = a_y sin(w t) cos(w t), w = 2 pi / period, around a centre
/// that starts at the swarm's start centroid plus `centre_offset_m` and advances with the
/// swarm's mean velocity (half the moving group's velocity: one group moves at a time), so the
/// swarm "follows the ground entity" as in the thesis. "5000 repeated measurements" are
/// `runs` x `epochs` fixes (default 50 x 100): each run a fresh mission seeded
/// mix_seed(seed, run), all fixes pooled in the histograms.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/histogram.hpp"
#include "uwb/swarm/ground_fix.hpp"
#include "uwb/swarm/mission.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwb::swarm {

/// Settings, with defaults (mu_rho = sigma_rho = 0.5 m as in Fig. 3.24).
struct Figure8Options {
  MissionOptions mission = figure8_mission();
  int epochs = 100;                     ///< epochs per run after l = 0
  int runs = 50;                        ///< independent runs
  Vec2 centre_offset_m = Vec2(0, 0);    ///< the 8's centre from the swarm's start centroid [m]
  double amplitude_x_m = 8;             ///< a_x [m]
  double amplitude_y_m = 4;             ///< a_y [m]
  double period_s = 50;                 ///< one full 8 [s]
  GroundFixOptions fix;

  /// The mission defaults with mu_rho = sigma_rho = 0.5 m (estimator sigma 0.5 m).
  static MissionOptions figure8_mission();
  std::string validate() const;
};

/// The entity's true planar position at time t for a mission starting at `start_p`.
Vec2 figure8_position(const Figure8Options& o, double t_s);

/// One epoch of one run.
struct Figure8Epoch {
  int run = 0;
  int epoch = 0;
  double t_s = 0;
  Vec2 truth = Vec2::Zero();       ///< entity, true [m]
  Vec2 estimate = Vec2::Zero();    ///< entity, fix [m]
  SolveStatus status = SolveStatus::kInvalidInput;  ///< the fix's
  int swaps = 0;                   ///< role swaps so far
  int hovering_group = 0;
  relative::Points<2> uav_truth;     ///< 2 x q [m]
  relative::Points<2> uav_estimate;  ///< 2 x q [m]
  Vec2 error() const { return estimate - truth; }
};

/// Runs one run (epochs 0..epochs, the fix at each). Precondition: o valid, run >= 0.
std::vector<Figure8Epoch> run_figure8(const Figure8Options& o, std::uint64_t seed, int run);

/// Fig. 3.24's numbers: every fix after l = 0 of the runs given, pooled in run order.
struct Figure8Summary {
  std::int64_t fixes = 0;       ///< fixes after l = 0
  std::int64_t failed = 0;      ///< of them, not usable
  double swaps_per_run = 0;     ///< role swaps at the last epoch, mean over runs
  AxisStats error_m;            ///< p_hat_T - p_T over the usable fixes [m] (n = usable)
  double median_m = 0, p95_m = 0;  ///< type-7 quantiles of |p_hat_T - p_T| [m]
  /// The histograms' half width: the 99.5 % quantile of |e_x|, |e_y| rounded up to 0.1 m
  /// (at least 0.1 m; 1 m without fixes).
  double hist_hi_m = 1;
  Histogram ex_hist, ey_hist;   ///< of e_x, e_y over [-hist_hi_m, hist_hi_m)
  std::vector<Vec2> errors_m;   ///< the usable fixes' errors, in run and epoch order
};

/// Summarizes runs of run_figure8 (each with at least one epoch); histograms of `bins` bins.
Figure8Summary summarize_figure8(std::span<const std::vector<Figure8Epoch>> runs, int bins = 60);

}  // namespace uwb::swarm
