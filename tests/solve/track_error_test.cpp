// Track error on synthetic tracks with closed-form answers.
#include "uwb/solve/track_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uwb/core/check.hpp"

using namespace uwb;
using namespace uwb::solve;

namespace {
constexpr double kExact = 1e-12;

std::vector<TruthRecord> line_truth(int n, double dt) {  // x = t, y = 0, z = 0
  std::vector<TruthRecord> tr;
  for (int i = 0; i < n; ++i) tr.push_back({i * dt, "t", i * dt, 0, 0, {}});
  return tr;
}
PositionRecord at(double t, double x, double y, double z = 0) {
  PositionRecord p;
  p.t = t;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}
}  // namespace

TEST(TrackError, ConstantOffsetGivesThatOffsetAsRmse) {
  const auto tr = line_truth(11, 1.0);
  std::vector<PositionRecord> est;
  for (int i = 0; i < 20; ++i) {
    const double t = 0.5 * i + 0.13;  // between truth samples: interpolation is exercised
    est.push_back(at(t, t + 0.3, 0.4, 1.2));
  }
  const TrackError e = track_error(tr, est);
  ASSERT_EQ(e.stats_2d.n, 20u);
  EXPECT_NEAR(e.stats_2d.rmse, 0.5, kExact);
  EXPECT_NEAR(e.stats_2d.max, 0.5, kExact);
  EXPECT_NEAR(e.stats_3d.rmse, 1.3, kExact);
}

TEST(TrackError, RmseOfTwoKnownErrors) {
  const auto tr = line_truth(3, 1.0);
  const std::vector<PositionRecord> est = {at(0.5, 0.5, 3.0), at(1.5, 1.5, -4.0)};
  const TrackError e = track_error(tr, est);
  EXPECT_NEAR(e.stats_2d.rmse, std::sqrt((9.0 + 16.0) / 2.0), kExact);
  EXPECT_NEAR(e.stats_2d.mean, 3.5, kExact);
  EXPECT_NEAR(e.stats_2d.median, 3.5, kExact);
}

TEST(TrackError, InterpolationIsLinearInTime) {
  const std::vector<TruthRecord> tr = {{0, "t", 0, 0, 0, {}}, {2, "t", 4, -2, 1, {}}};
  Vec3 p;
  ASSERT_TRUE(interpolate_truth(tr, 0.5, p));
  EXPECT_NEAR((p - Vec3(1, -0.5, 0.25)).norm(), 0, kExact);
  ASSERT_TRUE(interpolate_truth(tr, 2.0, p));  // exactly on the last sample
  EXPECT_NEAR((p - Vec3(4, -2, 1)).norm(), 0, kExact);
}

TEST(TrackError, EdgesClampOrDrop) {
  const auto tr = line_truth(3, 1.0);  // t in [0, 2]
  const std::vector<PositionRecord> est = {at(-1, 0, 0), at(1, 1, 0), at(5, 2, 0)};
  const TrackError clamp = track_error(tr, est);
  EXPECT_EQ(clamp.stats_2d.n, 3u);
  EXPECT_NEAR(clamp.stats_2d.max, 0, kExact);  // clamped to the end samples
  TrackErrorOptions o;
  o.edge = TruthEdge::kDrop;
  const TrackError drop = track_error(tr, est, o);
  EXPECT_EQ(drop.stats_2d.n, 1u);
  EXPECT_EQ(drop.n_dropped, 2u);
  EXPECT_EQ(drop.index[0], 1u);
}

TEST(TrackError, TruthGapLimitDropsEstimatesInsideLongGaps) {
  const std::vector<TruthRecord> tr = {{0, "t", 0, 0, 0, {}}, {1, "t", 1, 0, 0, {}},
                                       {5, "t", 5, 0, 0, {}}};
  TrackErrorOptions o;
  o.max_truth_gap_s = 2.0;
  const TrackError e = track_error(tr, std::vector<PositionRecord>{at(0.5, 0.5, 0), at(3, 3, 0)}, o);
  EXPECT_EQ(e.stats_2d.n, 1u);
  EXPECT_EQ(e.n_dropped, 1u);
}

TEST(TrackError, TruthZOffsetShiftsOnlyThe3dError) {
  const auto tr = line_truth(3, 1.0);
  TrackErrorOptions o;
  o.truth_z_offset_m = 1.0;
  const TrackError e = track_error(tr, std::vector<PositionRecord>{at(1, 1, 0, 1.0)}, o);
  EXPECT_NEAR(e.stats_2d.rmse, 0, kExact);
  EXPECT_NEAR(e.stats_3d.rmse, 0, kExact);
}

TEST(TrackError, PercentileIsNumpyLinear) {
  EXPECT_NEAR(percentile({4, 1, 3, 2}, 50), 2.5, kExact);
  EXPECT_NEAR(percentile({4, 1, 3, 2}, 90), 3.7, kExact);
  EXPECT_NEAR(percentile({4, 1, 3, 2}, 0), 1, kExact);
  EXPECT_NEAR(percentile({4, 1, 3, 2}, 100), 4, kExact);
  EXPECT_EQ(percentile({}, 50), 0);
}

TEST(TrackError, UnsortedTruthIsAPreconditionError) {
  const std::vector<TruthRecord> tr = {{1, "t", 0, 0, 0, {}}, {0, "t", 0, 0, 0, {}}};
  EXPECT_THROW(track_error(tr, std::vector<PositionRecord>{at(0.5, 0, 0)}), PreconditionError);
}

TEST(TrackError, EmptyInputsGiveZeroStats) {
  const TrackError e = track_error({}, std::vector<PositionRecord>{at(0, 0, 0)});
  EXPECT_EQ(e.stats_2d.n, 0u);
  EXPECT_EQ(e.n_dropped, 1u);
  EXPECT_EQ(e.stats_2d.rmse, 0);
}
