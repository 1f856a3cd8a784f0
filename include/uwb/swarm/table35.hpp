/// @file table35.hpp
/// The two Monte Carlo simulations of thesis 3.3.3, Table 3.5, as seeded trial runners.
///
///  (a) Uncertain infrastructure positions: the UAVs at their true positions (the mission's
///      start geometry), the broadcast estimates p_hat_i = p_i + eta_i with eta_i i.i.d.
///      N(mu_eta [1, 1]^T, sigma_eta^2 I_2); the ground entity's DTDoA differences simulated at
///      the TRUE positions and solved at the broadcast ones (ground_fix.hpp).
///  (b) Uncertain ranges: a mission (mission.hpp) with ranging errors N(mu_rho, sigma_rho^2),
///      run for `epochs` epochs (so that both groups have moved and the roles have swapped);
///      the UAVs' errors p_hat_i - p_i and the ground entity's fix error at the last epoch.
///      The ground entity sits at the swarm's true centroid at that epoch plus `ground_offset_m`.
///
/// Errors are estimate - truth (p_hat = p + eta, thesis notation). Determinism: trial k draws
/// from Rng(mix_seed(seed, k)) only, so results do not depend on chunking or threads, and
/// scenarios that differ only in mu / sigma see the same standard-normal draws.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uwb/swarm/ground_fix.hpp"
#include "uwb/swarm/mission.hpp"

namespace uwb::swarm {

/// Simulation (a).
struct InfraErrorScenario {
  MissionOptions geometry;            ///< start_p and height_m are used
  Vec2 ground_p = Vec2(5, 2.5);       ///< the entity (default: the default swarm's centroid) [m]
  double mu_eta_m = 0;                ///< mu_eta [m]
  double sigma_eta_m = 0.1;           ///< sigma_eta [m] (>= 0)
  GroundFixOptions fix;               ///< reference UAV, ground height, toa sigma

  std::string validate() const;
};

/// One trial's ground fix error.
struct GroundTrial {
  Vec2 error_m = Vec2::Zero();        ///< p_hat_T - p_T [m]
  SolveStatus status = SolveStatus::kInvalidInput;
  bool usable() const { return uwb::usable(status); }
};

/// Trials [first, first + count) of (a). Precondition: sc valid, count >= 0.
std::vector<GroundTrial> run_infra_error_trials(const InfraErrorScenario& sc, std::uint64_t seed,
                                                std::int64_t first, std::int64_t count);

/// Simulation (b).
struct RangingScenario {
  MissionOptions mission;             ///< range_bias_m / range_sigma_m are mu_rho / sigma_rho;
                                      ///< estimator.sigma_rho_m is set to range_sigma_m
                                      ///< (floored at 1 mm) unless keep_estimator_sigma
  bool keep_estimator_sigma = false;
  int epochs = 60;                    ///< epochs after l = 0 (default: swaps at l = 7, 47)
  Vec2 ground_offset_m = Vec2(1, 0.5);  ///< the entity from the swarm's true centroid [m]
  GroundFixOptions fix;

  std::string validate() const;
  /// The mission options the trials actually run (estimator sigma as above).
  MissionOptions effective_mission() const;
};

/// One trial of (b): every UAV's error and the entity's at the last epoch.
struct RangingTrial {
  std::vector<Vec2> uav_error_m;      ///< q errors p_hat_i - p_i [m]
  GroundTrial ground;
  SolveStatus infra_status = SolveStatus::kOk;  ///< the worst non-usable status over epochs,
                                                ///< else kOk / kMaxIterations
  int swaps = 0;
  bool usable() const { return uwb::usable(infra_status) && ground.usable(); }
};

/// Trials [first, first + count) of (b). Precondition: sc valid, count >= 0.
std::vector<RangingTrial> run_ranging_trials(const RangingScenario& sc, std::uint64_t seed,
                                             std::int64_t first, std::int64_t count);

/// Mean and (sample) standard deviation of a set of 2-D errors, per axis.
struct AxisStats {
  std::int64_t n = 0;
  Vec2 mean_m = Vec2::Zero();
  Vec2 sd_m = Vec2::Zero();
};

/// Accumulates in the order given (so the result is identical for any thread count).
AxisStats axis_stats(const std::vector<Vec2>& e);

}  // namespace uwb::swarm
