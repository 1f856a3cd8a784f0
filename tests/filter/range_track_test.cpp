// filter::RangeTrack on hand-made, noise-free range streams with closed-form truth: a tag
// walking a straight line at constant velocity past four anchors; the adaptive range noise
// (covariance matching) on seeded simulated ranges whose sigma the filter's prior gets wrong;
// and the consider range biases on seeded simulated ranges with constant or slowly varying
// per-anchor and common biases.
#include "uwb/filter/range_track.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "seed.hpp"
#include "uwb/core/random.hpp"
#include "uwb/model/constant_velocity.hpp"

using namespace uwb;
using namespace uwb::filter;

namespace {

constexpr double kHeight_m = 1.0;

Site square_site() {
  Site s;
  const auto add = [&](const char* id, Vec3 p) {
    Anchor a;
    a.id = id;
    a.p_world = p;
    s.anchors.push_back(a);
  };
  add("A", Vec3(0, 0, 2.0));
  add("B", Vec3(10, 0, 0.5));
  add("C", Vec3(10, 10, 2.0));
  add("D", Vec3(0, 10, 0.5));
  return s;
}

Vec3 truth_at(double t_s) { return Vec3(2.0 + 1.2 * t_s, 3.0 + 0.5 * t_s, kHeight_m); }

// Round-robin ranges, one anchor every 25 ms; each range measures the tag `delay_s` before its
// stamp (0: at the stamp).
std::vector<RangeRecord> stream(const Site& s, double duration_s, double delay_s = 0) {
  std::vector<RangeRecord> out;
  int k = 0;
  for (double t = 0; t < duration_s; t += 0.025, ++k) {
    const Anchor& a = s.anchors[static_cast<std::size_t>(k % 4)];
    RangeRecord r;
    r.t = t;
    r.tag = "tag";
    r.anchor = a.id;
    r.range_m = (truth_at(t - delay_s) - a.p_world).norm();
    out.push_back(r);
  }
  return out;
}

RangeTrackOptions planar() {
  RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kHeight_m;
  o.range_sigma_m = 0.05;
  return o;
}

}  // namespace

TEST(RangeTrack, NoiseFreeConstantVelocityConvergesToTruth) {
  const Site s = square_site();
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, stream(s, 6.0));
  ASSERT_FALSE(est.empty());
  // The first few ranges wait for a start fix (three anchors inside the 0.1 s start window).
  EXPECT_EQ(track.counters().starts, 1u);
  EXPECT_EQ(track.counters().gated, 0u);
  const PositionRecord& last = est.back();
  const Vec3 p = truth_at(last.t);
  EXPECT_NEAR(last.x, p.x(), 1e-3);
  EXPECT_NEAR(last.y, p.y(), 1e-3);
  EXPECT_DOUBLE_EQ(last.z, kHeight_m);
  const Mat3 c = unpack_cov(last.cov);
  EXPECT_GT(c(0, 0), 0);
  EXPECT_GT(c(1, 1), 0);
  EXPECT_EQ(c(2, 2), 0);  // z is known in 2-D
}

TEST(RangeTrack, DelayedRangesAreExplainedByTheDelayModel) {
  // Ranges that describe the tag 0.1 s before their stamp: without the delay model the track
  // lags by v * 0.1 = 0.13 m; with it, it is on the truth.
  const Site s = square_site();
  const auto rs = stream(s, 6.0, 0.1);
  RangeTrackOptions o = planar();
  RangeTrack plain(s, o);
  const auto lag = track_ranges(plain, rs);
  o.range_delay_s = 0.1;
  RangeTrack delayed(s, o);
  const auto on = track_ranges(delayed, rs);
  const auto err = [](const PositionRecord& e) { return (Vec3(e.x, e.y, kHeight_m) - truth_at(e.t)).norm(); };
  EXPECT_NEAR(err(lag.back()), 0.1 * std::hypot(1.2, 0.5), 0.02);
  EXPECT_LT(err(on.back()), 1e-3);
}

TEST(RangeTrack, OutlierRangeIsGatedAndDoesNotMoveTheTrack) {
  const Site s = square_site();
  auto rs = stream(s, 6.0);
  rs[150].range_m += 5.0;  // one NLOS-like range
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, rs);
  EXPECT_EQ(track.counters().gated, 1u);
  const auto err = [](const PositionRecord& e) { return (Vec3(e.x, e.y, kHeight_m) - truth_at(e.t)).norm(); };
  for (const auto& e : est) {
    if (e.t > 3.0) {
      EXPECT_LT(err(e), 0.01) << "t " << e.t;
    }
  }
}

