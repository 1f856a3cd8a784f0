// Robust multilateration: IRLS + gating recovers the truth with one grossly biased range, the
// weights / rejected fields say what happened, the minimum-measurement rule holds, and the
// status rules of the plain solvers carry over.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "uwb/core/check.hpp"
#include "uwb/solve/loss.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"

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
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  RecordProperty("seed", std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::uniform_int_distribution<int> pick(0, 5);
  const Vec3 truth(3.3, 2.7, 1.3);
  const int trials = 1000;
  double sq_robust = 0, sq_plain = 0, sq_oracle = 0;
  int caught = 0, within = 0, inconsistent = 0;
  for (int t = 0; t < trials; ++t) {
    auto obs = ranges(kSix, truth);
    for (auto& o : obs) o.range_m += 0.1 * n01(rng);
    const int bad = pick(rng);
    obs[static_cast<std::size_t>(bad)].range_m += 3.0;
    const Result r = solve_robust(obs, {});
    // After the rejection five ranges leave one degree of freedom, whose chi-square test fails
    // for 0.1 % of consistent sets (RobustOptions::consistency_probability): those say so.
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
