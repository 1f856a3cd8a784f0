/// @file model_concepts.hpp
/// What the filters ask of a model (STYLE.md habit 3: models are small value types, Jacobians
/// optional out-parameters). N is the filter's state size, M a measurement's size.
///
/// Process model (any of include/uwb/model/: ConstantVelocity, RandomWalk, RelativeMotion2D):
///     State predict(const State& x, Matrix* J_f_x = nullptr) const;   // f(x), J = df/dx
///     Matrix noise() const;                                          // Q
///     Matrix transition() const;                                     // F (linear models only)
/// Measurement model (PositionMeasurement, RangeMeasurement):
///     static constexpr int kDim = M;
///     Vector predict(const State& x, Jacobian* J_z_x = nullptr) const; // h(x), J = dh/dx (M x N)
///     Noise noise() const;                                            // R (M x M)
///     Jacobian observation() const;                                   // H (linear models only)
///     Vector residual(const Vector& z, const Vector& zhat) const;     // optional: z - zhat
///                                                                     // (e.g. angle wrapping)
/// For the linear filter a model may be affine: the mean goes through predict(x), the
/// covariance through transition() / observation().
#pragma once

#include <Eigen/Core>
#include <concepts>

namespace uwb::filter {

template <int R, int C>
using Mat = Eigen::Matrix<double, R, C>;

template <class P, int N>
concept ProcessModel = requires(const P& p, const Mat<N, 1>& x, Mat<N, N>* J) {
  { p.predict(x, J) } -> std::convertible_to<Mat<N, 1>>;
  { p.noise() } -> std::convertible_to<Mat<N, N>>;
};

template <class P, int N>
concept LinearProcessModel = ProcessModel<P, N> && requires(const P& p) {
  { p.transition() } -> std::convertible_to<Mat<N, N>>;
};

template <class H, int N>
concept MeasurementModel = requires(const H& h, const Mat<N, 1>& x, Mat<H::kDim, N>* J) {
  { h.predict(x, J) } -> std::convertible_to<Mat<H::kDim, 1>>;
  { h.noise() } -> std::convertible_to<Mat<H::kDim, H::kDim>>;
};

template <class H, int N>
concept LinearMeasurementModel = MeasurementModel<H, N> && requires(const H& h) {
  { h.observation() } -> std::convertible_to<Mat<H::kDim, N>>;
};

namespace detail {
/// z - zhat, or the model's own residual when it has one.
template <class H>
Mat<H::kDim, 1> residual(const H& h, const Mat<H::kDim, 1>& z, const Mat<H::kDim, 1>& zhat) {
  if constexpr (requires { { h.residual(z, zhat) } -> std::convertible_to<Mat<H::kDim, 1>>; })
    return h.residual(z, zhat);
  else
    return z - zhat;
}
}  // namespace detail

}  // namespace uwb::filter
