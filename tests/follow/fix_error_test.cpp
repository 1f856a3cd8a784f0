// Tests of the leader-fix error Monte Carlo (thesis 3.1.2, Figs 3.6-3.8 and R). Seeds printed.
#include "uwb/follow/fix_error.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>

#include "seed.hpp"
#include "uwb/core/check.hpp"

namespace uwb::follow {
namespace {

constexpr double kExact_m = 1e-9;  // noise-free recovery tolerance (STYLE.md habit 9)

void print_seed(const char* what, std::uint64_t seed) { uwb::test::print_seed(seed, what); }

FixErrorScenario lls(FixErrorScenario s) {
  s.fix.method = LeaderMethod::kLinear;
  return s;
}

// The 2-D CRLB of p_r (z known) for m ranges per anchor with per-anchor sigma, at p.
Mat2 crlb_2d(const FixErrorScenario& s, const Vec3& p) {
  const auto a = anchor_triangle(s.baseline_m);
  Mat2 J = Mat2::Zero();
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 u = (p - a[i]).normalized();
    const double sigma = s.radios[i].sigma((p - a[i]).norm());
    J += s.repeats * u.head<2>() * u.head<2>().transpose() / (sigma * sigma);
  }
  return J.inverse();
}

TEST(FixError, NoiseFreeRadiosGiveZeroError) {
  constexpr std::uint64_t kSeed = 1;
  print_seed("noise-free", kSeed);
  FixErrorScenario s;
  for (auto& r : s.radios) r.sigma = model::RangeSigma{0, 0, 0};  // Table 3.1 bias, no noise
  s.n_rep = 2;
  for (const FixErrorScenario& sc : {s, lls(s)}) {
    const auto t = run_fix_error_trials(sc, kSeed, 0, 200);
    for (const FixErrorTrial& x : t) {
      ASSERT_EQ(x.status, SolveStatus::kOk);
      ASSERT_EQ(x.n_usable, 2);
      EXPECT_NEAR(x.error_r().norm(), 0.0, kExact_m);
      const double d = x.uav_p_leader_r.norm();
      EXPECT_GE(d, s.min_distance_m);
      EXPECT_LE(d, s.max_distance_m);
    }
    const FixErrorStats st = summarize_fix_error(t);
    EXPECT_EQ(st.usable, 200);
    EXPECT_LT(st.mean_error_m, kExact_m);
    EXPECT_LT(st.cov_m2.norm(), 1e-15);
  }
}

TEST(FixError, TrialsDependOnlyOnSeedAndIndex) {
  constexpr std::uint64_t kSeed = 20240601;
  print_seed("chunking", kSeed);
  FixErrorScenario s;
  s.n_rep = 3;
  const auto all = run_fix_error_trials(s, kSeed, 0, 300);
  std::vector<FixErrorTrial> chunked;
  for (auto [first, count] : {std::pair<int, int>{0, 100}, {100, 37}, {137, 1}, {138, 162}}) {
    const auto c = run_fix_error_trials(s, kSeed, first, count);
    chunked.insert(chunked.end(), c.begin(), c.end());
  }
  ASSERT_EQ(chunked.size(), all.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    EXPECT_EQ(all[k].uav_p_leader_r, chunked[k].uav_p_leader_r) << k;
    EXPECT_EQ(all[k].estimate_r, chunked[k].estimate_r) << k;
  }
  const FixErrorStats a = summarize_fix_error(all), b = summarize_fix_error(chunked);
  EXPECT_EQ(a.mean_error_m, b.mean_error_m);
  EXPECT_EQ(a.cov_m2, b.cov_m2);
  EXPECT_EQ(fix_error_covariance(s, 300, kSeed), a.cov_m2);
  // Another seed gives other leaders; another estimator the same leaders and noise.
  EXPECT_NE(run_fix_error_trials(s, kSeed + 1, 0, 1)[0].uav_p_leader_r, all[0].uav_p_leader_r);
  const auto l = run_fix_error_trials(lls(s), kSeed, 0, 300);
  for (std::size_t k = 0; k < all.size(); ++k)
    EXPECT_EQ(l[k].uav_p_leader_r, all[k].uav_p_leader_r) << k;
}

TEST(FixError, ErrorShrinksWithBaselineAndNllsBeatsLlsAsInFig36) {
  constexpr std::uint64_t kSeed = 36;
  print_seed("baseline", kSeed);
  double prev_nlls = 1e9, prev_lls = 1e9;
  for (double b : {0.1, 0.2, 0.3, 0.5}) {
    FixErrorScenario s;
    s.baseline_m = b;
    const double e_nlls = fix_error_stats(s, 2000, kSeed).mean_error_m;
    const double e_lls = fix_error_stats(lls(s), 2000, kSeed).mean_error_m;
    std::printf("b = %.1f m: mean error LLS %.4f m, NLLS %.4f m\n", b, e_lls, e_nlls);
    EXPECT_LT(e_nlls, prev_nlls) << "b = " << b;
    EXPECT_LT(e_lls, prev_lls) << "b = " << b;
    EXPECT_LE(e_nlls, e_lls) << "b = " << b;
    prev_nlls = e_nlls;
    prev_lls = e_lls;
  }
}

TEST(FixError, NllsCovarianceAtOnePointIsNearTheCrlb) {
  // One leader position (distance and bearing ranges collapsed), b = 0.5 m so that the
  // linearisation holds; Table 3.1 sigmas, m_i = 5. The sample covariance's trace within 10 % of
  // the CRLB's (sampling error of a variance with 4000 trials ~2 %).
  constexpr std::uint64_t kSeed = 3131;
  print_seed("CRLB", kSeed);
  FixErrorScenario s;
  s.baseline_m = 0.5;
  s.min_distance_m = s.max_distance_m = 3.0;
  s.min_bearing_rad = s.max_bearing_rad = 0.5;
  const Vec3 p(3.0 * std::cos(0.5), 3.0 * std::sin(0.5), s.height_m);
  const FixErrorStats st = fix_error_stats(s, 4000, kSeed);
  const Mat2 C = crlb_2d(s, p);
  std::printf("sample trace %.5g m^2, CRLB trace %.5g m^2, ratio %.3f\n", st.cov_m2.trace(),
              C.trace(), st.cov_m2.trace() / C.trace());
  EXPECT_NEAR(st.cov_m2.trace() / C.trace(), 1.0, 0.10) << st.cov_m2 << "\nCRLB\n" << C;
  EXPECT_NEAR(st.mean_e_m.norm(), 0.0, 4 * std::sqrt(C.trace() / 4000) + 0.01);
}

TEST(FixError, AveragingNRepFixesDividesTheCovariance) {
  // Fig. 3.8: the mean of N_rep = 25 fixes; R shrinks by ~25 when the fixes are unbiased.
  constexpr std::uint64_t kSeed = 38;
  print_seed("N_rep", kSeed);
  FixErrorScenario s;
  s.baseline_m = 0.4;
  s.min_distance_m = s.max_distance_m = 3.0;
  s.min_bearing_rad = s.max_bearing_rad = 0.0;
  const double one = fix_error_covariance(s, 2000, kSeed).trace();
  s.n_rep = 25;
  const double many = fix_error_covariance(s, 2000, kSeed).trace();
  std::printf("trace R: N_rep 1: %.5g m^2, N_rep 25: %.5g m^2, ratio %.1f\n", one, many,
              one / many);
  EXPECT_NEAR(one / many, 25.0, 25.0 * 0.15);
}

TEST(FixError, UncompensatedBiasPushesTheLeaderAway) {
  // An equal uncompensated bias beta on all anchors, noise-free radios: the leader appears
  // farther along its bearing. NLLS fits the 3-D distance d3 + beta with z = h, so the
  // horizontal distance grows by sqrt((d3 + beta)^2 - h^2) - d2; LLS differences squared ranges,
  // (d1 + beta)^2 - (di + beta)^2 ~ (d1^2 - di^2)(1 + beta / d3), so p_r scales by 1 + beta / d3,
  // beta d2 / d3 farther (d2, d3: horizontal and 3-D distance). The two differ: Fig. 3.7.
  constexpr std::uint64_t kSeed = 37;
  print_seed("bias", kSeed);
  constexpr double kBeta_m = 0.20;
  FixErrorScenario s;
  s.min_distance_m = s.max_distance_m = 3.0;
  s.min_bearing_rad = s.max_bearing_rad = 0.0;
  for (auto& r : s.radios) {
    r.bias.b0_m += kBeta_m;  // the compensation still has Table 3.1 only
    r.sigma = model::RangeSigma{0, 0, 0};
  }
  const double h = s.height_m, d3 = std::hypot(3.0, h);
  const double nlls_m = std::sqrt((d3 + kBeta_m) * (d3 + kBeta_m) - h * h) - 3.0;
  const double lls_m = kBeta_m * 3.0 / d3;
  for (const FixErrorScenario& sc : {s, lls(s)}) {
    const bool linear = sc.fix.method == LeaderMethod::kLinear;
    const FixErrorStats st = fix_error_stats(sc, 10, kSeed);
    std::printf("%s: E e_x %.4f m (expected %.4f), E e_y %.4f m\n", linear ? "LLS" : "NLLS",
                st.mean_e_m.x(), -(linear ? lls_m : nlls_m), st.mean_e_m.y());
    // e = truth - estimate < 0: farther; the formulas are first order in b / d.
    EXPECT_NEAR(st.mean_e_m.x(), -(linear ? lls_m : nlls_m), 0.005);
    // Off-axis only through the unequal Table 3.1 weights of anchors 2 and 3 (NLLS).
    EXPECT_NEAR(st.mean_e_m.y(), 0.0, 0.01);
  }
}

TEST(FixError, ElevatedTagAppearsCloser) {
  constexpr std::uint64_t kSeed = 5;
  print_seed("elevation", kSeed);
  FixErrorScenario s;
  for (auto& r : s.radios) r.sigma = model::RangeSigma{0, 0, 0};
  s.tag_elevation_m = 1.0;
  for (const FixErrorTrial& t : run_fix_error_trials(s, kSeed, 0, 50)) {
    ASSERT_TRUE(t.usable());
    EXPECT_LT(t.estimate_r.norm(), t.uav_p_leader_r.norm());
  }
}

TEST(FixError, ValidateNamesTheBrokenField) {
  EXPECT_EQ(FixErrorScenario{}.validate(), "");
  auto bad = [](auto change) {
    FixErrorScenario s;
    change(s);
    return s.validate();
  };
  EXPECT_EQ(bad([](auto& s) { s.baseline_m = 0; }).rfind("baseline_m:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.height_m = -1; }).rfind("height_m:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.max_distance_m = 1; }).rfind("max_distance_m:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.max_bearing_rad = -4; }).rfind("max_bearing_rad:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.repeats = 0; }).rfind("repeats:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.n_rep = 0; }).rfind("n_rep:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.radios.resize(2); }).rfind("radios:", 0), 0u);
  EXPECT_EQ(bad([](auto& s) { s.compensation[0].sigma.floor_m = 0; }).rfind("compensation:", 0),
            0u);
  EXPECT_EQ(bad([](auto& s) { s.fix.max_iterations = 0; }).rfind("fix.max_iterations:", 0), 0u);
  FixErrorScenario s;
  s.repeats = 0;
  EXPECT_THROW(run_fix_error_trials(s, 1, 0, 1), PreconditionError);
  EXPECT_THROW(run_fix_error_trials(FixErrorScenario{}, 1, -1, 1), PreconditionError);
}

}  // namespace
}  // namespace uwb::follow