TEST(RangeTrack, UnknownAnchorAndLongGap) {
  const Site s = square_site();
  auto rs = stream(s, 3.0);
  auto later = stream(s, 8.0);
  // Drop 3 s .. 6 s (longer than max_gap_s = 2 s): the track restarts from a new start fix.
  for (const auto& r : later)
    if (r.t >= 6.0) rs.push_back(r);
  RangeRecord stranger = rs[10];
  stranger.anchor = "Z";
  rs.insert(rs.begin() + 10, stranger);
  RangeTrack track(s, planar());
  const auto est = track_ranges(track, rs);
  EXPECT_EQ(track.counters().unknown, 1u);
  EXPECT_EQ(track.counters().starts, 2u);
  const Vec3 p = truth_at(est.back().t);
  EXPECT_NEAR(est.back().x, p.x(), 1e-3);
}

TEST(RangeTrack, OptionsValidateNameTheField) {
  {
    RangeTrackOptions o;
    o.adaptive_window = -1;
    EXPECT_EQ(o.validate().rfind("adaptive_window", 0), 0u) << o.validate();
    o.adaptive_window = 50;
    o.adaptive_min_sigma_m = 0;
    EXPECT_EQ(o.validate().rfind("adaptive_min_sigma_m", 0), 0u) << o.validate();
  }
  RangeTrackOptions o;
  o.range_sigma_m = 0;
  EXPECT_EQ(o.validate().rfind("range_sigma_m", 0), 0u);
  o = {};
  o.range_delay_s = -1;
  EXPECT_EQ(o.validate().rfind("range_delay_s", 0), 0u);
  EXPECT_THROW(RangeTrack(Site{}, o), std::invalid_argument);
}

TEST(DelayedRangeMeasurement, JacobianMatchesCentralDifferences) {
  DelayedRangeMeasurement<2> m;
  m.anchor = Vec3(1, -2, 2.0);
  m.delay_s = 0.3;
  m.height_m = 1.0;
  DelayedRangeMeasurement<2>::State x(4.0, 3.0, 1.5, -0.7);
  DelayedRangeMeasurement<2>::Jacobian J;
  m.predict(x, &J);
  constexpr double kStep = 1e-6;
  for (int i = 0; i < 4; ++i) {
    auto xp = x, xm = x;
    xp(i) += kStep;
    xm(i) -= kStep;
    const double num = (m.predict(xp)(0) - m.predict(xm)(0)) / (2 * kStep);
    EXPECT_NEAR(J(0, i), num, 1e-8) << "column " << i;
  }
}

namespace {

// Mean 2-D NEES over `runs` simulated walks: a constant-velocity tag (white acceleration of
// density q, the filter's own model) inside a 20 m square of four anchors, one range every
// 25 ms round-robin with Gaussian noise of sigma `true_sigma_m`; the filter's prior sigma is
// 0.1 m. The NEES is taken every 2 s from 10 s to 30 s (`samples` counts them).
double simulated_mean_nees(int adaptive_window, double true_sigma_m, Rng& rng, int runs, int* samples) {
  Site s;
  const auto add = [&](const char* id, Vec3 p) {
    Anchor a;
    a.id = id;
    a.p_world = p;
    s.anchors.push_back(a);
  };
  add("A", Vec3(-10, -10, 2.0));
  add("B", Vec3(10, -10, 0.5));
  add("C", Vec3(10, 10, 2.0));
  add("D", Vec3(-10, 10, 0.5));
  constexpr double kQ = 0.005, kDt = 0.025;
  RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kHeight_m;
  o.range_sigma_m = 0.1;
  o.q_m2ps3 = kQ;
  o.adaptive_window = adaptive_window;
  o.consider_anchor_sigma_m = 0;  // white range noise: no bias to consider
  o.consider_common_sigma_m = 0;
  const model::ConstantVelocity<2> f{kDt, kQ};
  const Eigen::Matrix4d sqrtQ = f.noise().llt().matrixL();
  double sum = 0;
  *samples = 0;
  for (int run = 0; run < runs; ++run) {
    RangeTrack track(s, o);
    Eigen::Vector4d x(0, 0, 0.3, -0.2);
    int next_sample = 400;  // steps of 25 ms: 10 s
    for (int k = 0; k <= 1200; ++k) {
      if (k > 0) x = f.predict(x) + sqrtQ * rng.normal_vector<4>();
      const Anchor& a = s.anchors[static_cast<std::size_t>(k % 4)];
      RangeRecord r;
      r.t = k * kDt;
      r.tag = "tag";
      r.anchor = a.id;
      r.range_m = (Vec3(x(0), x(1), kHeight_m) - a.p_world).norm() + true_sigma_m * rng.normal();
      const auto est = track.push(r);
      if (k == next_sample && est) {
        const Eigen::Vector2d e(est->x - x(0), est->y - x(1));
        const Eigen::Matrix2d P = unpack_cov(est->cov).topLeftCorner<2, 2>();
        sum += e.dot(P.ldlt().solve(e));
        ++*samples;
        next_sample += 80;  // 2 s
      }
    }
  }
  return sum / *samples;
}

}  // namespace

