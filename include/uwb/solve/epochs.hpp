/// @file epochs.hpp
/// Grouping a stream of measurements into solver epochs.
///
/// Rule (used by `uwbkit locate` and the dataset pipelines): records are taken per device
/// (`tag`) in time order. An epoch opens at the earliest record not yet assigned and takes every
/// later record of the same tag with t < t_open + window_s. With `latest_per_anchor`, a repeated
/// anchor (or anchor pair) inside one epoch keeps only its latest measurement; otherwise all are
/// kept, which is the multi-measurement form of eq. (3.3)/(3.5). The epoch's time is the mean of
/// its records' times (the instant the fix best describes for a moving tag); `t_last` is when
/// the fix became computable. Stable: records with equal times keep their input order.
///
/// With `sliding` (a device that solves at every arrival with held measurements, as the
/// Hanyang authors' LS does), every record opens one epoch of its own: that record plus, per
/// other anchor (pair), the latest record of the same tag with t > t_record - window_s and
/// t <= t_record. Epochs overlap; `latest_per_anchor` is implied.
#pragma once

#include <algorithm>
#include <cstddef>
#include <map>
#include <numeric>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/core/records.hpp"

namespace uwb::solve {

struct EpochOptions {
  double window_s = 0.1;          ///< epoch length [s]; must be > 0
  bool latest_per_anchor = false; ///< keep only the latest measurement per anchor (pair)
  bool sliding = false;           ///< one epoch per record with held measurements (above)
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
}  // namespace detail

/// Groups RangeRecord or TdoaRecord spans (anything with .t, .tag and an anchor key).
/// Epochs come out sorted by (t_open, tag).
template <class Rec>
std::vector<Epoch> group_epochs(std::span<const Rec> records, const EpochOptions& opts = {}) {
  UWB_CHECK(opts.window_s > 0, "EpochOptions::window_s must be > 0");
  std::map<std::string, std::vector<std::size_t>> by_tag;
  for (std::size_t i = 0; i < records.size(); ++i) by_tag[records[i].tag].push_back(i);

  std::vector<std::pair<double, Epoch>> opened;
  for (auto& [tag, idx] : by_tag) {
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return records[a].t < records[b].t; });
    if (opts.sliding) {
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const double t_now = records[idx[k]].t;
        Epoch e;
        e.tag = tag;
        e.indices.push_back(idx[k]);
        const auto key_now = detail::anchor_key(records[idx[k]]);
        for (std::size_t j = k; j-- > 0 && records[idx[j]].t > t_now - opts.window_s;) {
          const auto key = detail::anchor_key(records[idx[j]]);
          if (key == key_now) continue;
          const bool seen = std::any_of(e.indices.begin(), e.indices.end(), [&](std::size_t q) {
            return detail::anchor_key(records[q]) == key;
          });
          if (!seen) e.indices.push_back(idx[j]);
        }
        std::reverse(e.indices.begin(), e.indices.end());  // time order
        double sum = 0;
        for (std::size_t q : e.indices) sum += records[q].t;
        e.t = sum / static_cast<double>(e.indices.size());
        e.t_last = t_now;
        opened.emplace_back(t_now, std::move(e));
      }
      continue;
    }
    std::size_t k = 0;
    while (k < idx.size()) {
      const double t_open = records[idx[k]].t;
      Epoch e;
      e.tag = tag;
      while (k < idx.size() && records[idx[k]].t < t_open + opts.window_s) e.indices.push_back(idx[k++]);
      if (opts.latest_per_anchor) {
        std::vector<std::size_t> kept;
        for (std::size_t j = e.indices.size(); j-- > 0;) {
          const auto key = detail::anchor_key(records[e.indices[j]]);
          const bool seen = std::any_of(kept.begin(), kept.end(), [&](std::size_t q) {
            return detail::anchor_key(records[q]) == key;
          });
          if (!seen) kept.push_back(e.indices[j]);
        }
        std::reverse(kept.begin(), kept.end());
        e.indices = std::move(kept);
      }
      double sum = 0;
      for (std::size_t q : e.indices) sum += records[q].t;
      e.t_last = records[e.indices.back()].t;  // indices are in time order
      e.t = sum / static_cast<double>(e.indices.size());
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
