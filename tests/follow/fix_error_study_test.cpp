// Tests of the tables of thesis 3.1.2's leader-fix studies (follow/fix_error_study.hpp): the
// summaries against hand-made trials (type-7 quantiles), each table against the trial runner it
// was built from, independence from how the runner splits the work, and option checks. Tiny
// seeded runs; seeds printed.
#include "uwb/follow/fix_error_study.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace uwb::follow {
namespace {

void print_seed(std::uint64_t seed) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
}

FixErrorTrial trial(double ex, double ey, int n_usable = 1) {
  FixErrorTrial t;
  t.uav_p_leader_r = Vec2(ex, ey);
  t.estimate_r = Vec2::Zero();  // e = p - p_hat
  t.n_usable = n_usable;
  t.status = n_usable > 0 ? SolveStatus::kOk : SolveStatus::kDegenerateGeometry;
  return t;
}

// A runner that counts its calls and runs the trials in chunks of 7, back to front.
struct ChunkedRunner {
  std::uint64_t seed;
  int* calls;
  std::vector<FixErrorTrial> operator()(const FixErrorScenario& s, std::int64_t n) const {
    ++*calls;
    std::vector<FixErrorTrial> out(static_cast<std::size_t>(n));
    for (std::int64_t first = (n - 1) / 7 * 7; first >= 0; first -= 7) {
      const auto part = run_fix_error_trials(s, seed, first, std::min<std::int64_t>(7, n - first));
      std::copy(part.begin(), part.end(), out.begin() + first);
    }
    return out;
  }
};

void expect_same(const FixErrorSummary& a, const FixErrorSummary& b) {
  EXPECT_EQ(a.st.usable, b.st.usable);
  EXPECT_EQ(a.st.mean_error_m, b.st.mean_error_m);
  EXPECT_EQ(a.st.cov_m2, b.st.cov_m2);
  EXPECT_EQ(a.p95_m, b.p95_m);
  EXPECT_EQ(a.norm_m, b.norm_m);
}

TEST(FixErrorStudy, SummaryOfHandMadeTrials) {
  // ||e|| = 0.5, 1, 2, 3 (3-4-5 triangles scaled) and one trial without a usable fix.
  const std::vector<FixErrorTrial> t{trial(0.3, 0.4), trial(2, 0, 0), trial(0.6, -0.8),
                                     trial(0, 2), trial(-1.8, 2.4)};
  const FixErrorSummary s = summarize_fix_error_trials(t);
  EXPECT_EQ(s.st.trials, 5);
  EXPECT_EQ(s.st.usable, 4);
  ASSERT_EQ(s.norm_m.size(), 4u);
  EXPECT_NEAR(s.norm_m[1], 1.0, 1e-15);  // trial order, the unusable one left out
  EXPECT_EQ(s.ex_m, (std::vector<double>{0.3, 0.6, 0, -1.8}));
  // Type 7 on {0.5, 1, 2, 3}: position q (n - 1) = 3q.
  EXPECT_NEAR(s.p50_m, 1.5, 1e-12);           // halfway between 1 and 2
  EXPECT_NEAR(s.p95_m, 2 + 0.85 * 1, 1e-12);  // position 2.85
  EXPECT_NEAR(s.p995_m, 2 + 0.985, 1e-12);
  EXPECT_NEAR(s.st.mean_error_m, 6.5 / 4, 1e-12);
}

TEST(FixErrorStudy, HelpersByHand) {
  EXPECT_DOUBLE_EQ(fig36_baseline_m(0), 0.1);
  EXPECT_DOUBLE_EQ(fig36_baseline_m(kFig36Baselines - 1), 0.5);
  std::int64_t sum = 0;
  for (int k = 0; k < kFig36Baselines; ++k) sum += fig36_trials(40, k);
  EXPECT_EQ(sum, 40);
  EXPECT_EQ(fig36_trials(40, 0), 4);  // 40 = 13 * 3 + 1: the first baseline gets one more
  EXPECT_EQ(fig36_trials(40, 1), 3);
  EXPECT_DOUBLE_EQ(round_up(0.31, 0.1), 0.4);
  EXPECT_DOUBLE_EQ(round_up(0, 0.1), 0.1);
  EXPECT_EQ(with_method({}, LeaderMethod::kLinear).fix.method, LeaderMethod::kLinear);
}

TEST(FixErrorStudy, BaselineTableIsTheRunnersTrials) {
  constexpr std::uint64_t kSeed = 7;
  print_seed(kSeed);
  int calls = 0;
  const FixErrorScenario base;
  const BaselineTable a = baseline_study(base, 13 * 30, ChunkedRunner{kSeed, &calls});
  EXPECT_EQ(calls, 2 * kFig36Baselines);
  const BaselineTable b = baseline_study(base, 13 * 30, serial_fix_error_runner(kSeed));
  ASSERT_EQ(a.rows.size(), 13u);
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    expect_same(a.rows[k].s.lls, b.rows[k].s.lls);
    expect_same(a.rows[k].s.nlls, b.rows[k].s.nlls);
  }
  // Row k is exactly the trials of its scenario.
  FixErrorScenario s = with_method(base, LeaderMethod::kLinear);
  s.baseline_m = fig36_baseline_m(4);
  const FixErrorStats direct = fix_error_stats(s, 30, kSeed);
  EXPECT_EQ(a.rows[4].baseline_m, s.baseline_m);
  EXPECT_EQ(a.rows[4].s.lls.st.mean_error_m, direct.mean_error_m);
  // The checks are what the rows say.
  bool below = true;
  for (const BaselineRow& r : a.rows)
    below = below && r.s.nlls.st.mean_error_m < r.s.lls.st.mean_error_m;
  EXPECT_EQ(a.nlls_below_lls, below);
  EXPECT_THROW(baseline_study(base, 12, serial_fix_error_runner(kSeed)), std::invalid_argument);
  FixErrorScenario bad = base;
  bad.repeats = 0;
  EXPECT_THROW(baseline_study(bad, 13, serial_fix_error_runner(kSeed)), std::invalid_argument);
}

