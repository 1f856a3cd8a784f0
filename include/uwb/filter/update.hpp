/// @file update.hpp
/// What the Kalman filters' predict() and update() return (STYLE.md habit 4): a status enum and,
/// for an update, the innovation, its covariance and the gate decision. Never NaN: when nothing
/// could be computed the fields are zero.
#pragma once

#include <Eigen/Core>
#include <string_view>

namespace uwb::filter {

enum class UpdateStatus {
  kAccepted,              ///< d^2 within the gate (or gating off): state and covariance updated
  kGated,                 ///< d^2 beyond the gate: state and covariance unchanged
  kReopened,              ///< the reopen_after-th consecutive gated update, applied with an
                          ///< inflated prior covariance (gating.hpp)
  kDegenerateInnovation,  ///< S = H P H^T + R not positive definite (to degenerate_rcond):
                          ///< state and covariance unchanged
  kInvalidInput,          ///< non-finite measurement, prediction, Jacobian or noise: unchanged
};

constexpr std::string_view to_string(UpdateStatus s) noexcept {
  switch (s) {
    case UpdateStatus::kAccepted: return "accepted";
    case UpdateStatus::kGated: return "gated";
    case UpdateStatus::kReopened: return "reopened";
    case UpdateStatus::kDegenerateInnovation: return "degenerate-innovation";
    case UpdateStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

/// True when the update changed the state (kAccepted or kReopened).
constexpr bool applied(UpdateStatus s) noexcept {
  return s == UpdateStatus::kAccepted || s == UpdateStatus::kReopened;
}

enum class PredictStatus {
  kOk,            ///< state and covariance propagated
  kInvalidInput,  ///< the model gave a non-finite state, Jacobian or noise: state unchanged
};

constexpr std::string_view to_string(PredictStatus s) noexcept {
  return s == PredictStatus::kOk ? "ok" : "invalid-input";
}

/// One measurement update of dimension M.
template <int M>
struct UpdateResult {
  using Vector = Eigen::Matrix<double, M, 1>;
  using Matrix = Eigen::Matrix<double, M, M>;

  UpdateStatus status = UpdateStatus::kInvalidInput;
  Vector innovation = Vector::Zero();      ///< y = z - h(x^-) (the model's residual)
  Matrix innovation_cov = Matrix::Zero();  ///< S = H P^- H^T + R, with the P^- used (inflated
                                           ///< when kReopened)
  double mahalanobis2 = 0;   ///< d^2 = y^T S^-1 y at the un-inflated P^- (the NIS)
  double gate = 0;           ///< chi2_M(p) the update was held against (0 when gating is off)
  double inflation = 1;      ///< covariance factor applied before a kReopened update, else 1
  int consecutive_gated = 0; ///< the filter's run of gated updates after this one
};

}  // namespace uwb::filter
