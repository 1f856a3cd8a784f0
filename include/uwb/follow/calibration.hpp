/// @file calibration.hpp
/// Per-anchor range calibration of thesis 3.1.2 ("UWB characterisation and calibration"):
/// ranges rho measured by each anchor against ground-truth distances rho_bar (MOCAP in the
/// thesis), giving the bias beta_i of eq. (3.2) and the standard deviation sigma_i of eta_i,
/// as in Table 3.1 (a1: 584 / 41 mm, a2: 695 / 48 mm, a3: 617 / 38 mm, batches of 2000 samples).
///
/// Method (Type A evaluation, GUM 4.2):
///  1. Residuals e_k = rho_k - rho_bar_k.
///  2. Bias fit. Constant (the thesis found beta independent of rho_bar, Fig. 3.5-a):
///     beta = mean(e). Affine (model::RangeBias, beta(rho_bar) = b0 + b1 rho_bar): ordinary least
///     squares of e on rho_bar.
///  3. Outlier removal (the thesis removed "around 0.5 %" of each batch without giving its
///     rule). Ours: against the fit of step 2, drop the floor(q n) samples with the most negative
///     residuals and the floor(q n) with the most positive, q = trim_fraction_per_side = 0.25 %,
///     so 0.5 % in all; then refit on the kept samples.
///  4. sigma = experimental standard deviation of the kept residuals about the fit
///     (n_kept - p degrees of freedom, p = 1 or 2 fitted parameters). Trimming both Gaussian tails
///     at the q quantiles shrinks the standard deviation (by 2.2 % for q = 0.25 %); with
///     `unbias_trimmed_sigma` (default) sigma is divided by the truncated-normal factor
///     sqrt(1 - 2 c phi(c) / (1 - 2 q)), c = Phi^{-1}(1 - q), so it estimates the sigma of the
///     untrimmed Gaussian noise. The thesis does not say whether it corrected; its sigma_i may be
///     the uncorrected one.
///  5. The bias's Type A standard uncertainty: sigma / sqrt(n_kept) for the constant bias, the
///     OLS standard error of b0 for the affine one (and of b1).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/status.hpp"
#include "uwb/model/range_model.hpp"

namespace uwb::follow {

enum class BiasShape {
  kConstant,  ///< beta = b0 (thesis 3.1.2, Table 3.1)
  kAffine,    ///< beta(rho_bar) = b0 + b1 rho_bar (model::RangeBias); needs several distances
};

struct CalibrationOptions {
  BiasShape bias_shape = BiasShape::kConstant;
  double trim_fraction_per_side = 0.0025;  ///< q: fraction dropped at each tail, in [0, 0.25)
  bool unbias_trimmed_sigma = true;        ///< correct sigma for the trimmed tails (step 4)
  int min_samples = 10;                    ///< fewer kept samples: kTooFewMeasurements (>= 3)
  double sigma_floor_m = 1e-3;             ///< RangeSigma floor of the produced model (> 0)

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

/// One anchor's calibration: a small value type, convertible to model::RangeModel.
struct AnchorCalibration {
  double bias0_m = 0;       ///< b0 [m]
  double bias_slope = 0;    ///< b1 (0 for a constant bias)
  double sigma_m = 0;       ///< sigma of eta [m]
  double bias0_u_m = 0;     ///< Type A standard uncertainty of b0 [m]
  double bias_slope_u = 0;  ///< Type A standard uncertainty of b1
  int n_samples = 0;        ///< samples given
  int n_rejected = 0;       ///< samples removed as outliers (step 3)
  SolveStatus status = SolveStatus::kInvalidInput;

  /// beta(rho) = b0 + b1 rho and a constant sigma (floored at `sigma_floor_m`).
  model::RangeModel to_range_model(double sigma_floor_m = 1e-3) const;
};

/// Calibrates one anchor from paired samples: `range_m[k]` measured, `truth_m[k]` true distance.
/// Statuses: kInvalidInput (sizes differ, or a non-finite sample; nothing is fitted),
/// kTooFewMeasurements (fewer than min_samples kept), kDegenerateGeometry (affine with all truth
/// distances equal: the constant fit is returned instead, slope 0), else kOk.
/// Precondition (UWB_CHECK): opts valid. Never NaN.
AnchorCalibration calibrate_anchor(std::span<const double> range_m, std::span<const double> truth_m,
                                   const CalibrationOptions& opts = {});

/// All anchors of a rig (the follower's three), in anchor order.
struct Calibration {
  std::vector<AnchorCalibration> anchors;
  /// One RangeModel per anchor, for locate_leader().
  std::vector<model::RangeModel> range_models(double sigma_floor_m = 1e-3) const;
  /// True when every anchor's status is kOk.
  bool ok() const;
};

/// The thesis's Table 3.1 as a Calibration (constant bias, n = 2000 per batch; uncertainty
/// sigma / sqrt(2000), rejected counts not given by the thesis: left 0).
Calibration thesis_table_3_1();

/// Samples for calibrate_anchor from records: each `range` record of `tag` to `anchor` paired
/// with the true tag-anchor distance at the range's time, from the truth tracks of the tag and
/// of the anchor (each sorted by t, checked). Truth at t: the sample at t if there is one, else
/// the linear blend of the two samples around t; none outside a track's span or between two
/// samples more than `max_gap_s` apart (such ranges are counted in `no_truth`, not paired).
struct RangeTruthSamples {
  std::vector<double> range_m;  ///< measured ranges, in record order
  std::vector<double> truth_m;  ///< true distances at their times
  std::size_t no_truth = 0;     ///< ranges of the pair without truth at their time
};
RangeTruthSamples pair_ranges_with_truth(std::span<const RangeRecord> ranges, std::string_view tag,
                                         std::string_view anchor, std::span<const TruthRecord> tag_truth,
                                         std::span<const TruthRecord> anchor_truth,
                                         double max_gap_s = 1.0);

}  // namespace uwb::follow
