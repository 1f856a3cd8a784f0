// Tests of the tables of thesis 3.3.3 (Table 3.5, swarm::table35) and of Figs 3.23-3.24's pooled
// numbers (swarm::summarize_figure8): row layout, rows against the trial runners they come
// from, independence from how a runner splits the work, the findings' checks recomputed, and
// the pooled statistics of hand-made epochs. Tiny seeded runs; seeds printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "uwb/swarm/figure8.hpp"
#include "uwb/swarm/table35.hpp"

namespace uwb::swarm {
namespace {

Table35Options tiny(std::uint64_t seed) {
  Table35Options o;
  o.trials = 4;
  o.epochs = 3;
  o.seed = seed;
  return o;
}

TEST(Table35, RowsAreTheRunnersTrialsInTheirLayout) {
  constexpr std::uint64_t kSeed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  const Table35 t = table35(tiny(kSeed));
  ASSERT_EQ(t.rows.size(), 12u + 4u * 7u);
  EXPECT_EQ(t.rows[0].part, "a");
  EXPECT_EQ(t.rows[5].mu_mm, 500);  // (a): mu_eta index 1, sigma_eta index 1
  EXPECT_EQ(t.rows[5].sigma_mm, 300);
  EXPECT_EQ(t.rows[5].group, 1);
  EXPECT_EQ(t.rows[5].index, 1);
  EXPECT_EQ(t.rows[12].entity, "p1");
  EXPECT_EQ(t.rows[18].entity, "T");
  EXPECT_EQ(t.rows[18].index, 6);
  EXPECT_EQ(t.rows.back().group, 3);
  // Row (a) mu 500 sigma 300 is run_infra_error_trials of its scenario, in mm.
  InfraErrorScenario sc;
  sc.fix.toa_sigma_m = tiny(kSeed).toa_sigma_m;
  sc.mu_eta_m = 0.5;
  sc.sigma_eta_m = 0.3;
  std::vector<Vec2> e;
  for (const GroundTrial& g : run_infra_error_trials(sc, kSeed, 0, 4))
    if (g.usable()) e.push_back(g.error_m * 1000);
  const AxisStats direct = axis_stats(e);
  EXPECT_EQ(t.rows[5].error_mm.n, direct.n);
  EXPECT_EQ(t.rows[5].error_mm.mean_m, direct.mean_m);
  EXPECT_EQ(t.find("a", "T", 500, 300), &t.rows[5]);
  EXPECT_EQ(t.find("a", "T", 1, 2), nullptr);
  // The checks are what the rows say.
  EXPECT_EQ(t.wider_with_sigma_rho, t.find("b", "T", 0, 500)->error_mm.sd_m.norm() >
                                        t.find("b", "T", 0, 100)->error_mm.sd_m.norm());
}

TEST(Table35, ChunkedRunnersGiveTheSameTable) {
  constexpr std::uint64_t kSeed = 9;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  int calls = 0;
  Table35Runners r;
  r.infra = [&](const InfraErrorScenario& sc, std::int64_t n) {
    ++calls;
    auto a = run_infra_error_trials(sc, kSeed, 0, 1);
    const auto b = run_infra_error_trials(sc, kSeed, 1, n - 1);
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  r.ranging = [&](const RangingScenario& sc, std::int64_t n) {
    ++calls;
    auto a = run_ranging_trials(sc, kSeed, 0, 2);
    const auto b = run_ranging_trials(sc, kSeed, 2, n - 2);
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const Table35 a = table35(tiny(kSeed), r), b = table35(tiny(kSeed));
  EXPECT_EQ(calls, 16);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].error_mm.mean_m, b.rows[i].error_mm.mean_m) << i;
    EXPECT_EQ(a.rows[i].error_mm.sd_m, b.rows[i].error_mm.sd_m) << i;
  }
}

TEST(Table35, OptionsAreChecked) {
  Table35Options o;
  EXPECT_TRUE(o.validate().empty());
  EXPECT_GT(o.toa_sigma_m, 0.05);
  o.trials = 1;
  EXPECT_EQ(o.validate(), "trials: must be >= 2");
  EXPECT_THROW(table35(o), std::invalid_argument);
  o = {};
  o.toa_sigma_m = 0;
  EXPECT_EQ(o.validate(), "toa_sigma_m: must be > 0");
  o = {};
  o.epochs = 0;
  EXPECT_EQ(o.validate(), "epochs: must be >= 1");
}

Figure8Epoch epoch(int k, Vec2 error, SolveStatus st = SolveStatus::kOk, int swaps = 0) {
  Figure8Epoch e;
  e.epoch = k;
  e.truth = Vec2::Zero();  // so that the errors are exact
  e.estimate = e.truth + error;
  e.status = st;
  e.swaps = swaps;
  return e;
}

TEST(Figure8Summary, PooledNumbersOfHandMadeEpochs) {
  // Two runs; epoch 0 is not counted; one failed fix.
  const std::vector<std::vector<Figure8Epoch>> runs{
      {epoch(0, Vec2(9, 9)), epoch(1, Vec2(0.3, 0.4)),
       epoch(2, Vec2(-0.6, 0.8), SolveStatus::kOk, 1)},
      {epoch(0, Vec2(9, 9)), epoch(1, Vec2(0, 0), SolveStatus::kDegenerateGeometry),
       epoch(2, Vec2(1.2, -1.6), SolveStatus::kOk, 2)}};
  const Figure8Summary s = summarize_figure8(runs, 10);
  EXPECT_EQ(s.fixes, 4);
  EXPECT_EQ(s.failed, 1);
  EXPECT_EQ(s.error_m.n, 3);
  EXPECT_DOUBLE_EQ(s.swaps_per_run, 1.5);
  EXPECT_NEAR(s.error_m.mean_m.x(), 0.3, 1e-12);
  EXPECT_NEAR(s.error_m.mean_m.y(), -0.4 / 3, 1e-12);
  // |e| = 0.5, 1, 2: type-7 median 1, p95 at position 1.9 -> 1 + 0.9.
  EXPECT_NEAR(s.median_m, 1, 1e-12);
  EXPECT_NEAR(s.p95_m, 1.9, 1e-12);
  // |components| {0.3, 0.4, 0.6, 0.8, 1.2, 1.6}: 99.5 % at position 4.975 -> 1.59, up to 1.6.
  EXPECT_NEAR(s.hist_hi_m, 1.6, 1e-12);
  std::int64_t in = 0;
  for (std::int64_t c : s.ex_hist.count) in += c;
  EXPECT_EQ(in, 3);
  // e_y = -1.6 sits on the lower edge, which is inside.
  EXPECT_EQ(s.ey_hist.count[0], 1);
  EXPECT_EQ(s.ey_hist.under + s.ey_hist.over, 0);
}

}  // namespace
}  // namespace uwb::swarm