// Covariance matching (Mehra 1972; Mohamed & Schwarz 1999): with the ranges' sigma three times
// the filter's prior, the fixed filter is over-confident and the adaptive one is consistent.
TEST(RangeTrackAdaptiveNoise, CovarianceMatchingRestoresConsistencyWhenThePriorSigmaIsWrong) {
  const std::uint64_t seed = 20261223;
  uwb::test::print_seed(seed);
  constexpr int kRuns = 40;
  int n_fixed = 0, n_adapt = 0;
  Rng rng_fixed(seed), rng_adapt(seed);  // the same walks and noise for both
  const double fixed = simulated_mean_nees(0, 0.3, rng_fixed, kRuns, &n_fixed);
  const double adapt = simulated_mean_nees(50, 0.3, rng_adapt, kRuns, &n_adapt);
  ASSERT_EQ(n_fixed, n_adapt);
  // Samples 2 s apart are close to independent; the mean of n chi2(2) draws is chi2(2n) / n.
  const auto chi2 = [](double p, double dof) {
    return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
  };
  const double lo = chi2(0.0005, 2.0 * n_adapt) / n_adapt, hi = chi2(0.9995, 2.0 * n_adapt) / n_adapt;
  std::printf("[ nees     ] %d samples: fixed sigma 0.1 m %.3f, adaptive (window 50) %.3f, "
              "99.9 %% bounds [%.3f, %.3f]\n", n_adapt, fixed, adapt, lo, hi);
  EXPECT_GT(adapt, lo);
  EXPECT_LT(adapt, hi);
  EXPECT_GT(fixed, hi);
}

TEST(RangeTrackAdaptiveNoise, CovarianceMatchingEstimatorTracksAKnownVarianceAndKeepsItsFloor) {
  // Innovations of variance s = H P H^T + R_true with H P H^T = 0.01: R_hat converges to R_true.
  const std::uint64_t seed = 7;
  uwb::test::print_seed(seed);
  Rng rng(seed);
  CovarianceMatching cm;
  cm.r_m2 = 0.01;
  cm.floor_m2 = 4e-4;
  cm.window = 200;
  constexpr double kHph = 0.01, kRTrue = 0.09;
  double mean = 0;
  for (int k = 0; k < 20000; ++k) {
    cm.add(std::sqrt(kHph + kRTrue) * rng.normal(), kHph + cm.r_m2);
    if (k >= 10000) mean += cm.r_m2 / 10000;
  }
  EXPECT_NEAR(mean, kRTrue, 0.1 * kRTrue);
  // Innovations smaller than H P H^T alone drive the estimate to the floor, never below.
  for (int k = 0; k < 5000; ++k) cm.add(0.01 * rng.normal(), kHph + cm.r_m2);
  EXPECT_DOUBLE_EQ(cm.r_m2, 4e-4);
}

