// The seeded Table 2.2 generator (sim/way_montecarlo.hpp) on a tiny run: sigma_rho = 0 is exact,
// the table does not depend on how the trials are split (the CLI's threads), a seed repeats and
// another seed differs, and the error grows with sigma_rho.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "uwb/sim/way_montecarlo.hpp"

namespace uwb::sim {
namespace {

constexpr std::uint64_t kWayMcSeed = 5;

TEST(WayTable22, TinySeededRun) {
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(kWayMcSeed));
  const relative::WayMonteCarloOptions o;
  const std::int64_t trials = 40;
  const std::vector<relative::WayTableRow> rows = way_table22(o, kWayMcSeed, trials);
  ASSERT_EQ(rows.size(), o.sigma_rho_m.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].sigma_rho_m, o.sigma_rho_m[k]);
    EXPECT_EQ(rows[k].trials, trials);
    EXPECT_EQ(rows[k].usable + rows[k].degenerate + rows[k].no_turn + rows[k].too_few +
                  rows[k].other + rows[k].wrong_flip,
              trials);
  }
  EXPECT_GT(rows[0].usable, 30);
  EXPECT_LT(rows[0].max_abs_m, 1e-6);  // sigma_rho = 0: exact
  // The per-axis sigma grows with sigma_rho (mean over the four nodes).
  double last = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    double s = 0;
    for (const Vec2& sd : rows[k].sd_m) s += sd.sum() / 8;
    EXPECT_GT(s, last) << k;
    EXPECT_GT(s, 0.3 * o.sigma_rho_m[k]);
    EXPECT_LT(s, 2.0 * o.sigma_rho_m[k]);
    last = s;
  }
  // Any split of the trials gives the same trials (streams per trial).
  const auto whole = run_way_trials(o, kWayMcSeed, 2, 0, trials);
  auto split = run_way_trials(o, kWayMcSeed, 2, 0, 13);
  const auto rest = run_way_trials(o, kWayMcSeed, 2, 13, trials - 13);
  split.insert(split.end(), rest.begin(), rest.end());
  ASSERT_EQ(split.size(), whole.size());
  for (std::size_t t = 0; t < whole.size(); ++t) {
    EXPECT_EQ(split[t].status, whole[t].status);
    EXPECT_EQ(split[t].error_m, whole[t].error_m);
  }
  const auto again = way_table22(o, kWayMcSeed, trials);
  EXPECT_EQ(again[3].sd_m, rows[3].sd_m);
  const auto other = way_table22(o, kWayMcSeed + 1, trials);
  EXPECT_NE(other[3].sd_m, rows[3].sd_m);
}

}  // namespace
}  // namespace uwb::sim
