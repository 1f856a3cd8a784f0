// filter::FixTracker (fix_tracker.hpp): a constant-velocity track over position fixes. Noise-
// free fixes of a constant-velocity target are followed exactly; noisy ones come out with a
// lower error than the fixes; an outlier is gated and a true jump re-opens the track; a gap
// restarts it; bad input leaves it as it was; the options name the broken field.
#include "uwb/filter/fix_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "uwb/core/random.hpp"

namespace uwb::filter {
namespace {

using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;

TEST(FixTracker, FollowsNoiseFreeConstantVelocityExactly) {
  FixTracker<2> t;
  const V2 v(1.0, -0.5);
  FixTracker<2>::Estimate e;
  for (int k = 0; k <= 200; ++k) {
    const double s = 0.05 * k;
    e = t.push(s, V2(1, 2) + s * v, 0.01 * M2::Identity());
  }
  EXPECT_LT((e.p - (V2(1, 2) + 10.0 * v)).norm(), 1e-6);
  EXPECT_LT((e.v - v).norm(), 1e-5);
  EXPECT_EQ(t.counters().fixes, 201u);
  EXPECT_EQ(t.counters().gated, 0u);
}

TEST(FixTracker, LowersTheErrorOfNoisyFixes) {
  const unsigned seed = 5;
  SCOPED_TRACE("seed " + std::to_string(seed));
  uwb::Rng rng(seed);
  FixTracker<2> t;
  double raw = 0, trk = 0;
  int count = 0;
  for (int k = 0; k < 2000; ++k) {
    const double s = 0.02 * k;
    const V2 truth(std::cos(0.1 * s) * 5, std::sin(0.1 * s) * 5);  // 0.5 m/s on a circle
    const V2 z = truth + 0.2 * rng.normal_vector<2>();
    const auto e = t.push(s, z, 0.04 * M2::Identity());
    if (k < 100) continue;
    raw += (z - truth).squaredNorm();
    trk += (e.p - truth).squaredNorm();
    ++count;
  }
  const double r = std::sqrt(raw / count), f = std::sqrt(trk / count);
  std::printf("fix RMSE %.3f m, tracked %.3f m\n", r, f);
  EXPECT_LT(f, 0.5 * r);
}

TEST(FixTracker, GatesAnOutlierAndReopensAfterATrueJump) {
  FixTracker<2> t;
  for (int k = 0; k < 50; ++k) t.push(0.1 * k, V2(0, 0), 0.01 * M2::Identity());
  const auto out = t.push(5.0, V2(3, 0), 0.01 * M2::Identity());  // 30 sigma away
  EXPECT_EQ(out.status, UpdateStatus::kGated);
  EXPECT_LT(out.p.norm(), 0.05);
  FixTracker<2>::Estimate e;
  for (int k = 1; k <= 10; ++k) e = t.push(5.0 + 0.1 * k, V2(3, 0), 0.01 * M2::Identity());
  EXPECT_EQ(t.counters().reopened, 1u);
  EXPECT_LT((e.p - V2(3, 0)).norm(), 0.1);
}

TEST(FixTracker, RestartsAfterAGapAndIgnoresBadInput) {
  FixTracker<3> t;
  t.push(0, Eigen::Vector3d(0, 0, 1), 0.01 * Eigen::Matrix3d::Identity());
  const auto bad = t.push(0.1, Eigen::Vector3d(NAN, 0, 1), 0.01 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(bad.status, UpdateStatus::kInvalidInput);
  const auto e = t.push(10, Eigen::Vector3d(5, 5, 1), 0.01 * Eigen::Matrix3d::Identity());
  EXPECT_TRUE(e.started);
  EXPECT_EQ(t.counters().restarts, 1u);
  EXPECT_EQ(e.p, Eigen::Vector3d(5, 5, 1));
}

TEST(FixTracker, OptionsNameTheBrokenField) {
  FixTrackerOptions o;
  EXPECT_EQ(o.validate(), "");
  o.q_m2ps3 = -1;
  EXPECT_EQ(o.validate().rfind("q_m2ps3:", 0), 0u);
  o = {};
  o.max_gap_s = 0;
  EXPECT_EQ(o.validate().rfind("max_gap_s:", 0), 0u);
  o = {};
  o.kalman.gate.probability = 1;
  EXPECT_EQ(o.validate().rfind("kalman.gate.probability:", 0), 0u);
}

}  // namespace
}  // namespace uwb::filter
