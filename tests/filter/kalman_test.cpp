// Kalman and extended Kalman filters (filter/kalman_filter.hpp, extended_kalman_filter.hpp):
// steady state against closed forms (scalar random walk: the discrete Riccati root; the
// alpha-beta filter of the discrete white-noise acceleration model: Kalata's gains), noise-free
// recovery, NEES / NIS inside chi-square bounds over seeded Monte-Carlo runs (KF with position
// fixes, EKF with scalar ranges), the gate's false-alarm rate, gating of a 5-sigma outlier and
// re-opening after a true jump, degenerate and invalid input, Joseph-form positivity, option
// validation, and the thesis's leader tracker (eq. (3.6)) on a yawing UAV.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <vector>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/filter/extended_kalman_filter.hpp"
#include "uwb/filter/kalman_filter.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/filter/random.hpp"
#include "uwb/filter/range_measurement.hpp"
#include "uwb/model/constant_velocity.hpp"
#include "uwb/model/random_walk.hpp"
#include "uwb/model/relative_motion.hpp"

namespace uwb::filter {
namespace {

using Vec1 = Eigen::Matrix<double, 1, 1>;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

void print_seed(std::uint64_t seed) {
  uwb::test::print_seed(seed);
}

double chi2_quantile(double p, double dof) {
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

KalmanOptions no_gate() {
  KalmanOptions o;
  o.gate.enabled = false;
  return o;
}

TEST(KalmanSteadyState, ScalarRandomWalkMatchesTheRiccatiRoot) {
  // x_{k+1} = x_k + w, w ~ N(0, q); z = x + v, v ~ N(0, r). The prior variance solves
  // P = P - P^2 / (P + r) + q, i.e. P^2 - q P - q r = 0: P- = (q + sqrt(q^2 + 4 q r)) / 2.
  for (auto [q, r] : {std::pair{0.01, 1.0}, std::pair{1.0, 1.0}, std::pair{4.0, 0.25}}) {
    const model::RandomWalk<1> f{1.0, std::sqrt(q)};
    PositionMeasurement<1, 1> h;
    h.cov_m2 = Vec1(r);
    KalmanFilter<1> kf(Vec1(0), Vec1(100), no_gate());
    UpdateResult<1> last;
    double gain = 0;
    for (int k = 0; k < 300; ++k) {
      kf.predict(f);
      const double x_prior = kf.state()(0);
      last = kf.update(h, Vec1(1.0 + 0.01 * k));
      gain = (kf.state()(0) - x_prior) / last.innovation(0);
    }
    const double p_prior = (q + std::sqrt(q * q + 4 * q * r)) / 2;
    const double k_ss = p_prior / (p_prior + r);
    EXPECT_NEAR(last.innovation_cov(0, 0), p_prior + r, 1e-12) << q << " " << r;
    EXPECT_NEAR(gain, k_ss, 1e-12);
    EXPECT_NEAR(kf.covariance()(0, 0), (1 - k_ss) * p_prior, 1e-12);
  }
}

// Discrete white-noise acceleration (piecewise-constant acceleration per step), [BLK01] ch. 6:
// Q = sigma_a^2 G G^T, G = [dt^2/2; dt]. A process model written in the test, to show the
// filters take any model with the interface of model_concepts.hpp.
struct DiscreteWhiteAcceleration1D {
  static constexpr int kDim = 2;
  using State = Eigen::Vector2d;
  using Matrix = Eigen::Matrix2d;
  double dt_s = 0.1;
  double sigma_a = 1.0;
  Matrix transition() const { return (Matrix() << 1, dt_s, 0, 1).finished(); }
  State predict(const State& x, Matrix* J = nullptr) const {
    if (J) *J = transition();
    return transition() * x;
  }
  Matrix noise() const {
    const Eigen::Vector2d G(dt_s * dt_s / 2, dt_s);
    return sigma_a * sigma_a * G * G.transpose();
  }
};

TEST(KalmanSteadyState, AlphaBetaGainsMatchKalatasClosedForm) {
  // Kalata (1984): lambda = sigma_a dt^2 / sigma_v, alpha = -(l^2 + 8l - (l + 4) sqrt(l^2 + 8l)) / 8,
  // beta = (l^2 + 4l - l sqrt(l^2 + 8l)) / 4; the steady-state gain is [alpha, beta / dt].
  for (auto [dt, sa, sv] : {std::tuple{0.1, 1.0, 0.1}, std::tuple{1.0, 0.5, 2.0}, std::tuple{0.05, 3.0, 0.02}}) {
    const DiscreteWhiteAcceleration1D f{dt, sa};
    PositionMeasurement<2, 1> h;
    h.cov_m2 = Vec1(sv * sv);
    KalmanFilter<2> kf(Eigen::Vector2d::Zero(), 100 * Eigen::Matrix2d::Identity(), no_gate());
    Eigen::Vector2d gain = Eigen::Vector2d::Zero();
    for (int k = 0; k < 2000; ++k) {
      kf.predict(f);
      const Eigen::Vector2d prior = kf.state();
      const auto r = kf.update(h, Vec1(std::sin(0.1 * k)));
      if (std::abs(r.innovation(0)) > 1e-3) gain = (kf.state() - prior) / r.innovation(0);
    }
    const double l = sa * dt * dt / sv, s = std::sqrt(l * l + 8 * l);
    const double alpha = -(l * l + 8 * l - (l + 4) * s) / 8;
    const double beta = (l * l + 4 * l - l * s) / 4;
    EXPECT_NEAR(gain(0), alpha, 1e-9) << dt;
    EXPECT_NEAR(gain(1), beta / dt, 1e-9 / dt) << dt;
  }
}

TEST(Kalman, NoiseFreeConstantVelocityRecoversTheTruth) {
  const model::ConstantVelocity2D f{0.1, 0.0};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 1e-14 * Eigen::Matrix2d::Identity();
  KalmanFilter<4> kf(Vec4::Zero(), 1e4 * Mat4::Identity());
  Vec4 truth(1.0, -2.0, 0.7, 0.3);
  for (int k = 0; k < 5; ++k) {
    if (k > 0) {
      truth = f.predict(truth);
      kf.predict(f);
    }
    const auto r = kf.update(h, Eigen::Vector2d(truth.head<2>()));
    EXPECT_TRUE(applied(r.status));
    if (k >= 2) {
      EXPECT_LT((kf.state() - truth).cwiseAbs().maxCoeff(), 1e-6) << k;
    }
  }
}

TEST(Kalman, LinearAndExtendedAgreeOnALinearModel) {
  const std::uint64_t seed = 11;
  print_seed(seed);
  Rng rng(seed);
  const model::ConstantVelocity2D f{0.1, 0.5};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 0.04 * Eigen::Matrix2d::Identity();
  KalmanFilter<4> kf(Vec4::Zero(), Mat4::Identity());
  ExtendedKalmanFilter<4> ekf(Vec4::Zero(), Mat4::Identity());
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d noise = 0.2 * rng.normal_vector<2>();
    const Eigen::Vector2d z(0.1 * k + noise(0), noise(1));
    kf.predict(f);
    ekf.predict(f);
    EXPECT_EQ(kf.update(h, z).status, ekf.update(h, z).status);
  }
  EXPECT_LT((kf.state() - ekf.state()).norm(), 1e-12);
  EXPECT_LT((kf.covariance() - ekf.covariance()).norm(), 1e-12);
}

// Seeded Monte-Carlo consistency of the linear KF (CV 2-D, position fixes), [BLK01] ch. 5:
// at each step the NEES averaged over runs ~ chi2(4 runs) / runs (two-sided 95 % bounds, so
// about 95 % of the steps fall inside); the NIS summed over runs and steps ~ chi2(2 runs steps)
// exactly (innovations of a consistent KF are white); with the gate on, a fraction 1 - p of the
// updates is gated.
TEST(KalmanConsistency, NeesAndNisInsideChiSquareBounds) {
  const std::uint64_t seed = 20240601;
  print_seed(seed);
  Rng rng(seed);
  constexpr int kRuns = 100, kSteps = 100;
  const model::ConstantVelocity2D f{0.1, 0.5};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 0.04 * Eigen::Matrix2d::Identity();
  const Mat4 sqrtQ = f.noise().llt().matrixL();
  const Mat4 P0 = Eigen::Vector4d(1, 1, 0.25, 0.25).asDiagonal();
  const Mat4 sqrtP0 = P0.llt().matrixL();
  std::vector<double> anees(kSteps, 0.0);
  double nis_sum = 0;
  int gated = 0, updates = 0;
  for (int run = 0; run < kRuns; ++run) {
    Vec4 truth = sqrtP0 * rng.normal_vector<4>();
    KalmanFilter<4> kf(Vec4::Zero(), P0, no_gate());
    KalmanFilter<4> gated_kf(Vec4::Zero(), P0);  // the same data through the default gate
    for (int k = 0; k < kSteps; ++k) {
      truth = f.predict(truth) + sqrtQ * rng.normal_vector<4>();
      const Eigen::Vector2d z = truth.head<2>() + 0.2 * rng.normal_vector<2>();
      kf.predict(f);
      gated_kf.predict(f);
      const auto r = kf.update(h, z);
      ASSERT_EQ(r.status, UpdateStatus::kAccepted);
      nis_sum += r.mahalanobis2;
      const Vec4 e = kf.state() - truth;
      anees[k] += e.dot(kf.covariance().ldlt().solve(e)) / kRuns;
      gated += gated_kf.update(h, z).status == UpdateStatus::kGated;
      ++updates;
    }
  }
  const double lo = chi2_quantile(0.025, 4.0 * kRuns) / kRuns, hi = chi2_quantile(0.975, 4.0 * kRuns) / kRuns;
  int inside = 0;
  double mean = 0;
  for (double a : anees) {
    inside += (a >= lo && a <= hi);
    mean += a / kSteps;
  }
  std::printf("[ nees     ] mean %.3f (N = 4), %d/%d steps inside [%.3f, %.3f]\n", mean, inside, kSteps, lo, hi);
  EXPECT_GE(inside, 88);  // binomial(100, 0.95): 88 is below its 0.1 % quantile
  const double dof = 2.0 * kRuns * kSteps;
  std::printf("[ nis      ] mean %.4f (M = 2), 99.9 %% bounds [%.4f, %.4f]\n", nis_sum / (kRuns * kSteps),
              chi2_quantile(0.0005, dof) / (kRuns * kSteps), chi2_quantile(0.9995, dof) / (kRuns * kSteps));
  EXPECT_GT(nis_sum, chi2_quantile(0.0005, dof));
  EXPECT_LT(nis_sum, chi2_quantile(0.9995, dof));
  // Gate false alarms: Poisson(10) for 10^4 updates at p = 0.999; [1, 25] holds it to < 0.1 %.
  std::printf("[ gate     ] %d of %d consistent updates gated (expected %.0f)\n", gated, updates, 1e-3 * updates);
  EXPECT_GE(gated, 1);
  EXPECT_LE(gated, 25);
}

// EKF with scalar range updates from four anchors (CV 3-D): the filter stays consistent (the
// linearisation error is small at 0.05 m range noise and 3-10 m ranges).
TEST(ExtendedKalmanConsistency, RangeOnlyNeesInsideChiSquareBounds) {
  const std::uint64_t seed = 424242;
  print_seed(seed);
  Rng rng(seed);
  constexpr int kRuns = 60, kSteps = 80;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  const model::ConstantVelocity3D f{0.1, 0.2};
  const std::vector<Vec3> anchors = {{0, 0, 0.3}, {8, 0, 2.7}, {8, 6, 0.4}, {0, 6, 2.6}};
  constexpr double kSigma_m = 0.05;
  const Mat6 sqrtQ = f.noise().llt().matrixL();
  Vec6 p0_diag;
  p0_diag << 0.04, 0.04, 0.04, 0.01, 0.01, 0.01;
  const Mat6 P0 = p0_diag.asDiagonal();
  const Mat6 sqrtP0 = P0.llt().matrixL();
  std::vector<double> anees(kSteps, 0.0);
  double nis_sum = 0;
  int n_nis = 0;
  for (int run = 0; run < kRuns; ++run) {
    Vec6 mean0;
    mean0 << 4, 3, 1.2, 0.3, -0.2, 0;
    Vec6 truth = mean0 + sqrtP0 * rng.normal_vector<6>();
    ExtendedKalmanFilter<6> ekf(mean0, P0, no_gate());
    for (int k = 0; k < kSteps; ++k) {
      truth = f.predict(truth) + sqrtQ * rng.normal_vector<6>();
      ekf.predict(f);
      for (const Vec3& a : anchors) {
        const double z = (truth.head<3>() - a).norm() + kSigma_m * rng.normal();
        const auto r = ekf.update(RangeMeasurement<6>{a, kSigma_m}, z);
        ASSERT_EQ(r.status, UpdateStatus::kAccepted);
        nis_sum += r.mahalanobis2;
        ++n_nis;
      }
      const Vec6 e = ekf.state() - truth;
      anees[k] += e.dot(ekf.covariance().ldlt().solve(e)) / kRuns;
    }
  }
  const double lo = chi2_quantile(0.025, 6.0 * kRuns) / kRuns, hi = chi2_quantile(0.975, 6.0 * kRuns) / kRuns;
  int inside = 0;
  double mean = 0;
  for (double a : anees) {
    inside += (a >= lo && a <= hi);
    mean += a / kSteps;
  }
  std::printf("[ nees     ] mean %.3f (N = 6), %d/%d steps inside [%.3f, %.3f]; mean NIS %.4f\n", mean, inside,
              kSteps, lo, hi, nis_sum / n_nis);
  EXPECT_GE(inside, 68);  // binomial(80, 0.95) has its 0.1 % quantile near 70
  EXPECT_GT(nis_sum, chi2_quantile(0.0005, n_nis));
  EXPECT_LT(nis_sum, chi2_quantile(0.9995, n_nis));
}

// A converged 2-D CV filter on a target at rest at the origin, for the gating tests.
KalmanFilter<4> converged_filter(Rng& rng, const model::ConstantVelocity2D& f, const PositionMeasurement<4, 2>& h,
                                 const KalmanOptions& opts = {}) {
  KalmanFilter<4> kf(Vec4::Zero(), Mat4::Identity(), opts);
  for (int k = 0; k < 100; ++k) {
    kf.predict(f);
    kf.update(h, Eigen::Vector2d(0.1 * rng.normal_vector<2>()));
  }
  return kf;
}

TEST(KalmanGating, RejectsAFiveSigmaOutlierAndLeavesTheStateAlone) {
  const std::uint64_t seed = 5;
  print_seed(seed);
  Rng rng(seed);
  const model::ConstantVelocity2D f{0.1, 0.1};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 0.01 * Eigen::Matrix2d::Identity();
  KalmanFilter<4> kf = converged_filter(rng, f, h);
  kf.predict(f);
  // 5 sigma along x of the innovation covariance: d^2 = 25 > chi2_2(0.999) = 13.8.
  const Eigen::Matrix2d S = h.observation() * kf.covariance() * h.observation().transpose() + h.cov_m2;
  const Eigen::Vector2d z = kf.state().head<2>() + Eigen::Vector2d(5 * std::sqrt(S(0, 0)), 0);
  const Vec4 x_before = kf.state();
  const Mat4 P_before = kf.covariance();
  const auto r = kf.update(h, z);
  EXPECT_EQ(r.status, UpdateStatus::kGated);
  EXPECT_NEAR(r.gate, chi2_quantile(0.999, 2), 1e-9);
  EXPECT_GT(r.mahalanobis2, 24.0);  // 25 for the x-axis alone; S's correlation can only raise it
  EXPECT_EQ(r.consecutive_gated, 1);
  EXPECT_EQ(kf.state(), x_before);
  EXPECT_EQ(kf.covariance(), P_before);
  EXPECT_LT((r.innovation_cov - S).norm(), 1e-15);
  // The next good fix is accepted and clears the run.
  const auto ok = kf.update(h, Eigen::Vector2d(0.05, -0.02));
  EXPECT_EQ(ok.status, UpdateStatus::kAccepted);
  EXPECT_EQ(kf.consecutive_gated(), 0);
}

TEST(KalmanGating, ReopensAfterATrueJumpAndTracksTheNewPosition) {
  const std::uint64_t seed = 6;
  print_seed(seed);
  Rng rng(seed);
  const model::ConstantVelocity2D f{0.1, 0.1};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 0.01 * Eigen::Matrix2d::Identity();
  KalmanOptions opts;
  opts.gate.reopen_after = 4;
  KalmanFilter<4> kf = converged_filter(rng, f, h, opts);
  const Eigen::Vector2d jumped(3.0, -2.0);  // the target (or the frame) jumped by 3.6 m
  std::vector<UpdateStatus> statuses;
  for (int k = 0; k < 12; ++k) {
    kf.predict(f);
    statuses.push_back(kf.update(h, Eigen::Vector2d(jumped + 0.1 * rng.normal_vector<2>())).status);
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(statuses[k], UpdateStatus::kGated) << k;
  EXPECT_EQ(statuses[3], UpdateStatus::kReopened);
  for (int k = 4; k < 12; ++k) EXPECT_EQ(statuses[k], UpdateStatus::kAccepted) << k;
  EXPECT_LT((kf.state().head<2>() - jumped).norm(), 0.2);
  EXPECT_EQ(kf.consecutive_gated(), 0);
}

TEST(KalmanGating, OneFaultySensorAmongGoodOnesStaysRejected) {
  const std::uint64_t seed = 8;
  print_seed(seed);
  Rng rng(seed);
  const model::ConstantVelocity2D f{0.1, 0.1};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 0.01 * Eigen::Matrix2d::Identity();
  KalmanFilter<4> kf = converged_filter(rng, f, h);
  for (int k = 0; k < 50; ++k) {
    kf.predict(f);
    EXPECT_EQ(kf.update(h, Eigen::Vector2d(0.1 * rng.normal_vector<2>())).status, UpdateStatus::kAccepted);
    EXPECT_EQ(kf.update(h, Eigen::Vector2d(2.0, 2.0)).status, UpdateStatus::kGated) << k;  // a stuck sensor
  }
  EXPECT_LT(kf.state().head<2>().norm(), 0.1);
}

TEST(KalmanGating, ReopenInflationIsTheSmallestPowerThatPasses) {
  KalmanOptions opts;
  opts.gate.reopen_after = 1;
  opts.gate.reopen_inflation = 10;
  KalmanFilter<1> kf(Vec1(0), Vec1(1e-4), opts);
  PositionMeasurement<1, 1> h;
  h.cov_m2 = Vec1(1e-4);
  // d^2 = 1 / (2e-4) = 5000 > 10.83; with P * 10^j: 1 / (1e-4 (10^j + 1)) <= 10.83 first at j = 3.
  const auto r = kf.update(h, Vec1(1.0));
  EXPECT_EQ(r.status, UpdateStatus::kReopened);
  EXPECT_DOUBLE_EQ(r.inflation, 1000.0);
  EXPECT_NEAR(r.mahalanobis2, 5000, 1e-6);
  EXPECT_NEAR(r.innovation_cov(0, 0), 1e-4 * 1001, 1e-15);
  EXPECT_NEAR(kf.state()(0), 1000.0 / 1001.0, 1e-12);
}

TEST(Kalman, DegenerateAndInvalidInputLeaveTheStateAlone) {
  const Vec4 x0(1, 2, 0, 0);
  KalmanFilter<4> kf(x0, Mat4::Zero());
  PositionMeasurement<4, 2> h;
  h.cov_m2.setZero();  // S = 0
  const auto r = kf.update(h, Eigen::Vector2d(1, 2));
  EXPECT_EQ(r.status, UpdateStatus::kDegenerateInnovation);
  EXPECT_TRUE(r.innovation.allFinite());
  EXPECT_EQ(kf.state(), x0);
  h.cov_m2 = Eigen::Matrix2d::Identity();
  const auto bad = kf.update(h, Eigen::Vector2d(std::nan(""), 0));
  EXPECT_EQ(bad.status, UpdateStatus::kInvalidInput);
  EXPECT_EQ(bad.mahalanobis2, 0.0);
  EXPECT_EQ(kf.state(), x0);
  EXPECT_EQ(kf.predict(model::ConstantVelocity2D{std::nan(""), 1.0}), PredictStatus::kInvalidInput);
  EXPECT_EQ(kf.state(), x0);
  EXPECT_TRUE(kf.covariance().allFinite());
  // An EKF range from a tag exactly at its anchor: zero Jacobian, S = R, nothing moves.
  ExtendedKalmanFilter<4> ekf(x0, Mat4::Identity());
  const auto at = ekf.update(RangeMeasurement<4, 2>{Vec3(1, 2, 0), 0.1, 0.0}, 0.05);
  EXPECT_EQ(at.status, UpdateStatus::kAccepted);
  EXPECT_EQ(ekf.state(), x0);
}

TEST(Kalman, JosephFormKeepsTheCovariancePositiveWithNearExactMeasurements) {
  // P0 = 1e6 I and measurements 1e12 times more precise, where the short form P - K H P is
  // prone to lose positivity to rounding: the Joseph form must keep P symmetric and PSD.
  KalmanFilter<4> kf(Vec4::Zero(), 1e6 * Mat4::Identity(), no_gate());
  const model::ConstantVelocity2D f{0.1, 1e-6};
  PositionMeasurement<4, 2> h;
  h.cov_m2 = 1e-6 * Eigen::Matrix2d::Identity();
  for (int k = 0; k < 50; ++k) {
    kf.predict(f);
    const auto r = kf.update(h, Eigen::Vector2d(0.01 * k, 0));
    ASSERT_TRUE(applied(r.status));
    const Mat4& P = kf.covariance();
    EXPECT_EQ((P - P.transpose()).norm(), 0.0);
    const Eigen::SelfAdjointEigenSolver<Mat4> es(P);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12 * es.eigenvalues().maxCoeff()) << k;
  }
}

TEST(KalmanOptions, ValidateNamesTheBrokenField) {
  KalmanOptions o;
  EXPECT_EQ(o.validate(), "");
  o.gate.probability = 1.0;
  EXPECT_EQ(o.validate(), "gate.probability: must be in (0, 1)");
  o = {};
  o.gate.reopen_after = 0;
  EXPECT_EQ(o.validate(), "gate.reopen_after: must be >= 1");
  o = {};
  o.gate.reopen_inflation = 1.0;
  EXPECT_EQ(o.validate(), "gate.reopen_inflation: must be > 1 and finite");
  o = {};
  o.gate.max_inflation = 10;
  EXPECT_EQ(o.validate(), "gate.max_inflation: must be >= reopen_inflation and finite");
  o = {};
  o.degenerate_rcond = 0;
  EXPECT_EQ(o.validate(), "degenerate_rcond: must be in (0, 1)");
  EXPECT_THROW(KalmanFilter<2>(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity(), o), PreconditionError);
  EXPECT_THROW(KalmanFilter<2>(Eigen::Vector2d(std::nan(""), 0), Eigen::Matrix2d::Identity()), PreconditionError);
}

// Thesis 3.1.1: the leader's planar position in the UAV frame, eq. (3.6) with v_m = 2 m/s,
// fixes with the R of 3.1.2 and P_0 = R. The UAV yaws while the leader stands still; the KF must
// follow the rotation and average the fixes down.
TEST(LeaderTracker, RelativeMotionKalmanFollowsAYawingUav) {
  const std::uint64_t seed = 36;
  print_seed(seed);
  Rng rng(seed);
  const Eigen::Matrix2d R = thesis_leader_fix_cov_m2();
  const Eigen::Matrix2d sqrtR = R.llt().matrixL();
  PositionMeasurement<2, 2> h;
  h.cov_m2 = R;
  const Eigen::Vector2d p_world(3.0, 0.5);
  double theta = 0;
  auto body = [&](double th) {
    return Eigen::Vector2d(std::cos(th) * p_world(0) + std::sin(th) * p_world(1),
                           -std::sin(th) * p_world(0) + std::cos(th) * p_world(1));
  };
  const Eigen::Vector2d z0 = body(theta) + sqrtR * rng.normal_vector<2>();
  KalmanFilter<2> kf(z0, R);
  double se_fix = 0, se_kf = 0;
  int gated = 0;
  constexpr int kSteps = 400;
  for (int k = 0; k < kSteps; ++k) {
    const double dyaw = 0.01;  // 0.2 rad/s at dt = 0.05 s
    theta += dyaw;
    kf.predict(model::RelativeMotion2D{0.05, dyaw});
    const Eigen::Vector2d z = body(theta) + sqrtR * rng.normal_vector<2>();
    const UpdateStatus st = kf.update(h, z).status;
    EXPECT_TRUE(applied(st) || st == UpdateStatus::kGated);
    gated += st == UpdateStatus::kGated;
    se_fix += (z - body(theta)).squaredNorm() / kSteps;
    se_kf += (kf.state() - body(theta)).squaredNorm() / kSteps;
  }
  std::printf("[ leader   ] rms fix error %.3f m, rms KF error %.3f m, %d of %d fixes gated\n", std::sqrt(se_fix),
              std::sqrt(se_kf), gated, kSteps);
  EXPECT_LT(se_kf, 0.6 * se_fix);
  EXPECT_LE(gated, 4);  // p = 0.999: 0.4 false alarms expected in 400 fixes
}

}  // namespace
}  // namespace uwb::filter
