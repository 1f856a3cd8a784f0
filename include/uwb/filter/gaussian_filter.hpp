/// @file gaussian_filter.hpp
/// The state, covariance and measurement update shared by KalmanFilter and ExtendedKalmanFilter
/// (kalman_filter.hpp, extended_kalman_filter.hpp): a Gaussian N(x, P) of fixed size N, on
/// fixed-size Eigen storage, so that predict and update allocate nothing.
///
/// Update (correct()) from a linearised measurement: innovation y, Jacobian H (M x N), noise R:
///     S = H P H^T + R                                   (symmetrised)
///     d^2 = y^T S^-1 y,  gate and re-open as in gating.hpp
///     K = P H^T S^-1                                    (Cholesky solve of S K^T = H P; no inverse)
///     x <- x + K y
///     P <- (I - K H) P (I - K H)^T + K R K^T            (Joseph form, [BLK01] ch. 5)
/// The Joseph form is evaluated without forming I - K H: with A = P - K (H P),
/// (I - K H) P (I - K H)^T = A - (A H^T) K^T, so the update costs O(N^2 M), not O(N^3). It keeps
/// P symmetric positive semi-definite for any gain, where P - K H P loses it to rounding once
/// K H is close to the identity; the result is symmetrised once more.
/// Prediction (propagate()): x <- f(x), P <- F P F^T + Q, symmetrised.
///
/// Invariants: x and P are finite, P is symmetric. Every numerical failure (non-finite input, S
/// not positive definite) leaves them unchanged and is a status, never NaN.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <limits>

#include "uwb/core/check.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/filter/update.hpp"

namespace uwb::filter {

template <int N>
class GaussianFilter {
  static_assert(N >= 1, "GaussianFilter: N must be >= 1");

 public:
  static constexpr int kDim = N;
  using State = Eigen::Matrix<double, N, 1>;
  using Covariance = Eigen::Matrix<double, N, N>;

  /// Precondition (UWB_CHECK): opts.validate() is empty, x0 and P0 finite.
  GaussianFilter(const State& x0, const Covariance& P0, const KalmanOptions& opts = {})
      : opts_(checked(opts)), gates_(opts.gate.probability) {
    reset(x0, P0);
  }

  const State& state() const noexcept { return x_; }
  const Covariance& covariance() const noexcept { return P_; }
  const KalmanOptions& options() const noexcept { return opts_; }
  /// The current run of consecutive gated updates (0 after any applied one).
  int consecutive_gated() const noexcept { return gated_run_; }

  /// Re-initialises the Gaussian (e.g. from a fix after kReopened) and clears the gated run.
  /// Precondition (UWB_CHECK): x and P finite. P is symmetrised.
  void reset(const State& x, const Covariance& P) {
    UWB_CHECK(x.allFinite() && P.allFinite(), "GaussianFilter::reset: x and P must be finite");
    x_ = x;
    P_ = 0.5 * (P + P.transpose());
    gated_run_ = 0;
  }

  /// The measurement update from a linearised measurement (file comment): innovation y,
  /// Jacobian H = dh/dx at the prior, noise covariance R.
  template <int M>
  UpdateResult<M> correct(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, N>& H,
                          const Eigen::Matrix<double, M, M>& R) {
    static_assert(M >= 1 && M <= kMaxGateDim, "measurement dimension out of range");
    using MatM = Eigen::Matrix<double, M, M>;
    using MatNM = Eigen::Matrix<double, N, M>;
    UpdateResult<M> out;
    out.consecutive_gated = gated_run_;
    if (!y.allFinite() || !H.allFinite() || !R.allFinite()) return out;  // kInvalidInput

    MatNM PHt = P_ * H.transpose();
    MatM S = H * PHt + R;
    S = 0.5 * (S + S.transpose());
    out.innovation = y;
    out.innovation_cov = S;
    Eigen::LLT<MatM> llt(S);
    if (degenerate(llt, S)) {
      out.status = UpdateStatus::kDegenerateInnovation;
      return out;
    }
    out.mahalanobis2 = y.dot(llt.solve(y));
    out.status = UpdateStatus::kAccepted;
    if (opts_.gate.enabled) {
      out.gate = gates_(M);
      if (out.mahalanobis2 > out.gate) {
        ++gated_run_;
        out.consecutive_gated = gated_run_;
        if (gated_run_ < opts_.gate.reopen_after) {
          out.status = UpdateStatus::kGated;
          return out;
        }
        // Re-open: the smallest inflation (powers of reopen_inflation) that lets y through.
        const MatM HPHt = S - R;
        double alpha = opts_.gate.reopen_inflation;
        MatM Sa = alpha * HPHt + R;
        Eigen::LLT<MatM> llta(Sa);
        while (!degenerate(llta, Sa) && y.dot(llta.solve(y)) > out.gate &&
               alpha * opts_.gate.reopen_inflation <= opts_.gate.max_inflation) {
          alpha *= opts_.gate.reopen_inflation;
          Sa = alpha * HPHt + R;
          llta.compute(Sa);
        }
        if (degenerate(llta, Sa)) {  // cannot happen for S positive definite; kept as a guard
          out.status = UpdateStatus::kDegenerateInnovation;
          return out;
        }
        P_ *= alpha;
        PHt *= alpha;
        S = Sa;
        llt = llta;
        out.innovation_cov = S;
        out.inflation = alpha;
        out.status = UpdateStatus::kReopened;
      }
    }
    gated_run_ = 0;
    out.consecutive_gated = 0;

    // K^T = S^-1 (H P) = S^-1 PHt^T (P symmetric).
    const Eigen::Matrix<double, M, N> Kt = llt.solve(PHt.transpose());
    x_.noalias() += Kt.transpose() * y;
    // Joseph form without I - K H (file comment).
    Covariance A = P_;
    A.noalias() -= Kt.transpose() * PHt.transpose();
    const MatNM AHt = A * H.transpose();
    const MatNM KR = Kt.transpose() * R;
    P_ = A;
    P_.noalias() -= AHt * Kt;
    P_.noalias() += KR * Kt;
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    return out;
  }

 protected:
  /// x <- x_new, P <- F P F^T + Q (all finite, else kInvalidInput and nothing changes).
  PredictStatus propagate(const State& x_new, const Covariance& F, const Covariance& Q) {
    if (!x_new.allFinite() || !F.allFinite() || !Q.allFinite()) return PredictStatus::kInvalidInput;
    Covariance P = F * P_ * F.transpose() + Q;
    if (!P.allFinite()) return PredictStatus::kInvalidInput;
    x_ = x_new;
    P_ = 0.5 * (P + P.transpose());
    return PredictStatus::kOk;
  }

 private:
  static const KalmanOptions& checked(const KalmanOptions& opts) {
    const std::string err = opts.validate();
    UWB_CHECK(err.empty(), err.c_str());
    return opts;
  }

  template <class Llt, class MatM>
  bool degenerate(const Llt& llt, const MatM& S) const {
    if (llt.info() != Eigen::Success) return true;
    const double smax = S.diagonal().maxCoeff();
    if (!(smax > 0) || !std::isfinite(smax)) return true;
    const auto d = llt.matrixLLT().diagonal();
    const double pmin = d.minCoeff();
    return !(pmin * pmin >= opts_.degenerate_rcond * smax);
  }

  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  KalmanOptions opts_;
  GateTable gates_;
  int gated_run_ = 0;
};

}  // namespace uwb::filter
