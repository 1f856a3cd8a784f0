/// @file epochs.hpp
/// Grouping a stream of measurements into solver epochs: the measurements one fix is made of.
///
/// Rule (used by `uwbkit locate`, the Hanyang pipelines and the range tracker): records are
/// taken per device (`tag`) in time order. An epoch opens at the earliest record not yet
/// assigned and takes the following records of the same tag until one of these closes it:
///  - a record of an anchor (or anchor pair) the epoch already holds (`Repeats::kClose`, the
///    default): an epoch holds one measurement per anchor, so a fix is made at one instant;
///  - a record whose `seq` differs from the epoch's (where both carry one): the device's own
///    statement of which ranging round a measurement belongs to;
///  - a record at `window_s` or later after the epoch opened;
///  - with `kClose` and no `seq` on the epoch's first record, a record that comes half the
///    tag's period or more after the epoch's previous record (the silence between two rounds),
///    or a whole period or more after the epoch opened (a round never lasts longer). The
///    period is the median interval between consecutive measurements of the same anchor
///    (pair) of that tag (at least kMinPeriodIntervals of them; otherwise this rule is off).
///    A round whose first measurements are missing then cannot take the next round's (which
///    the repeated-anchor rule alone would let it do, and every later round would be shifted
///    by one anchor), as long as the gaps inside a round are shorter than half the period and
///    the silence between rounds is longer. A tag that ranges its anchors round-robin with no
///    silence (each anchor once per period, evenly spaced) is cut by the repeated anchor.
/// Times are compared with the tolerance kEpochTimeTolerance_s, never at a float boundary: a
/// record within that tolerance of an epoch's end belongs to the next epoch, so t = 1.1 and
/// t = 1.0 + 0.1 fall on the same side however the decimal times rounded.
///
/// With `Repeats::kLatest` (a device whose anchors report independently and a fix takes the
/// latest of each) or `Repeats::kAll` (the multi-measurement form of eq. (3.3)/(3.5), m_i
/// repeated ranges of one anchor), a repeated anchor does not close the epoch: the window is
/// then the rule and the period rule is off. kLatest keeps only the latest measurement per
/// anchor (pair) of the window; kAll keeps every one.
///
/// The epoch's time is the mean of its records' times (the instant the fix best describes for
/// a moving tag); `t_last` is when the fix became computable. Stable: records with equal times
/// keep their input order.
///
/// With `sliding` (a device that solves at every arrival with held measurements, as the
/// Hanyang authors' LS does), every record opens one epoch of its own: that record plus, per
/// other anchor (pair), the latest record of the same tag less than window_s older. Epochs
/// overlap; `Repeats::kLatest` is implied.
/// The incremental form (EpochCutter, for a processor fed one record at a time) applies the same
/// rules to records as they arrive, in time order per tag. It cannot see the whole stream, so a
/// tag's period is the median of the last kPeriodWindow same-anchor intervals seen so far (off
/// until kMinPeriodIntervals of them), where group_epochs takes the median over the whole tag;
/// on a stream with a steady period the two cut the same epochs (tests/solve/locator_test.cpp),
/// and they can differ in the first rounds of a tag (period not yet known) or where its period
/// changes. An epoch closes when the record that closes it arrives (or at flush()).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/core/records.hpp"

