// The fixed-width histogram (core/histogram.hpp) on hand-counted inputs.
#include "uwb/core/histogram.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace uwb {
namespace {

TEST(Histogram, CountsBinsAndTailsByHand) {
  // Bins of width 0.5 over [-1, 1): [-1, -0.5) [-0.5, 0) [0, 0.5) [0.5, 1).
  const std::vector<double> x{-1.5, -1.0, -0.75, -0.5, 0.0, 0.25, 0.49, 0.5, 0.999, 1.0, 7.0};
  const Histogram h = histogram(x, -1, 1, 4);
  EXPECT_EQ(h.count, (std::vector<std::int64_t>{2, 1, 3, 2}));
  EXPECT_EQ(h.under, 1);  // -1.5
  EXPECT_EQ(h.over, 2);   // 1.0 (the upper edge is exclusive) and 7.0
  EXPECT_DOUBLE_EQ(h.width(), 0.5);
  EXPECT_DOUBLE_EQ(h.edge(0), -1);
  EXPECT_DOUBLE_EQ(h.edge(4), 1);
  // Density: count / (n * width), n = every value given.
  EXPECT_DOUBLE_EQ(h.density(2, x.size()), 3.0 / (11 * 0.5));
  EXPECT_EQ(h.density(2, 0), 0);
}

TEST(Histogram, DensityIntegratesToTheFractionInside) {
  std::vector<double> x;
  for (int i = 0; i < 1000; ++i) x.push_back(std::sin(0.37 * i) * 1.3);  // some outside [-1, 1)
  const Histogram h = histogram(x, -1, 1, 40);
  double area = 0;
  std::int64_t inside = 0;
  for (std::size_t i = 0; i < h.count.size(); ++i) {
    area += h.density(i, x.size()) * h.width();
    inside += h.count[i];
  }
  EXPECT_EQ(inside + h.under + h.over, 1000);
  EXPECT_NEAR(area, static_cast<double>(inside) / 1000, 1e-12);
}

TEST(Histogram, NanCountsNowhere) {
  const std::vector<double> x{std::numeric_limits<double>::quiet_NaN(), 0.5};
  const Histogram h = histogram(x, 0, 1, 2);
  EXPECT_EQ(h.count, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(h.under + h.over, 0);
}

}  // namespace
}  // namespace uwb
