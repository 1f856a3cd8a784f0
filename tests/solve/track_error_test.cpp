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

// ---- zero-order-hold scoring (issue 22 part 4) ----------------------------------------------

TEST(HeldTrackError, HoldsTheLatestEstimateAtOrBeforeEachInstant) {
  const auto tr = line_truth(11, 1.0);  // truth x = t
  // Estimates exactly on the truth at t = 2 and t = 5; instants between and on them.
  const std::vector<PositionRecord> est = {at(2, 2, 0), at(5, 5, 0)};
  const std::vector<double> instants = {1.0, 2.0, 3.5, 5.0, 6.0};
  const HeldTrackError h = held_track_error(tr, est, instants);
  EXPECT_EQ(h.n_instants, 5u);
  EXPECT_EQ(h.n_missing, 1u);  // t = 1 is before our first estimate
  ASSERT_EQ(h.err.stats_2d.n, 4u);
  // At 2.0 and 5.0 the estimate is on time (error 0); at 3.5 the t = 2 estimate is 1.5 m
  // behind; at 6.0 the t = 5 one is 1 m behind.
  EXPECT_NEAR(h.err.err_2d_m[0], 0, kExact);
  EXPECT_NEAR(h.err.err_2d_m[1], 1.5, kExact);
  EXPECT_NEAR(h.err.err_2d_m[2], 0, kExact);
  EXPECT_NEAR(h.err.err_2d_m[3], 1.0, kExact);
  EXPECT_NEAR(h.err.stats_2d.rmse, std::sqrt((1.5 * 1.5 + 1.0) / 4.0), kExact);
  EXPECT_EQ(h.err.index[1], 0u);
  EXPECT_EQ(h.err.index[3], 1u);
  EXPECT_NEAR(h.hold_s[1], 1.5, kExact);
  EXPECT_EQ(h.n_held_long, 2u);  // 1.5 s and 1.0 s exceed the default 0.5 s
}

TEST(HeldTrackError, SilenceOnHardInstantsCostsWhatTheHeldFixIsOff) {
  // Truth moves 1 m/s; track A gives a fix every 0.1 s with a 0.2 m error, track B is silent
  // for 1 s in the middle: scored on its own fixes it looks perfect, held it does not.
  const auto tr = line_truth(11, 1.0);
  std::vector<PositionRecord> a, b;
  std::vector<double> instants;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    instants.push_back(t);
    a.push_back(at(t, t, 0.2));
    if (t < 4.0 - 1e-9 || t > 5.0 + 1e-9) b.push_back(at(t, t, 0));
  }
  EXPECT_NEAR(track_error(tr, b).stats_2d.rmse, 0, kExact);
  constexpr double kLongHold_s = 0.55;  // between two 0.1 s steps, away from float ties
  const HeldTrackError ha = held_track_error(tr, a, instants, {}, kLongHold_s);
  const HeldTrackError hb = held_track_error(tr, b, instants, {}, kLongHold_s);
  EXPECT_NEAR(ha.err.stats_2d.rmse, 0.2, 1e-9);
  EXPECT_EQ(ha.n_held_long, 0u);
  EXPECT_EQ(hb.n_missing, 0u);
  ASSERT_EQ(hb.err.stats_2d.n, 101u);
  EXPECT_NEAR(hb.err.stats_2d.max, 1.1, 1e-9);  // at t = 5.0, held from the fix at 3.9
  EXPECT_GT(hb.err.stats_2d.rmse, ha.err.stats_2d.rmse);
  EXPECT_EQ(hb.n_held_long, 6u);  // instants 4.5 .. 5.0 (hold 0.6 .. 1.1 s) after the fix at 3.9
}

TEST(HeldTrackError, NoEstimatesMeansEveryInstantMissing) {
  const auto tr = line_truth(3, 1.0);
  const std::vector<double> instants = {0.5, 1.5};
  const HeldTrackError h = held_track_error(tr, std::vector<PositionRecord>{}, instants);
  EXPECT_EQ(h.n_missing, 2u);
  EXPECT_EQ(h.err.stats_2d.n, 0u);
}

