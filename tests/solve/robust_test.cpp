// Robust multilateration: IRLS + gating recovers the truth with one grossly biased range, the
// weights / rejected fields say what happened, the minimum-measurement rule holds, and the
// status rules of the plain solvers carry over.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::solve {
namespace {

// A 3-D layout with real vertical spread: four wall anchors around the middle of a 7 x 6 x 3 m
// room, one on the floor and one on the ceiling. (A ceiling-only layout has a large VDOP: a
// single +3 m range then moves the plain estimate by metres, and after rejecting it the five
// left give 0.3-0.4 m vertical errors at sigma 0.1, so no 0.2 m check would hold.)
const std::vector<Vec3> kSix = {{0.0, 2.5, 1.5}, {7.0, 3.0, 1.6}, {3.0, 0.0, 1.4},
                                {4.0, 6.0, 1.5}, {3.0, 2.0, 0.0}, {4.0, 3.5, 3.0}};

std::vector<RangeObs> ranges(const std::vector<Vec3>& a, const Vec3& p, double sigma = 0.1) {
  std::vector<RangeObs> obs;
  for (const Vec3& x : a) obs.push_back({x, (p - x).norm(), sigma});
  return obs;
}

TEST(Robust, NoiseFreeExactWithAndWithoutOutlier) {
  const Vec3 truth(3, 2.5, 1.2);
  for (Loss loss : {Loss::kHuber, Loss::kCauchy, Loss::kTukey}) {
    SCOPED_TRACE(static_cast<int>(loss));
    RobustOptions ro;
    ro.loss = loss;
    ro.k = loss == Loss::kHuber ? 1.345 : loss == Loss::kCauchy ? 2.385 : 4.685;
    auto obs = ranges(kSix, truth);
    Result r = solve_robust(obs, {}, ro);
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), 1e-9);
    EXPECT_TRUE(r.rejected.empty());
    EXPECT_EQ(r.n_used, 6);
    EXPECT_NEAR(r.weights.minCoeff(), 1.0, 1e-12);
    obs[3].range_m += 3.0;
    r = solve_robust(obs, {}, ro);
    ASSERT_EQ(r.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - truth).norm(), 1e-9);
    ASSERT_EQ(r.rejected.size(), 1u);
    EXPECT_EQ(r.rejected[0], 3);
    EXPECT_EQ(r.weights(3), 0.0);
    EXPECT_EQ(r.n_used, 5);
    EXPECT_NEAR(r.residuals_m(3), 3.0, 1e-9);
  }
}

TEST(Robust, NoiseFree2DAndKnownHeight) {
  Options o;
  o.dim = 2;
  o.known_height_m = 1.0;
  const Vec3 truth(2, 4, 1.0);
  auto obs = ranges(kSix, truth);
  obs[0].range_m += 2.0;
  const Result r = solve_robust(obs, o);
  ASSERT_EQ(r.status, SolveStatus::kOk);
  EXPECT_LT((r.p_world - truth).norm(), 1e-9);
  EXPECT_EQ(r.rejected, std::vector<int>{0});
}

