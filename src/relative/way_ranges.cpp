// WAY from range records (relative/way_ranges.hpp): the schedule's update rate (2.15), the
// epoch collector and the collector + Way processor.
#include "uwb/relative/way_ranges.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "uwb/core/check.hpp"

namespace uwb::relative {

int way_slots_per_round(int n_nodes) {
  UWB_CHECK(n_nodes >= 2, "WAY schedule: needs n >= 2 nodes");
  return (n_nodes - 1) * (n_nodes - 1);  // eq. (2.15): n - 1 initiators x n - 1 responders
}

double way_update_rate_hz(int n_nodes, double slot_s) {
  UWB_CHECK(slot_s > 0, "way_update_rate_hz: slot_s must be > 0");
  return 1 / (slot_s * (n_nodes - 1) * (n_nodes - 1));  // f = 1 / (Delta (n - 1)^2), (2.15)
}

std::string WayRangeOptions::validate() const {
  if (!(slot_s > 0) || !std::isfinite(slot_s)) return "slot_s: must be > 0 and finite";
  if (rounds_per_epoch < 1) return "rounds_per_epoch: must be >= 1";
  return {};
}

int way_rounds_per_epoch(double window_s, int n_nodes, double slot_s) {
  UWB_CHECK(window_s >= 0 && std::isfinite(window_s) && slot_s > 0,
            "way_rounds_per_epoch: window_s >= 0 and slot_s > 0");
  const double round_s = slot_s * way_slots_per_round(n_nodes);
  return std::max(1, static_cast<int>(std::lround(window_s / round_s)));
}

WayRangeCollector::WayRangeCollector(std::vector<std::string> node_ids,
                                     const WayRangeOptions& opts)
    : ids_(std::move(node_ids)),
      n_(static_cast<int>(ids_.size())),
      opts_(opts),
      slots_per_round_(0) {
  UWB_CHECK(n_ >= 2, "WayRangeCollector: needs at least 2 nodes");
  UWB_CHECK(opts_.validate().empty(), "WayRangeCollector: invalid WayRangeOptions");
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j)
      UWB_CHECK(ids_[static_cast<std::size_t>(i)] != ids_[static_cast<std::size_t>(j)],
                "WayRangeCollector: node ids must differ");
  slots_per_round_ = way_slots_per_round(n_);
  sum_ = MatX::Zero(n_, n_);
  count_ = MatX::Zero(n_, n_);
  pair_seen_.assign(static_cast<std::size_t>(n_ * n_), 0);
}

int WayRangeCollector::node_of(const std::string& id) const {
  for (int i = 0; i < n_; ++i)
    if (ids_[static_cast<std::size_t>(i)] == id) return i;
  return -1;
}

int WayRangeCollector::epoch_of(double t_s) const {
  const auto slot = static_cast<long long>(std::floor(t_s / opts_.slot_s));
  const long long round = slot / slots_per_round_;
  return static_cast<int>(round / opts_.rounds_per_epoch);
}

std::vector<WayRangeEpoch> WayRangeCollector::push(const RangeRecord& r, bool* accepted) {
  return push(node_of(r.tag), node_of(r.anchor), r.t, r.range_m, accepted);
}

WayRangeEpoch WayRangeCollector::take_open() {
  WayRangeEpoch out;
  out.epoch = open_epoch_;
  out.input.range_m = MatX::Zero(n_, n_);
  out.input.weight = MatX::Zero(n_, n_);
  for (int i = 0; i < n_; ++i)
    for (int j = i + 1; j < n_; ++j) {
      const double cnt = count_(i, j) + count_(j, i);
      if (cnt == 0) continue;
      out.input.range_m(i, j) = out.input.range_m(j, i) = (sum_(i, j) + sum_(j, i)) / cnt;
      out.input.weight(i, j) = out.input.weight(j, i) = 1;
    }
  out.ranges = open_ranges_;
  out.t_first_s = t_first_;
  out.t_last_s = t_last_;
  sum_.setZero();
  count_.setZero();
  open_ranges_ = 0;
  t_first_ = t_last_ = 0;
  return out;
}

