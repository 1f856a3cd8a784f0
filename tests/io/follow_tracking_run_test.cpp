// Fig. 3.10's closed-loop runs (sim::run_follow_tracking) on the shipped leader-follower
// scenario: deterministic per seed, the walker replaces the scenario's path and walks for the
// whole run (also past the file's duration_s), the retreat extension keeps the leader further
// away, and the runs pool into the table row. Short runs; seeds printed.
#include "uwb/sim/follow_tracking.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "uwb/io/scenario.hpp"

namespace uwb::sim {
namespace {

Scenario shipped_tracking() {
  const auto path =
      std::filesystem::path(UWB_SOURCE_DIR) / "scenarios" / "leader-follower.yaml";
  return io::read_scenario(path.string());
}

FollowTrackingOptions quick(double duration_s) {
  FollowTrackingOptions o;
  o.duration_s = duration_s;
  o.fix_cov_trials = 500;
  return o;
}

TEST(FollowTrackingRun, DeterministicPerSeedAndTheWalkerIsAnotherPath) {
  constexpr std::uint64_t kSeed = 4;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  const Scenario base = shipped_tracking();
  const auto o = quick(8);
  const FollowLoopResult a = run_follow_tracking(base, TrackingLeader::kWalker, o, kSeed);
  const FollowLoopResult b = run_follow_tracking(base, TrackingLeader::kWalker, o, kSeed);
  const FollowLoopResult p = run_follow_tracking(base, TrackingLeader::kScenarioPath, o, kSeed);
  ASSERT_FALSE(a.steps.empty());
  ASSERT_EQ(a.steps.size(), b.steps.size());
  EXPECT_EQ(a.steps.back().leader_p, b.steps.back().leader_p);
  EXPECT_NE(a.steps.back().leader_p, p.steps.back().leader_p);
  EXPECT_LE(a.steps.back().step.t, 8.0);
  const std::vector<FollowLoopResult> runs{a, b};
  const FollowTrackingRow row = follow_tracking_row(runs, o);
  EXPECT_EQ(row.steps, 2 * tracking_errors(a, o.from_s).size());
  EXPECT_GT(row.rmse_m, 0);
  EXPECT_LT(row.rmse_m, 0.5);
}

TEST(FollowTrackingRun, WalkerWalksPastTheFilesDuration) {
  constexpr std::uint64_t kSeed = 2;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  Scenario base = shipped_tracking();
  base.duration_s = 3;  // the file's duration; the run is longer
  const FollowLoopResult r = run_follow_tracking(base, TrackingLeader::kWalker, quick(8), kSeed);
  ASSERT_FALSE(r.steps.empty());
  Vec3 at5 = Vec3::Zero();
  for (const FollowLoopStep& s : r.steps)
    if (s.step.t <= 5) at5 = s.leader_p;
  // About 1.2 m/s: some 3 m in the last 3 s.
  EXPECT_GT((r.steps.back().leader_p - at5).norm(), 1.0);
}

}  // namespace
}  // namespace uwb::sim