TEST(RobustMonteCarlo, OneOfSixBiasedThreeMetres) {
  const std::uint64_t seed = 424242;
  uwb::test::print_seed(seed);
  RecordProperty("seed", std::to_string(seed));
  uwb::Rng rng(seed);
  const Vec3 truth(3.3, 2.7, 1.3);
  const int trials = 1000;
  double sq_robust = 0, sq_plain = 0, sq_oracle = 0;
  int caught = 0, within = 0, inconsistent = 0;
  for (int t = 0; t < trials; ++t) {
    auto obs = ranges(kSix, truth);
    for (auto& o : obs) o.range_m += 0.1 * rng.normal();
    const int bad = static_cast<int>(rng.uniform_int(0, 5));
    obs[static_cast<std::size_t>(bad)].range_m += 3.0;
    const Result r = solve_robust(obs, {});
    // After the rejection five ranges leave one degree of freedom, whose chi-square test fails
    // for 0.1 % of consistent sets (RobustOptions::consistency_probability): those say so.
    // IRLS must converge: with this seed, before its Newton step, trials 535 and 779 ended at
    // max_irls_iterations (535 still moving after 100 rounds; two clipped residuals).
    ASSERT_TRUE(r.status == SolveStatus::kOk || r.status == SolveStatus::kInconsistent)
        << to_string(r.status) << " trial " << t << " iterations " << r.iterations << " rejected " << r.rejected.size();
    inconsistent += r.status == SolveStatus::kInconsistent ? 1 : 0;
    const double e = (r.p_world - truth).norm();
    sq_robust += e * e / trials;
    within += e < 0.2 ? 1 : 0;
    sq_plain += (solve_gauss_newton(obs, {}).p_world - truth).squaredNorm() / trials;
    auto good = obs;  // oracle: the five good ranges only
    good.erase(good.begin() + bad);
    sq_oracle += (solve_gauss_newton(good, {}).p_world - truth).squaredNorm() / trials;
    caught += (r.rejected.size() == 1 && r.rejected[0] == bad) ? 1 : 0;
  }
  std::printf("[ robust   ] RMS error robust %.3f m, plain GN %.3f m, oracle (5 good) %.3f m; "
              "outlier rejected %d/%d; error < 0.2 m in %d/%d; inconsistent %d\n",
              std::sqrt(sq_robust), std::sqrt(sq_plain), std::sqrt(sq_oracle), caught, trials,
              within, trials, inconsistent);
  EXPECT_LE(inconsistent, trials / 200);
  EXPECT_LT(std::sqrt(sq_robust), 0.2);
  EXPECT_GT(std::sqrt(sq_plain), 0.5);  // the test can fail: the outlier matters without IRLS
  EXPECT_GE(caught, trials * 99 / 100);
  // Five good ranges at sigma 0.1 leave an RMS 3-D error of about 0.16 m here, so "within
  // 0.2 m" holds for the RMS and for most, not all, single trials; the robust estimate must be
  // as good as the oracle that knows which range is bad.
  EXPECT_GE(within, trials * 75 / 100);
  EXPECT_LT(std::sqrt(sq_robust), 1.05 * std::sqrt(sq_oracle));
}

TEST(Robust, NeverRejectsBelowTheMinimum) {
  // Five anchors in 3-D with two bad ranges: the default keeps one redundant (Dim + 2 = 5), so
  // nothing can be rejected; max_rejected = 1 allows one.
  const Vec3 truth(3, 2, 1);
  auto obs = ranges({kSix.begin(), kSix.begin() + 5}, truth);
  obs[1].range_m += 4.0;
  const Result r = solve_robust(obs, {});
  EXPECT_TRUE(r.rejected.empty());
  EXPECT_EQ(r.n_used, 5);
  RobustOptions ro;
  ro.max_rejected = 1;
  const Result r1 = solve_robust(obs, {}, ro);
  EXPECT_EQ(r1.rejected, std::vector<int>{1});
  EXPECT_LT((r1.p_world - truth).norm(), 1e-9);
  ro.max_rejected = 0;
  EXPECT_TRUE(solve_robust(obs, {}, ro).rejected.empty());
  // Six anchors, three bad, default: at most 6 - 5 = 1 rejection.
  auto six = ranges(kSix, truth);
  six[0].range_m += 3;
  six[2].range_m += 5;
  six[4].range_m -= 4;
  EXPECT_LE(solve_robust(six, {}).rejected.size(), 1u);
  ro.max_rejected = 10;  // still bounded by Dim + 1 kept
  EXPECT_LE(solve_robust(six, {}, ro).rejected.size(), 2u);
}

TEST(Robust, ReopensAGoodAnchorRejectedFromABadStart) {
  // A tight gate from a far start: early estimates reject good anchors, which must come back.
  const Vec3 truth(3, 2, 1);
  auto obs = ranges(kSix, truth);
  obs[5].range_m += 3.0;
  RobustOptions ro;
  ro.loss = Loss::kCauchy;
  ro.k = 2.385;
  const Vec3 far(40, 30, -20);
  Options one;
  one.max_iterations = 2;  // the first rounds stop short of the minimum on purpose
  const Result r = solve_robust(obs, one, ro, &far);
  EXPECT_TRUE(usable(r.status));
  EXPECT_EQ(r.rejected, std::vector<int>{5});
  EXPECT_LT((r.p_world - truth).norm(), 1e-6);
}

