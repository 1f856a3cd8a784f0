// The closed-loop leader-follower (sim/follow_loop.hpp) on the shipped scenario: the UAV keeps
// the leader at about d* through sharp turns, the KF tracks the leader better than the raw fixes,
// runs are deterministic per seed, and bad scenarios are refused with the field named.
#include "uwb/sim/follow_loop.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "seed.hpp"
#include "uwb/follow/calibration.hpp"
#include "uwb/io/scenario.hpp"

namespace uwb::sim {
namespace {

Scenario shipped(std::uint64_t seed, double duration_s) {
  const auto path =
      std::filesystem::path(UWB_SOURCE_DIR) / "scenarios" / "leader-follower.yaml";
  Scenario s = io::read_scenario(path.string(), seed);
  s.duration_s = duration_s;
  return s;
}

FollowLoopOptions thesis_options() {
  FollowLoopOptions o;
  o.models = follow::thesis_table_3_1().range_models();
  o.fix_cov_trials = 2000;  // R from a Monte Carlo of the rig's fix error, as uwbkit follow
  return o;
}

TEST(FollowLoop, FollowsTheLeaderThroughSharpTurns) {
  const std::uint64_t seed = 3;
  uwb::test::print_seed(seed);
  const FollowLoopResult r = run_follow_loop(shipped(seed, 60), thesis_options());
  const FollowLoopSummary s = summarize(r, 5.0);
  std::printf("steps %zu, tracking RMSE %.3f m (fixes %.3f), distance %.2f [%.2f, %.2f] m, "
              "stopped %.1f %%\n",
              r.steps.size(), s.track_rmse_m, s.fix_rmse_m, s.distance_mean_m, s.distance_min_m,
              s.distance_max_m, 100 * s.stopped_fraction);
  // About 33 steps/s: 3 anchors x 5 repeats x 2 ms slots.
  EXPECT_GT(r.steps.size(), 60u * 30u);
  EXPECT_EQ(r.anchor_ids, (std::vector<std::string>{"U0", "U1", "U2"}));
  EXPECT_LT(s.track_rmse_m, 0.18);
  EXPECT_LT(s.track_rmse_m, s.fix_rmse_m);  // the KF helps
  // The UAV keeps the leader near d* = 2 m (the tag 1.4 m below the UAV is seen about 0.07 m
  // closer than it is, so the UAV holds a little more), and never runs away or into it.
  EXPECT_GT(s.distance_mean_m, 1.9);
  EXPECT_LT(s.distance_mean_m, 3.0);
  EXPECT_GT(s.distance_min_m, 1.2);
  EXPECT_LT(s.distance_max_m, 5.0);
  EXPECT_EQ(r.counters.restarts, 1u);
}

TEST(FollowLoop, DeterministicPerSeed) {
  const FollowLoopResult a = run_follow_loop(shipped(5, 6), thesis_options());
  const FollowLoopResult b = run_follow_loop(shipped(5, 6), thesis_options());
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_EQ(a.steps[k].uav_p, b.steps[k].uav_p);
    EXPECT_EQ(a.steps[k].step.uav_p_leader, b.steps[k].step.uav_p_leader);
  }
  const FollowLoopResult c = run_follow_loop(shipped(6, 6), thesis_options());
  EXPECT_NE(a.steps.back().uav_p, c.steps.back().uav_p);
}

TEST(FollowLoop, RefusesScenariosItCannotFly) {
  FollowLoopOptions o = thesis_options();
  o.uav = "drone";
  try {
    run_follow_loop(shipped(1, 1), o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "bodies: no body 'drone' (the UAV)");
  }
  o = thesis_options();
  o.leader_tag = "X";
  EXPECT_THROW(run_follow_loop(shipped(1, 1), o), std::invalid_argument);
  o = thesis_options();
  o.command_latency_s = 0;
  try {
    run_follow_loop(shipped(1, 1), o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "options: command_latency_s: must be > 0 and finite");
  }
  Scenario s = shipped(1, 1);
  s.protocol = DtdoaProtocol{};
  EXPECT_THROW(run_follow_loop(s, thesis_options()), std::invalid_argument);
}

}  // namespace
}  // namespace uwb::sim
