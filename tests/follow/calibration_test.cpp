// Tests of the per-anchor range calibration (thesis 3.1.2, Table 3.1).
#include "uwb/follow/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "seed.hpp"
#include "uwb/core/check.hpp"
#include "uwb/core/random.hpp"

namespace uwb::follow {
namespace {

struct Batch {
  std::vector<double> range_m, truth_m;
};

// n samples at `positions` true distances (round robin), rho = rho_bar + beta(rho_bar) + eta.
Batch simulate(uwb::Rng& rng, int n, const model::RangeBias& bias, double sigma_m,
               const std::vector<double>& positions) {
  Batch b;
  for (int k = 0; k < n; ++k) {
    const double d = positions[static_cast<std::size_t>(k) % positions.size()];
    b.truth_m.push_back(d);
    b.range_m.push_back(d + bias(d) + rng.normal(0.0, sigma_m));
  }
  return b;
}

TEST(Calibration, NoiseFreeConstantBiasIsExact) {
  std::vector<double> r, t;
  for (int k = 0; k < 100; ++k) {
    t.push_back(1.0 + 0.05 * k);
    r.push_back(t.back() + 0.584);
  }
  const AnchorCalibration c = calibrate_anchor(r, t);
  ASSERT_EQ(c.status, SolveStatus::kOk);
  EXPECT_NEAR(c.bias0_m, 0.584, 1e-12);
  EXPECT_NEAR(c.sigma_m, 0.0, 1e-12);
  EXPECT_EQ(c.n_rejected, 0);  // floor(0.0025 * 100) = 0 per side
  const model::RangeModel m = c.to_range_model();
  EXPECT_NEAR(m.correct(3.584).range_m, 3.0, 1e-12);
  EXPECT_EQ(m.correct(3.584).sigma_m, 1e-3);  // floored
}

TEST(Calibration, NoiseFreeAffineBiasIsExact) {
  std::vector<double> r, t;
  const model::RangeBias beta{0.04, 0.02};
  for (int k = 0; k < 50; ++k) {
    t.push_back(0.5 + 0.1 * k);
    r.push_back(t.back() + beta(t.back()));
  }
  CalibrationOptions o;
  o.bias_shape = BiasShape::kAffine;
  const AnchorCalibration c = calibrate_anchor(r, t, o);
  ASSERT_EQ(c.status, SolveStatus::kOk);
  EXPECT_NEAR(c.bias0_m, 0.04, 1e-12);
  EXPECT_NEAR(c.bias_slope, 0.02, 1e-12);
  EXPECT_NEAR(c.to_range_model().correct(7.0 + beta(7.0)).range_m, 7.0, 1e-12);
}

// Monte Carlo: Table 3.1's biases and sigmas, batches of 2000 as in the thesis, constant bias.
// Bias within 4 standard uncertainties (sigma / sqrt(n)); sigma within 4 of its standard error
// sigma / sqrt(2 n) (Gaussian), corrected for the trimmed tails.
TEST(Calibration, RecoversTable31FromSimulatedBatches) {
  constexpr std::uint64_t kSeed = 31;
  uwb::test::print_seed(kSeed, "Calibration Monte Carlo");
  uwb::Rng rng(kSeed);
  const Calibration truth = thesis_table_3_1();
  Calibration est;
  for (const AnchorCalibration& a : truth.anchors) {
    const Batch b = simulate(rng, 2000, {a.bias0_m, 0}, a.sigma_m, {1.0, 2.0, 3.0, 4.0});
    const AnchorCalibration c = calibrate_anchor(b.range_m, b.truth_m);
    ASSERT_EQ(c.status, SolveStatus::kOk);
    const double n = 2000 - c.n_rejected;
    EXPECT_NEAR(c.bias0_m, a.bias0_m, 4 * a.sigma_m / std::sqrt(n));
    EXPECT_NEAR(c.sigma_m, a.sigma_m, 4 * a.sigma_m / std::sqrt(2 * n));
    EXPECT_NEAR(c.bias0_u_m, a.sigma_m / std::sqrt(n), 0.1 * a.sigma_m / std::sqrt(n));
    EXPECT_EQ(c.n_rejected, 10);  // 0.5 % of 2000: 5 per side
    std::printf("anchor: bias %.4f m (true %.3f), sigma %.4f m (true %.3f)\n", c.bias0_m,
                a.bias0_m, c.sigma_m, a.sigma_m);
    est.anchors.push_back(c);
  }
  EXPECT_TRUE(est.ok());
  EXPECT_EQ(est.range_models().size(), 3u);
}

// Over many batches the estimators are unbiased (the trimmed-sigma correction works) and the
// bias's spread matches its stated Type A uncertainty.
TEST(Calibration, MonteCarloBiasAndSigmaAreUnbiased) {
  constexpr std::uint64_t kSeed = 7;
  uwb::test::print_seed(kSeed, "Calibration repeated-batch");
  uwb::Rng rng(kSeed);
  constexpr int kBatches = 200;
  constexpr double kSigma = 0.041, kBias = 0.584;
  double sum_b = 0, sum_b2 = 0, sum_s = 0, sum_s_raw = 0, sum_u = 0;
  CalibrationOptions raw;
  raw.unbias_trimmed_sigma = false;
  for (int k = 0; k < kBatches; ++k) {
    const Batch b = simulate(rng, 2000, {kBias, 0}, kSigma, {2.0});
    const AnchorCalibration c = calibrate_anchor(b.range_m, b.truth_m);
    const AnchorCalibration c_raw = calibrate_anchor(b.range_m, b.truth_m, raw);
    sum_b += c.bias0_m;
    sum_b2 += c.bias0_m * c.bias0_m;
    sum_s += c.sigma_m;
    sum_s_raw += c_raw.sigma_m;
    sum_u += c.bias0_u_m;
  }
  const double mean_b = sum_b / kBatches;
  const double sd_b = std::sqrt(sum_b2 / kBatches - mean_b * mean_b);
  const double mean_s = sum_s / kBatches;
  const double se_s = kSigma / std::sqrt(2.0 * 2000 * kBatches);
  std::printf("mean bias %.5f, mean sigma %.5f (uncorrected %.5f), sd(bias)/u %.3f\n", mean_b,
              mean_s, sum_s_raw / kBatches, sd_b / (sum_u / kBatches));
  EXPECT_NEAR(mean_b, kBias, 4 * kSigma / std::sqrt(2000.0 * kBatches));
  EXPECT_NEAR(mean_s, kSigma, 4 * se_s);
  // Without the correction sigma is ~2.2 % low, far outside the Monte-Carlo bound.
  EXPECT_LT(sum_s_raw / kBatches, kSigma - 10 * se_s);
  // Stated uncertainty vs spread of the estimates (the trimmed mean is a little less efficient
  // than the mean, so allow 20 %).
  EXPECT_NEAR(sd_b / (sum_u / kBatches), 1.0, 0.2);
}

TEST(Calibration, OutlierRemovalDropsHalfAPercentAndTheGrossErrors) {
  constexpr std::uint64_t kSeed = 55;
  uwb::test::print_seed(kSeed, "Calibration outlier");
  uwb::Rng rng(kSeed);
  Batch b = simulate(rng, 4000, {0.6, 0}, 0.04, {1.0, 3.0});
  // 0.25 % gross errors on each side: +/- 2 m (multipath-like), which shift the mean.
  for (int k = 0; k < 10; ++k) {
    b.range_m[static_cast<std::size_t>(k * 97)] += 2.0;
    b.range_m[static_cast<std::size_t>(k * 97 + 13)] -= 2.0 + 0.1 * k;
  }
  const AnchorCalibration c = calibrate_anchor(b.range_m, b.truth_m);
  ASSERT_EQ(c.status, SolveStatus::kOk);
  EXPECT_EQ(c.n_rejected, 20);
  EXPECT_NEAR(static_cast<double>(c.n_rejected) / c.n_samples, 0.005, 1e-12);
  EXPECT_NEAR(c.bias0_m, 0.6, 4 * 0.04 / std::sqrt(3980.0));
  EXPECT_NEAR(c.sigma_m, 0.04, 0.1 * 0.04);  // not inflated by the 2 m errors
  CalibrationOptions none;
  none.trim_fraction_per_side = 0;
  const AnchorCalibration c0 = calibrate_anchor(b.range_m, b.truth_m, none);
  EXPECT_EQ(c0.n_rejected, 0);
  EXPECT_GT(c0.sigma_m, 0.1);  // the gross errors dominate without trimming
}

TEST(Calibration, DegenerateInputGivesStatus) {
  std::vector<double> r = {1.6, 1.6, 1.6}, t = {1.0, 1.0, 1.0};
  EXPECT_EQ(calibrate_anchor(r, t).status, SolveStatus::kTooFewMeasurements);
  std::vector<double> t2 = {1.0, 1.0};
  EXPECT_EQ(calibrate_anchor(r, t2).status, SolveStatus::kInvalidInput);
  std::vector<double> r20(20, 1.6), t20(20, 1.0);
  r20[4] = std::numeric_limits<double>::quiet_NaN();
  const AnchorCalibration nan = calibrate_anchor(r20, t20);
  EXPECT_EQ(nan.status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(std::isfinite(nan.bias0_m) && std::isfinite(nan.sigma_m));
  r20[4] = 1.6;
  CalibrationOptions aff;
  aff.bias_shape = BiasShape::kAffine;
  const AnchorCalibration one_pos = calibrate_anchor(r20, t20, aff);  // all at 1 m
  EXPECT_EQ(one_pos.status, SolveStatus::kDegenerateGeometry);
  EXPECT_NEAR(one_pos.bias0_m, 0.6, 1e-12);
  EXPECT_EQ(one_pos.bias_slope, 0.0);
}

TEST(CalibrationOptions, ValidateNamesTheBrokenField) {
  EXPECT_EQ(CalibrationOptions{}.validate(), "");
  CalibrationOptions o;
  o.trim_fraction_per_side = 0.3;
  EXPECT_EQ(o.validate().rfind("trim_fraction_per_side:", 0), 0u);
  o = {};
  o.trim_fraction_per_side = -0.1;
  EXPECT_EQ(o.validate().rfind("trim_fraction_per_side:", 0), 0u);
  o = {};
  o.min_samples = 2;
  EXPECT_EQ(o.validate().rfind("min_samples:", 0), 0u);
  o = {};
  o.sigma_floor_m = 0;
  EXPECT_EQ(o.validate().rfind("sigma_floor_m:", 0), 0u);
  o = {};
  o.bias_shape = static_cast<BiasShape>(9);
  EXPECT_EQ(o.validate().rfind("bias_shape:", 0), 0u);
  o = {};
  o.min_samples = 0;
  const std::vector<double> r(20, 1.0);
  EXPECT_THROW(calibrate_anchor(r, r, o), PreconditionError);
}

TEST(Calibration, Table31AsRangeModels) {
  const auto models = thesis_table_3_1().range_models();
  ASSERT_EQ(models.size(), 3u);
  EXPECT_NEAR(models[1].correct(2.695).range_m, 2.0, 1e-12);
  EXPECT_NEAR(models[2].correct(2.617).sigma_m, 0.038, 1e-15);
}

// pair_ranges_with_truth: a tag moving along x at 1 m/s, an anchor still at (0, 2, 0); truth at
// 1 Hz (the tag's from 0 to 5 s with samples 3 and 4 missing: a 3 s gap), ranges at 0.5 s steps.
TEST(CalibrationSamples, PairsRangesWithInterpolatedTruthAndCountsTheRest) {
  std::vector<TruthRecord> tag_truth, anchor_truth;
  for (int k = 0; k <= 5; ++k) {
    if (k == 3 || k == 4) continue;
    tag_truth.push_back({double(k), "T", double(k), 0, 0, {}});
  }
  for (int k = 0; k <= 10; ++k) anchor_truth.push_back({double(k), "A", 0, 2, 0, {}});
  std::vector<RangeRecord> ranges;
  for (int k = -1; k <= 12; ++k) {
    RangeRecord r;
    r.t = 0.5 * k;
    r.tag = "T";
    r.anchor = "A";
    r.range_m = 100 + k;  // the measured value is passed through
    ranges.push_back(r);
    r.anchor = "B";  // another anchor's range: not this pair's
    ranges.push_back(r);
  }
  const RangeTruthSamples s = pair_ranges_with_truth(ranges, "T", "A", tag_truth, anchor_truth);
  // Paired: t = 0, 0.5, ..., 2 (5 ranges) and t = 5 (on the last sample). Not: t = -0.5 (before
  // the truth), 2.5 ... 4.5 (inside the 3 s gap: 5 ranges), 5.5, 6 (after it).
  ASSERT_EQ(s.range_m.size(), 6u);
  EXPECT_EQ(s.no_truth, 8u);
  for (std::size_t i = 0; i < 5; ++i) {
    const double x = 0.5 * static_cast<double>(i);
    EXPECT_EQ(s.range_m[i], 100 + static_cast<double>(i));
    EXPECT_NEAR(s.truth_m[i], std::hypot(x, 2.0), 1e-12);
  }
  EXPECT_NEAR(s.truth_m[5], std::hypot(5.0, 2.0), 1e-12);
  // A wider gap allowance pairs the ranges inside the gap too.
  EXPECT_EQ(pair_ranges_with_truth(ranges, "T", "A", tag_truth, anchor_truth, 5.0).range_m.size(), 11u);
  std::swap(tag_truth[0], tag_truth[1]);
  EXPECT_THROW(pair_ranges_with_truth(ranges, "T", "A", tag_truth, anchor_truth), PreconditionError);
}

}  // namespace
}  // namespace uwb::follow
