// The follower's on-board loop (follower.hpp): noise-free truth first (exact fixes, the
// prediction of eq. (3.6) under yaw and translation, p_d of Fig. 3.4, the set-point and the
// stop rule), then the gate against an outlier, then option validation.
#include "uwb/follow/follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/follow/anchor_triangle.hpp"

namespace uwb::follow {
namespace {

Mat2 rot(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Mat2() << c, -s, s, c).finished();
}

// A world with a UAV pose and a leader on the ground, both in the Z-down odometry frame.
struct World {
  UavPose uav;
  Vec2 leader = Vec2(5, 0);
  double h = 1.5;
  Vec2 in_uav() const { return rot(uav.yaw_rad).transpose() * (leader - uav.p_m); }
};

void feed(Follower& f, const World& w, int repeats, double sigma = 0, uwb::Rng* rng = nullptr) {
  const Vec2 p = w.in_uav();
  const Vec3 tag(p.x(), p.y(), w.h);
  for (int j = 0; j < repeats; ++j)
    for (std::size_t i = 0; i < f.anchors().size(); ++i) {
      const double r = (f.anchors()[i] - tag).norm();
      f.add_range(static_cast<int>(i), r + (rng ? sigma * rng->normal() : 0));
    }
}

std::vector<Vec3> triangle() {
  const auto a = anchor_triangle(kThesisBaseline_m);
  return {a.begin(), a.end()};
}

FollowerOptions small_r() {
  FollowerOptions o;
  o.fix_cov_m2 = 1e-4 * Mat2::Identity();
  o.velocity_smoothing_s = 0;
  return o;
}

TEST(Follower, NoiseFreeStaticLeaderIsLocatedExactlyAndApproachedAlongTheLineOfSight) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  World w;
  w.leader = Vec2(5, 1);
  EXPECT_FALSE(f.ready());
  feed(f, w, 5);
  ASSERT_TRUE(f.ready());
  const FollowerStep s = f.step(0.0, w.uav, w.h);
  EXPECT_TRUE(s.tracking);
  EXPECT_TRUE(s.restarted);
  EXPECT_LT((s.uav_p_leader - w.in_uav()).norm(), 1e-9);
  EXPECT_NEAR(s.cov_m2(0, 0), 1e-4, 1e-15);  // P_0 = R
  // Standing leader: p_d on the line of sight, d* short of the leader.
  const Vec2 los = w.in_uav().normalized();
  EXPECT_LT((s.uav_p_desired - (w.in_uav() - 2.0 * los)).norm(), 1e-9);
  // k_p |p_d| = 3.1 m/s, saturated at 2 m/s along p_d.
  EXPECT_NEAR(s.v_cmd_mps.norm(), 2.0, 1e-12);
  EXPECT_LT((s.v_cmd_mps.normalized() - s.uav_p_desired.normalized()).norm(), 1e-12);
  EXPECT_NEAR(s.yaw_rate_cmd_rps, std::clamp(1.5 * std::atan2(1.0, 5.0), -1.0, 1.0), 1e-12);
  EXPECT_FALSE(s.stopped);
  EXPECT_FALSE(f.ready());  // ranges consumed
}

TEST(Follower, StopsWhenTheLeaderIsCloserThanDesired) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  World w;
  w.leader = Vec2(1.5, 0.3);
  feed(f, w, 5);
  const FollowerStep s = f.step(0.0, w.uav, w.h);
  EXPECT_TRUE(s.stopped);
  EXPECT_EQ(s.v_cmd_mps, Vec2::Zero());
  EXPECT_EQ(f.counters().stops, 1u);

  FollowerOptions o = small_r();
  o.retreat_gain_per_s = 2.0;  // extension: back away along the line of sight
  Follower g(triangle(), {model::RangeModel{}}, o);
  feed(g, w, 5);
  const FollowerStep r = g.step(0.0, w.uav, w.h);
  EXPECT_TRUE(r.stopped);
  const Vec2 away = -2.0 * (2.0 - w.in_uav().norm()) * w.in_uav().normalized();
  EXPECT_LT((r.v_cmd_mps - away).norm(), 1e-9);
}

// Eq. (3.6): a leader fixed in the world, seen from a UAV that turns and moves, is predicted
// where it will appear; a step without a usable fix shows the prediction alone.
TEST(Follower, PredictionFollowsTheUavsYawAndDisplacement) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  World w;
  w.leader = Vec2(4, -2);
  feed(f, w, 5);
  f.step(0.0, w.uav, w.h);
  w.uav.yaw_rad = 0.5;
  w.uav.p_m = Vec2(0.3, 0.1);
  const FollowerStep s = f.step(0.05, w.uav, w.h);  // no ranges: too few, predict only
  EXPECT_EQ(s.fix.status, SolveStatus::kTooFewMeasurements);
  EXPECT_LT((s.uav_p_leader - w.in_uav()).norm(), 1e-9);
  EXPECT_NEAR(s.cov_m2(0, 0), 1e-4 + std::pow(2.0 * 0.05, 2), 1e-12);  // P + (v_m dt)^2
  EXPECT_EQ(f.counters().bad_fixes, 1u);
}

TEST(Follower, LiteralModelLeavesTheUavsTranslationToTheNoise) {
  FollowerOptions o = small_r();
  o.predict_motion = false;
  Follower f(triangle(), {model::RangeModel{}}, o);
  World w;
  feed(f, w, 5);
  f.step(0.0, w.uav, w.h);
  const Vec2 before = w.in_uav();
  w.uav.p_m = Vec2(0.3, 0);
  const FollowerStep s = f.step(0.05, w.uav, w.h);
  EXPECT_LT((s.uav_p_leader - before).norm(), 1e-9);  // (3.6) without input: C = I here
}

