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

#include <array>
#include <cstdint>
#include <functional>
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

// ---- the table ------------------------------------------------------------------------------

/// Table 3.5's cases [mm]: (a) mu_eta x sigma_eta; (b) (mu_rho, sigma_rho) (the thesis's last two
/// column groups carry no mu_rho label; we read them as mu_rho = 500 mm).
inline constexpr std::array<double, 3> kTable35MuEta_mm = {0, 500, 1000};
inline constexpr std::array<double, 4> kTable35SigmaEta_mm = {100, 300, 700, 1500};
inline constexpr std::array<std::array<double, 2>, 4> kTable35Rho_mm = {
    {{0, 100}, {0, 500}, {500, 100}, {500, 500}}};

struct Table35Options {
  std::int64_t trials = 5000;  ///< trials per case (>= 2)
  std::uint64_t seed = 1;
  /// Per-UAV DTDoA arrival sigma [m] (> 0); default from the DTDoA model, 5 slots (~0.135 m).
  double toa_sigma_m = dtdoa_toa_sigma_m(sync::DtdoaEstimatorSpec{}, 5);
  int epochs = 60;             ///< epochs per mission in (b) (>= 1)

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// How the trials run: each returns trials [0, n) of its scenario in order. Empty: serially on
/// the calling thread (run_infra_error_trials / run_ranging_trials with the options' seed). A
/// caller with a thread pool passes chunked runners; the table does not depend on them.
struct Table35Runners {
  std::function<std::vector<GroundTrial>(const InfraErrorScenario&, std::int64_t n)> infra;
  std::function<std::vector<RangingTrial>(const RangingScenario&, std::int64_t n)> ranging;
};

/// One row: (a) the ground entity for one (mu_eta, sigma_eta); (b) one entity (p1..p6 or T)
/// for one (mu_rho, sigma_rho). Errors estimate - truth in mm, over the usable trials.
struct Table35Row {
  std::string part;     ///< "a" or "b"
  std::string entity;   ///< "T" (ground entity) or "p1".."p6"
  double mu_mm = 0;     ///< mu_eta (a) or mu_rho (b) [mm]
  double sigma_mm = 0;  ///< sigma_eta (a) or sigma_rho (b) [mm]
  int group = 0;        ///< (a): index into kTable35MuEta_mm; (b): into kTable35Rho_mm
  int index = 0;        ///< (a): into kTable35SigmaEta_mm; (b): 0..5 the UAVs, 6 the entity
  AxisStats error_mm;   ///< n = usable trials
  std::int64_t trials = 0;
};

struct Table35 {
  std::vector<Table35Row> rows;  ///< (a) by mu then sigma, then (b) by case then entity
  /// The thesis's findings checked on ours: (a) a bias mu_eta moves the fix by mu_eta on both
  /// axes (within 10 %) and leaves the precision (|sd|) unchanged (within 10 %); (b) sigma_rho
  /// 500 mm gives a wider ground-entity error than 100 mm (mu_rho = 0).
  bool bias_moves_fix = true;
  bool precision_unchanged = true;
  bool wider_with_sigma_rho = true;

  /// The row, or nullptr.
  const Table35Row* find(const std::string& part, const std::string& entity, double mu_mm,
                         double sigma_mm) const;
};

/// Runs the 16 cases (12 of (a), 4 of (b)). Throws std::invalid_argument naming a bad option.
Table35 table35(const Table35Options& o, const Table35Runners& run = {});

}  // namespace uwb::swarm