namespace uwb::solve {

/// Two record times closer than this are the same instant for the epoch rules [s]. Far above
/// the resolution of a double holding Unix time in seconds (0.24 us in 2026), far below any
/// radio's ranging period.
inline constexpr double kEpochTimeTolerance_s = 1e-6;

/// Fewest same-anchor intervals from which a tag's period is estimated (epochs.hpp rule).
inline constexpr std::size_t kMinPeriodIntervals = 3;

/// Most recent same-anchor intervals from which EpochCutter estimates a tag's period.
inline constexpr std::size_t kPeriodWindow = 256;

/// What a second measurement of an anchor (pair) does to an open epoch.
enum class Repeats {
  kClose,   ///< it closes the epoch: one measurement per anchor (pair) per epoch (default)
  kLatest,  ///< it replaces the earlier one: the latest per anchor (pair) in the window
  kAll,     ///< it is kept beside it: the multi-measurement form of eq. (3.3)/(3.5)
};

struct EpochOptions {
  double window_s = 0.1;              ///< longest epoch [s]; must be > 0
  Repeats repeats = Repeats::kClose;  ///< rule for a repeated anchor (pair), above
  bool sliding = false;               ///< one epoch per record with held measurements (above)
};

/// One epoch: the tag, its time, and indices into the input span.
struct Epoch {
  std::string tag;
  double t = 0;       ///< mean time of the records [s]
  double t_last = 0;  ///< latest record time [s]
  std::vector<std::size_t> indices;
};

namespace detail {
inline auto anchor_key(const RangeRecord& r) { return std::tuple(r.anchor, std::string{}); }
inline auto anchor_key(const TdoaRecord& r) { return std::tuple(r.anchor_a, r.anchor_b); }

/// True when `later` is less than `span_s` after `earlier`, with the epochs' time tolerance.
inline bool within(double earlier, double later, double span_s) {
  return later - earlier < span_s - kEpochTimeTolerance_s;
}

/// The tag's period: the median of the intervals between consecutive records of the same
/// anchor key (`idx` in time order), or nothing when there are too few of them.
template <class Rec>
std::optional<double> tag_period(std::span<const Rec> records, const std::vector<std::size_t>& idx) {
  std::map<decltype(anchor_key(records[0])), double> last_t;
  std::vector<double> gaps;
  for (std::size_t i : idx) {
    const auto [it, fresh] = last_t.try_emplace(anchor_key(records[i]), records[i].t);
    if (fresh) continue;
    const double gap = records[i].t - it->second;
    if (gap > kEpochTimeTolerance_s) gaps.push_back(gap);
    it->second = records[i].t;
  }
  if (gaps.size() < kMinPeriodIntervals) return std::nullopt;
  const auto mid = gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2);
  std::nth_element(gaps.begin(), mid, gaps.end());
  return *mid;
}

template <class Rec>
std::optional<std::int64_t> seq_of(const Rec& r) {
  return r.seq;
}
}  // namespace detail

