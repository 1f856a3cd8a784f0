/// @file dop.hpp
/// Geometry quality: dilution of precision (thesis eq. (3.7)-(3.9)) and Cramer-Rao lower bounds
/// for ranging and for TDoA, at one point and over a grid for site planning.
#pragma once

#include <cstddef>
#include <vector>

#include "uwb/core/status.hpp"
#include "uwb/core/types.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::solve {

/// DoP values (unit-sigma). In 2-D, vdop is 0 and pdop == hdop. For ranging, gdop == pdop
/// (no clock unknown, thesis text after (3.8)); for TDoA the pseudorange form with a clock
/// column is used and gdop includes sigma_tt.
struct Dop {
  double hdop = 0, vdop = 0, pdop = 0, gdop = 0;
  SolveStatus status = SolveStatus::kInvalidInput;
};

/// Ranging DoP at `p_world` for anchors (rows of P are the unit vectors of eq. (3.9)).
/// `opts.dim` and `opts.known_height_m` select the unknowns as the solvers do; with a known height
/// the fixed z is `p_world.z()` (known_height_m only selects the mode). An anchor exactly at the
/// point contributes a zero row (its unit vector is undefined), as in model::TwrRange.
Dop range_dop(const std::vector<Vec3>& anchors, const Vec3& p_world, const Options& opts = {});

/// TDoA DoP at `p_world` (all anchors heard; clock bias as the 4th unknown, eq. (3.7)).
Dop tdoa_dop(const std::vector<Vec3>& anchors, const Vec3& p_world, const Options& opts = {});

/// CRLB of the position for ranges with per-anchor sigma (the inverse Fisher information).
/// Returns a 3x3 matrix with unsolved coordinates zero; `status` tells degenerate geometry.
Mat3 range_crlb(const std::vector<Vec3>& anchors, const std::vector<double>& sigma_m,
                const Vec3& p_world, const Options& opts = {}, SolveStatus* status = nullptr);

/// CRLB for a TDoA problem with its correlated noise (uses problem.pairs and the noise model or
/// covariance of TdoaProblem; ddiff values are ignored).
Mat3 tdoa_crlb(const TdoaProblem& problem, const Vec3& p_world, const Options& opts = {},
               SolveStatus* status = nullptr);

/// One cell of a planning map.
struct MapCell {
  double x = 0, y = 0;
  Dop dop;
  double crlb_rms_m = 0;  ///< sqrt(trace(CRLB)) at this cell with the given sigmas
};

enum class MapKind { kRange, kTdoa };

/// Grid from xmin to xmax and ymin to ymax (inclusive where the step lands) at height z.
/// `sigma_m` is one per anchor (empty: all 1).
std::vector<MapCell> dop_map(const std::vector<Vec3>& anchors, const std::vector<double>& sigma_m,
                             double xmin, double xmax, double ymin, double ymax, double step,
                             double z, MapKind kind, const Options& opts = {});

/// What a planning map holds: its cells, those with usable geometry (status kOk), and the PDoP
/// range over them (both 0 when none is usable).
struct MapSummary {
  std::size_t cells = 0;
  std::size_t usable = 0;
  double pdop_min = 0, pdop_max = 0;
};
MapSummary summarize_map(const std::vector<MapCell>& map);

}  // namespace uwb::solve
