/// @file histogram.hpp
/// A fixed-width histogram: `bins` equal bins over [lo, hi), values below lo counted in
/// `under`, values at or above hi in `over` (NaN counts in neither). The studies' figures
/// (Figs 3.7, 3.8, 3.10, 3.24) are drawn from these counts. Header-only, no I/O.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "uwb/core/check.hpp"

namespace uwb {

struct Histogram {
  double lo = 0;  ///< left edge of bin 0
  double hi = 1;  ///< right edge of the last bin (exclusive)
  std::vector<std::int64_t> count;  ///< one per bin
  std::int64_t under = 0;  ///< values < lo
  std::int64_t over = 0;   ///< values >= hi

  /// Width of one bin.
  double width() const { return (hi - lo) / static_cast<double>(count.size()); }
  /// Left edge of bin i.
  double edge(std::size_t i) const { return lo + static_cast<double>(i) * width(); }
  /// count[i] / (n * width): the density of bin i when `n` values were histogrammed (0 if n = 0).
  double density(std::size_t i, std::size_t n) const {
    return n == 0 ? 0.0 : static_cast<double>(count[i]) / (static_cast<double>(n) * width());
  }
};

/// Counts `values` into `bins` (>= 1) equal bins over [lo, hi) (lo < hi).
inline Histogram histogram(std::span<const double> values, double lo, double hi, int bins) {
  UWB_CHECK(bins >= 1 && lo < hi, "histogram: needs bins >= 1 and lo < hi");
  Histogram h{lo, hi, std::vector<std::int64_t>(static_cast<std::size_t>(bins), 0), 0, 0};
  for (double x : values) {
    if (x < lo) {
      ++h.under;
    } else if (x >= hi) {
      ++h.over;
    } else if (x >= lo) {  // not NaN
      const auto k = static_cast<std::size_t>((x - lo) / (hi - lo) * bins);
      ++h.count[std::min(k, h.count.size() - 1)];
    }
  }
  return h;
}

}  // namespace uwb
