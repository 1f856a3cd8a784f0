// Private to uwb::solve: counting and walking the k-subsets of n measurements, for the robust
// solvers' exhaustive exclusion search (robust_range.cpp, robust_tdoa.cpp).
#pragma once

#include <cstddef>
#include <vector>

namespace uwb::solve::detail {

/// n choose k (small arguments).
inline long binomial(int n, int k) {
  long b = 1;
  for (int i = 1; i <= k; ++i) b = b * (n - k + i) / i;
  return b;
}

/// The next k-combination of 0 .. n-1 after `c` (increasing indices); false after the last.
inline bool next_combination(std::vector<int>& c, int n) {
  const int k = static_cast<int>(c.size());
  int i = k - 1;
  while (i >= 0 && c[static_cast<std::size_t>(i)] == n - k + i) --i;
  if (i < 0) return false;
  ++c[static_cast<std::size_t>(i)];
  for (int j = i + 1; j < k; ++j) c[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j - 1)] + 1;
  return true;
}

}  // namespace uwb::solve::detail
