// Descriptive statistics against hand-computed and numpy (type 7) values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uwb/core/stats.hpp"

namespace uwb {
namespace {

TEST(Stats, EmptyAndSingleInputsGiveZero) {
  const std::vector<double> none;
  EXPECT_EQ(mean(none), 0);
  EXPECT_EQ(sd(none), 0);
  EXPECT_EQ(rms(none), 0);
  EXPECT_EQ(quantile(none, 0.5), 0);
  EXPECT_EQ(mad(none), 0);
  EXPECT_EQ(sd(std::vector<double>{3.0}), 0);
}

TEST(Stats, MeanSdRms) {
  const std::vector<double> x{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(x), 5);
  EXPECT_DOUBLE_EQ(population_sd(x), 2);
  EXPECT_DOUBLE_EQ(sd(x), std::sqrt(32.0 / 7.0));
  EXPECT_DOUBLE_EQ(rms(std::vector<double>{3, 4}), std::sqrt(12.5));
}

TEST(Stats, QuantileInterpolatesLikeNumpy) {
  // numpy.quantile([1, 2, 3, 4, 10], q): 0.25 -> 2, 0.9 -> 7.6, 0.95 -> 8.8.
  const std::vector<double> x{10, 3, 1, 4, 2};
  EXPECT_DOUBLE_EQ(quantile(x, 0), 1);
  EXPECT_DOUBLE_EQ(quantile(x, 0.25), 2);
  EXPECT_NEAR(quantile(x, 0.9), 7.6, 1e-12);
  EXPECT_NEAR(quantile(x, 0.95), 8.8, 1e-12);
  EXPECT_DOUBLE_EQ(quantile(x, 1), 10);
  EXPECT_DOUBLE_EQ(median(std::vector<double>{4, 1, 3, 2}), 2.5);
  EXPECT_THROW(quantile(x, 1.5), PreconditionError);
}

TEST(Stats, InfiniteNeighboursDoNotGiveNan) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(quantile(std::vector<double>{1, inf, inf}, 0.75), inf);
}

TEST(Stats, MadIgnoresOneOutlier) {
  const std::vector<double> x{1, 2, 3, 4, 1000};
  EXPECT_DOUBLE_EQ(mad(x), 1);  // |x - 3| = 2 1 0 1 997 -> median 1
  EXPECT_DOUBLE_EQ(mad_sigma(x), 1.4826);
}

}  // namespace
}  // namespace uwb