/// Groups RangeRecord or TdoaRecord spans (anything with .t, .tag, an optional .seq and an
/// anchor key). Epochs come out sorted by (t_open, tag).
template <class Rec>
std::vector<Epoch> group_epochs(std::span<const Rec> records, const EpochOptions& opts = {}) {
  UWB_CHECK(opts.window_s > kEpochTimeTolerance_s, "EpochOptions::window_s must be > 0");
  using Key = decltype(detail::anchor_key(std::declval<const Rec&>()));
  std::map<std::string, std::vector<std::size_t>> by_tag;
  for (std::size_t i = 0; i < records.size(); ++i) by_tag[records[i].tag].push_back(i);

  auto finish = [&](Epoch& e) {
    double sum = 0;
    for (std::size_t q : e.indices) sum += records[q].t;
    e.t = sum / static_cast<double>(e.indices.size());
  };

  std::vector<std::pair<double, Epoch>> opened;
  std::vector<Key> keys;  // the open epoch's anchor keys, in its indices' order
  for (auto& [tag, idx] : by_tag) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return records[a].t < records[b].t; });
    if (opts.sliding) {
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const double t_now = records[idx[k]].t;
        Epoch e;
        e.tag = tag;
        e.indices.push_back(idx[k]);
        keys.assign(1, detail::anchor_key(records[idx[k]]));
        for (std::size_t j = k; j-- > 0 && detail::within(records[idx[j]].t, t_now, opts.window_s);) {
          auto key = detail::anchor_key(records[idx[j]]);
          if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
          keys.push_back(std::move(key));
          e.indices.push_back(idx[j]);
        }
        std::reverse(e.indices.begin(), e.indices.end());  // time order
        finish(e);
        e.t_last = t_now;
        opened.emplace_back(t_now, std::move(e));
      }
      continue;
    }
    double period_s = std::numeric_limits<double>::infinity();  // unknown: the period rules are off
    if (opts.repeats == Repeats::kClose)
      if (const auto period = detail::tag_period<Rec>(records, idx)) period_s = *period;
    std::size_t k = 0;
    while (k < idx.size()) {
      const Rec& first = records[idx[k]];
      const double t_open = first.t;
      const std::optional<std::int64_t> seq = detail::seq_of(first);
      // A device's round number is the rule where it gives one: the period rules are then off.
      const double max_gap_s = seq ? opts.window_s : 0.5 * period_s;
      const double max_span_s = seq ? opts.window_s : std::min(opts.window_s, period_s);
      Epoch e;
      e.tag = tag;
      keys.clear();
      for (double t_prev = t_open; k < idx.size(); ++k) {
        const Rec& r = records[idx[k]];
        if (!e.indices.empty() &&
            (!detail::within(t_open, r.t, max_span_s) || !detail::within(t_prev, r.t, max_gap_s)))
          break;
        t_prev = r.t;
        const auto r_seq = detail::seq_of(r);
        if (seq && r_seq && *r_seq != *seq) break;
        auto key = detail::anchor_key(r);
        const auto seen = std::find(keys.begin(), keys.end(), key);
        if (seen != keys.end()) {
          if (opts.repeats == Repeats::kClose) break;
          if (opts.repeats == Repeats::kLatest) {  // the later one replaces it
            const auto pos = seen - keys.begin();
            keys.erase(seen);
            e.indices.erase(e.indices.begin() + pos);
          }
        }
        keys.push_back(std::move(key));
        e.indices.push_back(idx[k]);
      }
      finish(e);
      e.t_last = records[e.indices.back()].t;  // indices are in time order
      opened.emplace_back(t_open, std::move(e));
    }
  }
  std::stable_sort(opened.begin(), opened.end(), [](const auto& a, const auto& b) {
    return std::tie(a.first, a.second.tag) < std::tie(b.first, b.second.tag);
  });
  std::vector<Epoch> out;
  out.reserve(opened.size());
  for (auto& [t, e] : opened) out.push_back(std::move(e));
  return out;
}

/// One epoch closed by EpochCutter, holding copies of its records (in arrival order).
template <class Rec>
struct CutEpoch {
  std::string tag;
  double t = 0;       ///< mean time of the records [s]
  double t_open = 0;  ///< time of its first record [s]
  double t_last = 0;  ///< latest record time [s]
  std::vector<Rec> records;
};

/// group_epochs one record at a time (rules and the one difference in the file comment).
/// Records of one tag must arrive in time order (records of different tags interleave freely);
/// a record older than its tag's previous one by more than kEpochTimeTolerance_s is refused.
template <class Rec>
class EpochCutter {
 public:
  /// `opts.sliding` is not supported (checked).
  explicit EpochCutter(EpochOptions opts = {}) : opts_(opts) {
    UWB_CHECK(opts_.window_s > kEpochTimeTolerance_s, "EpochOptions::window_s must be > 0");
    UWB_CHECK(!opts_.sliding, "EpochCutter: sliding epochs are not supported");
  }

