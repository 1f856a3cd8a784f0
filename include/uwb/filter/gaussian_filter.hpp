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
#include <cmath>
#include <limits>

#include "uwb/core/check.hpp"
#include "uwb/filter/kalman_options.hpp"
#include "uwb/filter/update.hpp"

namespace uwb::filter {

namespace detail {
/// The factorisation of a symmetric positive definite S (M x M) that the update solves with:
/// Cholesky, declared degenerate when it fails or its smallest pivot squared is below
/// rcond times S's largest diagonal entry (KalmanOptions::degenerate_rcond).
template <int M>
class SpdFactor {
 public:
  using MatM = Eigen::Matrix<double, M, M>;
  bool compute(const MatM& S, double rcond) {
    llt_.compute(S);
    if (llt_.info() != Eigen::Success) return false;
    const double smax = S.diagonal().maxCoeff();
    if (!(smax > 0) || !std::isfinite(smax)) return false;
    const double pmin = llt_.matrixLLT().diagonal().minCoeff();
    return pmin * pmin >= rcond * smax;
  }
  template <class Rhs>
  Eigen::Matrix<double, M, Rhs::ColsAtCompileTime> solve(const Rhs& b) const {
    return llt_.solve(b);
  }

 private:
  Eigen::LLT<MatM> llt_;
};

/// M = 1 (a range, a TDoA): S is a positive number and the solve a division by it; the
/// relative pivot test is vacuous for one pivot, so only S > 0 and finite is checked.
template <>
class SpdFactor<1> {
 public:
  using MatM = Eigen::Matrix<double, 1, 1>;
  bool compute(const MatM& S, double /*rcond*/) {
    s_ = S(0, 0);
    return s_ > 0 && std::isfinite(s_);
  }
  template <class Rhs>
  Eigen::Matrix<double, 1, Rhs::ColsAtCompileTime> solve(const Rhs& b) const {
    return b / s_;
  }

 private:
  double s_ = 1;
};
}  // namespace detail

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

    MatNM PHt = P_.lazyProduct(H.transpose());  // lazy: small fixed sizes, no GEMV kernel dispatch
    MatM S = H.lazyProduct(PHt) + R;
    S = 0.5 * (S + S.transpose());
    out.innovation = y;
    out.innovation_cov = S;
    detail::SpdFactor<M> fac;
    if (!fac.compute(S, opts_.degenerate_rcond)) {
      out.status = UpdateStatus::kDegenerateInnovation;
      return out;
    }
    out.mahalanobis2 = y.dot(fac.solve(y));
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
        bool ok = fac.compute(Sa, opts_.degenerate_rcond);
        while (ok && y.dot(fac.solve(y)) > out.gate &&
               alpha * opts_.gate.reopen_inflation <= opts_.gate.max_inflation) {
          alpha *= opts_.gate.reopen_inflation;
          Sa = alpha * HPHt + R;
          ok = fac.compute(Sa, opts_.degenerate_rcond);
        }
        if (!ok) {  // cannot happen for S positive definite; kept as a guard
          out.status = UpdateStatus::kDegenerateInnovation;
          return out;
        }
        P_ *= alpha;
        PHt *= alpha;
        out.innovation_cov = Sa;
        out.inflation = alpha;
        out.status = UpdateStatus::kReopened;
      }
    }
    gated_run_ = 0;
    out.consecutive_gated = 0;

    // K^T = S^-1 (H P) = S^-1 PHt^T (P symmetric).
    const Eigen::Matrix<double, M, N> Kt = fac.solve(PHt.transpose());
    x_.noalias() += Kt.transpose().lazyProduct(y);
    // Joseph form without I - K H (file comment), in three passes over N x N:
    //   A = P - K (P H^T)^T,  D = A H^T - K R,  P <- sym(A - D K^T)
    // (A - (A H^T) K^T + K R K^T = A - D K^T). Products are lazy: small fixed sizes.
    Covariance A;
    A.noalias() = P_ - Kt.transpose().lazyProduct(PHt.transpose());
    MatNM D = A.lazyProduct(H.transpose());
    D.noalias() -= Kt.transpose().lazyProduct(R);
    A.noalias() -= D.lazyProduct(Kt);
    P_.noalias() = 0.5 * (A + A.transpose());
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

  State x_ = State::Zero();
  Covariance P_ = Covariance::Identity();
  KalmanOptions opts_;
  GateTable gates_;
  int gated_run_ = 0;
};

}  // namespace uwb::filter
