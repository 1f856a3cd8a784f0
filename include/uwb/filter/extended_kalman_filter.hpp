/// @file extended_kalman_filter.hpp
/// Extended Kalman filter of fixed state size N, generic over process and measurement models
/// with Jacobians (model_concepts.hpp), e.g. ConstantVelocity3D with scalar RangeMeasurement
/// updates to known anchors (one per two-way range, as on-board UWB filters do).
///
///     predict:  x <- f(x),  F = df/dx at x,  P <- F P F^T + Q
///     update:   zhat = h(x), H = dh/dx at x, y = z - zhat (or h.residual(z, zhat)),
///               S = H P H^T + R, gate on y^T S^-1 y, Joseph-form update
/// The linearisation is the first-order one ([BLK01] ch. 10); the update itself is the shared
/// one of gaussian_filter.hpp. Every step is allocation-free and returns a status, never NaN.
#pragma once

#include "uwb/filter/gaussian_filter.hpp"
#include "uwb/filter/model_concepts.hpp"

namespace uwb::filter {

template <int N>
class ExtendedKalmanFilter : public GaussianFilter<N> {
 public:
  using Base = GaussianFilter<N>;
  using typename Base::Covariance;
  using typename Base::State;
  using Base::Base;

  /// Time update: x <- f(x), P <- F P F^T + Q with F the model's Jacobian at the prior.
  template <ProcessModel<N> Process>
  PredictStatus predict(const Process& f) {
    Covariance F;
    const State x = f.predict(this->state(), &F);
    return this->propagate(x, F, f.noise());
  }

  /// Measurement update linearised at the prior state.
  template <MeasurementModel<N> Measurement>
  UpdateResult<Measurement::kDim> update(const Measurement& h,
                                         const Eigen::Matrix<double, Measurement::kDim, 1>& z) {
    Eigen::Matrix<double, Measurement::kDim, N> H;
    const Eigen::Matrix<double, Measurement::kDim, 1> zhat = h.predict(this->state(), &H);
    return this->correct(detail::residual(h, z, zhat), H, h.noise());
  }

  /// Scalar convenience: update(h, z) for a one-dimensional measurement given as a double.
  template <MeasurementModel<N> Measurement>
    requires(Measurement::kDim == 1)
  UpdateResult<1> update(const Measurement& h, double z) {
    return update(h, Eigen::Matrix<double, 1, 1>(z));
  }
};

}  // namespace uwb::filter
