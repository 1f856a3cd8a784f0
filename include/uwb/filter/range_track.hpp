/// @file range_track.hpp
/// A constant-velocity track updated by every two-way range as it arrives (a "tightly coupled"
/// range filter, the on-board form of thesis 3.1.1's Kalman tracking): a constant-velocity EKF
/// (model::ConstantVelocity<D>, white acceleration of density q; ExtendedKalmanFilter<2D> when
/// the consider range biases below are off, its Schmidt-Kalman form when on) and one scalar
/// range update per record, bias-corrected by the range model (inverse of eq. (3.2)) and gated by the filter's
/// chi-square gate and re-open rule (gating.hpp). It gives one estimate per range arrival, so a
/// consumer never holds a stale fix for long, and it needs no epoch grouping: an epoch with one
/// anchor missing, or with two anchors that share (x, y), still moves the track.
///
/// Start. The track (re)starts from a multilateration fix (solve::solve_gauss_newton, 2-D at the
/// known height or 3-D as the options say) on the latest corrected range of each anchor seen
/// within `start_window_s`, as soon as that solve is `ok`; the fix's covariance is the start
/// position covariance and `initial_speed_sigma_mps` the velocity prior. A gap of more than
/// `max_gap_s` with no accepted range restarts it the same way.
///
/// Delayed ranges. A device that reports each range as an average over the last few exchanges
/// (or stamps it late) measures the tag where it was `range_delay_s` earlier. The measurement
/// model then reads h(x) = |p - range_delay_s * v - a| (the constant-velocity state's own
/// position at that earlier instant); 0 (default) is the plain |p - a|.
///
/// Adaptive range noise (off by default). With `adaptive_window` = N > 0 each anchor's range
/// variance is estimated from its own innovations by covariance matching (Mehra 1972,
/// "Approaches to adaptive filtering", IEEE TAC 17(5); Mohamed & Schwarz 1999, "Adaptive Kalman
/// filtering for INS/GPS", J. Geodesy 73): E[nu^2] = H P- H^T + R, so
///   R_hat <- R_hat + (nu^2 - H P- H^T - R_hat) / N
/// (exponential forgetting with an effective window of N innovations, started at
/// range_sigma_m^2), floored at adaptive_min_sigma_m^2. Accepted and gated innovations feed it
/// (leaving the gated ones out truncates the sample and drives R_hat down whenever the prior
/// sigma is too small); re-opened ones, whose P- is inflated, do not. The start fix keeps
/// range_sigma_m. It assumes white range noise: ranges whose errors are correlated in time (the
/// Hanyang files' 3-sample averages) give innovations smaller than H P- H^T + R and drive R_hat
/// to the floor, which is why it is off by default (docs/filters.md).
///
/// Consider range biases (on by default; Schmidt 1966, "Application of state-space methods to
/// navigation problems", Adv. Control Syst. 3; Simon 2006, "Optimal State Estimation", 7.5;
/// first-order Gauss-Markov processes after Brown & Hwang, "Introduction to Random Signals and
/// Applied Kalman Filtering", 4th ed., 2012). A range's error after the bias model is not white:
/// it holds a part that varies slowly with the tag's position (the bench bias model's residual
/// about its line: a smooth function of distance) and a part common to every anchor (the tag's
/// antenna delay and mounting, which a bench calibration transfers only approximately). A
/// filter that treats all of it as white fits those errors with small innovations and shrinks
/// P as if each range were new information, so its covariance is optimistic. RangeTrack
/// carries, besides [p; v], the covariance of one bias b_i per site anchor (standard deviation
/// consider_anchor_sigma_m, correlation time consider_anchor_tau_s) and of one common bias c
/// (consider_common_sigma_m, consider_common_tau_s): the range model is
///   z = h(x) + b_i + c + eta,   b, c first-order Gauss-Markov (phi = exp(-dt / tau)),
/// S includes the biases' variance and cross-covariance with [p; v], and the gain of [p; v] is
/// the optimal one given them, K_x = (P_xx H^T + P_xb) S^-1, while the biases' gain rows are
/// zero (they are "considered", not estimated: their mean stays 0 and their block of P the
/// stationary diag(sigma^2)). P is updated in Joseph form, exact for this sub-optimal gain. The
/// estimate moves little; P stops shrinking below what the biases allow. A (re)start fix gets
/// the covariance its ranges' biases give it (dp = (J^T J)^-1 J^T E db). Both sigmas 0 give the
/// plain EKF above, bit for bit.
///
/// Each estimate is a PositionRecord at the range's time with the track's position covariance
/// (the 2-D part in 2-D, z fixed at the known height with zero variance). No I/O.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uwb/core/records.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/model/range_model.hpp"
#include "uwb/solve/problem.hpp"

namespace uwb::filter {

/// A range to a known anchor seen by a constant-velocity state x = [p; v] (D each) with the
/// tag's position taken `delay_s` before the state's time: z = |p - delay_s v - a| + eta,
/// eta ~ N(0, sigma_m^2); in 2-D the tag's z is the fixed `height_m`. J_z_x = [u^T, -delay_s u^T]
/// with u the unit vector from the anchor to the delayed position (zero at the anchor itself,
/// TwrRange's rule, so S = R and the update leaves the state alone).
template <int D>
struct DelayedRangeMeasurement {
  static_assert(D == 2 || D == 3, "DelayedRangeMeasurement: D must be 2 or 3");
  static constexpr int kDim = 1;
  static constexpr int kN = 2 * D;
  using State = Eigen::Matrix<double, kN, 1>;
  using Vector = Eigen::Matrix<double, 1, 1>;
  using Jacobian = Eigen::Matrix<double, 1, kN>;
  using Noise = Eigen::Matrix<double, 1, 1>;