// Fig. 3.4: a leader walking at constant velocity; the velocity from two consecutive estimates
// is exact without noise, and p_d is d* behind the leader along its motion.
TEST(Follower, WalkingLeaderGivesItsVelocityAndAPointBehindIt) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  World w;
  w.leader = Vec2(5, 0);
  const Vec2 v(0.6, 0.8);  // 1 m/s
  FollowerStep s;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.05 * k;
    w.leader = Vec2(5, 0) + v * t;
    w.uav.p_m = Vec2(0.2 * t, 0.0);
    w.uav.yaw_rad = 0.1 * t;
    feed(f, w, 5);
    s = f.step(t, w.uav, w.h);
  }
  const Vec2 v_u = rot(w.uav.yaw_rad).transpose() * v;
  EXPECT_LT((s.leader_v_mps - v_u).norm(), 1e-6) << s.leader_v_mps.transpose();
  // The random-walk model of (3.6) lags a moving leader by v dt (1 - K) / K: < 1 mm here.
  EXPECT_LT((s.uav_p_leader - w.in_uav()).norm(), 1e-3);
  EXPECT_LT((s.uav_p_desired - (s.uav_p_leader - 2.0 * v_u)).norm(), 1e-6);
  // The set-point is k_p p_d plus the leader's velocity, saturated at 2 m/s.
  const Vec2 cmd = s.uav_p_desired + v_u;
  EXPECT_LT((s.v_cmd_mps - cmd * std::min(1.0, 2.0 / cmd.norm())).norm(), 1e-6);
}

TEST(Follower, GateHoldsOutAFiveSigmaOutlier) {
  const std::uint64_t seed = 11;
  uwb::test::print_seed(seed);
  uwb::Rng rng(seed);
  FollowerOptions o;
  o.fix_cov_m2 = 0.01 * Mat2::Identity();
  Follower f(triangle(), {model::RangeModel{}}, o);
  World w;
  for (int k = 0; k < 20; ++k) {
    feed(f, w, 5, 0.002, &rng);
    f.step(0.03 * k, w.uav, w.h);
  }
  // One fix 5 sigma of the innovation away (S = P + R, P about R/5 in steady state here).
  World far = w;
  far.leader = w.leader + Vec2(0, 0.8);
  feed(f, far, 5);
  const FollowerStep s = f.step(0.6, w.uav, w.h);
  EXPECT_EQ(s.update, filter::UpdateStatus::kGated);
  EXPECT_EQ(f.counters().gated, 1u);
  EXPECT_LT((s.uav_p_leader - w.in_uav()).norm(), 0.1);
}

TEST(Follower, AGapRestartsTheFilter) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  World w;
  feed(f, w, 5);
  f.step(0.0, w.uav, w.h);
  w.leader = Vec2(6, 2);
  feed(f, w, 5);
  const FollowerStep s = f.step(5.0, w.uav, w.h);  // > max_gap_s = 1 s
  EXPECT_TRUE(s.restarted);
  EXPECT_LT((s.uav_p_leader - w.in_uav()).norm(), 1e-9);
  EXPECT_EQ(f.counters().restarts, 2u);
}

TEST(Follower, NoEstimateBeforeAUsableFix) {
  Follower f(triangle(), {model::RangeModel{}}, small_r());
  f.add_range(0, 3.0);
  f.add_range(7, 3.0);     // unknown anchor
  f.add_range(1, NAN);     // non-finite
  const FollowerStep s = f.step(0.0, UavPose{}, 1.0);
  EXPECT_FALSE(s.tracking);
  EXPECT_EQ(s.v_cmd_mps, Vec2::Zero());
  EXPECT_FALSE(f.initialised());
  EXPECT_EQ(f.counters().dropped_ranges, 2u);
}

TEST(Follower, OptionsNameTheBrokenField) {
  EXPECT_EQ(FollowerOptions{}.validate(), "");
  auto broken = [](auto edit) {
    FollowerOptions o;
    edit(o);
    return o.validate();
  };
  EXPECT_EQ(broken([](auto& o) { o.repeats = 0; }), "repeats: must be >= 1");
  EXPECT_EQ(broken([](auto& o) { o.desired_distance_m = 0; }),
            "desired_distance_m: must be > 0 and finite");
  EXPECT_EQ(broken([](auto& o) { o.fix_cov_m2 = -Mat2::Identity(); }),
            "fix_cov_m2: must be symmetric positive definite");
  EXPECT_EQ(broken([](auto& o) { o.fix_cov_m2(0, 1) = 0.5; }),
            "fix_cov_m2: must be symmetric positive definite");
  EXPECT_EQ(broken([](auto& o) { o.max_yaw_rate_rps = 0; }),
            "max_yaw_rate_rps: must be > 0 and finite");
  EXPECT_EQ(broken([](auto& o) { o.retreat_gain_per_s = -1; }),
            "retreat_gain_per_s: must be >= 0 and finite");
  EXPECT_EQ(broken([](auto& o) { o.velocity_smoothing_s = -1; }),
            "velocity_smoothing_s: must be >= 0 and finite");
  EXPECT_EQ(broken([](auto& o) { o.kalman.gate.probability = 2; }),
            "kalman.gate.probability: must be in (0, 1)");
}

}  // namespace
}  // namespace uwb::follow
