// Per-anchor range calibration of thesis 3.1.2 (bias beta_i and sigma_i by Type A evaluation
// after trimming the outlying residuals). See calibration.hpp for the method.
#include "uwb/follow/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>

#include "uwb/core/check.hpp"

namespace uwb::follow {

std::string CalibrationOptions::validate() const {
  if (bias_shape != BiasShape::kConstant && bias_shape != BiasShape::kAffine)
    return "bias_shape: not a BiasShape";
  if (!(trim_fraction_per_side >= 0 && trim_fraction_per_side < 0.25))
    return "trim_fraction_per_side: must be in [0, 0.25)";
  if (min_samples < 3) return "min_samples: must be >= 3";
  if (!(sigma_floor_m > 0) || !std::isfinite(sigma_floor_m))
    return "sigma_floor_m: must be finite and > 0";
  return {};
}

model::RangeModel AnchorCalibration::to_range_model(double sigma_floor_m) const {
  model::RangeModel m;
  m.bias = model::RangeBias{bias0_m, bias_slope};
  m.sigma = model::RangeSigma{sigma_m, 0.0, sigma_floor_m};
  return m;
}

std::vector<model::RangeModel> Calibration::range_models(double sigma_floor_m) const {
  std::vector<model::RangeModel> out;
  out.reserve(anchors.size());
  for (const AnchorCalibration& a : anchors) out.push_back(a.to_range_model(sigma_floor_m));
  return out;
}

bool Calibration::ok() const {
  return std::all_of(anchors.begin(), anchors.end(),
                     [](const AnchorCalibration& a) { return a.status == SolveStatus::kOk; });
}

Calibration thesis_table_3_1() {
  // Table 3.1 [mm] -> m; n = 2000 samples per batch.
  constexpr double kBias_m[3] = {0.584, 0.695, 0.617};
  constexpr double kSigma_m[3] = {0.041, 0.048, 0.038};
  constexpr int kBatch = 2000;
  Calibration c;
  for (int i = 0; i < 3; ++i) {
    AnchorCalibration a;
    a.bias0_m = kBias_m[i];
    a.sigma_m = kSigma_m[i];
    a.bias0_u_m = kSigma_m[i] / std::sqrt(static_cast<double>(kBatch));
    a.n_samples = kBatch;
    a.status = SolveStatus::kOk;
    c.anchors.push_back(a);
  }
  return c;
}

namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// c with Phi(c) = 1 - q, by bisection (q in (0, 0.5)); 200 halvings of [0, 40] reach 1e-15.
double upper_quantile(double q) {
  double lo = 0, hi = 40;
  for (int k = 0; k < 200 && hi - lo > 1e-15; ++k) {
    const double mid = 0.5 * (lo + hi);
    (1.0 - normal_cdf(mid) > q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Standard deviation of N(0, 1) truncated to [-c, c], c the upper q quantile (step 4).
double trimmed_sigma_factor(double q) {
  if (q <= 0) return 1.0;
  const double c = upper_quantile(q);
  const double phi = std::exp(-0.5 * c * c) / std::sqrt(2.0 * std::numbers::pi);
  return std::sqrt(1.0 - 2.0 * c * phi / (1.0 - 2.0 * q));
}

struct Fit {
  double b0 = 0, b1 = 0;
  double sigma = 0;       // residual standard deviation, n - p dof
  double u0 = 0, u1 = 0;  // standard errors of b0, b1
  bool degenerate = false;
};

// Least-squares fit of e on x over `idx` (constant: b1 = 0).
Fit fit(const std::vector<double>& x, const std::vector<double>& e, const std::vector<int>& idx,
        bool affine) {
  Fit f;
  const double n = static_cast<double>(idx.size());
  double mx = 0, me = 0;
  for (int k : idx) {
    mx += x[static_cast<std::size_t>(k)];
    me += e[static_cast<std::size_t>(k)];
  }
  mx /= n;
  me /= n;
  double sxx = 0, sxe = 0;
  for (int k : idx) {
    const double dx = x[static_cast<std::size_t>(k)] - mx;
    sxx += dx * dx;
    sxe += dx * (e[static_cast<std::size_t>(k)] - me);
  }
  // Affine fit needs spread in x: relative to the distances' scale (named tolerance).
  constexpr double kRelSpread = 1e-9;
  if (affine && sxx <= kRelSpread * kRelSpread * std::max(1.0, mx * mx) * n) {
    f.degenerate = true;
    affine = false;
  }
  f.b1 = affine ? sxe / sxx : 0.0;
  f.b0 = me - f.b1 * mx;
  const int p = affine ? 2 : 1;
  double ss = 0;
  for (int k : idx) {
    const double r = e[static_cast<std::size_t>(k)] - f.b0 - f.b1 * x[static_cast<std::size_t>(k)];
    ss += r * r;
  }
  f.sigma = n > p ? std::sqrt(ss / (n - p)) : 0.0;
  if (affine) {
    f.u1 = f.sigma / std::sqrt(sxx);
    f.u0 = f.sigma * std::sqrt(1.0 / n + mx * mx / sxx);
  } else {
    f.u0 = f.sigma / std::sqrt(n);
  }
  return f;
}

}  // namespace

AnchorCalibration calibrate_anchor(std::span<const double> range_m, std::span<const double> truth_m,
                                   const CalibrationOptions& opts) {
  const std::string err = opts.validate();
  UWB_CHECK(err.empty(), err.c_str());
  AnchorCalibration out;
  out.n_samples = static_cast<int>(range_m.size());
  if (range_m.size() != truth_m.size()) return out;  // kInvalidInput
  const std::size_t n = range_m.size();
  std::vector<double> x(n), e(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(range_m[k]) || !std::isfinite(truth_m[k])) return out;  // kInvalidInput
    x[k] = truth_m[k];
    e[k] = range_m[k] - truth_m[k];  // step 1
  }
  const double n_d = static_cast<double>(n);
  const auto trim = static_cast<std::size_t>(std::floor(opts.trim_fraction_per_side * n_d));
  if (n < 2 * trim + static_cast<std::size_t>(opts.min_samples)) {
    out.status = SolveStatus::kTooFewMeasurements;
    return out;
  }
  const bool affine = opts.bias_shape == BiasShape::kAffine;
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  Fit f = fit(x, e, idx, affine);  // step 2
  if (trim > 0) {                  // step 3: drop the trim most extreme on each side of the fit
    std::vector<double> r(n);
    for (std::size_t k = 0; k < n; ++k) r[k] = e[k] - f.b0 - f.b1 * x[k];
    std::sort(idx.begin(), idx.end(), [&](int a, int b) {
      return r[static_cast<std::size_t>(a)] < r[static_cast<std::size_t>(b)];
    });
    idx = std::vector<int>(idx.begin() + static_cast<std::ptrdiff_t>(trim),
                           idx.end() - static_cast<std::ptrdiff_t>(trim));
    f = fit(x, e, idx, affine);
  }
  out.n_rejected = static_cast<int>(2 * trim);
  // step 4: sigma, corrected for the trimmed tails with the realised fraction trim / n.
  const double factor =
      opts.unbias_trimmed_sigma ? trimmed_sigma_factor(static_cast<double>(trim) / n_d) : 1.0;
  out.bias0_m = f.b0;
  out.bias_slope = f.b1;
  out.sigma_m = f.sigma / factor;
  out.bias0_u_m = f.u0 / factor;  // step 5, with the corrected sigma
  out.bias_slope_u = f.u1 / factor;
  out.status = f.degenerate ? SolveStatus::kDegenerateGeometry : SolveStatus::kOk;
  return out;
}

namespace {
/// The truth of one track at t (pair_ranges_with_truth's rule).
std::optional<Vec3> calibration_truth_at(std::span<const TruthRecord> track, double t, double max_gap_s) {
  if (track.empty() || t < track.front().t || t > track.back().t) return std::nullopt;
  const auto it = std::lower_bound(track.begin(), track.end(), t,
                                   [](const TruthRecord& r, double v) { return r.t < v; });
  const Vec3 b(it->x, it->y, it->z);
  if (it->t == t) return b;
  const TruthRecord& ra = *(it - 1);
  const Vec3 a(ra.x, ra.y, ra.z);
  if (it->t - ra.t > max_gap_s) return std::nullopt;
  const double w = (t - ra.t) / (it->t - ra.t);
  return Vec3(a + w * (b - a));
}
}  // namespace

RangeTruthSamples pair_ranges_with_truth(std::span<const RangeRecord> ranges, std::string_view tag,
                                         std::string_view anchor, std::span<const TruthRecord> tag_truth,
                                         std::span<const TruthRecord> anchor_truth, double max_gap_s) {
  for (const auto track : {tag_truth, anchor_truth})
    for (std::size_t i = 1; i < track.size(); ++i)
      UWB_CHECK(track[i].t >= track[i - 1].t, "pair_ranges_with_truth: truth must be sorted by time");
  RangeTruthSamples out;
  for (const RangeRecord& g : ranges) {
    if (g.tag != tag || g.anchor != anchor) continue;
    const auto pt = calibration_truth_at(tag_truth, g.t, max_gap_s);
    const auto pa = calibration_truth_at(anchor_truth, g.t, max_gap_s);
    if (!pt || !pa) {
      ++out.no_truth;
      continue;
    }
    out.range_m.push_back(g.range_m);
    out.truth_m.push_back((*pt - *pa).norm());
  }
  return out;
}

}  // namespace uwb::follow
