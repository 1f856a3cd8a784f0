// Tests of Fig. 3.10's table (sim/follow_tracking.hpp) on hand-made closed-loop results: which
// steps are scored, the pooled statistics (type-7 quantiles) and histograms by hand, and the
// options' checks. The closed-loop runs themselves are tested on the shipped scenario in
// tests/io/follow_loop_test.cpp.
#include "uwb/sim/follow_tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace uwb::sim {
namespace {

FollowLoopStep step(double t, bool tracking, Vec2 error, double distance_m) {
  FollowLoopStep s;
  s.step.t = t;
  s.step.tracking = tracking;
  s.true_uav_p_leader = Vec2(2, 0) + error;
  s.step.uav_p_leader = Vec2(2, 0);
  s.true_distance_m = distance_m;
  return s;
}

TEST(FollowTracking, ScoresTrackingStepsFromTheStartTime) {
  FollowLoopResult r;
  r.steps = {step(1, true, Vec2(9, 9), 2), step(5, false, Vec2(9, 9), 2),
             step(5, true, Vec2(0.25, 0), 2), step(6, true, Vec2(0, -0.5), 2)};
  const std::vector<Vec2> e = tracking_errors(r, 5);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], Vec2(0.25, 0));
  EXPECT_EQ(e[1], Vec2(0, -0.5));
  EXPECT_EQ(summarize(r, 5).n, e.size());  // the same steps as FollowLoopSummary
}

TEST(FollowTracking, PooledRowByHand) {
  FollowTrackingOptions o;
  o.from_s = 0;
  o.hist_half_width_m = 1;
  o.hist_bins = 4;
  FollowLoopResult a, b;
  a.steps = {step(0, true, Vec2(0.25, 0), 1), step(1, true, Vec2(-0.75, 0), 2)};
  b.steps = {step(0, true, Vec2(0, 0.5), 3), step(1, true, Vec2(0, 2), 4)};
  const std::vector<FollowLoopResult> runs{a, b};
  const FollowTrackingRow row = follow_tracking_row(runs, o);
  EXPECT_EQ(row.steps, 4u);
  ASSERT_EQ(row.runs.size(), 2u);
  EXPECT_EQ(row.runs[1].n, 2u);
  EXPECT_DOUBLE_EQ(row.mean_m.x(), -0.125);
  EXPECT_DOUBLE_EQ(row.mean_m.y(), 0.625);
  // sd of {0.25, -0.75, 0, 0}: mean -0.125, squared deviations sum to 0.5625.
  EXPECT_NEAR(row.sd_m.x(), std::sqrt(0.5625 / 3), 1e-12);
  // |e| = {0.25, 0.75, 0.5, 2}: rms and the type-7 p95 (position 2.85 of the sorted four).
  EXPECT_NEAR(row.rmse_m, std::sqrt((0.0625 + 0.5625 + 0.25 + 4) / 4), 1e-12);
  EXPECT_NEAR(row.p95_m, 0.75 + 0.85 * (2 - 0.75), 1e-12);
  EXPECT_DOUBLE_EQ(row.distance_mean_m, 2.5);
  EXPECT_NEAR(row.distance_p5_m, 1 + 0.15, 1e-12);
  EXPECT_NEAR(row.distance_p95_m, 3 + 0.85, 1e-12);
  // e_x in bins of 0.5 over [-1, 1): -0.75 | | 0, 0, 0.25 | ; e_y: 2 is over.
  EXPECT_EQ(row.ex_hist.count, (std::vector<std::int64_t>{1, 0, 3, 0}));
  EXPECT_EQ(row.ey_hist.count, (std::vector<std::int64_t>{0, 0, 2, 1}));
  EXPECT_EQ(row.ey_hist.over, 1);
}

TEST(FollowTracking, OptionsAreChecked) {
  FollowTrackingOptions o;
  EXPECT_TRUE(o.validate().empty());
  o.duration_s = 5;
  EXPECT_EQ(o.validate(), "duration_s: must be > from_s");
  EXPECT_THROW(follow_tracking_row({}, o), std::invalid_argument);
  o = {};
  o.hist_bins = 0;
  EXPECT_EQ(o.validate(), "hist_bins: must be >= 1");
  o = {};
  o.retreat_gain_per_s = -1;
  EXPECT_EQ(o.validate(), "retreat_gain_per_s: must be >= 0");
  Scenario s;  // no bodies
  EXPECT_THROW(with_walker(s, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uwb::sim
