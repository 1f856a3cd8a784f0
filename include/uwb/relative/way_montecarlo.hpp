/// @file way_montecarlo.hpp
/// The Monte Carlo of thesis 2.2.3 (Table 2.2) of the WAY pipeline (way.hpp), simulation-free:
/// the layout of one trial, the trial itself, and the table's rows. The random draws come from
/// the caller (uniform on [0, 1) and standard normal), so this module needs no generator; the
/// seeded table, with its streams, is uwb::sim::way_table22 (sim/way_montecarlo.hpp), which
/// `uwbkit study way-montecarlo` prints.
///
/// Per trial: 4 static nodes p_1..p_4 uniform on an area_m x area_m square (225 m^2, the
/// thesis's area) and the moving node 0 at three epochs k, k+1, k+2 (two steps and one turn,
/// Corollary 2); every pair's range is rho_ij + eta_ij with eta_ij ~ N(0, sigma_rho^2) (2.12),
/// one draw per pair and epoch; the three distance matrices go through Way with node 0's turn
/// sign known (the thesis's minimal information); the map of epoch k+2 is compared with the
/// truth.
///
/// Reading of Table 2.2 (the thesis does not define s and u): the two components of a static
/// node's position error, per axis of node 0's frame (s: along node 0's first step, x; u: to its
/// left, y), mean mu and standard deviation sigma over the configurations. The thesis does not
/// say how the estimate is compared with the truth; its figures (sigma ~ 0.75-0.9 sigma_rho per
/// axis) match the map's shape error, so s, u are taken after a rigid alignment of the
/// estimated static nodes onto the true ones (rotation + translation, no reflection: the flip
/// is Way's to get right), for evaluation only. The error in node 0's frame as estimated (its
/// x-axis from one noisy step) is kept beside it.
///
/// Assumed (the thesis gives none of it): node 0 starts uniformly in the square, heading
/// uniform, two steps of step_m with a turn of turn_min-turn_max of random sign, both later
/// positions inside the square (redrawn otherwise).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "uwb/relative/way.hpp"

namespace uwb::relative {

/// Static nodes of Table 2.2 (p_1..p_4).
inline constexpr int kWayTableStatic = 4;

/// Per static node, a zero vector (Eigen leaves a default-constructed Vec2 uninitialised).
inline std::array<Vec2, kWayTableStatic> zero_per_static_node() {
  std::array<Vec2, kWayTableStatic> a;
  a.fill(Vec2::Zero());
  return a;
}

/// The trial set-up, with the defaults of Table 2.2 (and our assumptions, see the file comment).
struct WayMonteCarloOptions {
  /// sigma_rho, one table section each [m] (Table 2.2's 0, 100, 200, 300, 400 mm).
  std::vector<double> sigma_rho_m = {0.0, 0.1, 0.2, 0.3, 0.4};
  double area_m = 15;                               ///< side of the square (225 m^2)
  double step_m = 1.5;                              ///< node 0's two steps (assumed)
  double turn_min_rad = 30 * std::numbers::pi / 180;  ///< |turn| range (assumed)
  double turn_max_rad = 90 * std::numbers::pi / 180;
  WayOptions way;                                   ///< the pipeline's options

  /// Empty when valid, else "field: rule".
  std::string validate() const;
};

/// One configuration: nodes 1..4 static, node 0 at epochs k, k+1, k+2 (site coordinates).
struct WayLayout {
  std::array<Vec2, kWayTableStatic> p_static;
  std::array<Vec2, 3> p0;
  double turn_rad = 0;  ///< node 0's turn between its two steps (positive: left)
};

/// A source of random numbers: each call returns the next draw.
using Draw = std::function<double()>;

/// Draws one layout: per static node x, y (uniform01 each), then per attempt node 0's start
/// x, y, heading, turn magnitude and sign (5 uniforms), redrawn until both later positions are
/// inside the square. Precondition: opts valid.
WayLayout draw_way_layout(const WayMonteCarloOptions& opts, const Draw& uniform01);

/// What one trial gives. Errors are estimate - truth [m], in node 0's frame axes.
struct WayTrial {
  SolveStatus status = SolveStatus::kInvalidInput;
  bool wrong_flip = false;   ///< a reflection fits the static nodes better than any rotation
  bool no_map = false;       ///< no node located (nodes near collinear)
  std::array<Vec2, kWayTableStatic> error_m = zero_per_static_node();  ///< static nodes, after
                                                                      ///< the evaluation fit
  std::array<double, kWayTableStatic> frame_error2_m2{};  ///< squared 2-D error in node 0's
                                                          ///< frame as estimated
  std::array<double, 2> path_error2_m2{};  ///< node 0 at k+1, k+2, squared, after the fit
  bool usable() const { return uwb::usable(status) && !wrong_flip; }
};

/// Runs one trial: the 3 epochs' ranges (2.12) with `normal` (standard normal; 10 draws per
/// epoch, pairs in row order), through Way with the turn sign at epoch k+2, scored. Never NaN.
WayTrial run_way_trial(const WayLayout& layout, double sigma_rho_m, const Draw& normal,
                       const WayOptions& way = {});

/// One section of the table: the statistics of one sigma_rho over its trials.
struct WayTableRow {
  double sigma_rho_m = 0;
  std::int64_t trials = 0, usable = 0;
  std::int64_t degenerate = 0;  ///< degenerate-geometry with no map (nodes near collinear)
  std::int64_t no_turn = 0;     ///< ambiguous-flip: a map, but the turn not observable in it
  std::int64_t too_few = 0;     ///< too-few-measurements
  std::int64_t other = 0;       ///< any other non-usable status (not-rigid, a degenerate
                                ///< alignment, ...)
  std::int64_t wrong_flip = 0;  ///< usable, but the mirror map
  /// Per static node: mean and sample sd of the error along s (x) and u (y) [m].
  std::array<Vec2, kWayTableStatic> mu_m = zero_per_static_node();
  std::array<Vec2, kWayTableStatic> sd_m = zero_per_static_node();
  std::array<double, kWayTableStatic> frame_rms_m{};  ///< 2-D RMS in node 0's frame as estimated
  std::array<double, 2> path_rms_m{};                 ///< node 0 at k+1, k+2, after the fit
  double max_abs_m = 0;                               ///< largest |error component| used
};

/// The statistics of `trials` (summed in the order given, so the result does not depend on
/// how the trials were split over threads).
WayTableRow summarize_way_trials(double sigma_rho_m, std::span<const WayTrial> trials);

/// Thesis Table 2.2 [mm]: stat 0..3 = mu_s, mu_u, sigma_s, sigma_u; sigma index 0..4 = 0..400
/// mm; node 0..3 = p_1..p_4. The sigma_rho = 0 column reads "< 10^-3" (kept as 0).
double way_table22_thesis_mm(int stat, int sigma_index, int node);

}  // namespace uwb::relative
