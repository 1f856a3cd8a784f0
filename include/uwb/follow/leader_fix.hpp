/// @file leader_fix.hpp
/// The leader's position in the follower UAV's frame <U> from the ranges of the UAV's anchors to
/// the leader's tag (thesis 3.1.1, "Leader positioning solutions").
///
/// Steps, each reusing an existing piece:
///  1. Bias compensation, eq. (3.2) -> (3.1): every range of anchor i goes through anchor i's
///     model::RangeModel (calibrated as in 3.1.2, see calibration.hpp), which also gives its sigma.
///  2. The conservative z = h projection of 3.1.1: the tag's z in <U> (Z_u down) is not
///     observable with three coplanar anchors, so it is set to h, the UAV's height above the
///     ground (from a sonar/barometer), i.e. the tag is assumed on the ground plane. The planar
///     unknowns p_r = [x, y] are solved with the full 3-D ranges and z fixed to h
///     (solve::Options{dim = 2, known_height_m = h}). Taking z = h where the tag really is
///     higher makes the leader appear closer than it is (thesis: tilde p* = [x - dx, y - dy, 0]).
///  3. LLS, eq. (3.4) (solve::solve_linear), or NLLS, eq. (3.5), by Gauss-Newton started from
///     the LLS solution (solve::solve_gauss_newton, the thesis's choice: "a couple of
///     iterations") or by Levenberg-Marquardt (solve::solve_levenberg_marquardt).
///
/// Repeated measurements: with m_i ranges per anchor the thesis puts every rho_{i,j} in the
/// sums of (3.3) and (3.5) (text after (3.5)); we do the same by default, passing every repeat as
/// its own solve::RangeObs. `LeaderFixOptions::average_repeats` instead averages each anchor's
/// corrected ranges first (one observation per anchor, sigma / sqrt(m_i)); for NLLS with equal
/// sigmas this gives the same minimiser, for LLS it differs slightly (mean of rho vs of rho^2).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/model/range_model.hpp"

namespace uwb::follow {

/// Which of the thesis's two positioning solutions to use.
enum class LeaderMethod {
  kLinear,              ///< LLS, eq. (3.4)
  kGaussNewton,         ///< NLLS, eq. (3.5), Gauss-Newton from the LLS solution
  kLevenbergMarquardt,  ///< NLLS, eq. (3.5), Levenberg-Marquardt from the LLS solution
};

struct LeaderFixOptions {
  LeaderMethod method = LeaderMethod::kGaussNewton;  ///< thesis: NLLS beats LLS (Figs 3.6, 3.7)
  double height_m = 0.0;          ///< h: UAV height above ground [m]; the tag is put at z = +h
                                  ///< in <U> (Z_u down); finite, >= 0
  bool average_repeats = false;   ///< false: every repeat is an observation (thesis)
  int max_iterations = 10;        ///< NLLS iteration limit (>= 1); the thesis needs "a couple"
  double step_tolerance_m = 1e-9; ///< NLLS converged when the step is shorter (> 0)

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// The leader fix. Never NaN: when the status is not usable the estimate is the anchors'
/// centroid at z = h and the covariance is zero.
struct LeaderFix {
  Vec3 uav_p_leader = Vec3::Zero();  ///< [x, y, h] in <U> [m]
  Mat2 cov_m2 = Mat2::Zero();        ///< covariance of [x, y] [m^2] (from the solver, eq. (3.13)
                                     ///< style linearisation with the models' sigmas)
  int iterations = 0;                ///< NLLS iterations (0 for LLS)
  int n_used = 0;                    ///< observations that went into the solve
  SolveStatus status = SolveStatus::kInvalidInput;

  Vec2 uav_p_leader_r() const { return uav_p_leader.head<2>(); }  ///< p_r = [x, y]
};

/// The leader's position from `ranges_m[i]` (the m_i measured ranges of anchor i, in metres, as
/// delivered by the radio, i.e. still biased) to anchors at `uav_p_anchor[i]` in <U>.
/// `models` holds one RangeModel per anchor, or one for all.
/// Preconditions (UWB_CHECK): opts valid; ranges_m.size() == uav_p_anchor.size();
/// models.size() is 1 or uav_p_anchor.size().
/// Statuses: kTooFewMeasurements when fewer than three anchors have a range; kInvalidInput for a
/// non-finite anchor or range or a corrected range < 0; otherwise the solver's status.
LeaderFix locate_leader(std::span<const Vec3> uav_p_anchor,
                        std::span<const std::vector<double>> ranges_m,
                        std::span<const model::RangeModel> models,
                        const LeaderFixOptions& opts = {});

}  // namespace uwb::follow