TEST(HeldTrackError, UnsortedEstimatesAreAPreconditionError) {
  const auto tr = line_truth(3, 1.0);
  const std::vector<double> instants = {1.0};
  EXPECT_THROW(held_track_error(tr, std::vector<PositionRecord>{at(1, 0, 0), at(0.5, 0, 0)}, instants),
               PreconditionError);
}

TEST(HeldTrackError, TruthEdgeRuleAppliesAtTheInstant) {
  const auto tr = line_truth(3, 1.0);  // t in [0, 2]
  TrackErrorOptions o;
  o.edge = TruthEdge::kDrop;
  const std::vector<double> instants = {1.0, 3.0};
  const HeldTrackError h = held_track_error(tr, std::vector<PositionRecord>{at(0, 0, 0)}, instants, o);
  EXPECT_EQ(h.err.stats_2d.n, 1u);
  EXPECT_EQ(h.err.n_dropped, 1u);
}

// ---- 2-D NEES (issue 22 part 6) -------------------------------------------------------------

TEST(Nees2d, ClosedFormValues) {
  Mat3 c = Mat3::Identity();
  c.topLeftCorner<2, 2>() << 4, 0, 0, 1;
  const auto nees_2d = [&](double ex, double ey) { return position_nees(Vec3(ex, ey, 7), c, 2); };
  EXPECT_NEAR(nees_2d(2, 0), 1.0, kExact);
  EXPECT_NEAR(nees_2d(2, 1), 2.0, kExact);
  c.topLeftCorner<2, 2>() << 2, 1, 1, 2;  // inverse (1/3) [2 -1; -1 2]
  EXPECT_NEAR(nees_2d(1, 1), 2.0 / 3.0, kExact);
  c.topLeftCorner<2, 2>().setZero();
  EXPECT_TRUE(std::isinf(nees_2d(1, 0)));
  c.topLeftCorner<2, 2>() << 1, 2, 2, 1;  // indefinite
  EXPECT_TRUE(std::isinf(nees_2d(1, 0)));
  EXPECT_NEAR(nees_stats(std::vector<double>{}, 2).threshold, -2.0 * std::log(0.003), 1e-9);
}

TEST(Nees2d, ZeroCovarianceGivesInfiniteNeesAndNoNaNInTheStats) {
  const auto tr = line_truth(11, 1.0);
  std::vector<PositionRecord> est;
  for (int i = 0; i < 4; ++i) est.push_back(at(i, i + 0.5, 0));  // cov left at zero
  const NeesStats s = nees_2d_stats(tr, est);
  ASSERT_EQ(s.n, 4u);
  EXPECT_TRUE(std::isinf(s.mean));
  EXPECT_TRUE(std::isinf(s.median));
  EXPECT_EQ(s.outside, 1.0);
}

TEST(Nees2d, StatsOverATrackWithKnownErrors) {
  const auto tr = line_truth(11, 1.0);
  std::vector<PositionRecord> est;
  // Covariance diag(0.25, 0.25): errors 0.5 m -> NEES 1, 2 m -> 16 (outside the 99.7 % ellipse).
  for (int i = 0; i < 10; ++i) {
    PositionRecord p = at(i, i + (i == 3 ? 2.0 : 0.5), 0);
    Mat3 c = Mat3::Identity() * 0.25;
    p.cov = pack_cov(c);
    est.push_back(p);
  }
  std::vector<double> per;
  const NeesStats s = nees_2d_stats(tr, est, {}, &per);
  ASSERT_EQ(s.n, 10u);
  ASSERT_EQ(per.size(), 10u);
  EXPECT_NEAR(per[3], 16.0, kExact);
  EXPECT_NEAR(s.mean, (9 * 1.0 + 16.0) / 10.0, kExact);
  EXPECT_NEAR(s.outside, 0.1, kExact);
  EXPECT_NEAR(s.median, 1.0, kExact);
}
