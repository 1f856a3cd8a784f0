/// @file range_tracker.hpp
/// Per-epoch positioning from two-way ranges with the simplest sound temporal gating: a
/// processor that takes one epoch of ranges at a time (see epochs.hpp for how epochs are cut)
/// and returns at most one fix. It composes the shared pieces only: the range model
/// (model::RangeBias / RangeSigma, thesis eq. (3.2)), the multilateration and robust solvers
/// (multilateration.hpp, robust.hpp) and range_dop (dop.hpp); it has no least squares of its own.
///
/// Per epoch, in order:
/// 1. Bias correction: each range becomes bias.correct(range) (inverse of eq. (3.2) without
///    noise) and gets sigma(range) as its standard deviation (the weights of (3.11)-(3.12)).
/// 2. Range-jump gate (per anchor, when range_jump_m > 0): a corrected range is rejected when it
///    differs from that anchor's last accepted range by more than
///    range_jump_m + max_speed_mps * dt (dt since that accepted range). The tag cannot move
///    faster than max_speed_mps, so a larger jump is a ranging fault (multipath, a missed first
///    path). Re-open: after reopen_after consecutive rejections of one anchor its next range is
///    accepted whatever it is, so a wrong reference cannot lock an anchor out for ever.
/// 3. Solve with the chosen solver, started from the last accepted fix when there is one.
/// 4. Position-jump gate (when position_jump_m > 0): a fix farther from the last accepted fix
///    than position_jump_m + max_speed_mps * dt is rejected (no output for that epoch), with the
///    same re-open rule.
/// A solve whose status is not kOk gives no fix. Every decision is counted in Counters.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/dop.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/problem.hpp"
#include "uwb/solve/solver_kind.hpp"

namespace uwb::solve {

/// The solver choice is the one of every processor (solver_kind.hpp); the old name stays.
using TrackerSolver = SolverKind;

struct RangeTrackerOptions {
  Options solve;                  ///< dimension, known height, iteration limits
  SolverKind solver = SolverKind::kGaussNewton;
  RobustOptions robust;           ///< used with SolverKind::kRobust
  model::RangeBias bias;          ///< default: no bias
  model::RangeSigma sigma;        ///< default: 0.1 m for every range
  double range_jump_m = 0;        ///< range-jump gate threshold [m]; 0 disables the gate
  double position_jump_m = 0;     ///< position-jump gate threshold [m]; 0 disables the gate
  double max_speed_mps = 3.0;     ///< the tag's top speed, widening both gates with dt [m/s]
  int reopen_after = 5;           ///< consecutive rejections after which a gate re-opens
  bool with_dop = true;           ///< compute range_dop at each fix

  /// Empty when valid, otherwise "field: rule".
  std::string validate() const;
};

/// One fix and how it was made.
struct TrackerFix {
  PositionRecord position;        ///< t = the epoch time given to push(); pdop when with_dop
  Result result;                  ///< the solver's result (residuals, weights, cov, status)
  Dop dop;
  std::vector<std::string> range_gated;  ///< anchors whose range was gated out this epoch
};

struct TrackerCounters {
  int epochs = 0;
  int fixes = 0;
  int ranges = 0;
  int ranges_gated = 0;
  int range_gate_reopened = 0;
  int fixes_gated = 0;
  int position_gate_reopened = 0;
  std::map<std::string, int> solve_status;  ///< status name -> count (every solve)
};

class RangeTracker {
 public:
  /// `site` gives the anchors by id. Throws std::invalid_argument if options do not validate.
  RangeTracker(Site site, RangeTrackerOptions opts);

  /// One epoch of ranges of one tag (any order; unknown anchors are counted as gated and
  /// skipped). `t` is the epoch time stamped on the fix.
  std::optional<TrackerFix> push(double t, std::span<const RangeRecord> ranges);

  const TrackerCounters& counters() const { return counters_; }
  const RangeTrackerOptions& options() const { return opts_; }

 private:
  struct AnchorState {
    double range_m = 0;
    double t = 0;
    int rejected = 0;
  };
  Site site_;
  RangeTrackerOptions opts_;
  std::map<std::string, AnchorState, std::less<>> anchors_;
  std::optional<Vec3> last_p_;
  double last_t_ = 0;
  int position_rejected_ = 0;
  TrackerCounters counters_;
};

/// Runs `tracker` over `ranges` cut into epochs by `epochs` (epochs.hpp) and returns the
/// fixes in epoch order; `epoch_times`, when given, receives every epoch's time (availability).
std::vector<PositionRecord> track_epochs(RangeTracker& tracker, std::span<const RangeRecord> ranges,
                                         const EpochOptions& epochs,
                                         std::vector<double>* epoch_times = nullptr);

}  // namespace uwb::solve