  Vec3 anchor = Vec3::Zero();  ///< anchor position [m]
  double sigma_m = 0.1;        ///< range standard deviation [m]; > 0
  double delay_s = 0;          ///< the range describes the tag this long before the state [s]
  double height_m = 0;         ///< D == 2: the tag's fixed z [m]

  Vector predict(const State& x, Jacobian* J_z_x = nullptr) const;
  Noise noise() const { return Noise(sigma_m * sigma_m); }
};

struct RangeTrackOptions {
  solve::Options solve;          ///< dim (2 or 3) and known height (dim 2) of the track and start fix
  model::RangeBias bias;         ///< range bias model (default none)
  /// Range standard deviation of the filter [m] (one number for every range; the scatter of
  /// the channel as it behaves for a moving tag, not a static bench figure). > 0.
  double range_sigma_m = 0.1;
  double q_m2ps3 = 1.0;          ///< acceleration density [m^2/s^3] (FixTrackerOptions' default)
  double initial_speed_sigma_mps = 1.5;  ///< velocity prior at a (re)start [m/s]; > 0
  double range_delay_s = 0;      ///< see the file comment; >= 0
  double start_window_s = 0.1;   ///< ranges this recent form the start fix [s]; > 0
  double max_gap_s = 2.0;        ///< no accepted range for longer restarts the track [s]; > 0
  KalmanOptions kalman;          ///< gate (0.999) and re-open rule
  /// Covariance-matching window of the adaptive range noise (see the file comment), in
  /// innovations per anchor (50: 5 s at one range per anchor every 0.1 s); 0 (default) keeps
  /// range_sigma_m fixed. >= 0.
  int adaptive_window = 0;
  /// Floor of the adaptive range sigma [m] (about the static bench scatter of a DWM1001). > 0.
  double adaptive_min_sigma_m = 0.02;
  /// Consider range biases (see the file comment). Standard deviation of each anchor's slowly
  /// varying range bias [m]: the scatter of the bench bias model about its line (`uwbkit
  /// hanyang fit`: 4.6 cm rms over all heights, 5.2 cm at 1 m). 0 switches the per-anchor
  /// states off. >= 0.
  double consider_anchor_sigma_m = 0.05;
  /// Correlation time of each anchor's bias (first-order Gauss-Markov) [s]: that bench
  /// residual's correlation length in distance (about 4 m: autocorrelation 0.61 at 2 m, 0.35
  /// at 4 m) crossed at a walking pace of 1.3 m/s. > 0.
  double consider_anchor_tau_s = 3.0;
  /// Standard deviation of a range bias common to every anchor [m]: the transfer of the bias
  /// model's constant (the tag's antenna delay, its mounting) to another tag or setup, taken as
  /// the same bench scatter. 0 switches it off. >= 0.
  double consider_common_sigma_m = 0.05;
  /// Correlation time of the common bias [s]; +infinity (default) makes it a random constant
  /// over the track. > 0.
  double consider_common_tau_s = std::numeric_limits<double>::infinity();

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

struct RangeTrackCounters {
  std::uint64_t ranges = 0;     ///< ranges taken
  std::uint64_t unknown = 0;    ///< ranges from an anchor not in the site (skipped)
  std::uint64_t waiting = 0;    ///< ranges before the track could start (no estimate)
  std::uint64_t accepted = 0;   ///< range updates accepted
  std::uint64_t gated = 0;      ///< range updates held out by the gate
  std::uint64_t reopened = 0;   ///< re-opens after a run of gated ranges
  std::uint64_t starts = 0;     ///< (re)starts from a multilateration fix
};

/// Covariance matching of a scalar measurement's noise variance from its innovations (the
/// estimator of RangeTrack's adaptive range noise; Mehra 1972, Mohamed & Schwarz 1999):
/// R_hat <- max(floor, R_hat + (nu^2 - H P- H^T - R_hat) / window).
struct CovarianceMatching {
  double r_m2 = 0.01;       ///< current estimate of R [m^2]
  double floor_m2 = 4e-4;   ///< lower bound of R [m^2]
  int window = 50;          ///< effective number of innovations (forgetting 1 / window); >= 1

  /// One innovation nu with innovation variance s = H P- H^T + r_m2 (computed with the current
  /// estimate).
  void add(double nu, double s) {
    const double sample = nu * nu - (s - r_m2);
    r_m2 += (sample - r_m2) / window;
    if (!(r_m2 >= floor_m2)) r_m2 = floor_m2;
  }
};

/// The track of one tag. Ranges must come in non-decreasing time.
class RangeTrack {
 public:
  /// Throws std::invalid_argument when opts do not validate.
  RangeTrack(Site site, RangeTrackOptions opts);
  ~RangeTrack();
  RangeTrack(RangeTrack&&) noexcept;
  RangeTrack& operator=(RangeTrack&&) noexcept;

  /// Takes one range; returns the estimate after it (none while the track cannot start, or for
  /// an unknown anchor or a non-finite range).
  std::optional<PositionRecord> push(const RangeRecord& r);

  const RangeTrackCounters& counters() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs a RangeTrack over `ranges` (sorted by t) and returns the estimates in order.
std::vector<PositionRecord> track_ranges(RangeTrack& track, std::span<const RangeRecord> ranges);

}  // namespace uwb::filter
