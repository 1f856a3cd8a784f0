// The Table 2.2 trial (relative/way_montecarlo.hpp), simulation-free: layouts are inside the
// square with the asked steps and turn; with sigma_rho = 0 a trial recovers the static nodes and
// node 0's path exactly; the statistics are the plain mean and sample sd of the given errors,
// and each status lands in its column; options are validated; the thesis values are Table 2.2's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_util.hpp"
#include "uwb/core/random.hpp"
#include "uwb/relative/way_montecarlo.hpp"

namespace uwb::relative {
namespace {

using testing::print_seed;

// A uniform01 draw from the library's seeded generator (core/random.hpp).
struct Uniform {
  explicit Uniform(std::uint64_t seed) : rng(seed) {}
  double operator()() { return rng.uniform(); }
  uwb::Rng rng;
};

TEST(WayMonteCarlo, LayoutsAreInsideWithTheAskedStepsAndTurn) {
  const std::uint64_t seed = 81;
  print_seed(seed);
  Uniform u(seed);
  const WayMonteCarloOptions o;
  ASSERT_EQ(o.validate(), "");
  for (int t = 0; t < 200; ++t) {
    const WayLayout l = draw_way_layout(o, [&] { return u(); });
    for (const Vec2& p : l.p_static) EXPECT_TRUE((p.array() >= 0).all() && (p.array() <= 15).all());
    for (const Vec2& p : l.p0) EXPECT_TRUE((p.array() >= 0).all() && (p.array() <= 15).all());
    EXPECT_NEAR((l.p0[1] - l.p0[0]).norm(), 1.5, 1e-12);
    EXPECT_NEAR((l.p0[2] - l.p0[1]).norm(), 1.5, 1e-12);
    EXPECT_NEAR(turn_angle_rad(l.p0[0], l.p0[1], l.p0[2]), l.turn_rad, 1e-9);
    EXPECT_GE(std::abs(l.turn_rad), o.turn_min_rad);
    EXPECT_LE(std::abs(l.turn_rad), o.turn_max_rad);
  }
}

TEST(WayMonteCarlo, NoiseFreeTrialsRecoverTheTruth) {
  const std::uint64_t seed = 82;
  print_seed(seed);
  Uniform u(seed);
  const WayMonteCarloOptions o;
  int usable = 0;
  for (int t = 0; t < 100; ++t) {
    const WayLayout l = draw_way_layout(o, [&] { return u(); });
    int normals = 0;
    const WayTrial tr = run_way_trial(l, 0.0, [&] {
      ++normals;
      return 1.0;  // multiplied by sigma_rho = 0
    });
    EXPECT_EQ(normals, 30);  // 10 pairs x 3 epochs
    if (!tr.usable()) {
      // Only near-collinear layouts may fail (kDegenerateGeometry without a map).
      EXPECT_EQ(tr.status, SolveStatus::kDegenerateGeometry);
      continue;
    }
    ++usable;
    EXPECT_FALSE(tr.wrong_flip);
    for (int i = 0; i < kWayTableStatic; ++i) {
      EXPECT_LT(tr.error_m[static_cast<std::size_t>(i)].norm(), 1e-9);
      EXPECT_LT(tr.frame_error2_m2[static_cast<std::size_t>(i)], 1e-18);
    }
    EXPECT_LT(tr.path_error2_m2[0], 1e-18);
    EXPECT_LT(tr.path_error2_m2[1], 1e-18);
  }
  EXPECT_GE(usable, 90);
}

TEST(WayMonteCarlo, SummaryIsMeanAndSampleSdAndCountsEachStatus) {
  std::vector<WayTrial> v(6);
  const double xs[3] = {0.1, -0.2, 0.4};
  for (int k = 0; k < 3; ++k) {
    v[static_cast<std::size_t>(k)].status = SolveStatus::kOk;
    for (int i = 0; i < kWayTableStatic; ++i) {
      v[static_cast<std::size_t>(k)].error_m[static_cast<std::size_t>(i)] = Vec2(xs[k], 2 * xs[k]);
      v[static_cast<std::size_t>(k)].frame_error2_m2[static_cast<std::size_t>(i)] = 4.0;
    }
  }
  v[3].status = SolveStatus::kAmbiguousFlip;
  v[4].status = SolveStatus::kDegenerateGeometry;
  v[4].no_map = true;
  v[5].status = SolveStatus::kOk;
  v[5].wrong_flip = true;
  v[5].error_m[0] = Vec2(100, 100);  // not counted
  const WayTableRow r = summarize_way_trials(0.2, v);
  EXPECT_EQ(r.sigma_rho_m, 0.2);
  EXPECT_EQ(r.trials, 6);
  EXPECT_EQ(r.usable, 3);
  EXPECT_EQ(r.no_turn, 1);
  EXPECT_EQ(r.degenerate, 1);
  EXPECT_EQ(r.wrong_flip, 1);
  EXPECT_EQ(r.too_few + r.other, 0);
  const double mean = (0.1 - 0.2 + 0.4) / 3;
  const double sd = std::sqrt(((0.1 - mean) * (0.1 - mean) + (-0.2 - mean) * (-0.2 - mean) +
                               (0.4 - mean) * (0.4 - mean)) / 2);
  for (int i = 0; i < kWayTableStatic; ++i) {
    EXPECT_NEAR(r.mu_m[static_cast<std::size_t>(i)].x(), mean, 1e-15);
    EXPECT_NEAR(r.mu_m[static_cast<std::size_t>(i)].y(), 2 * mean, 1e-15);
    EXPECT_NEAR(r.sd_m[static_cast<std::size_t>(i)].x(), sd, 1e-15);
    EXPECT_NEAR(r.sd_m[static_cast<std::size_t>(i)].y(), 2 * sd, 1e-15);
    EXPECT_NEAR(r.frame_rms_m[static_cast<std::size_t>(i)], 2.0, 1e-15);
  }
  EXPECT_NEAR(r.max_abs_m, 0.8, 1e-15);
  const WayTableRow empty = summarize_way_trials(0.1, {});
  EXPECT_EQ(empty.usable, 0);
  EXPECT_EQ(empty.sd_m[0], Vec2::Zero());
}

TEST(WayMonteCarlo, OptionsAndThesisValues) {
  WayMonteCarloOptions o;
  o.sigma_rho_m = {};
  EXPECT_NE(o.validate(), "");
  o = {};
  o.sigma_rho_m = {0.1, -0.1};
  EXPECT_NE(o.validate(), "");
  o = {};
  o.step_m = 20;
  EXPECT_NE(o.validate(), "");
  o = {};
  o.turn_min_rad = 1.0;
  o.turn_max_rad = 0.5;
  EXPECT_NE(o.validate(), "");
  // Table 2.2: sigma_s of p_1 at 100 mm is 78 mm, sigma_u of p_4 at 400 mm 376 mm.
  EXPECT_EQ(way_table22_thesis_mm(2, 1, 0), 78);
  EXPECT_EQ(way_table22_thesis_mm(3, 4, 3), 376);
  EXPECT_EQ(way_table22_thesis_mm(0, 0, 2), 0);
}

}  // namespace
}  // namespace uwb::relative