TEST(FixErrorStudy, BiasTableShiftsTheErrorAndHistogramsCountEveryTrial) {
  constexpr std::uint64_t kSeed = 11;
  print_seed(kSeed);
  const BiasTable t = bias_study({}, 200, serial_fix_error_runner(kSeed), 20);
  ASSERT_EQ(t.rows.size(), kFig37Biases_m.size());
  // hi: a multiple of 0.1 m at or above every 99.5 % quantile.
  EXPECT_NEAR(std::round(t.hist_hi_m * 10), t.hist_hi_m * 10, 1e-9);
  for (const BiasRow& r : t.rows) {
    EXPECT_LE(r.s.lls.p995_m, t.hist_hi_m);
    EXPECT_LE(r.s.nlls.p995_m, t.hist_hi_m);
    std::int64_t in = 0;
    for (std::int64_t c : r.nlls_hist.count) in += c;
    EXPECT_EQ(in + r.nlls_hist.over + r.nlls_hist.under, r.s.nlls.st.usable);
    EXPECT_EQ(r.nlls_hist.count.size(), 20u);
  }
  // beta = 0 is the base scenario; an uncompensated 20 cm bias makes the fix worse.
  EXPECT_EQ(t.rows[0].s.nlls.st.mean_error_m,
            fix_error_stats(FixErrorScenario{}, 200, kSeed).mean_error_m);
  EXPECT_GT(t.rows.back().s.nlls.st.mean_error_m, t.rows[0].s.nlls.st.mean_error_m);
  EXPECT_THROW(bias_study({}, 0, serial_fix_error_runner(kSeed)), std::invalid_argument);
}

TEST(FixErrorStudy, RepeatsTableAgreesWithItself) {
  constexpr std::uint64_t kSeed = 13;
  print_seed(kSeed);
  const FixErrorScenario base;
  const std::vector<RepeatsVariant> v = fig38_variants(base);
  ASSERT_EQ(v.size(), 15u);
  EXPECT_EQ(v[0].name, "base: NLLS, N_rep 1");
  EXPECT_EQ(v[1].scenario.fix.method, LeaderMethod::kLinear);
  EXPECT_EQ(v.back().scenario.n_rep, 25);
  EXPECT_EQ(v[4].scenario.min_distance_m, 4);
  const RepeatsTable t = repeats_study(base, 40, serial_fix_error_runner(kSeed), 10);
  ASSERT_EQ(t.variants.size(), 15u);
  EXPECT_EQ(t.fig38[0].n_rep, 1);
  EXPECT_EQ(t.fig38[1].n_rep, 25);
  // The base variant is Fig. 3.8's N_rep 1 NLLS case, "LLS" its LLS case: same draws.
  expect_same(t.variants[0].s, t.fig38[0].s.nlls);
  expect_same(t.variants[1].s, t.fig38[0].s.lls);
  EXPECT_EQ(t.variants[1].method, LeaderMethod::kLinear);
  // Averaging 25 fixes shrinks R (about 25 times for unbiased independent fixes).
  EXPECT_DOUBLE_EQ(t.trace_ratio, t.fig38[0].s.nlls.st.cov_m2.trace() /
                                      t.fig38[1].s.nlls.st.cov_m2.trace());
  EXPECT_GT(t.trace_ratio, 5);
  // R ~ d^2: the distance where the base R reaches the thesis's, by its formula.
  EXPECT_DOUBLE_EQ(t.base_axis_m2, t.variants[0].s.st.cov_m2.trace() / 2);
  EXPECT_DOUBLE_EQ(t.mid_distance_m, 3);
  EXPECT_NEAR(t.thesis_distance_m,
              3 * std::sqrt((kThesisR_m2[0] + kThesisR_m2[2]) / 2 / t.base_axis_m2), 1e-12);
  for (const RepeatsRow& r : t.fig38) {
    EXPECT_DOUBLE_EQ(r.ex_hist[1].lo, -t.hist_hi_m);
    EXPECT_DOUBLE_EQ(r.ey_hist[0].hi, t.hist_hi_m);
    std::int64_t in = r.ex_hist[1].under + r.ex_hist[1].over;
    for (std::int64_t c : r.ex_hist[1].count) in += c;
    EXPECT_EQ(in, r.s.nlls.st.usable);
  }
  EXPECT_THROW(repeats_study(base, 1, serial_fix_error_runner(kSeed)), std::invalid_argument);
}

}  // namespace
}  // namespace uwb::follow
