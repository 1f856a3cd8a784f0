/// @file fix_tracker.hpp
/// A constant-velocity track over a stream of position fixes, each with its own covariance: the
/// "Kalman filter for tracking" use of thesis 3.1.1, where a trilateration (or TDoA) fix is the
/// measurement. KalmanFilter<2D> with model::ConstantVelocity<D> (white acceleration of density
/// q) and PositionMeasurement<2D, D>{cov of the fix}; the filter's chi-square gate and re-open
/// rule (gating.hpp) hold out a fix that disagrees with the track. The first fix, and a fix more
/// than max_gap_s after the previous one, (re)start the track at the fix with a velocity prior
/// of initial_speed_sigma_mps. Used by the DTDoA pipeline (sync::DtdoaOptions::track) and by
/// `uwbkit hanyang run --track`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "uwb/core/check.hpp"
#include "uwb/filter/kalman_filter.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/filter/position_measurement.hpp"
#include "uwb/model/constant_velocity.hpp"

namespace uwb::filter {

struct FixTrackerOptions {
  /// Acceleration spectral density [m^2/s^3]: sqrt(q dt) is the velocity change expected over
  /// dt. 1 suits walking people (about 1 m/s of change over a second).
  double q_m2ps3 = 1.0;
  double initial_speed_sigma_mps = 1.5;  ///< velocity prior at a (re)start [m/s]; > 0
  double max_gap_s = 2.0;                ///< a longer gap between fixes restarts the track; > 0
  KalmanOptions kalman;                  ///< gate (probability 0.999) and re-open rule

  /// Empty when valid, otherwise "field: rule" for the first broken field.
  std::string validate() const;
};

struct FixTrackerCounters {
  std::uint64_t fixes = 0;     ///< fixes taken
  std::uint64_t gated = 0;     ///< fixes the gate held out (the estimate is the prediction)
  std::uint64_t reopened = 0;  ///< re-opens after a run of gated fixes (a true jump)
  std::uint64_t restarts = 0;  ///< restarts after a gap of more than max_gap_s
};

template <int D>
class FixTracker {
  static_assert(D == 2 || D == 3, "FixTracker: D must be 2 or 3");

 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  using Filter = KalmanFilter<2 * D>;

  struct Estimate {
    Vec p = Vec::Zero();      ///< position after this fix [m]
    Vec v = Vec::Zero();      ///< velocity [m/s]
    Mat cov = Mat::Zero();    ///< position covariance [m^2]
    UpdateStatus status = UpdateStatus::kAccepted;  ///< of this fix's update (a start: accepted)
    bool started = false;     ///< this fix (re)started the track
  };

  /// Precondition (UWB_CHECK): opts.validate() is empty.
  explicit FixTracker(const FixTrackerOptions& opts = {}) : o_(opts) {
    UWB_CHECK(opts.validate().empty(), "FixTracker: invalid options");
  }

  /// Takes the fix at t_s (non-decreasing; an equal time updates without a prediction).
  /// A non-finite fix or covariance leaves the track as it was (status kInvalidInput).
  Estimate push(double t_s, const Vec& p, const Mat& cov) {
    ++c_.fixes;
    Estimate e;
    const double dt = t_s - t_;
    if (!kf_ || dt > o_.max_gap_s) {
      if (!p.allFinite() || !cov.allFinite()) {
        e.status = UpdateStatus::kInvalidInput;
        return e;
      }
      if (kf_) ++c_.restarts;
      typename Filter::State x0 = Filter::State::Zero();
      x0.template head<D>() = p;
      typename Filter::Covariance P0 = Filter::Covariance::Zero();
      P0.template topLeftCorner<D, D>() = cov;
      const double sv = o_.initial_speed_sigma_mps;
      P0.template bottomRightCorner<D, D>().diagonal().setConstant(sv * sv);
      kf_.emplace(x0, P0, o_.kalman);
      e.started = true;
    } else {
      if (dt > 0) kf_->predict(model::ConstantVelocity<D>{dt, o_.q_m2ps3});
      e.status = kf_->update(PositionMeasurement<2 * D, D>{cov}, p).status;
      if (e.status == UpdateStatus::kGated) ++c_.gated;
      if (e.status == UpdateStatus::kReopened) ++c_.reopened;
    }
    if (dt > 0 || e.started) t_ = t_s;
    e.p = kf_->state().template head<D>();
    e.v = kf_->state().template tail<D>();
    e.cov = kf_->covariance().template topLeftCorner<D, D>();
    return e;
  }

  bool started() const noexcept { return kf_.has_value(); }
  const FixTrackerCounters& counters() const noexcept { return c_; }

 private:
  FixTrackerOptions o_;
  std::optional<Filter> kf_;
  double t_ = 0;
  FixTrackerCounters c_;
};

}  // namespace uwb::filter
