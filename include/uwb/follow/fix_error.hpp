/// @file fix_error.hpp
/// Seeded Monte Carlo of the leader-fix error of thesis 3.1.2 ("Simulation results": Figs 3.6-3.8
/// and the matrix R of the Kalman filter, eq. (3.6)). A trial draws the leader's true position
/// around the UAV, simulates the radios' ranges of eq. (3.2) (true bias beta_i and Gaussian
/// eta_i ~ N(0, sigma_i^2)), runs the on-board estimator `locate_leader` (bias compensation, z = h
/// projection, LLS (3.4) or NLLS (3.5)) N_rep times with m_i ranges per anchor each, and averages
/// the N_rep fixes (Fig. 3.8: "the average position of the target is estimated").
///
/// Scenario assumptions (the thesis's Gazebo set-up is not described beyond b, m_i, N_rep, the
/// bias values and Table 3.1):
///  - The leader's horizontal distance from the UAV centre is uniform in
///    [min_distance_m, max_distance_m] (default 2-4 m, around a follow distance d* of 3 m) and
///    its bearing uniform in [min_bearing_rad, max_bearing_rad) (default the full circle). The
///    full circle matches the thesis's nearly isotropic R (0.627 vs 0.630 m^2, cross term
///    0.001 m^2): for a leader always ahead, the along-track (radial) variance would be far below
///    the cross-track one.
///  - The tag is on the ground plane, z = +h in <U> (Z_u down), and the estimator knows h exactly
///    (the thesis's assumption), unless `tag_elevation_m` lifts it above the ground.
///  - The radios' true models (`radios`) default to Table 3.1 (beta_i and sigma_i) and the
///    estimator's compensation models (`compensation`) to the same, so the bias is removed; an
///    "uncompensated bias" is a radio bias the compensation does not know.
///
/// Determinism: every random draw of trial k comes from a generator seeded with
/// splitmix64(seed, k) only, so a trial's outcome does not depend on which other trials are run,
/// in which order or chunks, or on how many threads run them; and two scenarios that differ only
/// in the estimator (method, compensation, b) see the same leader positions and noise draws.
#pragma once

#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/follow/anchor_triangle.hpp"
#include "uwb/follow/leader_fix.hpp"
#include "uwb/model/range_model.hpp"

namespace uwb::follow {

/// One Monte-Carlo set-up of the leader fix. Defaults: b = 20 cm, h = 1.5 m, leader 2-4 m away on
/// any bearing, m_i = 5, N_rep = 1, Table 3.1 radios fully compensated, NLLS (Gauss-Newton).
struct FixErrorScenario {
  double baseline_m = kThesisBaseline_m;  ///< b [m] (> 0)
  double height_m = 1.5;         ///< h: UAV height above the tag's ground plane [m] (>= 0); also
                                 ///< the estimator's h (a perfect sonar); `fix.height_m` is ignored
  double tag_elevation_m = 0.0;  ///< the tag's true height above the ground [m] (0: thesis)
  double min_distance_m = 2.0;   ///< leader's horizontal distance from the UAV centre, uniform
  double max_distance_m = 4.0;   ///< in [min, max] [m] (min > b, max >= min)
  double min_bearing_rad = -std::numbers::pi;  ///< leader's bearing from X_u towards Y_u,
  double max_bearing_rad = std::numbers::pi;   ///< uniform in [min, max] [rad] (max >= min)
  int repeats = 5;  ///< m_i: ranges per anchor and fix (>= 1)
  int n_rep = 1;    ///< N_rep: fixes per trial, averaged (>= 1)
  /// The simulated radios' true bias beta_i(rho_bar) and sigma_i(rho_bar), eq. (3.2): one model
  /// per anchor or one for all.
  std::vector<model::RangeModel> radios = thesis_radios();
  /// The models `locate_leader` compensates with (one per anchor or one for all).
  std::vector<model::RangeModel> compensation = thesis_radios();
  LeaderFixOptions fix;  ///< the estimator's options (method etc.); height_m is replaced by h

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;

  /// Table 3.1's three anchors as RangeModels (constant beta_i, constant sigma_i).
  static std::vector<model::RangeModel> thesis_radios();
};

/// One Monte-Carlo trial.
struct FixErrorTrial {
  Vec2 uav_p_leader_r = Vec2::Zero();  ///< true p_r = [x, y] in <U> [m]
  Vec2 estimate_r = Vec2::Zero();      ///< mean of the usable fixes of the N_rep [m]
  int n_usable = 0;                    ///< usable fixes among the N_rep
  /// kOk when all N_rep fixes are usable (a fix at kMaxIterations counts as usable), otherwise
  /// the status of the first unusable one (the estimate is then the mean of the others, or the
  /// anchors' centroid when none is usable).
  SolveStatus status = SolveStatus::kInvalidInput;

  /// e = p_r - p_hat_r (thesis: e_x = x - x_hat, e_y = y - y_hat).
  Vec2 error_r() const { return uav_p_leader_r - estimate_r; }
  bool usable() const { return n_usable > 0; }
};

/// Runs trials [first, first + count) of `scenario` with `seed`; element j is trial first + j.
/// Precondition (UWB_CHECK): scenario valid, first >= 0, count >= 0.
std::vector<FixErrorTrial> run_fix_error_trials(const FixErrorScenario& scenario,
                                                std::uint64_t seed, std::int64_t first,
                                                std::int64_t count);

/// Empirical statistics of the fix error over the trials with at least one usable fix.
struct FixErrorStats {
  std::int64_t trials = 0;    ///< trials given
  std::int64_t usable = 0;    ///< trials used (at least one usable fix)
  double mean_error_m = 0;    ///< mean of ||e|| (Figs 3.6, 3.7)
  double rms_error_m = 0;     ///< sqrt(mean ||e||^2)
  Vec2 mean_e_m = Vec2::Zero();  ///< E{e} [m]
  /// R = E{e e^T} with e = [e_x - E e_x, e_y - E e_y] (thesis, after Fig. 3.8): the sample
  /// covariance (n - 1 normalisation) [m^2]; zero with fewer than two usable trials.
  Mat2 cov_m2 = Mat2::Zero();
};

/// Statistics of given trials (summed in the order given, so the same trials give bit-identical
/// results however they were computed).
FixErrorStats summarize_fix_error(std::span<const FixErrorTrial> trials);

/// run_fix_error_trials(scenario, seed, 0, trials) then summarize_fix_error. trials >= 1.
FixErrorStats fix_error_stats(const FixErrorScenario& scenario, std::int64_t trials,
                              std::uint64_t seed);

/// The Monte-Carlo estimate of R, the 2x2 covariance of the fix error [m^2], for the Kalman
/// filter's measurement model (thesis 3.1.1 "Kalman filter for tracking", 3.1.2 after Fig. 3.8).
inline Mat2 fix_error_covariance(const FixErrorScenario& scenario, std::int64_t trials,
                                 std::uint64_t seed) {
  return fix_error_stats(scenario, trials, seed).cov_m2;
}

}  // namespace uwb::follow
