/// @file track_error.hpp
/// Error of an estimated track against a ground-truth track: the truth is interpolated linearly
/// in time at each estimate's time, and the 2-D (x, y) and 3-D errors are summarised as RMSE,
/// mean, percentiles and maximum. No I/O.
///
/// Interpolation rule (the one of the Hanyang authors' `localization_error_analysis.py`, which
/// is also the natural one): for an estimate at t, `before` is the last truth sample with
/// t_i <= t and `after` the first with t_i > t; the truth is the linear blend of the two. With
/// TruthEdge::kClamp an estimate before the first or after the last truth sample takes that
/// end sample (the script's behaviour); with kDrop it is not scored. The truth must be sorted
/// by time (checked).
///
/// Held scoring (held_track_error): a track that gives no fix on hard instants must not win by
/// its silence. At each instant of a reference clock (e.g. the timestamps of a published
/// estimator), the score takes our latest estimate at or before that instant (zero-order hold);
/// an instant before our first estimate is counted as missing and not scored.
///
/// NEES (position_nees): the squared Mahalanobis distance e^T C^-1 e of the error e under the
/// estimate's own covariance C; for a consistent estimator it is chi-square with dim degrees of
/// freedom (in 2-D: mean 2, 0.3 % above chi2_2(0.997) = -2 ln 0.003).
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "uwb/core/records.hpp"
#include "uwb/core/types.hpp"

namespace uwb::solve {

/// What to do with estimates outside the truth's time span.
enum class TruthEdge { kClamp, kDrop };

struct TrackErrorOptions {
  TruthEdge edge = TruthEdge::kClamp;
  /// Added to the interpolated truth z before the 3-D error (e.g. a tag antenna above the
  /// GNSS reference point). 0 by default; it never affects the 2-D error.
  double truth_z_offset_m = 0;
  /// Largest gap between the two truth samples that bracket an estimate; an estimate inside a
  /// longer gap is not scored. Infinity (default) scores everything.
  double max_truth_gap_s = std::numeric_limits<double>::infinity();
};

/// Summary of one error series (metres). All zero when `n == 0`.
struct ErrorStats {
  std::size_t n = 0;
  double rmse = 0, mean = 0, median = 0, p90 = 0, p95 = 0, max = 0;
};

struct TrackError {
  std::vector<double> t;          ///< times of the scored estimates [s]
  std::vector<std::size_t> index; ///< their indices in the estimate span
  std::vector<Vec3> truth;        ///< interpolated truth at each scored estimate (z offset added)
  std::vector<double> err_2d_m;   ///< horizontal error per scored estimate
  std::vector<double> err_3d_m;   ///< 3-D error per scored estimate
  ErrorStats stats_2d, stats_3d;
  std::size_t n_dropped = 0;      ///< estimates not scored (edge rule or truth gap)
};

/// Linear interpolation of the truth at t (the rule above). Returns false when t is outside
/// the truth span and `edge` is kDrop, or the bracketing gap exceeds `max_gap_s`, or truth is
/// empty.
bool interpolate_truth(std::span<const TruthRecord> truth, double t, Vec3& p_out,
                       TruthEdge edge = TruthEdge::kClamp,
                       double max_gap_s = std::numeric_limits<double>::infinity());

/// Scores `estimates` (any order) against `truth` (sorted by t).
TrackError track_error(std::span<const TruthRecord> truth, std::span<const PositionRecord> estimates,
                       const TrackErrorOptions& opts = {});

/// Scores at reference instants with a zero-order hold (see the file comment).
struct HeldTrackError {
  /// One entry per scored instant: t = the instant, index = the held estimate's index in the
  /// estimate span, truth and errors at the instant.
  TrackError err;
  std::vector<double> hold_s;   ///< per scored instant: instant - held estimate's time [s]
  std::size_t n_instants = 0;   ///< instants given
  std::size_t n_missing = 0;    ///< instants before our first estimate (not scored)
  std::size_t n_held_long = 0;  ///< scored instants held longer than `long_hold_s`
  double long_hold_s = 0;       ///< the threshold used for n_held_long [s]
};

/// Zero-order-hold score of `estimates` (sorted by t, checked) at `instants` (any order) against
/// `truth` (sorted by t). An instant whose truth cannot be interpolated under `opts` counts in
/// err.n_dropped. Holds strictly longer than long_hold_s (>= 0) count in n_held_long.
HeldTrackError held_track_error(std::span<const TruthRecord> truth,
                                std::span<const PositionRecord> estimates,
                                std::span<const double> instants, const TrackErrorOptions& opts = {},
                                double long_hold_s = 0.5);

/// Percentile q in [0, 100] of `values`: uwb::quantile (core/stats.hpp) at q / 100, linear
/// interpolation between order statistics (the numpy default). 0 for an empty input.
double percentile(std::vector<double> values, double q);

/// Summary statistics of a series of non-negative errors.
ErrorStats error_stats(const std::vector<double>& err_m);

/// Normalised estimation error squared of one position estimate, e^T P^-1 e over the first
/// `dim` axes (1, 2 or 3) of the error `err_m` = estimate - truth and of the covariance `cov`
/// (its top-left dim x dim block: the 2-D NEES of a 3-D fix is that of its x, y marginal). A
/// calibrated covariance gives NEES ~ chi-square with `dim` degrees of freedom (mean dim).
/// +infinity when that block is not positive definite (a covariance that claims certainty).
double position_nees(const Vec3& err_m, const Mat3& cov, int dim);

/// Consistency of a series of NEES values of one dimension: their mean (dim when calibrated),
/// median, and the share above the chi-square quantile of `prob` (the share of estimates outside
/// their own `prob` ellipse or ellipsoid: 1 - prob when calibrated). All zero when empty; the
/// mean is infinite when any value is.
struct NeesStats {
  std::size_t n = 0;
  double mean = 0;
  double median = 0;
  double threshold = 0;  ///< the chi-square quantile of prob with dim degrees of freedom
  double outside = 0;    ///< share of values above threshold
};
NeesStats nees_stats(std::span<const double> nees, int dim, double prob = 0.997);

/// 2-D NEES (position_nees, dim 2) of each estimate against the interpolated truth (same rule
/// and options as track_error; the covariance is the record's xx, xy, yy), summarised by
/// nees_stats at 99.7 %. Appends per-estimate values to `per_estimate` when given (in the order
/// of the scored estimates).
NeesStats nees_2d_stats(std::span<const TruthRecord> truth, std::span<const PositionRecord> est,
                        const TrackErrorOptions& opts = {}, std::vector<double>* per_estimate = nullptr);

}  // namespace uwb::solve
