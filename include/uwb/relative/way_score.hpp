/// @file way_score.hpp
/// Scoring WAY's maps against the truth (evaluation only: the pipeline never sees it), as
/// `uwbkit way` reports them (docs/way.md).
///
/// Way's output frame is node 0's own (origin at its first located epoch, x-axis along its
/// first step, way.hpp). Two ways to bring the truth into it:
///  - the evaluation fit: the rigid motion (rotation + translation, no reflection, eq. (2.11))
///    that takes the static nodes' true positions onto the mean of their estimates over the
///    usable epochs; a reflection fitting better means the flip was removed the wrong way
///    (`flip_correct` false). The errors of the map's shape.
///  - the frame as defined: node 0's true position at the origin epoch, its true first step as
///    the x-axis; adds the heading error of that first noisy step.
#pragma once

#include <optional>
#include <vector>

#include "uwb/relative/procrustes.hpp"
#include "uwb/relative/way.hpp"

namespace uwb::relative {

/// Running error statistics of one node [m].
struct WayNodeError {
  int epochs = 0;            ///< epochs scored
  double rms_m = 0, mean_m = 0, max_m = 0;
  double frame_as_defined_rms_m = 0;  ///< RMS against the truth in the frame as defined
};

/// One epoch's counts by what Way said.
struct WayEpochCounts {
  int total = 0;
  int ok = 0;            ///< usable: ok or max-iterations
  int degenerate = 0;    ///< degenerate-geometry (collinear nodes)
  int too_few = 0;       ///< too-few-measurements
  int not_rigid = 0;     ///< not-rigid (the present links do not pin the map down)
  int ambiguous_flip = 0;  ///< ambiguous-flip (node 0's frame or its flip not yet fixed)
  int other = 0;         ///< any other status
};

/// A WAY run scored against the truth.
struct WayScore {
  WayEpochCounts epochs;
  int origin_epoch = -1;         ///< first epoch node 0 was located (the frame's origin)
  int heading_epoch = -1;        ///< first epoch with the x-axis fixed
  int flip_epoch = -1;           ///< first epoch with the flip resolved
  bool have_fit = false;         ///< the evaluation fit succeeded
  bool flip_correct = false;     ///< no reflection fits the static nodes better
  double fit_rms_m = 0;          ///< RMS residual of the evaluation fit
  RigidTransform<2> frame_T_site;  ///< site (truth) -> node 0's frame, evaluation fit
  /// Per epoch: every node's truth in node 0's frame (evaluation fit), 2 x n.
  std::vector<Points<2>> truth_frame;
  /// Per epoch and node: |estimate - truth| in node 0's frame (0 where not located or no fit).
  std::vector<std::vector<double>> error_m;
  std::vector<WayNodeError> node;  ///< n, over the usable epochs where the node was located
  /// Node 0's path as the last epoch gives it (when the flip is resolved there), its truth in
  /// node 0's frame and its error, one entry per path point.
  std::vector<int> path_epoch;
  std::vector<Vec2> path, path_truth;
  std::vector<double> path_error_m;
  WayNodeError path_error;       ///< over the path points (frame_as_defined_rms_m unused)
  /// RMS over every static node's scored epochs (nodes 1..n-1 pooled).
  double static_rms_m = 0;
};

/// Scores Way's epochs `outs` (in order, one per epoch) against the truth in site coordinates:
/// `p0_site[e]` node 0's true position at epoch e (empty: unknown, taken as the origin), and
/// `p_static_site[i]` static node i's (i = 1..n-1; entry 0 is not used). Never NaN.
/// Precondition: p0_site.size() == outs.size(), p_static_site.size() == n.
WayScore score_way(const std::vector<WayEpoch>& outs,
                   const std::vector<std::optional<Vec2>>& p0_site,
                   const std::vector<Vec2>& p_static_site);

/// Node 0's turn from its truth, as an indicator reporting only turns of at least min_turn_rad:
/// the sign of turn_angle_rad(p0, p1, p2) (flip.hpp), kUnknown below the threshold.
Turn turn_indicator(const Vec2& p0, const Vec2& p1, const Vec2& p2, double min_turn_rad);

/// Mean of node 0's true positions per epoch (at the times of its ranges, say), for score_way.
class WayTruthTrack {
 public:
  void add(int epoch, const Vec2& p_site);
  /// The mean at `epoch`, empty when none was added.
  std::optional<Vec2> at(int epoch) const;
  /// One entry per epoch 0..n_epochs-1.
  std::vector<std::optional<Vec2>> means(int n_epochs) const;

 private:
  std::vector<Vec2> sum_;
  std::vector<int> n_;
};

}  // namespace uwb::relative
