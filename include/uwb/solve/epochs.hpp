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
///  - with `kClose` and no `seq` on the epoch's first record, a record at half the tag's period
///    or later after the epoch opened. The period is the median interval between consecutive
///    measurements of the same anchor (pair) of that tag (at least kMinPeriodIntervals of them;
///    otherwise this rule is off). The measurements of one round lie within half a period of
///    each other as long as a round spreads over less than half the period, and a round whose
///    first measurements are missing cannot then take the next round's (which a repeated-anchor
///    rule alone would let it do, and every later round would be shifted by one anchor).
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
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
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
    double half_period_s = opts.window_s;
    if (opts.repeats == Repeats::kClose)
      if (const auto period = detail::tag_period<Rec>(records, idx)) half_period_s = 0.5 * *period;
    std::size_t k = 0;
    while (k < idx.size()) {
      const Rec& first = records[idx[k]];
      const double t_open = first.t;
      const std::optional<std::int64_t> seq = detail::seq_of(first);
      // A device's round number is the rule where it gives one: the period rule is then off.
      const double span_s = seq ? opts.window_s : std::min(opts.window_s, half_period_s);
      Epoch e;
      e.tag = tag;
      keys.clear();
      for (; k < idx.size(); ++k) {
        const Rec& r = records[idx[k]];
        if (!e.indices.empty() && !detail::within(t_open, r.t, span_s)) break;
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

}  // namespace uwb::solve