TEST(Robust, StatusesCarryOver) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto obs = ranges(kSix, Vec3(1, 1, 1));
  obs[2].range_m = nan;
  EXPECT_EQ(solve_robust(obs, {}).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solve_robust(ranges({kSix[0], kSix[1], kSix[2]}, Vec3(1, 1, 1)), {}).status,
            SolveStatus::kTooFewMeasurements);
  Options tiny;
  tiny.max_distance_m = 1e-3;
  const Result d = solve_robust(ranges(kSix, Vec3(1, 1, 1)), tiny);
  EXPECT_EQ(d.status, SolveStatus::kDiverged);
  EXPECT_TRUE(d.p_world.allFinite());
  RobustOptions bad;
  bad.reopen_sigma = 5;  // above gate_sigma: programmer error
  EXPECT_THROW(solve_robust(ranges(kSix, Vec3(1, 1, 1)), {}, bad), uwb::PreconditionError);
}

TEST(Loss, WeightsAreDerivativesOverU) {
  for (Loss loss : {Loss::kHuber, Loss::kCauchy, Loss::kTukey}) {
    for (double u : {-5.0, -2.0, -0.7, 0.3, 1.2, 2.5, 4.0}) {
      const double k = 2.0, h = 1e-6;
      const double d = (loss_rho(loss, u + h, k) - loss_rho(loss, u - h, k)) / (2 * h);
      EXPECT_NEAR(loss_weight(loss, u, k), d / u, 1e-6) << static_cast<int>(loss) << " " << u;
    }
    EXPECT_EQ(loss_weight(loss, 0.0, 1.0), 1.0);
  }
}


// Two epochs of the shipped example (data/examples: anchor A3 in NLoS, +1.5 m, sigma 0.08 m)
// that defeated IRLS + gating from the biased start: the five good ranges have a second
// minimum mirrored through the nearly planar array (at t = 8.21 it even fits them better than
// the true one) in which A3 appears too SHORT. The robust solve must reject A3 and land on the
// true-side minimum of the five others: the oracle is Gauss-Newton on those five from truth.
TEST(RobustRegression, MirrorBasinOfTheExample) {
  const std::vector<Vec3> anchors = {{0, 0, 2.6}, {12, 0, 0.4}, {12, 8, 2.6},
                                     {0, 8, 0.5}, {6, 4, 2.9}, {6, -1, 1.5}};
  struct Case {
    std::array<double, 6> ranges;
    Vec3 truth;
  };
  const Case cases[] = {
      {{6.1947, 10.9247, 9.826, 5.3071, 3.8622, 7.1846}, {2.615972, 5.332929, 1.2}},
      {{4.1998, 10.4351, 11.0202, 6.6603, 4.2189, 5.8825}, {2.128812, 3.370671, 1.2}},
  };
  for (const auto& c : cases) {
    std::vector<RangeObs> obs, good;
    for (std::size_t i = 0; i < 6; ++i) {
      obs.push_back({anchors[i], c.ranges[i], 0.08});
      if (i != 3) good.push_back(obs.back());
    }
    const Result gn = solve_gauss_newton(obs);
    const Result oracle = solve_gauss_newton(good, {}, &c.truth);
    const Result r = solve_robust(obs);
    SCOPED_TRACE(::testing::Message() << "truth " << c.truth.transpose());
    EXPECT_GT((gn.p_world - c.truth).norm(), 2.0) << "the case no longer needs the robust solver";
    ASSERT_EQ(oracle.status, SolveStatus::kOk);
    EXPECT_LT((r.p_world - oracle.p_world).norm(), 1e-6) << "robust at " << r.p_world.transpose();
    EXPECT_EQ(r.status, SolveStatus::kOk);
    ASSERT_EQ(r.rejected.size(), 1u);
    EXPECT_EQ(r.rejected[0], 3);
  }
}

}  // namespace
}  // namespace uwb::solve