namespace {

Site big_square() {
  Site s;
  const auto add = [&](const char* id, Vec3 p) {
    Anchor a;
    a.id = id;
    a.p_world = p;
    s.anchors.push_back(a);
  };
  add("A", Vec3(-10, -10, 2.0));
  add("B", Vec3(10, -10, 0.5));
  add("C", Vec3(10, 10, 2.0));
  add("D", Vec3(-10, 10, 0.5));
  return s;
}

// The range biases of a simulated walk: one per anchor, a first-order Gauss-Markov process of
// standard deviation anchor_sigma_m and correlation time anchor_tau_s (infinite: constant over
// the run), started from its stationary distribution; plus one common to all anchors, constant
// over the run.
struct SimBiases {
  double anchor_sigma_m = 0;
  double anchor_tau_s = std::numeric_limits<double>::infinity();
  double common_sigma_m = 0;
  /// > 0: the walk starts at a velocity drawn from N(0, sigma^2) per axis (the filter's
  /// initial_speed_sigma_mps is set to match); 0: at (0.3, -0.2) m/s.
  double start_speed_sigma_mps = 0;
};

constexpr double kWhiteSigma_m = 0.02;

// Mean 2-D NEES of RangeTrack(o) over `runs` simulated walks of `steps` ranges in the 20 m square (the
// constant-velocity model of density q = o.q_m2ps3, one range every 25 ms round-robin, white
// noise kWhiteSigma_m plus the biases `b`). One sample per run, at its end: the biases are
// common to every estimate of a run, so samples inside one run are not independent.
double biased_mean_nees(const RangeTrackOptions& o, const SimBiases& b, Rng& rng, int runs,
                        int steps) {
  const Site s = big_square();
  constexpr double kDt = 0.025;
  const model::ConstantVelocity<2> f{kDt, o.q_m2ps3};
  const Eigen::Matrix4d sqrtQ = f.noise().llt().matrixL();
  const double phi = std::exp(-kDt / b.anchor_tau_s);
  double sum = 0;
  int n = 0;
  for (int run = 0; run < runs; ++run) {
    RangeTrack track(s, o);
    Eigen::Vector4d x(0, 0, 0.3, -0.2);
    if (b.start_speed_sigma_mps > 0) x.tail<2>() = b.start_speed_sigma_mps * rng.normal_vector<2>();
    Eigen::Vector4d bias;
    for (int i = 0; i < 4; ++i) bias(i) = b.anchor_sigma_m * rng.normal();
    const double common = b.common_sigma_m * rng.normal();
    std::optional<PositionRecord> est;
    for (int k = 0; k <= steps; ++k) {
      if (k > 0) {
        x = f.predict(x) + sqrtQ * rng.normal_vector<4>();
        for (int i = 0; i < 4; ++i)
          bias(i) = phi * bias(i) + std::sqrt(1 - phi * phi) * b.anchor_sigma_m * rng.normal();
      }
      const int i = k % 4;
      const Anchor& a = s.anchors[static_cast<std::size_t>(i)];
      RangeRecord r;
      r.t = k * kDt;
      r.tag = "tag";
      r.anchor = a.id;
      r.range_m = (Vec3(x(0), x(1), kHeight_m) - a.p_world).norm() + bias(i) + common +
                  kWhiteSigma_m * rng.normal();
      est = track.push(r);
    }
    if (!est) continue;
    const Eigen::Vector2d e(est->x - x(0), est->y - x(1));
    const Eigen::Matrix2d P = unpack_cov(est->cov).topLeftCorner<2, 2>();
    sum += e.dot(P.ldlt().solve(e));
    ++n;
  }
  EXPECT_EQ(n, runs);
  return sum / n;
}

RangeTrackOptions biased_filter(const SimBiases& b) {
  RangeTrackOptions o;
  o.solve.dim = 2;
  o.solve.known_height_m = kHeight_m;
  o.range_sigma_m = kWhiteSigma_m;
  o.q_m2ps3 = 0.005;
  o.consider_anchor_sigma_m = b.anchor_sigma_m;
  o.consider_anchor_tau_s = b.anchor_tau_s;
  o.consider_common_sigma_m = b.common_sigma_m;
  if (b.start_speed_sigma_mps > 0) o.initial_speed_sigma_mps = b.start_speed_sigma_mps;
  return o;
}

// Bounds of the mean of n independent chi2(2) draws (chi2(2n) / n) at 99.9 %.
std::pair<double, double> mean_chi2_2_bounds(int n) {
  const boost::math::chi_squared_distribution<double> d(2.0 * n);
  return {boost::math::quantile(d, 0.0005) / n, boost::math::quantile(d, 0.9995) / n};
}

// `steps` ranges of 25 ms per run: 600 (15 s) tests the track, 8 (0.2 s, just after the start
// fix) the start fix's covariance and its cross-covariance with the biases.
void expect_consider_is_consistent(const SimBiases& b, std::uint64_t seed, int steps = 600) {
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  constexpr int kRuns = 200;
  RangeTrackOptions with = biased_filter(b), without = with;
  without.consider_anchor_sigma_m = 0;
  without.consider_common_sigma_m = 0;
  Rng rng_with(seed), rng_without(seed);  // the same walks, biases and noise for both
  const double nees_with = biased_mean_nees(with, b, rng_with, kRuns, steps);
  const double nees_without = biased_mean_nees(without, b, rng_without, kRuns, steps);
  const auto [lo, hi] = mean_chi2_2_bounds(kRuns);
  std::printf("[ nees     ] %d runs of %d ranges: plain EKF %.2f, consider biases %.3f, 99.9 %% "
              "bounds [%.3f, %.3f]\n", kRuns, steps, nees_without, nees_with, lo, hi);
  EXPECT_GT(nees_without, hi);
  EXPECT_GT(nees_with, lo);
  EXPECT_LT(nees_with, hi);
}

}  // namespace