void WayRangeCollector::close_round() {
  if (open_round_ < 0) return;
  if (round_pairs_ == n_ * (n_ - 1) / 2) {
    if (complete_ == 0) first_complete_t_ = round_t_last_;
    last_complete_t_ = round_t_last_;
    ++complete_;
  }
  std::fill(pair_seen_.begin(), pair_seen_.end(), 0);
  round_pairs_ = 0;
  round_t_last_ = 0;
}

std::vector<WayRangeEpoch> WayRangeCollector::push(int i, int j, double t_s, double range_m,
                                                   bool* accepted) {
  std::vector<WayRangeEpoch> done;
  const bool valid = i >= 0 && j >= 0 && i < n_ && j < n_ && i != j && std::isfinite(range_m) &&
                     std::isfinite(t_s);
  const int e = valid ? epoch_of(t_s) : 0;
  const bool late = valid && e < open_epoch_;
  if (late) ++late_;
  if (accepted != nullptr) *accepted = valid && !late;
  if (!valid || late) return done;
  if (e > open_epoch_) {
    if (open_epoch_ >= 0) done.push_back(take_open());
    // Epochs without a range between the last one and this one: all links missing.
    for (int k = open_epoch_ + 1; k < e; ++k) {
      open_epoch_ = k;
      done.push_back(take_open());
    }
    open_epoch_ = e;
  }
  // The round: which unordered pairs it ranged, its last range.
  const long long round = static_cast<long long>(std::floor(t_s / opts_.slot_s)) /
                          slots_per_round_;
  if (round > open_round_) {
    close_round();
    open_round_ = round;
    rounds_ = static_cast<int>(round + 1);
  }
  if (round == open_round_) {
    const int lo = std::min(i, j), hi = std::max(i, j);
    char& seen = pair_seen_[static_cast<std::size_t>(lo * n_ + hi)];
    if (!seen) {
      seen = 1;
      ++round_pairs_;
    }
    round_t_last_ = std::max(round_t_last_, t_s);
  }
  sum_(i, j) += range_m;
  count_(i, j) += 1;
  if (open_ranges_ == 0) t_first_ = t_s;
  t_last_ = t_s;
  ++open_ranges_;
  return done;
}

std::vector<WayRangeEpoch> WayRangeCollector::finish() {
  std::vector<WayRangeEpoch> done;
  if (open_epoch_ >= 0 && open_ranges_ > 0) done.push_back(take_open());
  return done;
}

WayRounds WayRangeCollector::rounds() const {
  WayRounds r;
  r.rounds = rounds_;
  r.complete = complete_;
  r.first_complete_t_s = first_complete_t_;
  r.last_complete_t_s = last_complete_t_;
  double last = last_complete_t_;
  if (open_round_ >= 0 && round_pairs_ == n_ * (n_ - 1) / 2) {  // the open round, if complete
    if (r.complete == 0) r.first_complete_t_s = round_t_last_;
    ++r.complete;
    last = r.last_complete_t_s = round_t_last_;
  }
  if (r.complete >= 2)
    r.measured_hz = static_cast<double>(r.complete - 1) / (last - r.first_complete_t_s);
  return r;
}

WayRangeProcessor::WayRangeProcessor(std::vector<std::string> node_ids,
                                     const WayRangeOptions& opts, const WayOptions& way,
                                     TurnSource turn_source)
    : collector_(std::move(node_ids), opts),
      way_(collector_.n_nodes(), way),
      turn_source_(std::move(turn_source)) {}

std::vector<WayRangeResult> WayRangeProcessor::run(std::vector<WayRangeEpoch> epochs) {
  std::vector<WayRangeResult> out;
  out.reserve(epochs.size());
  for (WayRangeEpoch& e : epochs) {
    if (turn_source_) e.input.turn = turn_source_(e.epoch);
    WayEpoch map = way_.push(e.input);
    out.push_back({std::move(e), std::move(map)});
  }
  return out;
}

std::vector<WayRangeResult> WayRangeProcessor::push(const RangeRecord& r, bool* accepted) {
  return run(collector_.push(r, accepted));
}

std::vector<WayRangeResult> WayRangeProcessor::finish() { return run(collector_.finish()); }

}  // namespace uwb::relative
