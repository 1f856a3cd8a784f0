// Shared helpers of the relative module: raw stress and the link graph (embedding.hpp).
#include "uwb/relative/embedding.hpp"

#include <vector>

#include "uwb/core/check.hpp"

namespace uwb::relative {

template <int D>
double raw_stress(const MatX& range_m, const MatX& weight, const Points<D>& points) {
  const int n = static_cast<int>(points.cols());
  UWB_CHECK(range_m.rows() == n && range_m.cols() == n, "raw_stress: range_m must be n x n");
  UWB_CHECK(weight.size() == 0 || (weight.rows() == n && weight.cols() == n),
            "raw_stress: weight must be empty or n x n");
  const bool all = weight.size() == 0;
  double s = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) {
      const double w = all ? 1.0 : weight(i, j);
      if (w <= 0) continue;
      const double r = range_m(i, j) - (points.col(i) - points.col(j)).norm();
      s += w * r * r;
    }
  return s;
}

std::vector<int> link_counts(const MatX& weight, int n) {
  std::vector<int> c(static_cast<std::size_t>(n), n - 1);
  if (weight.size() == 0) return c;
  UWB_CHECK(weight.rows() == n && weight.cols() == n, "link_counts: weight must be n x n");
  for (int i = 0; i < n; ++i) {
    int k = 0;
    for (int j = 0; j < n; ++j)
      if (j != i && weight(i, j) > 0) ++k;
    c[static_cast<std::size_t>(i)] = k;
  }
  return c;
}

bool links_connected(const MatX& weight, int n) {
  if (n <= 1 || weight.size() == 0) return true;
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<int> stack{0};
  seen[0] = 1;
  int reached = 1;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int j = 0; j < n; ++j)
      if (!seen[static_cast<std::size_t>(j)] && j != i && weight(i, j) > 0) {
        seen[static_cast<std::size_t>(j)] = 1;
        ++reached;
        stack.push_back(j);
      }
  }
  return reached == n;
}

template double raw_stress<2>(const MatX&, const MatX&, const Points<2>&);
template double raw_stress<3>(const MatX&, const MatX&, const Points<3>&);

}  // namespace uwb::relative