// Schmidt-Kalman consider states (Simon 2006, 7.5): ranges with a constant bias per anchor
// (0.1 m, five times the white noise). The plain EKF fits the biases and its covariance shrinks
// as if every range were independent; with the biases considered its NEES is chi-square(2).
TEST(RangeTrackConsider, ConstantPerAnchorBiasesGiveAConsistentCovariance) {
  SimBiases b;
  b.anchor_sigma_m = 0.1;
  expect_consider_is_consistent(b, 20261224);
}

// The same with slowly varying biases (first-order Gauss-Markov, 0.1 m, tau 3 s) and a constant
// bias common to all anchors (0.05 m): the model the defaults describe.
TEST(RangeTrackConsider, SlowPerAnchorAndCommonBiasesGiveAConsistentCovariance) {
  SimBiases b;
  b.anchor_sigma_m = 0.1;
  b.anchor_tau_s = 3.0;
  b.common_sigma_m = 0.05;
  expect_consider_is_consistent(b, 20261225);
}

// Just after the start: the start fix carries its ranges' biases (its covariance and its
// cross-covariance with them), so the first updates are consistent too. The walk's start
// velocity is drawn from the filter's velocity prior (0.2 m/s per axis), so that prior is true.
TEST(RangeTrackConsider, EstimatesJustAfterTheStartFixAreConsistent) {
  SimBiases b;
  b.anchor_sigma_m = 0.1;
  b.common_sigma_m = 0.1;
  b.start_speed_sigma_mps = 0.2;
  expect_consider_is_consistent(b, 20261226, 8);
}

// With vanishing bias sigmas the consider form is the plain EKF: the same estimates, the same
// covariances, the same gate decisions (an outlier gated, a run of them re-opened).
TEST(RangeTrackConsider, VanishingBiasSigmasReproduceThePlainFilter) {
  const std::uint64_t seed = 99;
  std::printf("[ seed     ] %llu\n", static_cast<unsigned long long>(seed));
  Rng rng(seed);
  const Site s = square_site();
  auto rs = stream(s, 8.0);
  for (auto& r : rs) r.range_m += 0.05 * rng.normal();
  rs[100].range_m += 3.0;                                 // one gated range
  for (std::size_t k = 200; k < 224; ++k) rs[k].range_m += 2.0;  // a run that re-opens the gate
  RangeTrackOptions plain = planar();
  plain.consider_anchor_sigma_m = 0;
  plain.consider_common_sigma_m = 0;
  RangeTrackOptions tiny = plain;
  tiny.consider_anchor_sigma_m = 1e-9;
  tiny.consider_common_sigma_m = 1e-9;
  RangeTrack a(s, plain), b(s, tiny);
  const auto ea = track_ranges(a, rs), eb = track_ranges(b, rs);
  ASSERT_EQ(ea.size(), eb.size());
  EXPECT_GT(a.counters().gated, 0u);
  EXPECT_GT(a.counters().reopened, 0u);
  EXPECT_EQ(a.counters().gated, b.counters().gated);
  EXPECT_EQ(a.counters().reopened, b.counters().reopened);
  EXPECT_EQ(a.counters().accepted, b.counters().accepted);
  EXPECT_EQ(a.counters().starts, b.counters().starts);
  for (std::size_t k = 0; k < ea.size(); ++k) {
    ASSERT_NEAR(ea[k].x, eb[k].x, 1e-7) << k;
    ASSERT_NEAR(ea[k].y, eb[k].y, 1e-7) << k;
    for (Eigen::Index j = 0; j < ea[k].cov.size(); ++j)  // relative: re-opens inflate P to 1e3 m^2
      ASSERT_NEAR(ea[k].cov[j], eb[k].cov[j], 1e-9 * (1 + std::abs(ea[k].cov[j]))) << k;
  }
}

TEST(RangeTrackConsider, OptionsValidateNameTheField) {
  RangeTrackOptions o;
  o.consider_anchor_sigma_m = -0.1;
  EXPECT_EQ(o.validate().rfind("consider_anchor_sigma_m", 0), 0u) << o.validate();
  o = {};
  o.consider_anchor_tau_s = 0;
  EXPECT_EQ(o.validate().rfind("consider_anchor_tau_s", 0), 0u) << o.validate();
  o = {};
  o.consider_common_sigma_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.validate().rfind("consider_common_sigma_m", 0), 0u) << o.validate();
  o = {};
  o.consider_common_tau_s = -1;
  EXPECT_EQ(o.validate().rfind("consider_common_tau_s", 0), 0u) << o.validate();
  o = {};
  EXPECT_EQ(o.validate(), "");  // the defaults (on) validate, the common tau infinite
}