  /// Adds `r`; an epoch it closes is appended to `closed`. False (and nothing done) when `r` is
  /// older than its tag's previous record.
  bool push(const Rec& r, std::vector<CutEpoch<Rec>>& closed) {
    TagState& s = tags_[r.tag];
    if (s.seen && r.t < s.t_prev - kEpochTimeTolerance_s) return false;
    s.seen = true;
    s.add_interval(r, opts_.repeats == Repeats::kClose);
    auto key = detail::anchor_key(r);
    auto found = std::find(s.keys.begin(), s.keys.end(), key);
    if (!s.open.records.empty()) {
      const double period_s = s.period();
      const std::optional<std::int64_t> seq = detail::seq_of(s.open.records.front());
      const double max_gap_s = seq ? opts_.window_s : 0.5 * period_s;
      const double max_span_s = seq ? opts_.window_s : std::min(opts_.window_s, period_s);
      bool close = !detail::within(s.open.t_open, r.t, max_span_s) ||
                   !detail::within(s.t_prev, r.t, max_gap_s);
      const auto r_seq = detail::seq_of(r);
      close = close || (seq && r_seq && *r_seq != *seq);
      close = close || (found != s.keys.end() && opts_.repeats == Repeats::kClose);
      if (close) {
        closed.push_back(s.take());
        found = s.keys.end();
      } else if (found != s.keys.end() && opts_.repeats == Repeats::kLatest) {
        const auto pos = found - s.keys.begin();
        s.keys.erase(found);
        s.open.records.erase(s.open.records.begin() + pos);
      }
    }
    if (s.open.records.empty()) {
      s.open.tag = r.tag;
      s.open.t_open = r.t;
    }
    s.t_prev = r.t;
    s.keys.push_back(std::move(key));
    s.open.records.push_back(r);
    return true;
  }

  /// Closes every open epoch, appended in (t_open, tag) order.
  void flush(std::vector<CutEpoch<Rec>>& closed) {
    std::vector<CutEpoch<Rec>> open;
    for (auto& [tag, s] : tags_)
      if (!s.open.records.empty()) open.push_back(s.take());
    std::stable_sort(open.begin(), open.end(), [](const auto& a, const auto& b) {
      return std::tie(a.t_open, a.tag) < std::tie(b.t_open, b.tag);
    });
    for (auto& e : open) closed.push_back(std::move(e));
  }

  /// Epochs open now (one per tag at most).
  std::size_t open_epochs() const {
    std::size_t n = 0;
    for (const auto& [tag, s] : tags_) n += !s.open.records.empty();
    return n;
  }

 private:
  using Key = decltype(detail::anchor_key(std::declval<const Rec&>()));
  struct TagState {
    bool seen = false;
    double t_prev = 0;
    CutEpoch<Rec> open;
    std::vector<Key> keys;  // the open epoch's anchor keys, in its records' order
    std::map<Key, double> last_t;
    std::vector<double> gaps;  // ring of the last kPeriodWindow intervals
    std::size_t next_gap = 0;
    std::optional<double> period_s;
    bool period_stale = false;

    void add_interval(const Rec& r, bool wanted) {
      if (!wanted) return;
      const auto [it, fresh] = last_t.try_emplace(detail::anchor_key(r), r.t);
      if (fresh) return;
      const double gap = r.t - it->second;
      it->second = r.t;
      if (!(gap > kEpochTimeTolerance_s)) return;
      if (gaps.size() < kPeriodWindow) {
        gaps.push_back(gap);
      } else {
        gaps[next_gap] = gap;
        next_gap = (next_gap + 1) % kPeriodWindow;
      }
      period_stale = true;
    }
    double period() {
      if (period_stale) {
        period_stale = false;
        period_s.reset();
        if (gaps.size() >= kMinPeriodIntervals) {
          std::vector<double> g = gaps;  // the median as group_epochs takes it
          const auto mid = g.begin() + static_cast<std::ptrdiff_t>(g.size() / 2);
          std::nth_element(g.begin(), mid, g.end());
          period_s = *mid;
        }
      }
      return period_s.value_or(std::numeric_limits<double>::infinity());
    }
    CutEpoch<Rec> take() {
      CutEpoch<Rec> e = std::move(open);
      open = CutEpoch<Rec>{};
      keys.clear();
      double sum = 0;
      for (const Rec& q : e.records) sum += q.t;
      e.t = sum / static_cast<double>(e.records.size());
      e.t_last = e.records.back().t;
      return e;
    }
  };
  EpochOptions opts_;
  std::map<std::string, TagState, std::less<>> tags_;
};

}  // namespace uwb::solve