namespace uwb::solve {
namespace {

/// A test's seed, printed and recorded before its first draw.
std::uint64_t announced(std::uint64_t seed) {
  uwb::test::print_seed(seed);
  ::testing::Test::RecordProperty("seed", std::to_string(seed));
  return seed;
}

// Issue 22 part 3: six anchors in a 20 x 15 m hall at heights 0.2 to 6.1 m, sigma 0.1 m, a tag
// walking a loop at 1.2 m, one anchor +3 m on every one of 300 epochs (the case is run with
// each anchor as the bad one). The old solver stopped 9 to 41 of the 300 epochs at
// max-iterations (IRLS crawling at a rate of 0.96 towards a 1e-9 m step, gating only after it
// settled) and, with anchor 0 or 2 bad, picked the mirror solution 6 m up on 4 to 5 epochs.
TEST(RobustRegression, HallOfSixOneAnchorThreeMetresLongEveryEpoch) {
  const std::vector<Vec3> anchors = {{0, 0, 0.2},  {20, 0, 6.1},  {20, 15, 0.9},
                                     {0, 15, 5.2}, {10, -1, 3.4}, {11, 16, 1.8}};
  for (int bad = 0; bad < 6; ++bad) {
    SCOPED_TRACE(::testing::Message() << "anchor " << bad << " +3 m");
    Rng rng(announced(20261223));
    int ok = 0;
    double se = 0, so = 0;
    for (int e = 0; e < 300; ++e) {
      const double t = 0.1 * e;
      const Vec3 p(10 + 7 * std::cos(0.21 * t), 7.5 + 5 * std::sin(0.21 * t), 1.2);
      std::vector<RangeObs> obs, good;
      for (int i = 0; i < 6; ++i) {
        const Vec3& a = anchors[static_cast<std::size_t>(i)];
        obs.push_back({a, (p - a).norm() + 0.1 * rng.normal() + (i == bad ? 3.0 : 0.0), 0.1});
        if (i != bad) good.push_back(obs.back());
      }
      const Result r = solve_robust(obs);
      ok += r.status == SolveStatus::kOk ? 1 : 0;
      se += (r.p_world - p).squaredNorm();
      so += (solve_gauss_newton(good, {}, &p).p_world - p).squaredNorm();
    }
    std::printf("[ hall     ] anchor %d +3 m: %d/300 ok, RMSE %.3f m, oracle %.3f m\n", bad, ok,
                std::sqrt(se / 300), std::sqrt(so / 300));
    EXPECT_EQ(ok, 300);
    EXPECT_LE(std::sqrt(se), 1.15 * std::sqrt(so));
  }
}

/// One random layout: n anchors spread around the walls of a 20 x 15 m hall (an even spacing
/// jittered by 30 %, alternately low 0.2-2 m and high 4-6.1 m in 3-D, z = 0 in 2-D), a tag
/// inside at 0.5-2 m, sigma 0.1 m, and `outliers` of the ranges (TDoA: of the non-reference
/// arrivals) lengthened by 0.5 to 20 m.
struct Trial {
  std::vector<Vec3> anchors;
  Vec3 truth = Vec3::Zero();
  std::vector<double> measured_m;  ///< per anchor: distance + noise (+ outlier)
  std::vector<bool> bad;
};

Trial random_trial(Rng& rng, int dim, int n, int outliers, int first_bad) {
  Trial t;
  const double perimeter = 70, offset = rng.uniform() * perimeter;
  for (int i = 0; i < n; ++i) {
    const double u = std::fmod(offset + (i + rng.uniform(-0.3, 0.3)) * perimeter / n, perimeter);
    Vec3 a = u < 20 ? Vec3(u, 0, 0) : u < 35 ? Vec3(20, u - 20, 0) : u < 55 ? Vec3(55 - u, 15, 0) : Vec3(0, 70 - u, 0);
    a.z() = dim == 3 ? (i % 2 ? rng.uniform(0.2, 2.0) : rng.uniform(4.0, 6.1)) : 0.0;
    t.anchors.push_back(a);
  }
  const double x = rng.uniform(1, 19), y = rng.uniform(1, 14);
  t.truth = Vec3(x, y, dim == 3 ? rng.uniform(0.5, 2.0) : 0.0);
  t.bad.assign(static_cast<std::size_t>(n), false);
  for (int k = 0; k < outliers;) {
    const int b = first_bad + static_cast<int>(rng.uniform() * (n - first_bad));
    if (!t.bad[static_cast<std::size_t>(b)]) t.bad[static_cast<std::size_t>(b)] = true, ++k;
  }
  for (int i = 0; i < n; ++i)
    t.measured_m.push_back((t.truth - t.anchors[static_cast<std::size_t>(i)]).norm() + 0.1 * rng.normal() +
                           (t.bad[static_cast<std::size_t>(i)] ? rng.uniform(0.5, 20.0) : 0.0));
  return t;
}

// Seeded Monte Carlo over random layouts, 2-D and 3-D, ranges and DTDoA (pairs against anchor
// 0), one or two outliers of +0.5 to +20 m: every fix ok, and the RMSE within 1.15 x that of
// the oracle that drops the bad measurements (Gauss-Newton on the good ones from the truth).
// The layouts keep at least two degrees of freedom after the outliers are dropped: with one,
// another subset passes the test about as well as the true one in a few percent of 3-D layouts
// and no rule from one epoch's data tells them apart (bench/robust_mc.cpp measures that case).
TEST(RobustMonteCarlo, RandomLayoutsOneOrTwoOutliers) {
  const std::uint64_t seed = announced(2262201);
  constexpr int kTrials = 40;
  for (int dim : {2, 3})
    for (bool tdoa : {false, true})
      for (int outliers : {1, 2}) {
        SCOPED_TRACE(::testing::Message() << dim << "-D " << (tdoa ? "tdoa" : "ranges") << ", "
                                          << outliers << " outliers");
        Rng rng(mix_seed(seed, static_cast<std::uint64_t>(dim * 100 + tdoa * 10 + outliers)));
        Options o;
        o.dim = dim;
        int ok = 0;
        double se = 0, so = 0;
        for (int k = 0; k < kTrials; ++k) {
          // Enough for dim + 1 + 2 redundant good measurements (ranges) or pairs (TDoA).
          const int n = dim + 3 + outliers + (tdoa ? 1 : 0) + static_cast<int>(rng.uniform() * 3);
          const Trial t = random_trial(rng, dim, n, outliers, tdoa ? 1 : 0);
          Result r, oracle;
          if (!tdoa) {
            std::vector<RangeObs> obs, good;
            for (int i = 0; i < n; ++i) {
              obs.push_back({t.anchors[static_cast<std::size_t>(i)], t.measured_m[static_cast<std::size_t>(i)], 0.1});
              if (!t.bad[static_cast<std::size_t>(i)]) good.push_back(obs.back());
            }
            r = solve_robust(obs, o);
            oracle = solve_gauss_newton(good, o, &t.truth);
          } else {
            TdoaProblem pb;
            pb.anchors = t.anchors;
            pb.anchor_sigma_m.assign(static_cast<std::size_t>(n), 0.1);
            TdoaProblem gp = pb;
            for (int i = 1; i < n; ++i) {
              const double d = t.measured_m[static_cast<std::size_t>(i)] - t.measured_m[0];
              pb.pairs.push_back({0, i, d});
              if (!t.bad[static_cast<std::size_t>(i)]) gp.pairs.push_back({0, i, d});
            }
            r = solve_tdoa_robust(pb, o);
            oracle = solve_tdoa(gp, o, &t.truth);
          }
          ok += r.status == SolveStatus::kOk ? 1 : 0;
          se += (r.p_world - t.truth).squaredNorm();
          so += (oracle.p_world - t.truth).squaredNorm();
        }
        std::printf("[ layouts  ] %d-D %-6s %d outlier(s): %d/%d ok, RMSE %.3f m, oracle %.3f m, ratio %.3f\n",
                    dim, tdoa ? "tdoa" : "ranges", outliers, ok, kTrials, std::sqrt(se / kTrials),
                    std::sqrt(so / kTrials), std::sqrt(se / so));
        EXPECT_EQ(ok, kTrials);
        EXPECT_LE(std::sqrt(se / so), 1.15);
      }
}

}  // namespace
}  // namespace uwb::solve
