/// @file way.hpp
/// WAY ("Where Are You"), thesis section 2.2.2: every node's position in the frame of the moving
/// node 0, and node 0's path, from per-epoch distance matrices alone plus the sign of node 0's
/// turns.
///
/// Per epoch k: (1) a map from the distances, classical MDS (2.3)-(2.7) on a complete matrix,
/// SMACOF (smacof.hpp) on the present links otherwise; (2) the map centred on node 0,
/// P_k = P^k - p_{0,k}; (3) aligned to the previous epochs by the roto-translation of (2.11)
/// with the reflection alpha S allowed, fitted on the static nodes 1..n only (node 0 moves): the
/// translation is node 0's displacement, so the aligned centre is node 0's path (Fig. 2.9);
/// (4) the one flip that survives (Theorem 1) removed at the first epoch k+2 whose turn sign is
/// known and observable (Corollary 2, flip.hpp).
///
/// Node 0's frame (our choice; the thesis fixes only the origin): origin at node 0's position at
/// its first located epoch, x-axis along its first step of at least FlipOptions::min_step_m,
/// y-axis to the left of it (counter-clockwise), which the turn sign makes observable.
///
/// Assumptions, as in the thesis: only node 0 moves (the alignment trusts nodes 1..n to be
/// static); the plane is 2-D. The reference for the alignment is the running mean of each static
/// node's aligned positions over the epochs so far (our choice: it averages noise instead of
/// chaining epoch to epoch).
#pragma once

#include <string>
#include <vector>

#include "uwb/relative/flip.hpp"
#include "uwb/relative/smacof.hpp"

namespace uwb::relative {

/// Options of the pipeline, with defaults.
struct WayOptions {
  SmacofOptions smacof;              ///< for epochs with missing links
  bool refine_complete = false;      ///< also run SMACOF on complete matrices (the thesis uses
                                     ///< the classical solution (2.7) alone)
  FlipOptions flip;                  ///< step and turn thresholds of Corollary 2
  /// A point set is collinear (the map, or the static nodes used for the alignment) when the
  /// smaller singular value of its centred coordinates is below this fraction of the larger.
  double min_spread_ratio = 0.05;

  std::string validate() const;
};

/// One epoch's measurements.
struct WayInput {
  MatX range_m;                 ///< n x n ranges [m]; symmetric; diagonal ignored
  MatX weight;                  ///< n x n link weights, 0 = missing link; empty = all present
  std::vector<bool> node_ok;    ///< false = failed node (all its links ignored); empty = all ok
  Turn turn = Turn::kUnknown;   ///< node 0's turn between its previous step and this one
};

/// One epoch's output. Never NaN; positions of nodes not located are zero.
struct WayEpoch {
  /// kOk: map and path in node 0's frame, flip removed. kAmbiguousFlip: this epoch's map is
  /// fine but node 0's frame is not yet fixed (no step yet, or no observable turn yet:
  /// `heading_fixed` / `flip_resolved` say which). kDegenerateGeometry: the nodes or the static
  /// nodes are collinear (then `located` is all false). kTooFewMeasurements: node 0 failed,
  /// fewer than 4 nodes located, or fewer than 3 static nodes in common with the reference.
  /// kNotRigid: the present links do not pin the map down (smacof.hpp). kInvalidInput: a
  /// non-finite range on a present link, a negative or non-finite weight. kMaxIterations: as
  /// kOk, but SMACOF hit its iteration limit. Nodes with fewer than 3 links among the active
  /// ones are dropped (not located) rather than guessed.
  SolveStatus status = SolveStatus::kInvalidInput;
  Points<2> p_node0;            ///< 2 x n positions in node 0's frame [m]
  std::vector<bool> located;    ///< which columns of p_node0 hold a position this epoch
  std::vector<Vec2> path;       ///< node 0's positions at every located epoch so far
  std::vector<int> path_epoch;  ///< the epoch index of each path point
  bool heading_fixed = false;   ///< the frame's x-axis is fixed (node 0 has stepped)
  bool flip_resolved = false;   ///< the flip has been removed (Corollary 2)
  bool flip_applied = false;    ///< ... and removing it took a reflection of the working map
  double stress = 0;            ///< this epoch's raw stress on its present links [m^2]
  double align_rms_m = 0;       ///< RMS residual of the static nodes' alignment [m]
  int iterations = 0;           ///< SMACOF iterations this epoch
};

/// The WAY pipeline over epochs k, k+1, k+2, ... One instance per group of nodes; the number of
/// nodes n is fixed at construction (any n >= 4). Not thread-safe; no allocation beyond what
/// the per-epoch maps need.
class Way {
 public:
  /// Precondition (UWB_CHECK): n_nodes >= 4 and opts.validate() is empty.
  explicit Way(int n_nodes, const WayOptions& opts = {});

  /// Processes one epoch. Precondition: input matrices n x n (weight empty or n x n), node_ok
  /// empty or of size n.
  WayEpoch push(const WayInput& in);

  int n_nodes() const { return n_; }
  int epochs() const { return epoch_; }

 private:
  WayEpoch output(SolveStatus status) const;

  int n_;
  WayOptions opts_;
  int epoch_ = 0;
  bool started_ = false;
  // Working frame W: the first located epoch's map, centred on node 0 there.
  Points<2> ref_w_;            // running mean of static nodes' positions in W
  std::vector<int> ref_count_;  // epochs each static node was averaged over
  Points<2> last_w_;           // this epoch's aligned map in W
  std::vector<bool> last_located_;
  std::vector<Vec2> path_w_;
  std::vector<int> path_epoch_;
  bool heading_fixed_ = false;
  bool flip_resolved_ = false;
  bool flip_applied_ = false;
  Mat2 out_R_w_ = Mat2::Identity();  // output frame from W: rotation, then the flip
  double last_stress_ = 0;
  double last_align_rms_ = 0;
  int last_iterations_ = 0;
};

}  // namespace uwb::relative
