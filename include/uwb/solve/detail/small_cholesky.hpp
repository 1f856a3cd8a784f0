/// @file small_cholesky.hpp
/// Cholesky factorisation, solve and inverse of a small fixed-size symmetric matrix (the 2x2 /
/// 3x3 normal matrices of the fixed-size solvers), written out so that the compiler unrolls
/// them: Eigen's LLT for fixed sizes goes through its blocked, dynamic-loop kernels, which cost
/// more than the arithmetic at these sizes. Same acceptance rule as Eigen::LLT: a pivot that is
/// not > 0 (or not finite) fails the factorisation.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace uwb::solve::detail {

/// Lower-triangular L with A = L L^T, reading only A's lower triangle. False when A is not
/// (numerically) positive definite; L is then unspecified.
template <int D>
[[gnu::always_inline]] inline bool cholesky(const Eigen::Matrix<double, D, D>& A, Eigen::Matrix<double, D, D>& L) {
  for (int j = 0; j < D; ++j) {
    double s = A(j, j);
    for (int k = 0; k < j; ++k) s -= L(j, k) * L(j, k);
    if (!(s > 0) || !std::isfinite(s)) return false;
    const double d = std::sqrt(s);
    L(j, j) = d;
    for (int i = j + 1; i < D; ++i) {
      double t = A(i, j);
      for (int k = 0; k < j; ++k) t -= L(i, k) * L(j, k);
      L(i, j) = t / d;
    }
  }
  return true;
}

/// x with L L^T x = b.
template <int D>
[[gnu::always_inline]] inline Eigen::Matrix<double, D, 1> cholesky_solve(const Eigen::Matrix<double, D, D>& L,
                                           const Eigen::Matrix<double, D, 1>& b) {
  Eigen::Matrix<double, D, 1> y;
  for (int i = 0; i < D; ++i) {
    double t = b(i);
    for (int k = 0; k < i; ++k) t -= L(i, k) * y(k);
    y(i) = t / L(i, i);
  }
  for (int i = D - 1; i >= 0; --i) {
    double t = y(i);
    for (int k = i + 1; k < D; ++k) t -= L(k, i) * y(k);
    y(i) = t / L(i, i);
  }
  return y;
}

/// (L L^T)^-1, symmetric.
template <int D>
Eigen::Matrix<double, D, D> cholesky_inverse(const Eigen::Matrix<double, D, D>& L) {
  // M = L^-1 (lower), then A^-1 = M^T M.
  Eigen::Matrix<double, D, D> M = Eigen::Matrix<double, D, D>::Zero();
  for (int j = 0; j < D; ++j) {
    M(j, j) = 1.0 / L(j, j);
    for (int i = j + 1; i < D; ++i) {
      double t = 0;
      for (int k = j; k < i; ++k) t -= L(i, k) * M(k, j);
      M(i, j) = t / L(i, i);
    }
  }
  Eigen::Matrix<double, D, D> inv;
  for (int i = 0; i < D; ++i)
    for (int j = 0; j <= i; ++j) {
      double t = 0;
      for (int k = i; k < D; ++k) t += M(k, i) * M(k, j);
      inv(i, j) = inv(j, i) = t;
    }
  return inv;
}

/// The 1-norm (largest absolute column sum).
template <int D>
double norm1(const Eigen::Matrix<double, D, D>& A) {
  double best = 0;
  for (int j = 0; j < D; ++j) {
    double s = 0;
    for (int i = 0; i < D; ++i) s += std::abs(A(i, j));
    best = s > best ? s : best;
  }
  return best;
}

}  // namespace uwb::solve::detail
