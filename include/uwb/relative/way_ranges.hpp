/// @file way_ranges.hpp
/// WAY from `range` records (thesis 2.2.2-2.2.3): the all-pairs DS-TWR schedule's update rate
/// (eq. (2.15)), a processor that groups range records into epochs of whole schedule rounds and
/// hands each epoch's averaged distance matrix to relative::Way, and the rounds it saw.
///
/// The schedule (the simulator's `protocol: {type: way}`, docs/way.md): node i = 0..n-2 ranges
/// in turn with each of the n - 1 others, one exchange per slot Delta, so a round takes
/// (n - 1)^2 slots and the map is refreshed at f = 1 / (Delta (n - 1)^2) (2.15). Slot s of a
/// range at time t is floor(t / Delta); its round floor(s / (n - 1)^2); its epoch
/// floor(round / rounds_per_epoch). Each pair's ranges in an epoch (both directions, every
/// round) are averaged into one entry; a pair without a range is a missing link.
///
/// Records are expected in time order (a simulator's or a recording's); a range of an epoch that
/// has already been handed on is counted in `late()` and dropped (never folded into a later
/// epoch). Epochs with no range between two with ranges are handed on too (all links missing).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/relative/way.hpp"

namespace uwb::relative {

/// Slots per all-pairs round of the WAY schedule: (n - 1)^2 (eq. (2.15)). Precondition n >= 2.
int way_slots_per_round(int n_nodes);

/// The map update rate of eq. (2.15), f = 1 / (Delta (n - 1)^2) [Hz], for slot Delta = slot_s.
/// Precondition: n >= 2, slot_s > 0.
double way_update_rate_hz(int n_nodes, double slot_s);

/// How range records are grouped into epochs.
struct WayRangeOptions {
  double slot_s = 0.005;     ///< Delta: one DS-TWR exchange per slot [s] (> 0)
  int rounds_per_epoch = 1;  ///< whole schedule rounds per epoch (>= 1)
  /// Empty when valid, else "field: rule".
  std::string validate() const;
};

/// `rounds_per_epoch` for an epoch of about `window_s` seconds: round(window / round length),
/// at least 1 (window 0: one round per epoch). Precondition: window_s >= 0, n >= 2, slot_s > 0.
int way_rounds_per_epoch(double window_s, int n_nodes, double slot_s);

/// One epoch's distance matrix as handed to Way.
struct WayRangeEpoch {
  int epoch = 0;              ///< epoch index (0 = the slots from t = 0)
  WayInput input;             ///< averaged ranges and link weights (1 = present); turn as set
  int ranges = 0;             ///< range records averaged into it
  double t_first_s = 0;       ///< time of its first range (0 when it has none)
  double t_last_s = 0;        ///< time of its last range
  double t_mid_s() const { return 0.5 * (t_first_s + t_last_s); }
};

/// The rounds seen so far and the update rate they measure.
struct WayRounds {
  int rounds = 0;             ///< rounds up to the last range's (highest round index + 1)
  int complete = 0;           ///< rounds in which every one of the n (n - 1) / 2 pairs ranged
  double first_complete_t_s = 0, last_complete_t_s = 0;  ///< last range of the first / last
  /// (complete - 1) / (last - first) [Hz]: complete rounds per second; 0 with fewer than 2.
  double measured_hz = 0;
};

/// Groups range records into epochs (see the file comment). Node 0 is the moving node of Way.
class WayRangeCollector {
 public:
  /// `node_ids`: the nodes in Way's order (node 0 first); range records between other ids are
  /// ignored. Precondition: at least 2 distinct ids, opts.validate() empty (UWB_CHECK).
  WayRangeCollector(std::vector<std::string> node_ids, const WayRangeOptions& opts);

  /// Adds one range record (`tag` and `anchor` are the two nodes, either way round). Returns
  /// the epochs it completed (those before its own), in order; empty when none completed.
  std::vector<WayRangeEpoch> push(const RangeRecord& r, bool* accepted = nullptr);
  /// As push(RangeRecord), with node indices. Returns the completed epochs; `accepted` (when
  /// given) says whether the range was taken (false: same node, unknown node, non-finite
  /// range, or a late range).
  std::vector<WayRangeEpoch> push(int i, int j, double t_s, double range_m,
                                  bool* accepted = nullptr);
  /// Hands on the open epoch (the end of the run). Empty when no range was taken since the last.
  std::vector<WayRangeEpoch> finish();

  /// Node index of `id`, or -1.
  int node_of(const std::string& id) const;
  /// Epoch index of a range at t_s.
  int epoch_of(double t_s) const;

  int n_nodes() const { return n_; }
  const std::vector<std::string>& node_ids() const { return ids_; }
  const WayRangeOptions& options() const { return opts_; }
  int slots_per_round() const { return slots_per_round_; }
  double round_s() const { return opts_.slot_s * slots_per_round_; }
  double epoch_s() const { return round_s() * opts_.rounds_per_epoch; }
  /// The rounds so far (complete ones count once their last range is in).
  WayRounds rounds() const;
  /// Ranges dropped because their epoch had already been handed on.
  int late() const { return late_; }

 private:
  void close_round();
  WayRangeEpoch take_open();

  std::vector<std::string> ids_;
  int n_;
  WayRangeOptions opts_;
  int slots_per_round_;
  // The open epoch.
  int open_epoch_ = -1;
  MatX sum_, count_;
  int open_ranges_ = 0;
  double t_first_ = 0, t_last_ = 0;
  // The open round.
  long long open_round_ = -1;
  std::vector<char> pair_seen_;
  int round_pairs_ = 0;
  double round_t_last_ = 0;
  int rounds_ = 0, complete_ = 0;
  double first_complete_t_ = 0, last_complete_t_ = 0;
  int late_ = 0;
};

/// One epoch's output of WayRangeProcessor.
struct WayRangeResult {
  WayRangeEpoch epoch;        ///< the matrix (with the turn used)
  WayEpoch out;               ///< Way's map and path
};

/// Range records in, Way's maps out: a WayRangeCollector feeding a Way, epoch by epoch. The
/// turn of node 0 (Corollary 2) comes from `turn_source(epoch)`, asked when the epoch is
/// complete (a gyroscope or compass indicator; none: Turn::kUnknown, so the flip is never
/// resolved).
class WayRangeProcessor {
 public:
  using TurnSource = std::function<Turn(int epoch)>;

  /// Preconditions as WayRangeCollector and Way (n >= 4).
  WayRangeProcessor(std::vector<std::string> node_ids, const WayRangeOptions& opts,
                    const WayOptions& way = {}, TurnSource turn_source = {});

  /// One range record; the maps of the epochs it completed. `accepted` as
  /// WayRangeCollector::push.
  std::vector<WayRangeResult> push(const RangeRecord& r, bool* accepted = nullptr);
  /// The open epoch's map (end of the run).
  std::vector<WayRangeResult> finish();

  const WayRangeCollector& collector() const { return collector_; }

 private:
  std::vector<WayRangeResult> run(std::vector<WayRangeEpoch> epochs);

  WayRangeCollector collector_;
  Way way_;
  TurnSource turn_source_;
};

}  // namespace uwb::relative
