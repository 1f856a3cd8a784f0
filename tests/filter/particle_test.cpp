// Particle filter (filter/particle_filter.hpp) and its pieces: systematic resampling is
// unbiased (copy counts floor/ceil of n w, mean n w over seeded pointer offsets), ESS, the
// seeded generator, log-weights immune to the likelihood's offset, the weight-collapse guard
// (flatten and reinitialise, NaN likelihoods counted), and tracking a CV target with an RMSE
// near the Kalman filter's on the same linear-Gaussian data.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/filter/gaussian_proposal.hpp"
#include "uwb/filter/kalman_filter.hpp"
#include "uwb/filter/particle_filter.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/filter/resampling.hpp"
#include "uwb/model/constant_velocity.hpp"
#include "uwb/model/random_walk.hpp"

namespace uwb::filter {
namespace {

void print_seed(std::uint64_t seed) {
  uwb::test::print_seed(seed);
}

TEST(SystematicResampling, CountsAreFloorOrCeilAndUnbiased) {
  const std::uint64_t seed = 17;
  print_seed(seed);
  Rng rng(seed);
  const std::vector<double> w = {0.005, 0.3, 0.0, 0.1234, 0.2716, 0.05, 0.25};
  const int n = 40;
  constexpr int kTrials = 20000;
  std::vector<int> idx(n);
  std::vector<double> mean(w.size(), 0.0);
  for (int t = 0; t < kTrials; ++t) {
    systematic_resample(w, rng.uniform(), idx);
    std::vector<int> count(w.size(), 0);
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(idx[i], 0);
      ASSERT_LT(idx[i], static_cast<int>(w.size()));
      if (i > 0) {
        ASSERT_GE(idx[i], idx[i - 1]);
      }
      ++count[idx[i]];
    }
    for (std::size_t j = 0; j < w.size(); ++j) {
      const double e = n * w[j];
      ASSERT_GE(count[j], std::floor(e) - 1e-9) << j;
      ASSERT_LE(count[j], std::ceil(e) + 1e-9) << j;
      mean[j] += static_cast<double>(count[j]) / kTrials;
    }
  }
  // Each count takes two adjacent values, so its sd is <= 1/2 and the mean's <= 0.5/sqrt(kTrials).
  for (std::size_t j = 0; j < w.size(); ++j) EXPECT_NEAR(mean[j], n * w[j], 5 * 0.5 / std::sqrt(kTrials)) << j;
  EXPECT_EQ(mean[2], 0.0);  // a zero weight is never copied
}

TEST(SystematicResampling, PreconditionsFailLoudly) {
  std::vector<int> idx(3);
  EXPECT_THROW(systematic_resample(std::vector<double>{}, 0.5, idx), PreconditionError);
  EXPECT_THROW(systematic_resample(std::vector<double>{1.0}, 1.0, idx), PreconditionError);
}

TEST(EffectiveSampleSize, EqualOneHotAndKnownWeights) {
  EXPECT_NEAR(effective_sample_size(std::vector<double>(50, 0.02)), 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(effective_sample_size(std::vector<double>{0, 1, 0, 0}), 1.0);
  EXPECT_NEAR(effective_sample_size(std::vector<double>{0.5, 0.25, 0.25}), 1.0 / 0.375, 1e-12);
  EXPECT_EQ(effective_sample_size(std::vector<double>{}), 0.0);
}

TEST(FilterRng, SameSeedSameDrawsAndStandardMoments) {
  Rng a(99), b(99), c(100);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.normal(), b.normal());
  EXPECT_NE(a.normal(), c.normal());
  Rng r(123);
  double s = 0, s2 = 0, u = 0;
  constexpr int kDraws = 200000;
  for (int i = 0; i < kDraws; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
    const double v = r.uniform();
    ASSERT_GE(v, 0.0);
    ASSERT_LT(v, 1.0);
    u += v;
  }
  EXPECT_NEAR(s / kDraws, 0.0, 0.01);
  EXPECT_NEAR(s2 / kDraws, 1.0, 0.01);
  EXPECT_NEAR(u / kDraws, 0.5, 0.003);
}

TEST(ParticleFilter, WeightsFollowTheLikelihoodWhateverItsOffset) {
  // Log-weights: a likelihood shifted by -1e5 (exp() of it is 0 in doubles) gives the same
  // posterior weights as the unshifted one, once the collapse threshold is out of the way.
  ParticleOptions opts;
  opts.particles = 64;
  opts.resample_threshold = 1e-9;  // never resample here
  opts.min_log_likelihood = -std::numeric_limits<double>::infinity();
  ParticleFilter<1> a(opts, 1), b(opts, 1);
  a.initialize(Eigen::Matrix<double, 1, 1>(0), Eigen::Matrix<double, 1, 1>(1));
  b.initialize(Eigen::Matrix<double, 1, 1>(0), Eigen::Matrix<double, 1, 1>(1));
  auto ll = [](double offset) { return [offset](const Eigen::Matrix<double, 1, 1>& x) { return offset - 2.0 * (x(0) - 0.3) * (x(0) - 0.3); }; };
  const auto ra = a.update(ll(0.0));
  const auto rb = b.update(ll(-1e5));
  EXPECT_EQ(ra.status, ParticleStatus::kUpdated);
  EXPECT_EQ(rb.status, ParticleStatus::kUpdated);
  double sum = 0;
  for (int i = 0; i < 64; ++i) {
    EXPECT_NEAR(a.weights()[i], b.weights()[i], 1e-12);
    EXPECT_NEAR(std::exp(b.log_weights()[i]), b.weights()[i], 1e-15);
    sum += b.weights()[i];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(ra.ess, a.ess(), 1e-12);
  EXPECT_NEAR(rb.log_evidence - ra.log_evidence, -1e5, 1e-6);
}

TEST(ParticleFilter, ResamplesBelowTheEssThreshold) {
  ParticleOptions opts;
  opts.particles = 500;
  ParticleFilter<2> pf(opts, 4);
  pf.initialize(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
  // A weak likelihood keeps the ESS above n/2, a sharp one drops it below.
  const auto weak = pf.update([](const Eigen::Vector2d& x) { return -0.01 * x.squaredNorm(); });
  EXPECT_EQ(weak.status, ParticleStatus::kUpdated);
  EXPECT_GT(weak.ess, 250);
  const auto sharp = pf.update([](const Eigen::Vector2d& x) { return -50.0 * (x - Eigen::Vector2d(0.5, 0)).squaredNorm(); });
  EXPECT_EQ(sharp.status, ParticleStatus::kResampled);
  EXPECT_LT(sharp.ess, 250);
  EXPECT_NEAR(pf.ess(), 500, 1e-9);  // equal weights after resampling
  EXPECT_LT((pf.mean() - Eigen::Vector2d(0.5, 0)).norm(), 0.15);
}

TEST(ParticleFilter, CollapseGuardFlattensOrReinitialises) {
  ParticleOptions opts;
  opts.particles = 300;
  ParticleFilter<2> pf(opts, 21);
  pf.initialize(Eigen::Vector2d(1, 1), 0.01 * Eigen::Matrix2d::Identity());
  const auto before = pf.particles();
  // Every particle gets zero likelihood (-inf), a few NaN.
  int calls = 0;
  const auto r = pf.update([&calls](const Eigen::Vector2d&) {
    return (calls++ % 50 == 0) ? std::nan("") : -std::numeric_limits<double>::infinity();
  });
  EXPECT_EQ(r.status, ParticleStatus::kCollapseFlattened);
  EXPECT_EQ(r.invalid_likelihoods, 6);
  EXPECT_EQ(pf.particles(), before);
  EXPECT_NEAR(pf.ess(), 300, 1e-9);
  EXPECT_TRUE(pf.mean().allFinite());
  // Finite but hopeless: the best particle 100 sigma away (log-likelihood -5000 < -744).
  const auto far = pf.update([](const Eigen::Vector2d& x) { return -0.5 * (x - Eigen::Vector2d(11, 1)).squaredNorm() / 0.01; });
  EXPECT_EQ(far.status, ParticleStatus::kCollapseFlattened);
  EXPECT_LT(far.max_log_weight, -744);

  opts.on_collapse = CollapseAction::kReinitialise;
  ParticleFilter<2> pr(opts, 22);
  pr.initialize(Eigen::Vector2d(5, -5), 4 * Eigen::Matrix2d::Identity());
  for (int k = 0; k < 5; ++k)  // shrink the cloud well away from the prior's spread
    pr.update([](const Eigen::Vector2d& x) { return -0.5 * (x - Eigen::Vector2d(6, -5)).squaredNorm() / 0.01; });
  EXPECT_LT(pr.covariance().trace(), 0.5);
  const auto re = pr.update([](const Eigen::Vector2d&) { return -std::numeric_limits<double>::infinity(); });
  EXPECT_EQ(re.status, ParticleStatus::kCollapseReinitialised);
  EXPECT_LT((pr.mean() - Eigen::Vector2d(5, -5)).norm(), 0.5);  // redrawn from N((5, -5), 4 I)
  EXPECT_NEAR(pr.covariance().trace(), 8.0, 1.5);
}

TEST(ParticleOptions, ValidateNamesTheBrokenField) {
  ParticleOptions o;
  EXPECT_EQ(o.validate(), "");
  o.particles = 0;
  EXPECT_EQ(o.validate(), "particles: must be >= 1");
  o = {};
  o.resample_threshold = 1.5;
  EXPECT_EQ(o.validate(), "resample_threshold: must be in (0, 1]");
  o = {};
  o.min_log_likelihood = std::nan("");
  EXPECT_EQ(o.validate(), "min_log_likelihood: must not be NaN or +inf");
  EXPECT_THROW(ParticleFilter<2>(o, 1), PreconditionError);
}

TEST(ParticleFilter, SameSeedSameRun) {
  ParticleOptions opts;
  opts.particles = 100;
  const GaussianProposal<model::RandomWalk<2>> q(model::RandomWalk<2>{0.1, 1.0});
  auto run = [&](std::uint64_t seed) {
    ParticleFilter<2> pf(opts, seed);
    pf.initialize(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity());
    for (int k = 0; k < 10; ++k) {
      pf.predict(q);
      pf.update([](const Eigen::Vector2d& x) { return -0.5 * (x - Eigen::Vector2d(1, 0)).squaredNorm() / 0.04; });
    }
    return pf.mean();
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

// Linear-Gaussian CV 2-D target with position fixes: the KF is optimal, so a bootstrap PF with
// the CV proposal must come close to its RMSE (and cannot beat it by more than noise).
TEST(ParticleFilter, TracksAConstantVelocityTargetNearTheKalmanRmse) {
  const std::uint64_t seed = 31337;
  print_seed(seed);
  Rng rng(seed);
  using Vec4 = Eigen::Vector4d;
  using Mat4 = Eigen::Matrix4d;
  const model::ConstantVelocity2D f{0.1, 0.5};
  constexpr double kSigma_m = 0.3;
  PositionMeasurement<4, 2> h;
  h.cov_m2 = kSigma_m * kSigma_m * Eigen::Matrix2d::Identity();
  const Mat4 sqrtQ = f.noise().llt().matrixL();
  const Mat4 P0 = Eigen::Vector4d(0.25, 0.25, 0.25, 0.25).asDiagonal();
  const GaussianProposal<model::ConstantVelocity2D> q(f);
  ParticleOptions opts;
  opts.particles = 2000;
  double se_kf = 0, se_pf = 0;
  int n = 0, resampled = 0, collapsed = 0;
  constexpr int kRuns = 4, kSteps = 100;
  for (int run = 0; run < kRuns; ++run) {
    Vec4 truth = P0.llt().matrixL() * rng.normal_vector<4>();
    KalmanFilter<4> kf(Vec4::Zero(), P0);
    ParticleFilter<4> pf(opts, seed + 1 + run);
    pf.initialize(Vec4::Zero(), P0);
    for (int k = 0; k < kSteps; ++k) {
      truth = f.predict(truth) + sqrtQ * rng.normal_vector<4>();
      const Eigen::Vector2d z = truth.head<2>() + kSigma_m * rng.normal_vector<2>();
      kf.predict(f);
      kf.update(h, z);
      pf.predict(q);
      const auto r = pf.update([&](const Vec4& x) {
        return -0.5 * (z - x.head<2>()).squaredNorm() / (kSigma_m * kSigma_m);
      });
      resampled += r.status == ParticleStatus::kResampled;
      collapsed += r.status == ParticleStatus::kCollapseFlattened;
      if (k >= 10) {
        se_kf += (kf.state().head<2>() - truth.head<2>()).squaredNorm();
        se_pf += (pf.mean().head<2>() - truth.head<2>()).squaredNorm();
        ++n;
      }
    }
  }
  const double rmse_kf = std::sqrt(se_kf / n), rmse_pf = std::sqrt(se_pf / n);
  std::printf("[ pf vs kf ] position RMSE: KF %.4f m, PF %.4f m (ratio %.3f), %d resamplings, %d collapses\n", rmse_kf,
              rmse_pf, rmse_pf / rmse_kf, resampled, collapsed);
  EXPECT_EQ(collapsed, 0);
  EXPECT_GT(resampled, 0);
  EXPECT_LT(rmse_pf, 1.10 * rmse_kf);
  EXPECT_GT(rmse_pf, 0.95 * rmse_kf);
}

}  // namespace
}  // namespace uwb::filter
