/// @file map_score.hpp
/// A relative map from one epoch's links, scored against the truth up to an isometry: the
/// map-and-score step of `uwbkit miluv relative` (docs/validation.md, "MILUV relative map"),
/// usable on any data set with ranges and a reference (motion capture, a survey).
///
/// Only the nodes with at least one link take part (the others carry no information in the
/// epoch). SMACOF (smacof.hpp) maps them; only then is the map aligned to the truth by the best
/// rigid motion, reflection allowed by default (Procrustes, (2.11), procrustes.hpp), to score
/// it: the RMSE of the nodes' positions after that motion, over every node with a truth and
/// over a group of them (e.g. the tags, apart from fixed anchors). The map is never corrected
/// by the truth.
#pragma once

#include <vector>

#include "uwb/relative/smacof.hpp"

namespace uwb::relative {

/// Options of map_and_score, with defaults.
struct MapScoreOptions {
  SmacofOptions smacof = [] {
    SmacofOptions o;
    o.max_iterations = 3000;  // sparse real graphs converge slowly (MILUV: up to ~1000)
    return o;
  }();
  bool allow_reflection = true;  ///< score up to an isometry (a map from distances alone has
                                 ///< no handedness)
  std::string validate() const;
};

/// One epoch's map, scored. Never NaN.
struct MapScore {
  int nodes = 0;            ///< nodes with a link (those mapped)
  /// SMACOF's status; kTooFewMeasurements also when fewer than D + 1 nodes have a link.
  SolveStatus status = SolveStatus::kInvalidInput;
  double stress = 0;        ///< SMACOF's raw stress [m^2]
  int iterations = 0;
  bool scored = false;      ///< the map was usable and aligned (rmse below are meaningful)
  double rmse_m = 0;        ///< over the mapped nodes with a truth, after the alignment
  double rmse_group_m = 0;  ///< ... over those of them in the group (0 when none)
  std::vector<int> mapped;  ///< the node indices that took part, ascending
};

/// Maps the nodes of an n x n graph (`range_m` symmetric, `weight` > 0 = link present) with
/// SMACOF in D dimensions and scores the map against `truth` (D x n; columns with
/// truth_valid[i] false are not scored). `in_group[i]` marks the nodes of the group RMSE (empty:
/// none). Preconditions: matching sizes, opts valid (UWB_CHECK).
template <int D>
MapScore map_and_score(const MatX& range_m, const MatX& weight, const Points<D>& truth,
                       const std::vector<bool>& truth_valid, const std::vector<bool>& in_group,
                       const MapScoreOptions& opts = {});

}  // namespace uwb::relative
