// Tests of the follower's anchor triangle and the leader fix (thesis 3.1.1).
#include "uwb/follow/leader_fix.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"
#include "uwb/follow/anchor_triangle.hpp"

namespace uwb::follow {
namespace {

constexpr double kExact_m = 1e-9;  // noise-free recovery tolerance (STYLE.md habit 9)

// Noise-free ranges rho = |p - a| + beta for `m` repeats per anchor.
std::vector<std::vector<double>> ranges_to(const std::array<Vec3, 3>& anchors, const Vec3& p,
                                           int m, const model::RangeBias& bias = {}) {
  std::vector<std::vector<double>> r(3);
  for (std::size_t i = 0; i < 3; ++i) {
    const double d = (p - anchors[i]).norm();
    r[i].assign(static_cast<std::size_t>(m), d + bias(d));
  }
  return r;
}

TEST(AnchorTriangle, EquilateralAtBaselineWithVertexForward) {
  const double b = kThesisBaseline_m;
  const auto a = anchor_triangle(b);
  for (const Vec3& ai : a) {
    EXPECT_NEAR(ai.head<2>().norm(), b, 1e-15);
    EXPECT_EQ(ai.z(), 0.0);
  }
  const double side = std::sqrt(3.0) * b;
  EXPECT_NEAR((a[0] - a[1]).norm(), side, 1e-15);
  EXPECT_NEAR((a[1] - a[2]).norm(), side, 1e-15);
  EXPECT_NEAR((a[2] - a[0]).norm(), side, 1e-15);
  EXPECT_NEAR((a[0] + a[1] + a[2]).norm(), 0.0, 1e-15);  // centred on the UAV
  EXPECT_NEAR(a[0].x(), b, 1e-15);                        // vertex on +X_u
  EXPECT_NEAR(a[0].y(), 0.0, 1e-15);
  EXPECT_GT(a[1].y(), 0.0);  // anchor 2 towards +Y_u
  const auto off = anchor_triangle(0.3, -0.05);
  for (const Vec3& ai : off) EXPECT_EQ(ai.z(), -0.05);
}

class LeaderFixExact : public ::testing::TestWithParam<LeaderMethod> {};

TEST_P(LeaderFixExact, NoiseFreeRangesRecoverLeaderOnGroundPlane) {
  const auto anchors = anchor_triangle(kThesisBaseline_m);
  const model::RangeModel none;
  LeaderFixOptions opts;
  opts.method = GetParam();
  for (double h : {0.0, 1.5, 4.0}) {
    for (const Vec2& p_r : {Vec2(3.0, 0.0), Vec2(2.0, -1.5), Vec2(-1.0, 4.0)}) {
      for (int m : {1, 5}) {
        opts.height_m = h;
        const Vec3 p(p_r.x(), p_r.y(), h);  // the tag on the ground: z = +h in <U>
        const auto r = ranges_to(anchors, p, m);
        const LeaderFix f = locate_leader(anchors, r, std::span(&none, 1), opts);
        ASSERT_EQ(f.status, SolveStatus::kOk) << "h=" << h << " m=" << m;
        EXPECT_NEAR((f.uav_p_leader - p).norm(), 0.0, kExact_m) << "h=" << h << " m=" << m;
        EXPECT_EQ(f.n_used, 3 * m);
        EXPECT_TRUE(f.cov_m2.allFinite());
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, LeaderFixExact,
                         ::testing::Values(LeaderMethod::kLinear, LeaderMethod::kGaussNewton,
                                           LeaderMethod::kLevenbergMarquardt));

TEST(LeaderFix, AveragedRepeatsGiveOneObservationPerAnchor) {
  const auto anchors = anchor_triangle(0.2);
  const Vec3 p(2.5, 0.7, 1.2);
  const model::RangeModel none;
  LeaderFixOptions opts;
  opts.height_m = 1.2;
  opts.average_repeats = true;
  const LeaderFix f = locate_leader(anchors, ranges_to(anchors, p, 5), std::span(&none, 1), opts);
  ASSERT_EQ(f.status, SolveStatus::kOk);
  EXPECT_EQ(f.n_used, 3);
  EXPECT_NEAR((f.uav_p_leader - p).norm(), 0.0, kExact_m);
}

TEST(LeaderFix, BiasCompensationRemovesKnownPerAnchorBias) {
  // Table 3.1's constant biases, plus a slope on anchor 3 to exercise the affine inverse.
  const auto anchors = anchor_triangle(0.2);
  const Vec3 p(3.0, -0.4, 1.0);
  const model::RangeBias biases[3] = {{0.584, 0}, {0.695, 0}, {0.617, 0.01}};
  std::vector<std::vector<double>> r(3);
  std::vector<model::RangeModel> models(3);
  for (std::size_t i = 0; i < 3; ++i) {
    const double d = (p - anchors[i]).norm();
    r[i].assign(5, d + biases[i](d));
    models[i].bias = biases[i];
  }
  LeaderFixOptions opts;
  opts.height_m = 1.0;
  for (LeaderMethod meth : {LeaderMethod::kLinear, LeaderMethod::kGaussNewton}) {
    opts.method = meth;
    const LeaderFix fixed = locate_leader(anchors, r, models, opts);
    ASSERT_EQ(fixed.status, SolveStatus::kOk);
    EXPECT_NEAR((fixed.uav_p_leader - p).norm(), 0.0, kExact_m);
    // Without compensation the fix is far off (the thesis's Fig. 3.7 point).
    const model::RangeModel none;
    const LeaderFix raw = locate_leader(anchors, r, std::span(&none, 1), opts);
    EXPECT_GT((raw.uav_p_leader - p).norm(), 0.1);
  }
}

TEST(LeaderFix, ConservativeProjectionMakesAnElevatedLeaderAppearCloser) {
  // Tag 1 m above the ground (z = h - 1 in <U>, Z_u down), solved with z = h: the planar
  // estimate is closer than the true planar position (thesis 3.1.1, delta >= 0).
  const auto anchors = anchor_triangle(0.2);
  const double h = 2.0;
  const Vec3 p(4.0, 0.0, h - 1.0);
  const model::RangeModel none;
  LeaderFixOptions opts;
  opts.height_m = h;
  const LeaderFix f = locate_leader(anchors, ranges_to(anchors, p, 1), std::span(&none, 1), opts);
  ASSERT_TRUE(usable(f.status));
  EXPECT_LT(f.uav_p_leader_r().norm(), p.head<2>().norm());
  EXPECT_EQ(f.uav_p_leader.z(), h);
}

TEST(LeaderFix, NoisyNllsCovarianceMatchesSampleCovariance) {
  // Monte Carlo: b = 20 cm, m_i = 5, sigma = 41 mm (Table 3.1 a1), seed printed.
  constexpr std::uint64_t kSeed = 20240531;
  uwb::test::print_seed(kSeed, "LeaderFix Monte Carlo");
  uwb::Rng rng(kSeed);
  const auto anchors = anchor_triangle(0.2);
  const Vec3 p(3.0, 0.5, 1.5);
  model::RangeModel m;
  m.sigma = model::RangeSigma{0.041, 0, 1e-3};
  LeaderFixOptions opts;
  opts.height_m = 1.5;
  constexpr int kTrials = 2000;
  Mat2 S = Mat2::Zero();
  Vec2 mean = Vec2::Zero();
  Mat2 cov_sum = Mat2::Zero();
  for (int t = 0; t < kTrials; ++t) {
    auto r = ranges_to(anchors, p, 5);
    for (auto& ri : r)
      for (double& x : ri) x += rng.normal(0.0, 0.041);
    const LeaderFix f = locate_leader(anchors, r, std::span(&m, 1), opts);
    ASSERT_TRUE(usable(f.status));
    const Vec2 e = f.uav_p_leader_r() - p.head<2>();
    mean += e;
    S += e * e.transpose();
    cov_sum += f.cov_m2;
  }
  mean /= kTrials;
  S = S / kTrials - mean * mean.transpose();
  const Mat2 C = cov_sum / kTrials;
  std::printf("sample/predicted trace ratio %.4f (sample trace %.4g m^2)\n", S.trace() / C.trace(),
              S.trace());
  // Trace of the sample covariance within 15 % of the predicted one (sampling error of a
  // variance with 2000 trials is ~3 %; the linearisation at 3 m with b = 0.2 m adds bias).
  EXPECT_NEAR(S.trace() / C.trace(), 1.0, 0.15) << "sample " << S << "\npredicted " << C;
}

TEST(LeaderFix, NllsIsMoreAccurateThanLlsAsInFig36) {
  // Thesis Fig. 3.6: with b = 20 cm and m_i = 5 the NLLS error is below the LLS error.
  // Table 3.1 sigmas, leaders on a ring of 3 m, h = 1.5 m; seed printed.
  constexpr std::uint64_t kSeed = 36;
  uwb::test::print_seed(kSeed, "LLS vs NLLS");
  uwb::Rng rng(kSeed);
  const double sigmas[3] = {0.041, 0.048, 0.038};
  const auto anchors = anchor_triangle(kThesisBaseline_m);
  std::vector<model::RangeModel> models(3);
  for (std::size_t i = 0; i < 3; ++i) models[i].sigma = model::RangeSigma{sigmas[i], 0, 1e-3};
  LeaderFixOptions lls, nlls;
  lls.method = LeaderMethod::kLinear;
  lls.height_m = nlls.height_m = 1.5;
  constexpr int kTrials = 1000;
  double err_lls = 0, err_nlls = 0;
  for (int t = 0; t < kTrials; ++t) {
    const double az = 2.0 * std::numbers::pi * t / kTrials;
    const Vec3 p(3.0 * std::cos(az), 3.0 * std::sin(az), 1.5);
    auto r = ranges_to(anchors, p, 5);
    for (std::size_t i = 0; i < 3; ++i) {
      for (double& x : r[i]) x += rng.normal(0.0, sigmas[i]);
    }
    err_lls += (locate_leader(anchors, r, models, lls).uav_p_leader - p).norm();
    err_nlls += (locate_leader(anchors, r, models, nlls).uav_p_leader - p).norm();
  }
  err_lls /= kTrials;
  err_nlls /= kTrials;
  std::printf("mean position error: LLS %.4f m, NLLS %.4f m\n", err_lls, err_nlls);
  EXPECT_LT(err_nlls, err_lls);
}

TEST(LeaderFix, DegenerateInputGivesStatusNotCrash) {
  const auto anchors = anchor_triangle(0.2);
  const Vec3 p(3.0, 0.0, 1.0);
  const model::RangeModel none;
  LeaderFixOptions opts;
  opts.height_m = 1.0;
  auto r = ranges_to(anchors, p, 3);
  // Too few anchors: anchor 3 has no range.
  auto two = r;
  two[2].clear();
  LeaderFix f = locate_leader(anchors, two, std::span(&none, 1), opts);
  EXPECT_EQ(f.status, SolveStatus::kTooFewMeasurements);
  EXPECT_TRUE(f.uav_p_leader.allFinite());
  EXPECT_EQ(f.cov_m2, Mat2::Zero());
  // Only two anchors in the rig.
  f = locate_leader(std::span(anchors.data(), 2), std::span(r.data(), 2), std::span(&none, 1),
                    opts);
  EXPECT_EQ(f.status, SolveStatus::kTooFewMeasurements);
  // NaN range.
  auto bad = r;
  bad[1][1] = std::numeric_limits<double>::quiet_NaN();
  f = locate_leader(anchors, bad, std::span(&none, 1), opts);
  EXPECT_EQ(f.status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(f.uav_p_leader.allFinite());
  EXPECT_EQ(f.uav_p_leader.z(), 1.0);
  // A range shorter than the bias: corrected range negative.
  model::RangeModel big;
  big.bias.b0_m = 10.0;
  f = locate_leader(anchors, r, std::span(&big, 1), opts);
  EXPECT_EQ(f.status, SolveStatus::kInvalidInput);
  // Collinear (all anchors coincident): degenerate geometry, still finite.
  const std::array<Vec3, 3> same = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  f = locate_leader(same, r, std::span(&none, 1), opts);
  EXPECT_FALSE(usable(f.status));
  EXPECT_TRUE(f.uav_p_leader.allFinite());
  EXPECT_TRUE(f.cov_m2.allFinite());
}

TEST(LeaderFixOptions, ValidateNamesTheBrokenField) {
  EXPECT_EQ(LeaderFixOptions{}.validate(), "");
  LeaderFixOptions o;
  o.height_m = -1;
  EXPECT_EQ(o.validate().rfind("height_m:", 0), 0u);
  o = {};
  o.height_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(o.validate().rfind("height_m:", 0), 0u);
  o = {};
  o.max_iterations = 0;
  EXPECT_EQ(o.validate().rfind("max_iterations:", 0), 0u);
  o = {};
  o.step_tolerance_m = 0;
  EXPECT_EQ(o.validate().rfind("step_tolerance_m:", 0), 0u);
  o = {};
  o.method = static_cast<LeaderMethod>(7);
  EXPECT_EQ(o.validate().rfind("method:", 0), 0u);
  // An invalid options struct is a programmer error: the precondition check fires.
  o = {};
  o.height_m = -1;
  const auto anchors = anchor_triangle(0.2);
  const std::vector<std::vector<double>> r(3, std::vector<double>{1.0});
  const model::RangeModel none;
  EXPECT_THROW(locate_leader(anchors, r, std::span(&none, 1), o), PreconditionError);
}

}  // namespace
}  // namespace uwb::follow
