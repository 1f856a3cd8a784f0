/// @file kalman_filter.hpp
/// Linear Kalman filter of fixed state size N, generic over linear process and measurement
/// models (model_concepts.hpp), e.g. the thesis's leader tracker: RelativeMotion2D (eq. (3.6))
/// with a PositionMeasurement of the trilateration fix (R of 3.1.2, P_0 = R).
///
///     predict:  x <- f(x) (= F x for a linear model),  P <- F P F^T + Q      F, Q from the model
///     update:   y = z - H x,  S = H P H^T + R,  gate on y^T S^-1 y,  Joseph-form update
/// (gaussian_filter.hpp for the update, gating.hpp for the gate and re-open rule). Every step
/// runs on fixed-size Eigen matrices and allocates nothing; each returns a status, never NaN.
#pragma once

#include "uwb/filter/gaussian_filter.hpp"
#include "uwb/filter/model_concepts.hpp"

namespace uwb::filter {

template <int N>
class KalmanFilter : public GaussianFilter<N> {
 public:
  using Base = GaussianFilter<N>;
  using typename Base::Covariance;
  using typename Base::State;
  using Base::Base;

  /// Time update with a linear process model: x <- f.predict(x), P <- F P F^T + Q.
  template <LinearProcessModel<N> Process>
  PredictStatus predict(const Process& f) {
    return this->propagate(f.predict(this->state()), f.transition(), f.noise());
  }

  /// Measurement update with a linear model: y = z - h.predict(x) (or h.residual), H from
  /// h.observation(), R from h.noise().
  template <LinearMeasurementModel<N> Measurement>
  UpdateResult<Measurement::kDim> update(const Measurement& h,
                                         const Eigen::Matrix<double, Measurement::kDim, 1>& z) {
    const Eigen::Matrix<double, Measurement::kDim, 1> zhat = h.predict(this->state());
    return this->correct(detail::residual(h, z, zhat), h.observation(), h.noise());
  }
};

}  // namespace uwb::filter
